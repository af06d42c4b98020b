"""`quadrl report`: write reports/README.md, its figures, the ablation tables and the headline metrics
(reports/headline.json) from the stage outputs."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import report as stage
from pipeline.runs.report import ReportInputs, ReportOutputs
from stages.common import ParamsOption, RolloutsFolder, load_params_or_exit, reported_errors


def report(
    params: ParamsOption = Path("params.yaml"),
    reports: Annotated[Path, typer.Option(help="The reports folder the other stages wrote into.")] = Path("reports"),
    rollouts: RolloutsFolder = Path("data/rollouts"),
    ablation: Annotated[Path, typer.Option(help="Folder of the ablation variants (one subfolder each).")] = Path(
        "data/ablate"
    ),
) -> None:
    """Render the report: what was run, teacher and student per level, the ablation, the claims."""
    loaded = load_params_or_exit(params)
    inputs = ReportInputs(
        terrain_previews=reports / "terrain",
        teacher_log=reports / "teacher" / "training.csv",
        teacher_metrics=reports / "teacher" / "metrics.json",
        rollouts_manifest=rollouts / "manifest.json",
        student_log=reports / "student" / "training.csv",
        student_metrics=reports / "student" / "metrics.json",
        student_finetune_log=reports / "student" / "finetune.csv",
        evaluation_metrics=reports / "metrics.json",
        evaluation_run=reports / "evaluation" / "run.json",
        evaluation_episodes=reports / "evaluation" / "episodes.csv",
        ablation=ablation,
        timing=reports / "timing",
    )
    outputs = ReportOutputs(readme=reports / "README.md", figures=reports / "figures", ablation_tables=reports / "ablation",
                            timing_summary=reports / "timing" / "summary.md", headline=reports / "headline.json")
    with reported_errors():
        path = stage.run(loaded, inputs, outputs)
    typer.echo(f"report: {path}, {outputs.headline}")
