"""`quadrl gait-check`: does a mirror-symmetry loss give the teacher an even gait? (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import gait_check as tool
from pipeline.runs.gait_check import GaitCheckOptions
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors
from stages.tool_options import parse_seeds, validated


def gait_check(
    mirror_weight: Annotated[float, typer.Option(
        help="Weight of the mirror loss (0: today's PPO, a reference for other params).")] = 1.0,
    eval_seeds: Annotated[str | None, typer.Option(
        help="Evaluation seeds, comma-separated (default evaluate.seed and evaluate.seed + 1000).")] = None,
    episodes: Annotated[int | None, typer.Option(
        help="Episodes per level and seed (default evaluate.episodes).")] = None,
    out: Annotated[Path | None, typer.Option(
        help="Folder for episodes.csv, levels.csv, summary.md, run.json, training.csv "
             "(default reports/experiments/mirror_loss_w<weight>).")] = None,
    checkpoints: Annotated[Path | None, typer.Option(
        help="Folder of the candidate teacher (default data/checkpoints/mirror_loss/w<weight>).")] = None,
    reference_timing: Annotated[Path, typer.Option(
        help="The reference teacher's timing file.")] = Path("reports/timing/teacher.json"),
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train a teacher with a mirror-symmetry loss, evaluate it and the stage's teacher, and judge each by the
    issue's bars: contact spread <= 0.05, falls <= 10 %, flat >= 1.3 m/s, hills_rough >= 1.1 m/s."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        options = validated(GaitCheckOptions, {"mirror_weight": mirror_weight, "episodes": episodes,
                                               "eval_seeds": parse_seeds(eval_seeds)}, "gait-check")
        out = out or Path(f"reports/experiments/mirror_loss_w{options.mirror_weight:g}")
        checkpoints = checkpoints or Path(f"data/checkpoints/mirror_loss/w{options.mirror_weight:g}")
        tool.run(loaded, options, teacher, terrain, out, checkpoints, reference_timing)
    typer.echo((out / "summary.md").read_text())
