"""One variant of the teacher ablation (stage `ablate`): train at the reduced budget, evaluate, summarize.

A variant is the default teacher with its learning rate schedule, entropy coefficient and seed replaced and
`ablate.total_timesteps` steps. Its summary carries what the report compares: peak and final return (means
over `SMOOTHING` PPO iterations, so one lucky batch does not count as a peak), the value loss at the end,
and the evaluation per level.
"""

import json
from pathlib import Path

import numpy as np

from pipeline.evaluation.episodes import evaluate_levels
from pipeline.evaluation.policies import TeacherPolicy
from pipeline.files import atomic_write_text
from pipeline.params import LEVEL_NAMES, Params, validate_params
from pipeline.teacher.train import TeacherOutputs, read_log, train_teacher
from pipeline.terrain.store import load_terrains

SMOOTHING = 10
"""PPO iterations averaged for peak and final return and final value loss."""
EVAL_SEED = 40_000
SUMMARY_FILE = "metrics.json"


def variant_name(schedule: str, ent_coef: float, seed: int) -> str:
    """The folder name of a variant, as `dvc.yaml` spells it."""
    return f"{schedule}-ent{ent_coef}-seed{seed}"


def variant_params(params: Params, schedule: str, ent_coef: float, seed: int) -> Params:
    """`params` with the variant's teacher settings (validated like any params file)."""
    raw = params.model_dump(mode="json")
    raw["teacher"]["ppo"].update(schedule=schedule, ent_coef=ent_coef)
    raw["teacher"].update(seed=seed, total_timesteps=params.ablate.total_timesteps)
    return validate_params(raw, f"ablation variant {variant_name(schedule, ent_coef, seed)}")


def smoothed(values: np.ndarray, window: int = SMOOTHING) -> np.ndarray:
    """Trailing moving average (shorter at the start)."""
    cumulative = np.cumsum(np.insert(np.asarray(values, float), 0, 0.0))
    index = np.arange(1, len(values) + 1)
    start = np.maximum(index - window, 0)
    return (cumulative[index] - cumulative[start]) / (index - start)


def summarize_training(rows: list[dict]) -> dict[str, float]:
    """Peak and final smoothed return, final value loss and learning rate of one training log."""
    if not rows:
        raise ValueError("the training log has no rows")
    returns = smoothed(np.array([row["mean_return"] for row in rows]))
    value_loss = smoothed(np.array([row["value_loss"] for row in rows]))
    return {
        "peak_return": float(np.nanmax(returns)),
        "final_return": float(returns[-1]),
        "final_value_loss": float(value_loss[-1]),
        "final_learning_rate": float(rows[-1]["learning_rate"]),
        "final_fall_rate": float(rows[-1]["fall_rate"]),
    }


def run_variant(
    params: Params, schedule: str, ent_coef: float, seed: int, terrain_dir: Path, out: Path, checkpoints: Path
) -> dict:
    """Train and evaluate one variant; write `out/model`, `out/training.csv` and `out/metrics.json`."""
    variant = variant_params(params, schedule, ent_coef, seed)
    out = Path(out)
    manifest = train_teacher(
        variant, terrain_dir, TeacherOutputs(out / "model", checkpoints, out / "training.csv"), show_progress=False
    )
    levels = evaluate_levels(
        TeacherPolicy(out / "model"), variant.env, load_terrains(terrain_dir, "eval"), params.ablate.eval_episodes,
        seed=EVAL_SEED,
    )
    summary = {
        "variant": variant_name(schedule, ent_coef, seed),
        "schedule": schedule,
        "ent_coef": ent_coef,
        "seed": seed,
        "timesteps": manifest["timesteps"],
        "wall_time_s": manifest["wall_time_s"],
        **summarize_training(read_log(out / "training.csv")),
        "hardest_level": LEVEL_NAMES[-1],
        "hardest_level_success": levels[LEVEL_NAMES[-1]]["success_rate"],
        "mean_success": float(np.mean([levels[level]["success_rate"] for level in LEVEL_NAMES])),
        "levels": levels,
    }
    atomic_write_text(out / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    return summary
