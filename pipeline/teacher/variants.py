"""Variants of the teacher for the ablation: their names, their params, and their training summaries.

A variant is the default teacher with its learning rate schedule, entropy coefficient and seed replaced, its
(initial) learning rate set to `ablate.learning_rate` (both schedules start from the same rate) and
`ablate.total_timesteps` steps. Its summary carries what the report compares: peak and final return (means
over `SMOOTHING` PPO iterations, so one lucky batch does not count as a peak) and the value loss at the end.
"""

import numpy as np

from pipeline.params import Params, validate_params

SMOOTHING = 10
"""PPO iterations averaged for peak and final return and final value loss."""
SUMMARY_FILE = "metrics.json"
"""A variant's summary, in its output folder."""


def variant_name(schedule: str, ent_coef: float, seed: int) -> str:
    """The folder name of a variant, as `dvc.yaml` spells it."""
    return f"{schedule}-ent{ent_coef}-seed{seed}"


def variant_stage(schedule: str, ent_coef: float, seed: int) -> str:
    """The `dvc.yaml` stage that trains the variant (DVC names a matrix stage by its values)."""
    return f"ablate@{schedule}-{ent_coef}-{seed}"


def variant_params(params: Params, schedule: str, ent_coef: float, seed: int) -> Params:
    """`params` with the variant's teacher settings (validated like any params file)."""
    raw = params.model_dump(mode="json")
    raw["teacher"]["ppo"].update(schedule=schedule, ent_coef=ent_coef, learning_rate=params.ablate.learning_rate)
    raw["teacher"].update(seed=seed, total_timesteps=params.ablate.total_timesteps)
    return validate_params(raw, f"ablation variant {variant_name(schedule, ent_coef, seed)}")


def smoothed(values: np.ndarray, window: int = SMOOTHING) -> np.ndarray:
    """Trailing moving average (shorter at the start) over the finite values only: iterations in which no
    episode finished log NaN, and they neither count nor poison later windows (NaN where a whole window is
    NaN)."""
    values = np.asarray(values, float)
    finite = np.isfinite(values)
    sums = np.cumsum(np.insert(np.where(finite, values, 0.0), 0, 0.0))
    counts = np.cumsum(np.insert(finite.astype(float), 0, 0.0))
    index = np.arange(1, len(values) + 1)
    start = np.maximum(index - window, 0)
    count = counts[index] - counts[start]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, (sums[index] - sums[start]) / np.maximum(count, 1), np.nan)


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
