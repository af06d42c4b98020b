"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs:
- `student_seed{k}/metrics.json` here: the clearance students with the decaying rate (their candidates' scores);
- `student_bar/levels.csv` here: `quadrl student-bar` of them (names k0, k1);
- the paired baseline: `../student_finetune_clearance/student_seed{k}/metrics.json` and
  `../student_finetune_clearance/student_bar/levels.csv` (names c0, c1).

    python reports/experiments/student_finetune_clearance_decay/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
BASELINE = HERE.parent / "student_finetune_clearance"
SEEDS = (0, 1)
HARD_LEVELS = ("steep_slopes", "hills_rough")
MAX_STEADY_DROP = 0.10
ALPHA = 0.05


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


def falls(rows: list[dict], levels: tuple[str, ...]) -> tuple[int, int]:
    chosen = [row for row in rows if row["level"] in levels]
    return sum(int(row["student_falls"]) for row in chosen), sum(int(row["episodes"]) for row in chosen)


def main() -> None:
    print("Rule 1, steadier: largest drop of the score between successive candidates (<= 0.10, both seeds):")
    steady = []
    for seed in SEEDS:
        ours = scores(HERE / f"student_seed{seed}" / "metrics.json")
        theirs = scores(BASELINE / f"student_seed{seed}" / "metrics.json")
        steady.append(largest_drop(ours) <= MAX_STEADY_DROP)
        same_start = "same" if ours[0] == theirs[0] else "DIFFERENT"
        print(f"  seed {seed}: linear {largest_drop(ours):.3f} ({', '.join(f'{s:+.3f}' for s in ours)})")
        print(f"          fixed  {largest_drop(theirs):.3f} ({', '.join(f'{s:+.3f}' for s in theirs)}); "
              f"candidate at 0 steps: {same_start}")
    rule1 = all(steady)
    print(f"  -> {'holds' if rule1 else 'does not hold'}")

    rows, baseline = bar_rows(HERE / "student_bar" / "levels.csv"), bar_rows(BASELINE / "student_bar" / "levels.csv")
    a, n = falls(rows, HARD_LEVELS)
    b, m = falls(baseline, HARD_LEVELS)
    p_more, p_fewer = fisher_less(b, m, a, n), fisher_less(a, n, b, m)
    harm = p_more < ALPHA
    print(f"Rule 2, hard-level falls: linear {a} of {n} vs fixed {b} of {m}; one-sided p(more) = {p_more:.4f}, "
          f"p(fewer) = {p_fewer:.4f}: {'HARM' if harm else 'no harm found'}")
    for level in HARD_LEVELS:
        print(f"  {level}: linear {falls(rows, (level,))[0]}, fixed {falls(baseline, (level,))[0]} (of {n // 2} each)")

    print("Rule 3, the issue's bar (every level, both evaluation seeds):")
    for group in (rows, baseline):
        for name in sorted({row["student"] for row in group}):
            misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                      f"{100 * float(row['fall_rate_gap']):+.1f})" for row in group
                      if row["student"] == name and row["meets_bar"] != "True"]
            print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")

    verdict = "refuted" if not rule1 else "steadier but worse" if harm else "supported"
    print(f"-> hypothesis {verdict}")


if __name__ == "__main__":
    main()
