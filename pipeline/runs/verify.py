"""`quadrl verify`: do the outputs in the workspace hold the results a reference `dvc.lock` promises?

A fresh clone carries the small final artifacts (policies, normalizers, the exported student, reports) in git
and regenerates the rest (terrains, rollouts, recordings). `make reproduce` keeps a copy of the committed
`dvc.lock`, runs `dvc repro`, and then compares every output's hash in the new lock with the copy: equal
hashes mean the regenerated files are the committed results, byte for byte. The declared timing files hold
wall times and differ on every run, so they are set aside (see README, "Same inputs, same bytes").

Bytes agree only on the kind of machine that built the results: another CPU runs other floating-point kernels
(`pipeline/machine.py`). When the hashes differ and this machine's platform differs from the recorded one (or
none was recorded), the evaluation's episodes are compared instead: per policy and level, the difference in
mean distance and in fall rate between the committed episodes and the regenerated ones, each with an interval
that holds 95 % for all cells together (Bonferroni). The results are reproduced, not byte for byte, when every
interval holds 0. On the same platform a hash that differs is a failure whatever the episodes say.
"""

import math
from dataclasses import dataclass
from pathlib import Path
from statistics import NormalDist

import pandas as pd
import yaml

from pipeline.errors import PipelineError
from pipeline.machine import describe, numeric_differences, read_description
from pipeline.reporting.stats import wilson_interval

TIMING_PREFIX = "reports/timing/"
"""Outputs under this folder hold wall times: never compared."""


class LockMismatchError(PipelineError):
    """The workspace's outputs differ from the reference lock's."""


@dataclass(frozen=True)
class LockComparison:
    compared: list[str]
    """Outputs whose hashes were compared (timing files aside)."""
    differing: list[str]
    """Outputs whose hash differs: `path (stage): reference -> current`."""
    missing: list[str]
    """Outputs of the reference lock that the current lock lacks, or the reverse."""

    @property
    def mismatches(self) -> list[str]:
        """Every output that differs or is missing, one line each."""
        return [*self.differing, *self.missing]

    @property
    def identical(self) -> bool:
        return not self.mismatches


def lock_outputs(path: Path) -> dict[str, tuple[str, str]]:
    """Every output of a `dvc.lock` file: path -> (stage, hash)."""
    try:
        document = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LockMismatchError(f"{path}: no such lock file") from None
    except (UnicodeDecodeError, yaml.YAMLError) as error:
        raise LockMismatchError(f"{path}: not a readable dvc.lock ({error})") from None
    if not isinstance(document, dict) or not isinstance(document.get("stages"), dict):
        raise LockMismatchError(f"{path}: not a dvc.lock file (expected a mapping with a `stages` mapping)")
    outputs = {}
    for stage, entry in document["stages"].items():
        for out in (entry or {}).get("outs", []) or []:
            if not isinstance(out, dict) or "path" not in out:
                raise LockMismatchError(f"{path}: stage {stage!r} has an output without a path: {out!r}")
            outputs[out["path"]] = (stage, str(out.get("md5") or out.get("hash") or ""))
    return outputs


def compare_locks(reference: Path, current: Path) -> LockComparison:
    """Compare every output's hash of `current` with `reference`, timing files aside."""
    before, after = lock_outputs(reference), lock_outputs(current)
    kept = sorted(path for path in set(before) | set(after) if not path.startswith(TIMING_PREFIX))
    missing = [f"{path} (only in {reference if path in before else current})"
               for path in kept if (path in before) != (path in after)]
    differing = [f"{path} ({before[path][0]}): {before[path][1]} -> {after[path][1]}"
                 for path in kept if path in before and path in after and before[path][1] != after[path][1]]
    return LockComparison([path for path in kept if path in before and path in after], differing, missing)


EPISODE_COLUMNS = ("policy", "level", "distance", "fell")
"""What the comparison reads of `reports/evaluation/episodes.csv`: one row per evaluation episode."""
FAMILY_CONFIDENCE = 0.95
"""Joint coverage of all the intervals of one comparison (each cell's two intervals at 1 - 0.05 / (2 cells))."""


@dataclass(frozen=True)
class CellAgreement:
    """One policy on one level: committed episodes against regenerated ones."""

    policy: str
    level: str
    episodes: tuple[int, int]
    distance: tuple[float, float]
    """Mean distance (m): reference, current."""
    distance_interval: tuple[float, float]
    """Interval of current - reference mean distance (Welch, normal approximation)."""
    fall_rate: tuple[float, float]
    fall_rate_interval: tuple[float, float]
    """Interval of current - reference fall rate (Newcombe's hybrid score interval)."""

    @property
    def agrees(self) -> bool:
        return all(low <= 0.0 <= high for low, high in (self.distance_interval, self.fall_rate_interval))

    def line(self) -> str:
        (d0, d1), (f0, f1) = self.distance, self.fall_rate
        (dl, dh), (fl, fh) = self.distance_interval, self.fall_rate_interval
        return (f"{self.policy:8s} {self.level:14s} distance {d0:6.2f} -> {d1:6.2f} m [{dl:+.2f}, {dh:+.2f}]  "
                f"falls {100 * f0:5.1f} -> {100 * f1:5.1f} % [{100 * fl:+.1f}, {100 * fh:+.1f}]  "
                f"{'agrees' if self.agrees else 'DIFFERS'}")


