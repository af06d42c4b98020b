"""The ablation matrix's variants, read back from their folders and aggregated over seeds."""

from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.params import LEVEL_NAMES, Params
from pipeline.reporting.inputs import read_json
from pipeline.teacher.variants import CONFIG_FILE, GRID_FILE, SUMMARY_FILE, variant_name, variant_params, variant_stage
from pipeline.teacher.train import read_log
from pipeline.errors import PipelineError

RUN_COLUMNS = ("variant", "schedule", "ent_coef", "seed", "timesteps", "peak_return",
               "final_return", "final_value_loss", "final_learning_rate", "hardest_level_success", "mean_success")
COMPARED = ("peak_return", "final_return", "final_value_loss", "hardest_level_success", "mean_success",
            "hardest_level_distance", "mean_distance", "value_l2_error", "pushes_success", "low_friction_success")
"""Columns summarized as mean and spread over seeds."""
WALK_TARGET_M = 15.0
"""The distance per 20-s episode on flat that the default cell's deterministic policy should walk at the end of
its budget (0.75 m/s): the ablation's budget is judged by it (here and by `quadrl ablate-budget`)."""


class AblationError(PipelineError, ValueError):
    """An ablation folder that is missing or incomplete."""


def _read_summary(path: Path, rerun: str) -> dict:
    summary = read_json(path, RUN_COLUMNS + ("levels",), AblationError, f"the variant did not finish; {rerun}", rerun)
    levels = summary["levels"] if isinstance(summary["levels"], dict) else {}
    missing = [f"levels.{level}.distance" for level in LEVEL_NAMES
               if not isinstance(levels.get(level), dict) or "distance" not in levels[level]]
    if missing:
        raise AblationError(f"{path}: missing keys {missing}; {rerun}")
    return summary


def _run_row(variant: Path, rerun: str) -> dict:
    summary = _read_summary(variant / SUMMARY_FILE, rerun)
    distances = [summary["levels"][level]["distance"] for level in LEVEL_NAMES]
    value_error = summary.get("value_error") if isinstance(summary.get("value_error"), dict) else {}
    return {**{key: summary[key] for key in RUN_COLUMNS}, "folder": str(variant),
            "flat_distance": distances[0], "hardest_level_distance": distances[-1],
            "mean_distance": float(np.mean(distances)),
            # Optional: summaries written before these were measured read as NaN (the claims say so).
            "value_l2_error": float(value_error.get("lambda_l2_error", np.nan)),
            "pushes_success": float(summary.get("pushes_success", np.nan)),
            "low_friction_success": float(summary.get("low_friction_success", np.nan)),
            "success_min_distance_m": float(summary["levels"][LEVEL_NAMES[-1]].get("success_min_distance_m", np.nan))}


def _grid_variants(folder: Path) -> list[dict] | None:
    """The variants of `folder/grid.json` (the `ablate` stage's index of its current grid), None without one."""
    path = folder / GRID_FILE
    if not path.exists():
        return None
    index = read_json(path, ("variants",), AblationError, "rerun `dvc repro ablate`", "rerun `dvc repro ablate`")
    variants = index["variants"]
    if not isinstance(variants, list) or not all(isinstance(v, dict) and {"variant", "schedule", "ent_coef", "seed"}
                                                 <= set(v) for v in variants):
        raise AblationError(f"{path}: not an index of variants; rerun `dvc repro ablate`")
    return variants


