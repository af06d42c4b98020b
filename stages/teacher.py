"""`quadrl teacher`: train the PPO teacher on privileged + proprioceptive observations."""

from pathlib import Path
from typing import Annotated

import typer

from pipeline.runs import teacher as stage
from pipeline.runs.teacher import TeacherOutputs
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit, reported_errors, timing_option


def teacher(
    params: ParamsOption = Path("params.yaml"),
    terrain: TerrainFolder = Path("data/terrain"),
    out: Annotated[Path, typer.Option(help="Folder for model.zip, vecnormalize.pkl, manifest.json.")] = Path(
        "data/teacher"
    ),
    checkpoints: Annotated[Path, typer.Option(help="Resumable checkpoints (kept between runs).")] = Path(
        "data/checkpoints/teacher"
    ),
    log: Annotated[Path, typer.Option(help="Per-iteration training log (CSV, DVC plots).")] = Path(
        "reports/teacher/training.csv"
    ),
    metrics: Annotated[Path, typer.Option(help="Per-level evaluation of the trained teacher (DVC metrics).")] = Path(
        "reports/teacher/metrics.json"
    ),
    timing: timing_option("teacher") = Path("reports/timing/teacher.json"),
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train the teacher with PPO (resuming from the last checkpoint of the same configuration), then evaluate
    it on every level of the evaluation terrains."""
    loaded = load_params_or_exit(params)
    outputs = TeacherOutputs(model_dir=out, checkpoint_dir=checkpoints, log_csv=log)
    with reported_errors():
        results = stage.run(loaded, terrain, outputs, metrics, timing, progress)
    typer.echo(f"teacher: {results['timesteps']} steps in {results['timing']['training_wall_time_s'] / 60:.1f} min -> {out}")
    for level, summary in results["levels"].items():
        typer.echo(
            f"  {level:<14} v {summary['forward_velocity']:5.2f} m/s  falls {summary['fall_rate']:4.2f}  "
            f"contact {summary['contact_fraction']}"
        )