def read_episodes(path: Path) -> pd.DataFrame:
    """The evaluation's per-episode table, checked for the columns the comparison reads."""
    try:
        table = pd.read_csv(path)
    except FileNotFoundError:
        raise LockMismatchError(f"{path}: no such episode table (the evaluate stage writes one)") from None
    except (UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise LockMismatchError(f"{path}: not a readable episode table ({error})") from None
    missing = [column for column in EPISODE_COLUMNS if column not in table.columns]
    if missing:
        raise LockMismatchError(f"{path}: episode table lacks column(s) {', '.join(missing)} "
                                f"(expected {', '.join(EPISODE_COLUMNS)})")
    if table.empty:
        raise LockMismatchError(f"{path}: episode table has no episodes")
    distance = pd.to_numeric(table["distance"], errors="coerce")
    fell = table["fell"].astype(str).str.strip().str.lower()
    if distance.isna().any() or not fell.isin(("true", "false")).all():
        raise LockMismatchError(f"{path}: every distance must be a number and every fell True or False")
    return table.assign(distance=distance, fell=fell == "true")


def _mean_difference_interval(reference: pd.Series, current: pd.Series, z: float) -> tuple[float, float]:
    difference = current.mean() - reference.mean()
    half = z * math.sqrt(reference.var(ddof=1) / len(reference) + current.var(ddof=1) / len(current))
    return difference - half, difference + half


def _rate_difference_interval(reference: pd.Series, current: pd.Series, z: float) -> tuple[float, float]:
    (p0, (l0, h0)), (p1, (l1, h1)) = ((series.mean(), wilson_interval(int(series.sum()), len(series), z))
                                      for series in (reference, current))
    difference = p1 - p0
    return (difference - math.sqrt((p1 - l1) ** 2 + (h0 - p0) ** 2),
            difference + math.sqrt((h1 - p1) ** 2 + (p0 - l0) ** 2))


def compare_evaluations(reference: Path, current: Path) -> list[CellAgreement]:
    """Every (policy, level) of two episode tables compared, with intervals that jointly cover 95 %."""
    before, after = read_episodes(reference), read_episodes(current)
    cells_before, cells_after = (set(map(tuple, table[["policy", "level"]].drop_duplicates().to_numpy()))
                                 for table in (before, after))
    if cells_before != cells_after:
        raise LockMismatchError(f"{current}: policies and levels differ from {reference}: only in the reference "
                                f"{sorted(cells_before - cells_after)}, only here {sorted(cells_after - cells_before)}")
    z = NormalDist().inv_cdf(1 - (1 - FAMILY_CONFIDENCE) / (2 * 2 * len(cells_before)))
    cells = []
    for policy, level in sorted(cells_before):
        old, new = (table[(table.policy == policy) & (table.level == level)] for table in (before, after))
        if min(len(old), len(new)) < 2:
            raise LockMismatchError(f"{reference} / {current}: {policy} on {level} has fewer than 2 episodes")
        cells.append(CellAgreement(
            policy, level, (len(old), len(new)), (old.distance.mean(), new.distance.mean()),
            _mean_difference_interval(old.distance, new.distance, z), (old.fell.mean(), new.fell.mean()),
            _rate_difference_interval(old.fell, new.fell, z)))
    return cells


@dataclass(frozen=True)
class Verification:
    comparison: LockComparison
    platform_differences: list[str] | None = None
    """How this machine differs from the one that built the reference; None: not known."""
    evaluation: list[CellAgreement] | None = None
    """The episode comparison, made only when the bytes differ."""

    @property
    def exact(self) -> bool:
        return self.comparison.identical


def _platform_differences(reference_platform: Path | None) -> list[str] | None:
    if reference_platform is None:
        return None
    return numeric_differences(read_description(reference_platform), describe())


def run(reference: Path, current: Path, reference_episodes: Path | None = None,
        current_episodes: Path = Path("reports/evaluation/episodes.csv"),
        reference_platform: Path | None = None) -> Verification:
    """Equal bytes, or (with `reference_episodes`, on another platform) an evaluation that agrees within its
    intervals; otherwise raise `LockMismatchError` naming every output that differs and why it is not accepted."""
    comparison = compare_locks(reference, current)
    if comparison.identical:
        return Verification(comparison)
    lines = comparison.mismatches
    summary = f"{current}: {len(lines)} output(s) differ from {reference}:\n  " + "\n  ".join(lines)
    if reference_episodes is None:
        raise LockMismatchError(summary)
    platform = _platform_differences(reference_platform)
    if platform == []:
        raise LockMismatchError(f"{summary}\nThis machine's floating-point platform is the one recorded in "
                                f"{reference_platform}, so the bytes should agree: the run is not deterministic here.")
    evaluation = compare_evaluations(reference_episodes, current_episodes)
    if not all(cell.agrees for cell in evaluation):
        raise LockMismatchError(f"{summary}\nand the evaluation differs from {reference_episodes} beyond chance "
                                f"(intervals of current - reference, {FAMILY_CONFIDENCE:.0%} for all together):\n  "
                                + "\n  ".join(cell.line() for cell in evaluation))
    return Verification(comparison, platform, evaluation)