def load_runs(folder: Path, expected: list[tuple[str, float, int]] | None = None) -> pd.DataFrame:
    """One row per variant under `folder` (each variant's folder holds metrics.json from `quadrl ablate`).

    With `expected` (schedule, ent_coef, seed) combinations, only their folders are read, by the names
    `variant_name` gives them; any other folder (a backup copy, a variant of a larger matrix, an unfinished
    leftover) is ignored. A missing or unfinished expected variant is an error naming the stage to rerun, and
    so is one that the stage's index of its current grid (`grid.json`, when present) does not list.
    Without `expected`, the variants `grid.json` lists are read, or every folder when there is no index.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise AblationError(f"{folder}: no ablation folder (run the `ablate` stage first)")
    grid = _grid_variants(folder)
    if expected is None and grid is not None:
        expected = [(entry["schedule"], entry["ent_coef"], entry["seed"]) for entry in grid]
    if expected is None:
        rows = [_run_row(path, "rerun `dvc repro`") for path in sorted(p for p in folder.iterdir() if p.is_dir())]
        if not rows:
            raise AblationError(f"{folder}: no variant folders")
        return pd.DataFrame(rows)
    listed = None if grid is None else {entry["variant"] for entry in grid}
    missing = [combo for combo in expected if not (folder / variant_name(*combo)).is_dir()
               or (listed is not None and variant_name(*combo) not in listed)]
    if missing:
        stages = " ".join(sorted({variant_stage(*combo) for combo in missing}))
        raise AblationError(f"{folder}: no finished variant for (schedule, ent_coef, seed) {missing}; rerun "
                            f"`dvc repro {stages}`")
    rows = []
    for combo in expected:
        variant, rerun = folder / variant_name(*combo), f"rerun `dvc repro {variant_stage(*combo)}`"
        rows.append(_run_row(variant, rerun))
        if rows[-1]["variant"] != variant.name:
            raise AblationError(f"{variant / SUMMARY_FILE}: holds the summary of variant {rows[-1]['variant']!r}, "
                                f"not of {variant.name!r} (a copied folder?); {rerun}")
    return pd.DataFrame(rows)


def changed_settings(runs: pd.DataFrame, params: Params) -> dict[str, list[str]]:
    """The variants trained from other `env` or `teacher` settings than `params` gives them now, each with the
    dotted keys that differ (its config record against `variant_params`). A variant without a config record
    (an ablation written before records existed) is not listed."""
    changed = {}
    for row in runs.itertuples():
        path = Path(row.folder) / CONFIG_FILE
        if not path.exists():
            continue
        recorded = read_json(path, ("params",), AblationError, "rerun `dvc repro ablate`", "rerun `dvc repro ablate`")
        now = variant_params(params, row.schedule, row.ent_coef, row.seed)
        keys = [key for section in ("env", "teacher")
                for key in _differing_keys(recorded["params"].get(section), getattr(now, section).model_dump(mode="json"),
                                           section)]
        if keys:
            changed[row.variant] = keys
    return changed


def _differing_keys(recorded, now, prefix: str) -> list[str]:
    if isinstance(recorded, dict) and isinstance(now, dict):
        return [key for name in sorted(set(recorded) | set(now))
                for key in _differing_keys(recorded.get(name), now.get(name), f"{prefix}.{name}")]
    return [] if recorded == now else [prefix]


def summarize_runs(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (schedule, ent_coef): seeds, and mean / std / min / max of every compared column."""
    grouped = runs.groupby(["schedule", "ent_coef"], sort=True)
    table = grouped.size().rename("seeds").to_frame()
    for column in COMPARED:
        stats = grouped[column].agg(["mean", "std", "min", "max"])
        stats.columns = [f"{column}_{stat}" for stat in stats.columns]
        table = table.join(stats)
    return table.reset_index()


def training_curves(runs: pd.DataFrame) -> dict[tuple[str, float], pd.DataFrame]:
    """Per (schedule, ent_coef): mean_return per logged step (rows: timesteps; columns: one per seed)."""
    curves: dict[tuple[str, float], pd.DataFrame] = {}
    for (schedule, ent_coef), group in runs.groupby(["schedule", "ent_coef"], sort=True):
        columns = {}
        for _, run in group.iterrows():
            log = read_log(Path(run["folder"]) / "training.csv")
            columns[f"seed{run['seed']}"] = pd.Series(
                [row["mean_return"] for row in log], index=[int(row["timesteps"]) for row in log]
            )
        curves[(schedule, float(ent_coef))] = pd.DataFrame(columns).sort_index()
    return curves


def optimizer_curves(runs: pd.DataFrame, schedule: str = "adaptive") -> dict[str, pd.DataFrame]:
    """Per run of `schedule` (by variant name): timesteps, learning_rate and the KL the adaptive rule saw
    (`adaptive_kl`, the update's mean, and `adaptive_kl_last`; NaN in logs written before they were logged;
    SB3's `approx_kl` beside them)."""
    curves = {}
    for _, run in runs[runs.schedule == schedule].iterrows():
        log = pd.DataFrame(read_log(Path(run["folder"]) / "training.csv"))
        for column in ("learning_rate", "adaptive_kl", "adaptive_kl_last", "approx_kl"):
            if column not in log:
                log[column] = np.nan
        curves[run["variant"]] = log[["timesteps", "learning_rate", "adaptive_kl", "adaptive_kl_last", "approx_kl"]]
    return curves


def curve_file_name(schedule: str, ent_coef: float) -> str:
    return f"{schedule}-ent{ent_coef}.csv"


def curve_table(curve: pd.DataFrame) -> pd.DataFrame:
    """timesteps, mean and spread over seeds (for DVC plots)."""
    return pd.DataFrame(
        {"timesteps": curve.index, "mean_return": curve.mean(axis=1).to_numpy(),
         "min_return": curve.min(axis=1).to_numpy(), "max_return": curve.max(axis=1).to_numpy()}
    )

