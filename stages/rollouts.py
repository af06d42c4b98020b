"""`quadrl rollouts`: record the trained teacher on every curriculum level."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import rollouts as stage
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors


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
    with reported_errors():
        manifest = stage.run(loaded, teacher, terrain, out)
    typer.echo(f"rollouts: {manifest['samples']} samples -> {out}")
