"""`quadrl record`: one Rerun recording of one policy on one level, on demand (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import torch
import typer

from pipeline.evaluation.policies import TeacherPolicy
from pipeline.evaluation.run import POLICIES, evaluate_policy_on_level
from pipeline.params import LEVEL_NAMES
from pipeline.scene import build_scene
from pipeline.terrain.store import TerrainFileError, load_terrains
from pipeline.viz.episode import record_episode
from stages.common import ParamsOption, TerrainFolder, TeacherFolder, StudentFolder, load_params_or_exit


def record(
    policy: Annotated[str, typer.Option(help=f"Which policy: {' or '.join(POLICIES)}.")],
    level: Annotated[str, typer.Option(help=f"Terrain level: {', '.join(LEVEL_NAMES)}.")],
    params: ParamsOption = Path("params.yaml"),
    out: Annotated[Path | None, typer.Option(help="Rerun file to write (default: recordings/<policy>_<level>.rrd).")] = None,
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
    out = out or Path("recordings") / f"{policy}_{level}.rrd"
    try:
        terrains = load_terrains(terrain, "eval")
        torch.set_num_threads(1)
        teacher_policy = TeacherPolicy(teacher) if policy == "teacher" else None
        _, traces = evaluate_policy_on_level(policy, teacher_policy, student, loaded, terrains, level, episodes=1)
    except (FileNotFoundError, TerrainFileError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=1) from None
    record_episode(out, traces[0], terrains.levels[level], build_scene(terrains.levels[level]),
                   f"{policy} on {level}", loaded.evaluate.recording_mesh_vertices)
    typer.echo(
        f"{out}: {policy} on {level}, {traces[0].steps * traces[0].control_dt:.1f} s, "
        f"{'fell' if traces[0].fell else 'no fall'}, {out.stat().st_size / 1e6:.1f} MB (open with `rerun {out}`)"
    )
