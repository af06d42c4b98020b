"""`quadrl student-bar`: does the student bar hold across student seeds? (a tool, not a stage)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import student_bar as tool
from stages.common import ParamsOption, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors
from stages.tool_options import parse_seeds

ENSEMBLE_SEPARATOR = "+"


def _parse_student(text: str) -> tuple[str, tuple[Path, ...]]:
    name, separator, folders = text.partition("=")
    members = [folder.strip() for folder in folders.split(ENSEMBLE_SEPARATOR)]
    if not separator or not name.strip() or not all(members):
        raise typer.BadParameter(f"expected NAME=FOLDER or NAME=FOLDER+FOLDER+..., got {text!r}",
                                 param_hint="--student")
    return name.strip(), tuple(Path(folder) for folder in members)


def student_bar(
    student: Annotated[list[str], typer.Option(
        help="A student to judge as NAME=FOLDER (its model folder); repeat for each seed. NAME=FOLDER+FOLDER+... "
             "judges an ensemble: the mean action of those students (so a folder's path cannot contain '+').")],
    out: Annotated[Path, typer.Option(help="Folder for episodes.csv, levels.csv, summary.md, run.json.")] = Path(
        "reports/experiments/student_bar"),
    eval_seeds: Annotated[str | None, typer.Option(
        help="Evaluation seeds, comma-separated (default evaluate.seed and evaluate.seed + 1000).")] = None,
    episodes: Annotated[int | None, typer.Option(
        help="Episodes per level and seed (default evaluate.episodes).")] = None,
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
) -> None:
    """Evaluate the teacher and every named student on the evaluation levels and judge the student bar per
    student, evaluation seed and level."""
    loaded = load_params_or_exit(params)
    students = dict(_parse_student(text) for text in student)
    if len(students) != len(student):
        raise typer.BadParameter("each student needs its own NAME", param_hint="--student")
    seeds = parse_seeds(eval_seeds)
    if episodes is not None and episodes < 1:
        raise typer.BadParameter(f"expected at least 1, got {episodes}", param_hint="--episodes")
    with reported_errors():
        tool.run(loaded, teacher, students, terrain, out, seeds, episodes)
    typer.echo((out / "summary.md").read_text())
