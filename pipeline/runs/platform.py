"""`quadrl platform`: record this machine's floating-point platform beside the results it built."""

import json
from pathlib import Path

from pipeline.files import atomic_write_text
from pipeline.machine import describe


def run(out: Path | None = None) -> dict[str, object]:
    """This machine's `describe()`, also written to `out` as JSON (atomically) when given."""
    record = describe()
    if out is not None:
        atomic_write_text(Path(out), json.dumps(record, indent=2) + "\n")
    return record
