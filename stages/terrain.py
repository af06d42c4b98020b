"""`quadrl terrain`: generate the curriculum terrains (training and evaluation sets)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import terrain as stage
from pipeline.runs.terrain import TerrainOutputs
from stages.common import ParamsOption, load_params_or_exit, reported_errors


def terrain(
    params: ParamsOption = Path("params.yaml"),
    out: Annotated[Path, typer.Option(help="Folder for the heightfield arrays and terrain.json.")] = Path(
        "data/terrain"
    ),
    previews: Annotated[Path, typer.Option(help="Folder for one PNG preview per level.")] = Path("reports/terrain"),
    recording: Annotated[Path, typer.Option(help="Rerun recording of the terrains as meshes.")] = Path(
        "data/recordings/terrain.rrd"
    ),
) -> None:
    """Generate the four curriculum levels from `terrain.seed` (and an evaluation set from `terrain.eval_seed`)."""
    settings = load_params_or_exit(params).terrain
    with reported_errors():
        metadata = stage.run(settings, TerrainOutputs(data_dir=out, preview_dir=previews, recording=recording))
    rows, cols = metadata["shape"]
    typer.echo(
        f"terrain: {len(metadata['levels'])} levels x {len(metadata['files'])} splits, "
        f"{settings.length:g} x {settings.width:g} m at {settings.resolution:g} m ({rows} x {cols}) -> {out}"
    )
