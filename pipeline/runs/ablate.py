"""One variant of the `ablate` stage: train one teacher variant at the reduced budget, evaluate it on every
level and under perturbation on the hard ones (`pipeline/evaluation/perturbation.py`), summarize.

`pipeline/runs/ablate_grid.py` runs this for every variant of the grid, as Ray tasks."""

import json
from pathlib import Path

import numpy as np

from pipeline.evaluation.episodes import evaluate_levels
from pipeline.evaluation.perturbation import evaluate_perturbed, mean_success
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.seeds import seed_for
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.train import TeacherOutputs, read_log, train_teacher
from pipeline.teacher.value_error import measure_value_error
from pipeline.teacher.variants import SUMMARY_FILE, summarize_training, variant_name, variant_params
from pipeline.terrain.store import load_terrains
from pipeline.timing import StageClock


def run_variant(
    params: Params, schedule: str, ent_coef: float, seed: int, terrain_dir: Path, out: Path, checkpoints: Path,
    timing: Path,
) -> dict:
    """Train and evaluate one variant; write `out/model`, `out/training.csv`, `out/metrics.json` and `timing`."""
    clock = StageClock()
    variant = variant_params(params, schedule, ent_coef, seed)
    out = Path(out)
    eval_terrains = load_terrains(terrain_dir, "eval")  # read now: a damaged file must not wait for training
    ensure_writable(files=(timing,), folders=(out, checkpoints))
    manifest = train_teacher(
        variant, terrain_dir, TeacherOutputs(out / "model", checkpoints, out / "training.csv"), show_progress=False
    )
    policy, settings = TeacherPolicy(out / "model"), params.ablate
    levels = evaluate_levels(policy, variant.env, eval_terrains, settings.eval_episodes,
                             seed=seed_for(params, "ablate.evaluation"), min_distance_m=settings.success_min_distance_m)
    perturbed = evaluate_perturbed(policy, variant.env, eval_terrains, settings.perturbation,
                                   settings.perturbation_episodes, seed=seed_for(params, "ablate.perturbed"),
                                   min_distance_m=settings.success_min_distance_m)
    summary = {
        "variant": variant_name(schedule, ent_coef, seed),
        "schedule": schedule,
        "ent_coef": ent_coef,
        "seed": seed,
        "timesteps": manifest["timesteps"],
        **summarize_training(read_log(out / "training.csv")),
        "hardest_level": LEVEL_NAMES[-1],
        "hardest_level_success": levels[LEVEL_NAMES[-1]]["success_rate"],
        "mean_success": float(np.mean([levels[level]["success_rate"] for level in LEVEL_NAMES])),
        "levels": levels,
        "pushes_success": mean_success(perturbed, "pushes"),
        "low_friction_success": mean_success(perturbed, "low_friction"),
        "perturbed": perturbed,
        "value_error": measure_value_error(out / "model", variant.env, variant.teacher.ppo, eval_terrains,
                                           params.ablate.eval_episodes, seed_for(params, "ablate.value_error")),
    }
    atomic_write_text(out / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    return {**summary, "timing": clock.write(timing, training_wall_time_s=manifest["wall_time_s"])}
