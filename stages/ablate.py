"""`quadrl ablate`: one teacher variant of the ablation matrix (the stage `ablate@...` runs one each)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.params import ParamsError
from pipeline.teacher.ablation import run_variant
from pipeline.teacher.checkpoints import CheckpointError
from pipeline.teacher.monitor import TrainingDivergedError
from pipeline.terrain.store import TerrainFileError
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit


def ablate(
    schedule: Annotated[str, typer.Option(help="Learning rate schedule: fixed, linear or adaptive.")],
    ent_coef: Annotated[float, typer.Option(help="Entropy coefficient c2.")],
    seed: Annotated[int, typer.Option(help="Training seed.")],
    out: Annotated[Path, typer.Option(help="Folder for the variant's model, training.csv and metrics.json.")],
    checkpoints: Annotated[Path, typer.Option(help="Resumable checkpoints of this variant.")],
    params: ParamsOption = Path("params.yaml"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train the default teacher with one schedule, entropy coefficient and seed at `ablate.total_timesteps`."""
    loaded = load_params_or_exit(params)
    try:
        summary = run_variant(loaded, schedule, ent_coef, seed, terrain, out, checkpoints)
    except ParamsError as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=2) from None
    except (TerrainFileError, TrainingDivergedError, CheckpointError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(
        f"ablate {summary['variant']}: {summary['timesteps']} steps in {summary['wall_time_s'] / 60:.1f} min, "
        f"final return {summary['final_return']:.1f} (peak {summary['peak_return']:.1f}), "
        f"success on {summary['hardest_level']} {summary['hardest_level_success']:.2f}"
    )
