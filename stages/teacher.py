"""`quadrl teacher`: train the PPO teacher on privileged + proprioceptive observations."""

import json

from pathlib import Path
from typing import Annotated

import typer

from pipeline.evaluation.episodes import evaluate_levels
from pipeline.evaluation.policies import TeacherPolicy
from pipeline.files import atomic_write_text
from pipeline.teacher.checkpoints import CheckpointError
from pipeline.teacher.monitor import TrainingDivergedError
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import TerrainFileError, load_terrains
from stages.common import ParamsOption, TerrainFolder, load_params_or_exit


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
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train the teacher with PPO (resuming from the last checkpoint of the same configuration)."""
    loaded = load_params_or_exit(params)
    try:
        manifest = train_teacher(
            loaded, terrain, TeacherOutputs(model_dir=out, checkpoint_dir=checkpoints, log_csv=log), progress
        )
    except (TerrainFileError, TrainingDivergedError, CheckpointError) as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(f"teacher: {manifest['timesteps']} steps in {manifest['wall_time_s'] / 60:.1f} min -> {out}")
    results = evaluate_levels(
        TeacherPolicy(out), loaded.env, load_terrains(terrain, "eval"), loaded.teacher.eval_episodes, seed=10_000
    )
    results = {"training_wall_time_s": manifest["wall_time_s"], "timesteps": manifest["timesteps"], "levels": results}
    atomic_write_text(metrics, json.dumps(results, indent=2) + "\n")
    for level, summary in results["levels"].items():
        typer.echo(
            f"  {level:<14} v {summary['forward_velocity']:5.2f} m/s  falls {summary['fall_rate']:4.2f}  "
            f"contact {summary['contact_fraction']}"
        )
