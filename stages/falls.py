"""`quadrl falls`: why the policy falls on the evaluation levels, one row per fall (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError

from pipeline.params import ParamsError
from pipeline.runs import falls as tool
from pipeline.runs.falls import FallsOptions
from stages.common import ParamsOption, StudentFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors


def falls(
    policy: Annotated[str | None, typer.Option(help="teacher or student (default teacher).")] = None,
    levels: Annotated[str | None, typer.Option(
        help="Evaluation levels, comma-separated (default steep_slopes,hills_rough).")] = None,
    episodes: Annotated[int | None, typer.Option(help="Episodes per level (default evaluate.episodes).")] = None,
    seed: Annotated[int | None, typer.Option(
        help="Seed of level index 0; level k uses seed + k (default evaluate.seed, the evaluation's episodes).")] = None,
    out: Annotated[Path, typer.Option(help="Folder for falls.csv and summary.md.")] = Path("reports/experiments/falls"),
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    student: StudentFolder = Path("data/student"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Run the policy on evaluation levels with traced episodes and classify every fall: its trigger, the
    motion before it, and a category (rules in pipeline/evaluation/falls.py). Prints the summary."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        given = {"policy": policy, "episodes": episodes, "seed": seed,
                 "levels": None if levels is None else tuple(part.strip() for part in levels.split(",") if part.strip())}
        try:
            options = FallsOptions.model_validate({key: value for key, value in given.items() if value is not None})
        except ValidationError as error:
            raise ParamsError(f"falls options: {error}") from None
        _, summary = tool.run(loaded, options, teacher, student, terrain, out)
    typer.echo(summary)
