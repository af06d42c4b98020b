"""`quadrl evaluate`: teacher and student on every evaluation level; metrics, tables, Rerun recordings."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import evaluate as stage
from pipeline.runs.evaluate import EvaluateOutputs
from stages.common import ParamsOption, StudentFolder, TeacherFolder, TerrainFolder, load_params_or_exit, reported_errors, timing_option


def evaluate(
    params: ParamsOption = Path("params.yaml"),
    teacher: TeacherFolder = Path("data/teacher"),
    student: StudentFolder = Path("data/student"),
    terrain: TerrainFolder = Path("data/terrain"),
    metrics: Annotated[Path, typer.Option(help="{policy: {level: {metric}}} (DVC metrics).")] = Path(
        "reports/metrics.json"
    ),
    table: Annotated[Path, typer.Option(help="Folder for metrics.csv, metrics.md, episodes.csv and run.json.")] = Path(
        "reports/evaluation"
    ),
    recordings: Annotated[Path, typer.Option(help="Folder for one Rerun file per policy and level, and teacher_vs_student_<level>.rrd.")] = Path(
        "data/recordings/evaluation"
    ),
    timing: timing_option("evaluate") = Path("reports/timing/evaluate.json"),
) -> None:
    """Run both policies with fixed seeds on every level of the evaluation terrains."""
    loaded = load_params_or_exit(params)
    outputs = EvaluateOutputs(metrics_json=metrics, table_csv=table / "metrics.csv", table_markdown=table / "metrics.md",
                              run_json=table / "run.json", episodes_csv=table / "episodes.csv", timing=timing, recordings=recordings)
    with reported_errors():
        result = stage.run(loaded, teacher, student, terrain, outputs)
    for policy, levels in result["metrics"].items():
        for level, m in levels.items():
            typer.echo(
                f"  {policy:<8} {level:<14} success {m['success_rate']:4.2f}  v {m['forward_velocity']:5.2f} m/s  "
                f"distance {m['distance']:5.1f} m"
            )
    sizes = result["timing"]["recording_bytes"]
    if sizes:
        typer.echo(f"  {len(sizes)} recordings in {recordings}, {min(sizes.values()) / 1e6:.1f}-"
                   f"{max(sizes.values()) / 1e6:.1f} MB each")
    typer.echo(f"evaluate: {result['timing']['wall_time_s'] / 60:.1f} min")
