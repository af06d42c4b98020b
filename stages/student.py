"""`quadrl student`: train the proprioceptive student (behaviour cloning, DAgger, optional PPO fine-tuning)."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import student as stage
from pipeline.runs.student import StudentOutputs
from stages.common import ParamsOption, RolloutsFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors, timing_option


def student(
    params: ParamsOption = Path("params.yaml"),
    rollouts: RolloutsFolder = Path("data/rollouts"),
    teacher: TeacherFolder = Path("data/teacher"),
    terrain: TerrainFolder = Path("data/terrain"),
    out: Annotated[Path, typer.Option(help="Folder for the student model files.")] = Path("data/student"),
    log: Annotated[Path, typer.Option(help="Per-epoch training log (CSV, DVC plots).")] = Path(
        "reports/student/training.csv"
    ),
    finetune_log: Annotated[Path, typer.Option(help="Per-iteration log of the PPO fine-tuning (CSV, DVC plots).")] = Path(
        "reports/student/finetune.csv"
    ),
    metrics: Annotated[Path, typer.Option(help="Student vs teacher per level (DVC metrics).")] = Path(
        "reports/student/metrics.json"
    ),
    timing: timing_option("student") = Path("reports/timing/student.json"),
) -> None:
    """Clone the teacher from its rollouts, run DAgger rounds, fine-tune with PPO (optional), export, and compare
    with the teacher per level."""
    loaded = load_params_or_exit(params)
    with reported_errors():
        result = stage.run(loaded, rollouts, teacher, terrain, StudentOutputs(out, log, metrics, finetune_log, timing))
    for level, row in result["student_vs_teacher"].items():
        ratio = "n/a" if row["distance_ratio"] is None else f"{row['distance_ratio']:.2f}"
        typer.echo(f"  {level:<14} distance ratio {ratio}  fall-rate gap {row['fall_rate_gap']:+.2f}")
