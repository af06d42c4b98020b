"""`quadrl rollouts`: record the trained teacher on every curriculum level."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.student.stages import run_rollouts
from pipeline.terrain.store import TerrainFileError
from stages.common import ParamsOption, TerrainFolder, TeacherFolder, load_params_or_exit


def rollouts(
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
    out: Annotated[Path, typer.Option(help="Folder for the dataset (manifest.json + one .npy per field).")] = Path(
        "data/rollouts"
    ),
) -> None:
    """Run the teacher on every level and store proprio, privileged, teacher action, reward, dones, level, episode."""
    loaded = load_params_or_exit(params)
    try:
        manifest = run_rollouts(loaded, teacher, terrain, out)
    except (FileNotFoundError, TerrainFileError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(f"rollouts: {manifest['samples']} samples -> {out}")
