"""Diagnosis (no rule): do the students' falls depend on which heightfield of a level they walk?

Every level is one generated heightfield per split: the training terrains (`data/terrain`, split train, seed 0),
the evaluation terrains (`data/terrain`, split eval, seed 1) and a second evaluation set (`data/terrain_eval2`,
split eval, seed 2, built by `../student_default_confirm/`). This runs the teacher and each named student
(deterministic) on the hard levels of all three, with the same robots (64 episodes per level, level k: seed
50000 + k, a seed no selection or bar uses), and prints falls with 95 % Wilson intervals. A student that fits
the field it was fine-tuned on, and not the level, falls rarely on the training field and often on the others,
while the teacher, which senses the ground, falls rarely on all three. It also prints each field's slopes in
the corridor the robots walk (y within 1 m of the centre line, the 27 m after the spawn pad).

    nice -n 19 python reports/experiments/student_terrain_transfer/probe.py \
        --student s0=data/student --student s1=reports/experiments/student_selection_depth/student_seed1/model ...
"""

import argparse
from pathlib import Path

import numpy as np
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.reporting.stats import wilson_interval
from pipeline.student.export import load_student_policy
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

LEVELS = ("steep_slopes", "hills_rough")
FIELDS = {"train": (Path("data/terrain"), "train"), "eval": (Path("data/terrain"), "eval"),
          "eval2": (Path("data/terrain_eval2"), "eval")}
SEED = 50000
CORRIDOR_Y_M, CORRIDOR_X_M = 1.0, 27.0


def corridor_slopes_deg(heights: np.ndarray, resolution: float, pad_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Slope angles along x and across (y) in the walked corridor of one heightfield (rows y, columns x)."""
    middle, half = heights.shape[0] // 2, round(CORRIDOR_Y_M / resolution)
    start = round(pad_m / resolution)
    band = heights[middle - half:middle + half + 1, start:start + round(CORRIDOR_X_M / resolution)]
    along = np.degrees(np.arctan(np.abs(np.diff(band, axis=1)) / resolution))
    across = np.degrees(np.arctan(np.abs(np.diff(band, axis=0)) / resolution))
    return along, across


def print_corridor_slopes(fields: dict, pad_m: float, width: int, levels: tuple[str, ...] = LEVELS) -> None:
    """Print one line per field (`fields`: name -> level name -> heightfield): each level's corridor slopes as
    mean / 95th percentile, along x | across, in degrees."""
    print("corridor slopes (degrees): mean / 95th percentile, along x | across")
    for name, fields_by_level in fields.items():
        cells = []
        for level in levels:
            field = fields_by_level[level]
            along, across = corridor_slopes_deg(field.heights, field.resolution, pad_m)
            cells.append(f"{level} {along.mean():.1f} / {np.percentile(along, 95):.1f} | "
                         f"{across.mean():.1f} / {np.percentile(across, 95):.1f}")
        print(f"  {name:{width}s}: " + "; ".join(cells))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--student", action="append", default=[], help="name=model folder")
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--no-teacher", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = load_params(args.params)
    layout = ObservationLayout(params.env.observation)
    terrains = {name: load_terrains(folder, split) for name, (folder, split) in FIELDS.items()}
    print_corridor_slopes({name: terrain.levels for name, terrain in terrains.items()}, params.terrain.spawn_pad, 5)
    policies = [] if args.no_teacher else [("teacher", lambda: TeacherPolicy(Path("data/teacher"), deterministic=True,
                                                                           layout=layout))]
    policies += [(name, lambda folder=folder: load_student_policy(Path(folder), layout))
                 for name, folder in (spec.split("=", 1) for spec in args.student)]
    print(f"falls of {args.episodes} episodes per level and field (seed {SEED} + level index)")
    for name, make in policies:
        cells = []
        for field_name, terrain in terrains.items():
            for level in LEVELS:
                episodes = run_episodes(make(), params.env, terrain, level, args.episodes,
                                        SEED + LEVEL_NAMES.index(level))
                falls = sum(bool(e["fell"]) for e in episodes)
                low, high = wilson_interval(falls, args.episodes)
                cells.append(f"{field_name} {level} {falls} [{100 * low:.0f}-{100 * high:.0f} %]")
        print(f"{name}: " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main()
