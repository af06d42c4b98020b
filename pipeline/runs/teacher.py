"""The work of the `teacher` stage: train the PPO teacher, then evaluate it on every evaluation level."""

import json
from pathlib import Path

from pipeline.evaluation.episodes import evaluate_levels
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import Params
from pipeline.seeds import seed_for
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import load_terrains
from pipeline.timing import StageClock


def run(params: Params, terrain_dir: Path, outputs: TeacherOutputs, metrics: Path, timing: Path,
        show_progress: bool = True) -> dict:
    """Train (or resume) the teacher, evaluate it with `teacher.eval_episodes` per level on the evaluation
    terrains, write `metrics` (steps, whether it resumed, per-level summaries) and `timing` (wall times);
    return both."""
    clock = StageClock()
    eval_terrains = load_terrains(terrain_dir, "eval")  # read now: a damaged file must not wait for training
    ensure_writable(files=(outputs.log_csv, metrics, timing), folders=(outputs.model_dir, outputs.checkpoint_dir))
    manifest = train_teacher(params, terrain_dir, outputs, show_progress)
    levels = evaluate_levels(
        TeacherPolicy(outputs.model_dir), params.env, eval_terrains, params.teacher.eval_episodes,
        seed=seed_for(params, "teacher.evaluation"),
    )
    results = {"timesteps": manifest["timesteps"], "resumed_from": manifest["resumed_from"], "levels": levels}
    atomic_write_text(metrics, json.dumps(results, indent=2) + "\n")
    times = clock.write(timing, training_wall_time_s=manifest["wall_time_s"],
                        this_run_training_wall_time_s=manifest["this_run_wall_time_s"])
    return {**results, "timing": times}
