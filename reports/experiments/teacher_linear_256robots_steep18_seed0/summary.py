"""Per-level teacher summary of teacher recipes (every `_seed<k>` folder), 64 episodes per level and evaluation seed.

Run from the repository root: `python reports/experiments/teacher_linear_256robots_steep18_seed0/summary.py
[RECIPE ...]`, where each RECIPE is a folder name without its `_seed<k>` ending (default: the 9-18 degree trio
and its 9-14 degree twins, `teacher_linear_256robots_steep18 teacher_linear_256robots`). Prints velocity, falls
(count, share, 95 % Wilson interval) per teacher, level and evaluation seed, the verdict
of the pre-registered rule, and the mean share of training robots per level over the first and last 1 M steps.
"""

import sys
from pathlib import Path

import pandas as pd

from pipeline.reporting.stats import wilson_interval

ROOT = Path("reports/experiments")
SEEDS = (30000, 31000)
LEVELS = ("flat", "gentle_slopes", "steep_slopes", "hills_rough")
DEFAULT_RECIPES = ("teacher_linear_256robots_steep18", "teacher_linear_256robots")


def level_rows(folder: Path) -> list[dict]:
    rows = []
    for seed in SEEDS:
        episodes = pd.read_csv(folder / f"eval{seed}" / "episodes.csv")
        episodes = episodes[episodes.policy == "teacher"]
        for level in LEVELS:
            one = episodes[episodes.level == level]
            falls, n = int(one.fell.sum()), len(one)
            low, high = wilson_interval(falls, n)
            rows.append({"seed": seed, "level": level, "v": one.forward_velocity.mean(), "falls": falls, "n": n,
                         "share": falls / n, "low": low, "high": high})
    return rows


def verdict(rows: list[dict]) -> str:
    by = {(r["seed"], r["level"]): r for r in rows}
    steep = [by[(s, "steep_slopes")]["share"] for s in SEEDS]
    if max(steep) > 0.20:
        return "no help"
    others_ok = all(by[(s, level)]["share"] <= 0.10 for s in SEEDS for level in LEVELS)
    speed_ok = all(by[(s, "flat")]["v"] >= 1.3 and by[(s, "hills_rough")]["v"] >= 1.1 for s in SEEDS)
    return "helps" if others_ok and speed_ok else "not decided"


def training_levels(folder: Path) -> str:
    log = pd.read_csv(folder / "training.csv")
    columns = [f"level_{level}" for level in LEVELS]
    first = log[log.timesteps <= 1_000_000][columns].mean()
    last = log[log.timesteps > log.timesteps.max() - 1_000_000][columns].mean()
    return ("first 1 M " + " ".join(f"{v:.2f}" for v in first) + " | last 1 M " + " ".join(f"{v:.2f}" for v in last))


def teacher_seeds(recipes: tuple[str, ...]) -> list[int]:
    """The teacher seeds that have a folder for at least one of `recipes`, in order."""
    suffixes = {folder.name.removeprefix(f"{recipe}_seed")
                for recipe in recipes for folder in ROOT.glob(f"{recipe}_seed*")}
    return sorted(int(suffix) for suffix in suffixes if suffix.isdigit())


def main(recipes: tuple[str, ...]) -> None:
    for seed in teacher_seeds(recipes):
        for name in (f"{recipe}_seed{seed}" for recipe in recipes):
            folder = ROOT / name
            if not folder.is_dir():
                continue
            if not (folder / "eval31000" / "episodes.csv").exists():
                print(f"{name}: not evaluated")
                continue
            rows = level_rows(folder)
            print(f"{name}: {verdict(rows)}")
            for r in rows:
                print(f"  {r['seed']} {r['level']:<14} {r['v']:.2f} m/s  falls {r['falls']:2d}/{r['n']}"
                      f"  {100 * r['share']:3.0f} % ({100 * r['low']:.0f}-{100 * r['high']:.0f})")
            if (folder / "training.csv").exists():
                print("  training robots per level (flat gentle steep hills):", training_levels(folder))


if __name__ == "__main__":
    main(tuple(sys.argv[1:]) or DEFAULT_RECIPES)
