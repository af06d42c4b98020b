"""`quadrl ablate`: one teacher variant of the ablation matrix (the stage `ablate@...` runs one each)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import ablate as stage
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit, reported_errors


def ablate(
    schedule: Annotated[str, typer.Option(help="Learning rate schedule: fixed, linear or adaptive.")],
    ent_coef: Annotated[float, typer.Option(help="Entropy coefficient c2.")],
    seed: Annotated[int, typer.Option(help="Training seed.")],
    out: Annotated[Path, typer.Option(help="Folder for the variant's model, training.csv and metrics.json.")],
    checkpoints: Annotated[Path, typer.Option(help="Resumable checkpoints of this variant.")],
    timing: Annotated[Path | None, typer.Option(
        help="Wall times of this variant (JSON; default reports/timing/ablate/<variant>.json).")] = None,
    params: ParamsOption = Path("params.yaml"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train the default teacher with one schedule, entropy coefficient and seed at `ablate.total_timesteps`."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        timing = timing or Path("reports/timing/ablate") / f"{stage.variant_name(schedule, ent_coef, seed)}.json"
        summary = stage.run(loaded, schedule, ent_coef, seed, terrain, out, checkpoints, timing)
    typer.echo(
        f"ablate {summary['variant']}: {summary['timesteps']} steps in {summary['timing']['wall_time_s'] / 60:.1f} min, "
        f"final return {summary['final_return']:.1f} (peak {summary['peak_return']:.1f}), "
        f"success on {summary['hardest_level']} {summary['hardest_level_success']:.2f}"
    )
