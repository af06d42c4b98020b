"""`quadrl ablate`: the teacher ablation grid (schedule x entropy coefficient x seed) as Ray tasks."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import ablate_grid as stage
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit, reported_errors


def ablate(
    out: Annotated[Path, typer.Option(
        help="Folder of the variants (<variant>/ with model, training.csv, metrics.json, config.json) and grid.json.")
    ] = Path("data/ablate"),
    checkpoints: Annotated[Path, typer.Option(help="Resumable checkpoints, <variant>/ each.")] = Path(
        "data/checkpoints/ablate"),
    timing: Annotated[Path, typer.Option(
        help="Folder of the variants' timing files (<variant>.json: wall times, host, CPU, Ray node).")] = Path(
        "reports/timing/ablate"),
    address: Annotated[str | None, typer.Option(
        help="Ray cluster to run on (host:port of `ray start --head`); default $RAY_ADDRESS, else a Ray instance "
             "started on this machine with ablate.local_cpus cores.")] = None,
    params: ParamsOption = Path("params.yaml"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train and evaluate every variant of `ablate.schedules` x `ablate.ent_coefs` x `ablate.seeds` at
    `ablate.total_timesteps`, `ablate.cpus_per_variant` cores each; finished variants whose configuration did
    not change are kept, not retrained."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        result = stage.run(loaded, terrain, stage.GridOutputs(out, checkpoints, timing), address=address,
                           log=typer.echo)
    typer.echo(f"ablate: {len(result['trained'])} variant(s) trained, {len(result['skipped'])} kept")
