"""`quadrl bench`: throughput of the simulation and of PPO, as a table (a tool, not a DVC stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import bench as tool
from pipeline.runs.bench import BenchSettings
from stages.common import ParamsOption, load_params_or_exit, reported_errors


def bench(
    params: ParamsOption = Path("params.yaml"),
    seconds: Annotated[float, typer.Option(min=0.1, help="Seconds each measurement runs.")] = 10.0,
    num_envs: Annotated[int | None, typer.Option(min=1, help="Robots (default: env.num_envs).")] = None,
    num_threads: Annotated[int | None, typer.Option(min=1, help="Simulation threads (default: env.num_threads).")] = None,
    update_threads: Annotated[int, typer.Option(min=1, help="Torch threads of the update in ppo_batched_update_threads.")] = 2,
    json_path: Annotated[Path | None, typer.Option("--json", help="Also write every figure and ratio here.")] = None,
) -> None:
    """Print control steps per second of the physics ceiling, the batched env, DummyVecEnv, SubprocVecEnv
    and PPO on the batched env and on SubprocVecEnv, with their ratios."""
    loaded = load_params_or_exit(params)
    settings = BenchSettings(
        num_envs=num_envs or loaded.env.num_envs,
        num_threads=num_threads or loaded.env.num_threads,
        seconds=seconds,
        update_threads=update_threads,
    )
    with reported_errors():
        table = tool.run(loaded, settings, json_path, log=typer.echo)
    typer.echo("\n" + table)
