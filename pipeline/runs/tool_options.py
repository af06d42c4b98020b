"""What the evaluation tools' options share (`transfer-check`, `gait-check`, `student-bar`): the evaluation
seeds, validated once, and the reference teacher's training time."""

import json
from pathlib import Path
from typing import Annotated

from pydantic import AfterValidator, Field


def distinct_seeds_problem(seeds: tuple[int, ...]) -> str | None:
    """Why `seeds` are not usable evaluation seeds (None if they are)."""
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        return f"eval_seeds must be distinct non-negative integers, got {list(seeds)}"
    return None


def distinct_names_problem(names: tuple[str, ...], allowed: tuple[str, ...], what: str) -> str | None:
    """Why `names` are not distinct members of `allowed` (None if they are); `what` names the option."""
    if any(name not in allowed for name in names) or len(set(names)) != len(names):
        return f"{what} must be distinct names of {list(allowed)}, got {list(names)}"
    return None


def _distinct(seeds: tuple[int, ...] | None) -> tuple[int, ...] | None:
    problem = None if seeds is None else distinct_seeds_problem(seeds)
    if problem:
        raise ValueError(problem)
    return seeds


EvalSeeds = Annotated[tuple[int, ...] | None, Field(min_length=1), AfterValidator(_distinct)]
"""Evaluation seeds of level index 0 (None: the tool's default, `evaluate.seed` and `evaluate.seed` + 1000)."""


def reference_training_wall_time(timing_file: Path | None) -> float | None:
    """The training wall time (s) in a teacher stage's timing file, or None where there is no such file."""
    if timing_file is None or not Path(timing_file).is_file():
        return None
    return json.loads(Path(timing_file).read_text()).get("training_wall_time_s")
