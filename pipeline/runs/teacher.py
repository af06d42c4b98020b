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


def run(params: Params, terrain_dir: Path, outputs: TeacherOutputs, metrics: Path, show_progress: bool = True) -> dict:
    """Train (or resume) the teacher, evaluate it with `teacher.eval_episodes` per level on the evaluation
    terrains, write `metrics` (training wall time, steps, per-level summaries) and return what it wrote."""
    ensure_writable(files=(outputs.log_csv, metrics), folders=(outputs.model_dir, outputs.checkpoint_dir))
    eval_terrains = load_terrains(terrain_dir, "eval")  # read now: a damaged file must not wait for training
    manifest = train_teacher(params, terrain_dir, outputs, show_progress)
    levels = evaluate_levels(
        TeacherPolicy(outputs.model_dir), params.env, eval_terrains, params.teacher.eval_episodes,
        seed=seed_for(params, "teacher.evaluation"),
    )
    results = {"training_wall_time_s": manifest["wall_time_s"], "timesteps": manifest["timesteps"],
               "resumed_from": manifest["resumed_from"], "levels": levels}
    atomic_write_text(metrics, json.dumps(results, indent=2) + "\n")
    return results
