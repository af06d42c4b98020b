"""`quadrl blind-teacher`: the teacher's falls once it no longer sees the terrain (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import blind_teacher as tool
from pipeline.runs.blind_teacher import BlindTeacherOptions
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors
from stages.tool_options import parse_seeds, validated


def _names(text: str | None) -> tuple[str, ...] | None:
    return None if text is None else tuple(part.strip() for part in text.split(",") if part.strip())


def blind_teacher(
    perceptions: Annotated[str | None, typer.Option(
        help="Perceptions, comma-separated: true, flat, feet_only (default all three).")] = None,
    levels: Annotated[str | None, typer.Option(
        help="Evaluation levels, comma-separated (default steep_slopes,hills_rough).")] = None,
    episodes: Annotated[int | None, typer.Option(help="Episodes per level and seed (default evaluate.episodes).")] = None,
    eval_seeds: Annotated[str | None, typer.Option(
        help="Evaluation seeds, comma-separated (default evaluate.seed and evaluate.seed + 1000).")] = None,
    out: Annotated[Path, typer.Option(help="Folder for episodes.csv, levels.csv, summary.md, run.json.")] = Path(
        "reports/experiments/blind_teacher"),
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Run the teacher on evaluation levels with its terrain fields rewritten as on level ground, and count its
    falls per perception (rules in pipeline/evaluation/perception.py). Prints the summary."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        options = validated(BlindTeacherOptions, {
            "perceptions": _names(perceptions), "levels": _names(levels), "episodes": episodes,
            "eval_seeds": parse_seeds(eval_seeds)}, "blind-teacher")
        tool.run(loaded, options, teacher, terrain, out)
    typer.echo((out / "summary.md").read_text())
