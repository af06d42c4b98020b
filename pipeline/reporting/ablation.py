"""The ablation matrix's variants, read back from their folders and aggregated over seeds."""

from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.params import LEVEL_NAMES
from pipeline.reporting.inputs import read_json
from pipeline.teacher.variants import SUMMARY_FILE
from pipeline.teacher.train import read_log
from pipeline.errors import PipelineError

RUN_COLUMNS = ("variant", "schedule", "ent_coef", "seed", "timesteps", "peak_return",
               "final_return", "final_value_loss", "final_learning_rate", "hardest_level_success", "mean_success")
COMPARED = ("peak_return", "final_return", "final_value_loss", "hardest_level_success", "mean_success",
            "hardest_level_distance", "mean_distance")
"""Columns summarized as mean and spread over seeds."""


class AblationError(PipelineError, ValueError):
    """An ablation folder that is missing or incomplete."""


def _read_summary(path: Path) -> dict:
    summary = read_json(path, RUN_COLUMNS + ("levels",), AblationError, "the variant did not finish; rerun `dvc repro`")
    missing = [f"levels.{level}.distance" for level in LEVEL_NAMES
               if "distance" not in summary["levels"].get(level, {})]
    if missing:
        raise AblationError(f"{path}: missing keys {missing}")
    return summary


def load_runs(folder: Path, expected: list[tuple[str, float, int]] | None = None) -> pd.DataFrame:
    """One row per variant folder under `folder` (each holds metrics.json from `quadrl ablate`).

    With `expected` (schedule, ent_coef, seed) combinations, only those are kept (folders left over from a
    larger matrix are ignored) and a missing one is an error.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise AblationError(f"{folder}: no ablation folder (run the `ablate` stage first)")
    rows = []
    for variant in sorted(path for path in folder.iterdir() if path.is_dir()):
        summary = _read_summary(variant / SUMMARY_FILE)
        distances = [summary["levels"][level]["distance"] for level in LEVEL_NAMES]
        rows.append({**{key: summary[key] for key in RUN_COLUMNS}, "folder": str(variant),
                     "hardest_level_distance": distances[-1], "mean_distance": float(np.mean(distances))})
    if not rows:
        raise AblationError(f"{folder}: no variant folders")
    runs = pd.DataFrame(rows)
    if expected is None:
        return runs
    keys = list(zip(runs.schedule, runs.ent_coef.astype(float), runs.seed.astype(int), strict=True))
    wanted = {(schedule, float(ent_coef), int(seed)) for schedule, ent_coef, seed in expected}
    missing = sorted(wanted - set(keys))
    if missing:
        raise AblationError(f"{folder}: no finished variant for (schedule, ent_coef, seed) {missing}; rerun `dvc repro`")
    return runs[[key in wanted for key in keys]].reset_index(drop=True)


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


def curve_file_name(schedule: str, ent_coef: float) -> str:
    return f"{schedule}-ent{ent_coef}.csv"


def curve_table(curve: pd.DataFrame) -> pd.DataFrame:
    """timesteps, mean and spread over seeds (for DVC plots)."""
    return pd.DataFrame(
        {"timesteps": curve.index, "mean_return": curve.mean(axis=1).to_numpy(),
         "min_return": curve.min(axis=1).to_numpy(), "max_return": curve.max(axis=1).to_numpy()}
    )

