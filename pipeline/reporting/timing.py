"""`reports/timing/summary.md`: the wall time of every stage, from the timing files the stages wrote."""

from pathlib import Path

from pipeline.reporting.tables import markdown_table
from pipeline.timing import read_timing

STAGES = (
    ("teacher", "teacher", "training_wall_time_s", "training"),
    ("teacher", "teacher", "wall_time_s", "training and its evaluation"),
    ("rollouts", "rollouts", "wall_time_s", ""),
    ("student", "student", "wall_time_s", "training and its evaluation"),
    ("evaluate", "evaluate", "wall_time_s", "with the recordings"),
)
"""(row label, timing file stem, key, note) of each row of the table."""


def _minutes(seconds: object) -> str:
    return "–" if not isinstance(seconds, (int, float)) else f"{seconds / 60:.1f} min"


def timing_summary(folder: Path) -> str:
    """The table of wall times read from `folder` (`<stage>.json`, `ablate/<variant>.json`); a missing file is a
    dash, never an error."""
    folder = Path(folder)
    rows = [[label, note, _minutes(read_timing(folder / f"{stem}.json").get(key))] for label, stem, key, note in STAGES]
    variants = sorted((folder / "ablate").glob("*.json")) if (folder / "ablate").is_dir() else []
    ablate = [read_timing(path).get("wall_time_s") for path in variants]
    total = sum(value for value in ablate if isinstance(value, (int, float)))
    rows.append(["ablate", f"{len(variants)} variants as Ray tasks (sum of their wall times)",
                 _minutes(total) if variants else "–"])
    rows += [[f"ablate {path.stem}", read_timing(path).get("host", ""), _minutes(seconds)]
             for path, seconds in zip(variants, ablate, strict=True)]
    recordings = read_timing(folder / "evaluate.json").get("recording_bytes") or {}
    lines = ["# Wall times", "",
             "Measured on the machine that ran each stage (`reports/timing/<stage>.json`). They are the only outputs "
             "that differ between two rebuilds of the same code and params, so they live here and nowhere else.", "",
             markdown_table(["stage", "what", "wall time"], rows)]
    if recordings:
        lines += ["Recording sizes (they vary by a few bytes between rebuilds):", "",
                  markdown_table(["file", "size (MB)"], [[name, f"{size / 1e6:.2f}"] for name, size in sorted(recordings.items())])]
    return "\n".join(lines)
