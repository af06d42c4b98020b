"""`quadrl record`: one Rerun recording of one policy on one level, on demand (a tool, not a stage)."""

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from pipeline.params import LEVEL_NAMES
from stages.common import ParamsOption, StudentFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors


class Policy(str, Enum):
    """The policies `quadrl evaluate` compares (`pipeline.runs.evaluate.POLICIES`, checked by a test)."""

    teacher = "teacher"
    student = "student"


Level = Enum("Level", {name: name for name in LEVEL_NAMES}, type=str)
"""The evaluation levels (`pipeline.params.LEVEL_NAMES`)."""


def record(
    policy: Annotated[Policy, typer.Option(help="Which policy.", case_sensitive=False)],
    level: Annotated[Level, typer.Option(help="Terrain level.", case_sensitive=False)],
    params: ParamsOption = Path("params.yaml"),
    out: Annotated[Path | None, typer.Option(help="Rerun file to write (default: data/recordings/<policy>_<level>.rrd).")] = None,
    teacher: TeacherFolder = Path("data/teacher"),
    student: StudentFolder = Path("data/student"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Run one evaluation episode (the same seed as `quadrl evaluate`) and save it as a Rerun recording."""
    from pipeline.runs import record as tool  # loads torch: only when the command runs, not for `--help`

    loaded = load_params_or_exit(params)
    out = out or Path("data/recordings") / f"{policy.value}_{level.value}.rrd"
    with reported_errors():
        trace = tool.run(loaded, policy.value, level.value, teacher, student, terrain, out)
    typer.echo(
        f"{out}: {policy.value} on {level.value}, {trace.steps * trace.control_dt:.1f} s, "
        f"{'fell' if trace.fell else 'no fall'}, {out.stat().st_size / 1e6:.1f} MB (open with `rerun {out}`)"
    )
