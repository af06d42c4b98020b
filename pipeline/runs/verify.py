"""`quadrl verify`: do the outputs in the workspace hold the results a reference `dvc.lock` promises?

A fresh clone carries the small final artifacts (policies, normalizers, the exported student, reports) in git
and regenerates the rest (terrains, rollouts, recordings). `make reproduce` keeps a copy of the committed
`dvc.lock`, runs `dvc repro`, and then compares every output's hash in the new lock with the copy: equal
hashes mean the regenerated files are the committed results, byte for byte. The declared timing files hold
wall times and differ on every run, so they are set aside (see README, "Same inputs, same bytes").
"""

from dataclasses import dataclass
from pathlib import Path

import yaml

from pipeline.errors import PipelineError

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
    def identical(self) -> bool:
        return not self.differing and not self.missing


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


def run(reference: Path, current: Path) -> LockComparison:
    """Raise `LockMismatchError` naming every output that differs; return the comparison when all agree."""
    comparison = compare_locks(reference, current)
    if not comparison.identical:
        lines = [*comparison.differing, *comparison.missing]
        raise LockMismatchError(
            f"{current}: {len(lines)} output(s) differ from {reference}:\n  " + "\n  ".join(lines)
        )
    return comparison
