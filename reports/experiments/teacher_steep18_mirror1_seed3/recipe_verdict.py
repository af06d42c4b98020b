"""The pre-registered six-seed verdict of the mirror-loss recipe (PREREGISTERED.md in this folder).

Run from the repository root: `python reports/experiments/teacher_steep18_mirror1_seed3/recipe_verdict.py`.
Prints, per teacher seed of `teacher_steep18_mirror1` and of its twins without the loss
(`teacher_linear_256robots_steep18`), the per-seed verdict of `../teacher_linear_256robots_steep18_seed0/summary.py`
and the hard-level falls (steep_slopes + hills_rough over evaluation seeds 30000 and 31000); the falls per level
over the evaluated seeds (descriptive); then the recipe's verdict over seeds 0-5 and the reading of the
cost-of-the-loss question, both as pre-registered.
"""

import importlib.util
from pathlib import Path

SUMMARY = Path(__file__).parents[1] / "teacher_linear_256robots_steep18_seed0" / "summary.py"
RECIPE, TWINS = "teacher_steep18_mirror1", "teacher_linear_256robots_steep18"
NEW_SEEDS = (3, 4, 5)
WORST_TWIN = 13
"""Hard-level falls of 256 of the worst twin without the loss (seed 2: steep 9 + hills 4), fixed before these runs."""


def load_summary():
    spec = importlib.util.spec_from_file_location("summary", SUMMARY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def seed_rows(summary, recipe: str) -> dict[int, list[dict]]:
    """Per teacher seed with both evaluations, its rows of `summary.level_rows` (each table read once)."""
    return {seed: summary.level_rows(summary.ROOT / f"{recipe}_seed{seed}") for seed in summary.teacher_seeds((recipe,))
            if (summary.ROOT / f"{recipe}_seed{seed}" / "eval31000" / "episodes.csv").exists()}


def seed_results(summary, rows_by_seed: dict[int, list[dict]]) -> dict[int, tuple[str, int, int]]:
    """Per teacher seed: (verdict, hard-level falls, episodes)."""
    results = {}
    for seed, rows in rows_by_seed.items():
        hard = [r for r in rows if r["level"] in ("steep_slopes", "hills_rough")]
        results[seed] = (summary.verdict(rows), sum(r["falls"] for r in hard), sum(r["n"] for r in hard))
    return results


def pooled_falls(summary, rows_by_seed: dict[int, list[dict]]) -> str:
    """Falls per level over the seeds and both evaluation seeds, with the per-seed range (the seeds' spread, which
    a pooled interval would hide)."""
    parts = []
    for level in summary.LEVELS:
        rows = [[r for r in seed_rows if r["level"] == level] for seed_rows in rows_by_seed.values()]
        per_seed = [sum(r["falls"] for r in level_rows) for level_rows in rows]
        n = sum(r["n"] for level_rows in rows for r in level_rows)
        parts.append(f"{level} {sum(per_seed)}/{n} ({100 * sum(per_seed) / n:.1f} %, per seed {min(per_seed)}-"
                     f"{max(per_seed)} of {n // len(rows)})")
    return "; ".join(parts)


def recipe_verdict(verdicts: dict[int, str]) -> str:
    """The pre-registered rule; a new seed without a verdict (stopped by the time rule) rules out *adopted*."""
    new = [verdicts[seed] for seed in NEW_SEEDS if seed in verdicts]
    missing = [str(seed) for seed in NEW_SEEDS if seed not in verdicts]
    if sum(v == "no help" for v in new) >= 2:
        return "rejected"
    if not missing and all(v == "helps" for v in new):
        return "adopted"
    return "not decided" + (f" (seed {', '.join(missing)} without a verdict: cannot be adopted)" if missing else "")


def seeds_above(hard_falls: dict[int, int]) -> list[int]:
    """The new seeds whose hard-level falls exceed the worst twin's."""
    return [seed for seed in NEW_SEEDS if seed in hard_falls and hard_falls[seed] > WORST_TWIN]


def loss_reading(hard_falls: dict[int, int]) -> str:
    """Cost of the loss (>= 2 new seeds above the worst twin) or seed spread (<= 1), counting a new seed without
    a verdict as above when that could change the reading."""
    above = len(seeds_above(hard_falls))
    missing = sum(seed not in hard_falls for seed in NEW_SEEDS)
    if above >= 2:
        return "a cost of the loss"
    if above + missing <= 1:
        return "seed spread"
    return "no reading (too few new seeds evaluated)"


def main() -> None:
    summary = load_summary()
    rows = {name: seed_rows(summary, name) for name in (RECIPE, TWINS)}
    results = {name: seed_results(summary, rows[name]) for name in rows}
    for name in rows:
        print(name)
        for seed, (verdict, falls, n) in results[name].items():
            print(f"  seed {seed}: {verdict:<12} hard-level falls {falls:3d}/{n}")
    for name in rows:
        print(f"{name}, seeds {sorted(rows[name])}: {pooled_falls(summary, rows[name])}")
    recipe = results[RECIPE]
    print("recipe over seeds 0-5:", recipe_verdict({seed: v for seed, (v, _, _) in recipe.items()}))
    hard = {seed: falls for seed, (_, falls, _) in recipe.items() if seed in NEW_SEEDS}
    print(f"new seeds above {WORST_TWIN}/256 hard-level falls: {seeds_above(hard) or 'none'} of {sorted(hard)} -> "
          f"{loss_reading(hard)}")

if __name__ == "__main__":
    main()
