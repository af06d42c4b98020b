"""Apply PREREGISTERED.md's three rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs:
- `student_seed{k}/metrics.json`: the `quadrl student` metrics of each balanced student (its candidates' scores);
- `student_bar*/levels.csv` here: `quadrl student-bar` of the balanced students (names b0, b1, ...);
- the adaptive baseline: `reports/student/metrics.json` (seed 0), `../student_bar_recipe/student_seed{1,2}/`,
  and their bar rows `../student_bar_recipe/levels.csv`, `../student_bar_recipe/seed2_bar/levels.csv`.

    python reports/experiments/student_balanced_finetune/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
ROOT = HERE.parents[2]
HARD_LEVELS = ("steep_slopes", "hills_rough")
MAX_STEADY_DROP = 0.10
BASELINE_METRICS = {0: ROOT / "reports/student/metrics.json",
                    1: HERE.parent / "student_bar_recipe/student_seed1/metrics.json",
                    2: HERE.parent / "student_bar_recipe/student_seed2/metrics.json"}
BASELINE_BAR = (HERE.parent / "student_bar_recipe/levels.csv", HERE.parent / "student_bar_recipe/seed2_bar/levels.csv")


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def largest_drop(metrics: Path) -> tuple[float, list[float]]:
    scores = [c["score"] for c in json.loads(metrics.read_text())["finetune_candidates"]]
    return max(a - b for a, b in zip(scores, scores[1:])), scores


def bar_rows(paths) -> list[dict]:
    rows = []
    for path in paths:
        with open(path) as handle:
            rows.extend(csv.DictReader(handle))
    return rows


def hard_falls(rows: list[dict], students: set[str]) -> tuple[int, int]:
    hard = [row for row in rows if row["student"] in students and row["level"] in HARD_LEVELS]
    return sum(int(row["student_falls"]) for row in hard), sum(int(row["episodes"]) for row in hard)


def main() -> None:
    seeds = sorted(int(p.parent.name.removeprefix("student_seed")) for p in HERE.glob("student_seed*/metrics.json"))
    print("Rule 1, steadier: largest drop of the score between successive candidates (<= 0.10):")
    for seed, path in BASELINE_METRICS.items():
        drop, scores = largest_drop(path)
        print(f"  adaptive seed {seed}: {drop:.3f} ({', '.join(f'{s:+.3f}' for s in scores)})")
    steady = 0
    for seed in seeds:
        drop, scores = largest_drop(HERE / f"student_seed{seed}" / "metrics.json")
        steady += drop <= MAX_STEADY_DROP
        print(f"  balanced seed {seed}: {drop:.3f} ({', '.join(f'{s:+.3f}' for s in scores)})")
    needed = len(seeds) if len(seeds) <= 2 else len(seeds) - 1
    rule1 = bool(seeds) and steady >= needed
    print(f"  -> {steady} of {len(seeds)} seeds steady (needed {needed}): {'holds' if rule1 else 'does not hold'}")

    rows = bar_rows(sorted(HERE.glob("student_bar*/levels.csv")))
    students = sorted({row["student"] for row in rows})
    print("Rule 2, the issue's bar (every level, both evaluation seeds):")
    cleared = 0
    for name in students:
        misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                  f"{100 * float(row['fall_rate_gap']):+.1f})" for row in rows
                  if row["student"] == name and row["meets_bar"] != "True"]
        cleared += not misses
        print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")
    print(f"  -> {cleared} of {len(students)} balanced students clear it (the default changes only at 4 of 5)")

    baseline = bar_rows(BASELINE_BAR)
    falls, episodes = hard_falls(rows, set(students))
    base_falls, base_episodes = hard_falls(baseline, {"s0", "s1", "s2"})
    p = fisher_less(falls, episodes, base_falls, base_episodes) if episodes else float("nan")
    rule3 = episodes > 0 and p < 0.05
    print(f"Rule 3, hard-level falls: balanced {falls} of {episodes} vs adaptive seeds 0-2 {base_falls} of "
          f"{base_episodes}; one-sided Fisher p = {p:.4f}: {'holds' if rule3 else 'does not hold'}")
    paired = {f"b{k}" for k in (0, 1)} & set(students)
    if paired:
        f01, n01 = hard_falls(rows, paired)
        b01, m01 = hard_falls(baseline, {f"s{name[1:]}" for name in paired})
        print(f"  beside it (not judged): balanced {sorted(paired)} {f01} of {n01} vs adaptive same seeds {b01} of "
              f"{m01}, p = {fisher_less(f01, n01, b01, m01):.4f}")
    for level in HARD_LEVELS:
        a = [r for r in rows if r["level"] == level]
        b = [r for r in baseline if r["level"] == level]
        print(f"  {level}: balanced {sum(int(r['student_falls']) for r in a)} of {sum(int(r['episodes']) for r in a)}"
              f", adaptive {sum(int(r['student_falls']) for r in b)} of {sum(int(r['episodes']) for r in b)}")
    verdict = "supported" if rule1 and rule3 else "refuted" if not (rule1 or rule3) else "not decided"
    print(f"-> hypothesis {verdict}")


if __name__ == "__main__":
    main()
