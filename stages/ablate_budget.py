"""`quadrl ablate-budget`: the step budget at which the ablation's default cell walks (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError

from pipeline.params import ParamsError
from pipeline.runs import ablate_budget as tool
from pipeline.runs.ablate_budget import BudgetSettings
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit, reported_errors


def ablate_budget(
    seeds: Annotated[str | None, typer.Option(help="Seeds of the default cell, comma-separated (default 0,1).")] = None,
    max_timesteps: Annotated[int | None, typer.Option(help="Largest budget probed (default 3,000,000).")] = None,
    every: Annotated[int | None, typer.Option(help="Steps between evaluations (default 500,000).")] = None,
    episodes: Annotated[int | None, typer.Option(help="Flat episodes per evaluation (default ablate.eval_episodes).")] = None,
    target: Annotated[float | None, typer.Option(help="Distance per episode to reach, m (default 15).")] = None,
    penalty_start_scale: Annotated[float | None, typer.Option(
        help="Penalty curriculum: the penalties' weight scale at step 0, in [0, 1] (default 1: no curriculum).")] = None,
    penalty_ramp_steps: Annotated[int | None, typer.Option(
        help="Steps over which the penalty scale rises to 1 (default 500,000).")] = None,
    out: Annotated[Path, typer.Option(help="Folder for budget.csv, budget.md and run.json.")] = Path(
        "reports/experiments/ablation_budget"),
    address: Annotated[str | None, typer.Option(
        help="Ray cluster to run on; default $RAY_ADDRESS, else a Ray instance started on this machine.")] = None,
    params: ParamsOption = Path("params.yaml"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train the default ablation cell in segments and evaluate it on flat after each: the budget it needs."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        given = {"max_timesteps": max_timesteps, "every": every, "episodes": episodes, "target_distance_m": target,
                 "penalty_start_scale": penalty_start_scale, "penalty_ramp_steps": penalty_ramp_steps}
        try:
            if seeds is not None:
                given["seeds"] = [int(part) for part in seeds.split(",") if part.strip()]
        except ValueError:
            raise typer.BadParameter(f"expected comma-separated integers, got {seeds!r}", param_hint="--seeds") from None
        try:
            settings = BudgetSettings.model_validate({key: value for key, value in given.items() if value is not None})
        except ValidationError as error:
            raise ParamsError(f"ablate-budget options: {error}") from None
        tool.run(loaded, settings, terrain, out, address=address, log=typer.echo)
    typer.echo((out / "budget.md").read_text())
