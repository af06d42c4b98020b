"""`quadrl rollouts`: record the trained teacher on every curriculum level."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import rollouts as stage
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors, timing_option


def rollouts(
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
    out: Annotated[Path, typer.Option(help="Folder for the dataset (manifest.json + one .npy per field).")] = Path(
        "data/rollouts"
    ),
    timing: timing_option("rollouts") = Path("reports/timing/rollouts.json"),
) -> None:
    """Run the teacher on every level and store proprio, command, privileged, teacher action, reward, dones, level, episode."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        manifest = stage.run(loaded, teacher, terrain, out, timing)
    typer.echo(f"rollouts: {manifest['samples']} samples -> {out}")
