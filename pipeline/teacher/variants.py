"""Variants of the teacher for the ablation: their names, their params, and their training summaries.

A variant is the default teacher with its learning rate schedule, entropy coefficient and seed replaced, its
(initial) learning rate set to `ablate.learning_rate` (both schedules start from the same rate),
`ablate.total_timesteps` steps with `ablate.num_envs` robots and the reward weights `ablate.reward_weights`
laid over the teacher's. Its summary carries what the report compares: peak and final return (means over
`SMOOTHING` PPO iterations, so one lucky batch does not count as a peak) and the value loss at the end.
"""

import hashlib
import itertools
import json

import numpy as np

from pipeline.params import Params, validate_params

SMOOTHING = 10
"""PPO iterations averaged for peak and final return and final value loss."""
SUMMARY_FILE = "metrics.json"
"""A variant's summary, in its output folder."""
CONFIG_FILE = "config.json"
"""A variant's config record, in its output folder, written last: what it was trained from (see
`variant_config`). A folder whose record matches the current one and that holds a summary is finished."""
GRID_FILE = "grid.json"
"""In the ablation folder: the variants of the current grid (folders not listed are leftovers)."""
ABLATE_STAGE = "ablate"
"""The `dvc.yaml` stage that trains the whole grid."""


def variant_name(schedule: str, ent_coef: float, seed: int) -> str:
    """The folder name of a variant, as `dvc.yaml` spells it."""
    return f"{schedule}-ent{ent_coef}-seed{seed}"


def variant_stage(schedule: str, ent_coef: float, seed: int) -> str:
    """The `dvc.yaml` stage that trains the variant: one stage, `ablate`, trains every variant of the grid
    (and skips the finished ones)."""
    return ABLATE_STAGE


def variant_grid(params: Params) -> list[tuple[str, float, int]]:
    """The (schedule, ent_coef, seed) of every variant: `ablate.schedules` x `ablate.ent_coefs` x
    `ablate.seeds`, in that order."""
    settings = params.ablate
    return list(itertools.product(settings.schedules, settings.ent_coefs, settings.seeds))


def variant_params(params: Params, schedule: str, ent_coef: float, seed: int) -> Params:
    """`params` with the variant's teacher settings, its robots (`ablate.num_envs`), its reward weights
    (`ablate.reward_weights` over `env.reward.weights`) and its simulation threads, `ablate.cpus_per_variant`
    (validated like any params file)."""
    raw = params.model_dump(mode="json")
    raw["teacher"]["ppo"].update(schedule=schedule, ent_coef=ent_coef, learning_rate=params.ablate.learning_rate)
    raw["teacher"].update(seed=seed, total_timesteps=params.ablate.total_timesteps)
    if params.ablate.num_envs is not None:
        raw["teacher"]["num_envs"] = params.ablate.num_envs
    raw["env"]["num_threads"] = params.ablate.cpus_per_variant
    raw["env"]["reward"]["weights"] = {**raw["env"]["reward"]["weights"], **params.ablate.reward_weights}
    return validate_params(raw, f"ablation variant {variant_name(schedule, ent_coef, seed)}")


NOT_IN_RECORD = ("schedules", "ent_coefs", "seeds", "cpus_per_variant", "local_cpus", "bootstrap_seed",
                 "bootstrap_resamples")
"""`ablate` settings a variant's results do not depend on: the grid (the variant's own values are in its
`teacher` section), where it runs (its simulation threads are in its `env` section) and the report's
bootstrap. Any other `ablate` setting, including one added later, enters the record."""


def variant_config(params: Params, schedule: str, ent_coef: float, seed: int, terrain_files: dict,
                   code: str) -> dict:
    """A variant's config record: every setting its training and evaluation read (the effective `env` and
    `teacher` sections, every `ablate` setting but `NOT_IN_RECORD`), the hashes of the terrain files, and
    the fingerprint of the code (`pipeline.sources.source_fingerprint`). Two runs with equal records write
    equal outputs; a finished variant is retrained only when its record changes."""
    variant = variant_params(params, schedule, ent_coef, seed)
    settings = params.ablate
    return {
        "variant": variant_name(schedule, ent_coef, seed),
        "params": {
            "env": variant.env.model_dump(mode="json"),
            "teacher": variant.teacher.model_dump(mode="json"),
            "ablate": settings.model_dump(mode="json", exclude=set(NOT_IN_RECORD)),
        },
        "terrain": terrain_files,
        "code": code,
    }


def config_digest(config: dict) -> str:
    """SHA-256 (hex, 16 chars) of a config record's canonical JSON."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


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
