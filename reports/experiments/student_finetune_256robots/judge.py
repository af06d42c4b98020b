"""Apply PREREGISTERED.md's three rules to this experiment's outputs and print the verdicts.

Written before any result of the run or of its baseline existed (its commit is the record). Inputs:
- `student_seed{k}/metrics.json` here: the 256-robot students (their candidates' scores);
- `student_bar/levels.csv` here: `quadrl student-bar` of them (names r0, r1);
- the paired baseline: `../student_balanced_finetune/adaptive_seed{k}/metrics.json` and
  `../student_balanced_finetune/adaptive_bar/levels.csv` (names a0, a1).

    python reports/experiments/student_finetune_256robots/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
BASELINE = HERE.parent / "student_balanced_finetune"
HARD_LEVELS = ("steep_slopes", "hills_rough")
MAX_STEADY_DROP = 0.10
SEEDS = (0, 1)


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def scores(metrics: Path) -> list[float]:
    return [c["score"] for c in json.loads(metrics.read_text())["finetune_candidates"]]


def largest_drop(values: list[float]) -> float:
    return max(a - b for a, b in zip(values, values[1:]))


def bar_rows(path: Path) -> list[dict]:
    with open(path) as handle:
        return list(csv.DictReader(handle))


def hard_falls(rows: list[dict]) -> tuple[int, int]:
    hard = [row for row in rows if row["level"] in HARD_LEVELS]
    return sum(int(row["student_falls"]) for row in hard), sum(int(row["episodes"]) for row in hard)


def main() -> None:
    print("Rule 1, steadier: largest drop of the score between successive candidates (<= 0.10, both seeds):")
    steady = []
    for seed in SEEDS:
        ours, theirs = scores(HERE / f"student_seed{seed}" / "metrics.json"), scores(
            BASELINE / f"adaptive_seed{seed}" / "metrics.json")
        steady.append(largest_drop(ours) <= MAX_STEADY_DROP)
        same_start = "same" if ours[0] == theirs[0] else "DIFFERENT"
        print(f"  seed {seed}: 256 robots {largest_drop(ours):.3f} ({', '.join(f'{s:+.3f}' for s in ours)})")
        print(f"          64 robots  {largest_drop(theirs):.3f} ({', '.join(f'{s:+.3f}' for s in theirs)}); "
              f"candidate at 0 steps: {same_start}")
    rule1 = all(steady)
    print(f"  -> {'holds' if rule1 else 'does not hold'}")

    rows, baseline = bar_rows(HERE / "student_bar" / "levels.csv"), bar_rows(BASELINE / "adaptive_bar" / "levels.csv")
    print("Rule 2, the issue's bar (every level, both evaluation seeds):")
    for group in (rows, baseline):
        for name in sorted({row["student"] for row in group}):
            misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                      f"{100 * float(row['fall_rate_gap']):+.1f})" for row in group
                      if row["student"] == name and row["meets_bar"] != "True"]
            print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")

    falls, episodes = hard_falls(rows)
    base_falls, base_episodes = hard_falls(baseline)
    p = fisher_less(falls, episodes, base_falls, base_episodes)
    rule3 = p < 0.05
    print(f"Rule 3, hard-level falls: 256 robots {falls} of {episodes} vs 64 robots {base_falls} of {base_episodes}; "
          f"one-sided Fisher p = {p:.4f}: {'holds' if rule3 else 'does not hold'}")
    for level in HARD_LEVELS:
        a = sum(int(r["student_falls"]) for r in rows if r["level"] == level)
        b = sum(int(r["student_falls"]) for r in baseline if r["level"] == level)
        print(f"  {level}: 256 robots {a}, 64 robots {b} (of {episodes // 2} each)")
    verdict = "supported" if rule1 and rule3 else "refuted" if not (rule1 or rule3) else "not decided"
    print(f"-> hypothesis {verdict}")


if __name__ == "__main__":
    main()
