"""Wall times, kept apart from every other output.

They are the one thing two runs of the same code and params do not share, so no model, dataset, metric
or report holds them: each stage writes its own `reports/timing/<stage>.json` (declared in dvc.yaml, and set
aside when two rebuilds are compared byte for byte), and the report gathers them in
`reports/timing/summary.md`.
"""

import json
import time
from pathlib import Path

from pipeline.files import atomic_write_text


class StageClock:
    """Started when made; `write(path, **more)` records the seconds since then and any other timings."""

    def __init__(self) -> None:
        self.start = time.perf_counter()

    @property
    def elapsed_s(self) -> float:
        return round(time.perf_counter() - self.start, 1)

    def write(self, path: Path, **more: object) -> dict:
        record = {"wall_time_s": self.elapsed_s, **more}
        atomic_write_text(path, json.dumps(record, indent=2) + "\n")
        return record


def read_timing(path: Path) -> dict:
    """A stage's timing record, or {} when it is missing or unreadable (timings never block a report)."""
    try:
        record = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}
    return record if isinstance(record, dict) else {}
