"""Reading the JSON files other stages wrote, with errors that name the file and what is wrong."""

from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.errors import PipelineError
from pipeline.loading import read_json_object
from pipeline.params import LEVEL_NAMES


class ReportInputError(PipelineError, ValueError):
    """A stage output the report needs is missing or unreadable."""



def read_json(path: Path, required: tuple[str, ...], error: type[PipelineError], missing_hint: str,
              advice: str | None = None) -> dict:
    """The JSON object in `path`; `error` names the file if it is missing (with `missing_hint`), unparsable or
    lacks a `required` key (with `advice`, by default `missing_hint`)."""
    path = Path(path)
    if not path.is_file():
        raise error(f"{path}: missing ({missing_hint})")
    return read_json_object(path, error, advice or missing_hint, required)


EVALUATION_METRICS = ("episodes", "success_rate", "fall_rate", "forward_velocity", "distance", "cost_of_transport",
                      "contact_fraction", "reward_terms")
"""What the report reads of every policy and level of the evaluation."""
TEACHER_METRICS = ("value_l2_error", "value_explained_variance", "mean_observed_return")
"""What it reads of the teacher's levels in addition."""
STAGE_HINT = "run the stage that writes it: `dvc repro`"


def read_stage_json(path: Path, required: tuple[str, ...]) -> dict:
    """A stage's JSON output for the report (`ReportInputError` names the file)."""
    return read_json(path, required, ReportInputError, STAGE_HINT)


def read_stage_csv(path: Path, required: tuple[str, ...], empty_ok: bool = False) -> pd.DataFrame:
    """The table in `path`; with `empty_ok`, an empty file (a stage that logged nothing) is an empty table."""
    if not Path(path).is_file():
        raise ReportInputError(f"{path}: missing ({STAGE_HINT})")
    if empty_ok and Path(path).stat().st_size == 0:
        return pd.DataFrame()
    try:
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise ReportInputError(f"{path}: not a readable CSV table ({error})") from None
    missing = [column for column in required if column not in table.columns]
    if missing:
        raise ReportInputError(f"{path}: missing columns {missing}")
    return table


def read_evaluation(path: Path) -> dict:
    """The evaluate stage's metrics, checked to hold every policy, level and metric the report shows."""
    evaluation = read_stage_json(path, ("teacher", "student"))
    for policy in ("teacher", "student"):
        for level in LEVEL_NAMES:
            if level not in evaluation[policy]:
                raise ReportInputError(f"{path}: {policy} lacks level {level!r}")
            required = EVALUATION_METRICS + (TEACHER_METRICS if policy == "teacher" else ())
            missing = [key for key in required if key not in evaluation[policy][level]]
            if missing:
                raise ReportInputError(f"{path}: {policy}.{level} lacks {missing}")
    return evaluation


EPISODE_COLUMNS = ("policy", "level", "episode", "distance", "fell")
"""What the report reads of the evaluate stage's `episodes.csv`."""


def read_evaluation_episodes(path: Path, evaluation: dict) -> pd.DataFrame:
    """The evaluate stage's per-episode table, checked against its metrics: every policy and level of
    `evaluation`, with as many episodes as it counts and finite distances."""
    table = read_stage_csv(path, EPISODE_COLUMNS)
    for policy, levels in evaluation.items():
        for level, metrics in levels.items():
            rows = table[(table.policy == policy) & (table.level == level)]
            if len(rows) != int(metrics["episodes"]):
                raise ReportInputError(f"{path}: {policy} on {level} has {len(rows)} episodes, the metrics count "
                                       f"{metrics['episodes']} (rerun the evaluate stage: `dvc repro evaluate`)")
    distances = pd.to_numeric(table.distance, errors="coerce")
    if not distances.notna().all() or not np.isfinite(distances).all():
        raise ReportInputError(f"{path}: column distance holds non-numeric or non-finite values")
    if not table.fell.isin([True, False]).all():
        raise ReportInputError(f"{path}: column fell must hold True or False, got {sorted(set(table.fell.astype(str)))}")
    return table.assign(distance=distances.astype(float), fell=table.fell.astype(bool))
