"""`quadrl kl-probe`: the KL one PPO update causes, per learning rate, action noise and minibatch size: why
the KL-adaptive rate settles where it does (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError

from pipeline.params import ParamsError
from pipeline.runs import kl_probe as tool
from pipeline.runs.kl_probe import KLProbeSettings
from stages.common import ParamsOption, load_params_or_exit, reported_errors
from stages.tool_options import parse_numbers


def kl_probe(
    learning_rates: Annotated[str | None, typer.Option(
        help="Learning rates, comma-separated (default 1e-5,3e-5,1e-4,3e-4,1e-3).")] = None,
    log_stds: Annotated[str | None, typer.Option(
        help="Initial log stds of the policy, comma-separated (default -1.0,0.0).")] = None,
    num_minibatches: Annotated[str | None, typer.Option(help="Minibatches per epoch, comma-separated (default 4,1).")] = None,
    warmup_iterations: Annotated[int | None, typer.Option(
        help="PPO iterations before the probed rollout (default 0: the fresh policy).")] = None,
    out: Annotated[Path, typer.Option(help="Folder for kl.csv and summary.md.")] = Path("reports/experiments/adaptive_kl"),
    params: ParamsOption = Path("params.yaml"),
) -> None:
    """Take the teacher's PPO update from one rollout at each learning rate, action noise and minibatch count,
    and print the KL before each step as the adaptive rule sees it (training terrains generated in memory)."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        given = {"learning_rates": parse_numbers(learning_rates, float, "--learning-rates"),
                 "log_stds": parse_numbers(log_stds, float, "--log-stds"),
                 "num_minibatches": parse_numbers(num_minibatches, int, "--num-minibatches"),
                 "warmup_iterations": warmup_iterations}
        try:
            settings = KLProbeSettings.model_validate({key: value for key, value in given.items() if value is not None})
        except ValidationError as error:
            raise ParamsError(f"kl-probe options: {error}") from None
        tool.run(loaded, settings, out)
    typer.echo((out / "summary.md").read_text())
