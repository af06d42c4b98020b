"""Where on the track the students fall (descriptive, written after every bar below had been seen; not a rule).

Every evaluation episode of a level starts at the same spawn point of the same heightfield and follows the centre
line (the heading command steers back to y = 0), so the distance walked at a fall is a place on one track. This
tabulates the falls of every student and ensemble judged in this folder (AVX-512 bars; each bar's policy once)
by the distance at the fall, per level and field, with the terrain's centre-line profile at the place most falls
share.

    python reports/experiments/student_ensemble/fall_places.py   # needs data/terrain, data/terrain_eval5, _eval6
"""

from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.terrain.store import TerrainSet, load_terrains

HERE = Path(__file__).parent
ROOT = HERE.parents[2]
FIELDS = {30000: "data/terrain", 31000: "data/terrain", 38000: "data/terrain_eval5", 39000: "data/terrain_eval6"}
LEVELS = ("flat", "gentle_slopes", "steep_slopes", "hills_rough")
WINDOW = 2.0
"""Metres: the width of the place most falls share."""


def episodes() -> pd.DataFrame:
    """Every episode of every bar here, each (bar, policy, evaluation seed, level, episode) once."""
    rows = [pd.read_csv(path).assign(bar=path.parent.name) for path in sorted(HERE.glob("bar_*/episodes.csv"))]
    table = pd.concat(rows, ignore_index=True)
    return table.drop_duplicates(["bar", "policy", "eval_seed", "level", "episode"])


def busiest_window(distances: np.ndarray) -> tuple[float, int]:
    """The start of the WINDOW-metre stretch holding the most of `distances`, and how many it holds."""
    starts = np.arange(0.0, 30.0, 0.1)
    counts = [int(((distances >= s) & (distances < s + WINDOW)).sum()) for s in starts]
    best = int(np.argmax(counts))
    return float(starts[best]), counts[best]


@cache
def evaluation_terrains(field: str) -> TerrainSet:
    """The evaluation split of a terrain folder, read (and hash-checked) once."""
    return load_terrains(ROOT / field, "eval")


def profile(field: str, level: str, start: float) -> str:
    """The centre line's (|y| <= 1 m) mean height and slope along x, and the cross slope (dh/dy, |y| <= 0.3 m,
    positive where the left side is higher), over the window and the two metres before it."""
    terrains = evaluation_terrains(field)
    grid = terrains.levels[level]
    heights, resolution = grid.heights, grid.resolution
    rows = heights.shape[0]
    x0 = terrains.spawn_x + grid.length / 2  # the spawn point, m from the field's edge
    centre = heights[rows // 2 - int(1 / resolution): rows // 2 + int(1 / resolution) + 1].mean(axis=0)
    slope = np.degrees(np.arctan(np.gradient(centre, resolution)))
    near = slice(rows // 2 - int(0.3 / resolution), rows // 2 + int(0.3 / resolution) + 1)  # |y| <= 0.3 m
    cross = np.degrees(np.arctan(np.gradient(heights, resolution, axis=0)[near].mean(axis=0)))  # + = left side up

    def stretch(a: float, b: float) -> str:
        lo, hi = int(round((x0 + a) / resolution)), int(round((x0 + b) / resolution))
        return (f"height {centre[lo:hi].mean():+.2f} m, slope {slope[lo:hi].min():+.1f} to {slope[lo:hi].max():+.1f} "
                f"deg, cross slope {cross[lo:hi].min():+.1f} to {cross[lo:hi].max():+.1f} deg")

    return f"before ({stretch(start - 2, start)}); at ({stretch(start, start + WINDOW)})"


def main() -> None:
    table = episodes()
    print(f"{len(table)} episodes from {table.bar.nunique()} bars; falls by the distance walked at the fall\n")
    for level in LEVELS:
        for seed, field in FIELDS.items():
            cell = table[(table.level == level) & (table.eval_seed == seed)]
            students, teacher = cell[cell.policy != "teacher"], cell[cell.policy == "teacher"]
            falls = students[students.fell].distance.to_numpy()
            if len(falls) < 5:
                print(f"{level:13s} {seed}: students {len(falls)} falls of {len(students)}")
                continue
            start, count = busiest_window(falls)
            early = int((falls < 2).sum())
            teacher_falls = [round(float(d), 1) for d in np.sort(teacher[teacher.fell].distance.unique())]
            print(f"{level:13s} {seed}: students {len(falls)} falls of {len(students)}; {count} "
                  f"({100 * count / len(falls):.0f} %) at {start:.1f}-{start + WINDOW:.1f} m, {early} in the first "
                  f"2 m; teacher falls at {teacher_falls} m")
            print(f"{'':20s}{profile(field, level, start)}")


if __name__ == "__main__":
    main()
