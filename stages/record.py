"""`quadrl record`: one Rerun recording of one policy on one level, on demand (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.params import LEVEL_NAMES
from pipeline.runs import record as tool
from pipeline.runs.evaluate import POLICIES
from stages.common import ParamsOption, StudentFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors


def record(
    policy: Annotated[str, typer.Option(help=f"Which policy: {' or '.join(POLICIES)}.")],
    level: Annotated[str, typer.Option(help=f"Terrain level: {', '.join(LEVEL_NAMES)}.")],
    params: ParamsOption = Path("params.yaml"),
    out: Annotated[Path | None, typer.Option(help="Rerun file to write (default: data/recordings/<policy>_<level>.rrd).")] = None,
    teacher: TeacherFolder = Path("data/teacher"),
    student: StudentFolder = Path("data/student"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Run one evaluation episode (the same seed as `quadrl evaluate`) and save it as a Rerun recording."""
    if policy not in POLICIES:
        typer.echo(f"error: --policy must be one of {list(POLICIES)}, got {policy!r}", err=True)
        raise typer.Exit(code=2)
    if level not in LEVEL_NAMES:
        typer.echo(f"error: --level must be one of {list(LEVEL_NAMES)}, got {level!r}", err=True)
        raise typer.Exit(code=2)
    loaded = load_params_or_exit(params)
    out = out or Path("data/recordings") / f"{policy}_{level}.rrd"
    with reported_errors():
        trace = tool.run(loaded, policy, level, teacher, student, terrain, out)
    typer.echo(
        f"{out}: {policy} on {level}, {trace.steps * trace.control_dt:.1f} s, "
        f"{'fell' if trace.fell else 'no fall'}, {out.stat().st_size / 1e6:.1f} MB (open with `rerun {out}`)"
    )
