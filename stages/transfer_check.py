"""`quadrl transfer-check`: may the teacher train under cheaper physics? (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import transfer_check as tool
from pipeline.runs.physics_variants import VARIANTS
from pipeline.runs.transfer_check import TransferOptions
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors
from stages.tool_options import parse_seeds, validated


def transfer_check(
    variant: Annotated[str, typer.Option(help=f"Cheaper physics to train under: one of {', '.join(VARIANTS)}.")],
    eval_seeds: Annotated[str | None, typer.Option(
        help="Evaluation seeds, comma-separated (default evaluate.seed and evaluate.seed + 1000).")] = None,
    episodes: Annotated[int | None, typer.Option(help="Episodes per level and seed (default evaluate.episodes).")] = None,
    out: Annotated[Path | None, typer.Option(
        help="Folder for episodes.csv, summary.md, run.json (default reports/experiments/transfer_<variant>).")] = None,
    checkpoints: Annotated[Path | None, typer.Option(
        help="Folder of the candidate teacher (default data/checkpoints/transfer/<variant>).")] = None,
    reference_timing: Annotated[Path, typer.Option(
        help="The reference teacher's timing file.")] = Path("reports/timing/teacher.json"),
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Train a teacher under a cheaper physics variant, evaluate it and the stage's teacher under today's
    physics, and judge whether the variant keeps >= 95 % of the distance with no more falls on every level."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        options = validated(TransferOptions, {"variant": variant, "episodes": episodes,
                                              "eval_seeds": parse_seeds(eval_seeds)}, "transfer-check")
        out = out or Path(f"reports/experiments/transfer_{options.variant}")
        checkpoints = checkpoints or Path(f"data/checkpoints/transfer/{options.variant}")
        tool.run(loaded, options, teacher, terrain, out, checkpoints, reference_timing)
    typer.echo((out / "summary.md").read_text())
