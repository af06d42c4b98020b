"""`quadrl teacher`: train the PPO teacher on privileged + proprioceptive observations."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.teacher.monitor import TrainingDivergedError
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import TerrainFileError
from stages.common import ParamsOption, load_params_or_exit


def teacher(
    params: ParamsOption = Path("params.yaml"),
    terrain: Annotated[Path, typer.Option(help="Output folder of the terrain stage.")] = Path("data/terrain"),
    out: Annotated[Path, typer.Option(help="Folder for model.zip, vecnormalize.pkl, manifest.json.")] = Path(
        "data/teacher"
    ),
    checkpoints: Annotated[Path, typer.Option(help="Resumable checkpoints (kept between runs).")] = Path(
        "data/checkpoints/teacher"
    ),
    log: Annotated[Path, typer.Option(help="Per-iteration training log (CSV, DVC plots).")] = Path(
        "reports/teacher/training.csv"
    ),
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train the teacher with PPO (resuming from the last checkpoint of the same configuration)."""
    loaded = load_params_or_exit(params)
    try:
        manifest = train_teacher(
            loaded, terrain, TeacherOutputs(model_dir=out, checkpoint_dir=checkpoints, log_csv=log), progress
        )
    except (TerrainFileError, TrainingDivergedError, ValueError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(f"teacher: {manifest['timesteps']} steps in {manifest['wall_time_s'] / 60:.1f} min -> {out}")
