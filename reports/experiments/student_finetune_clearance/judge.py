"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs:
- `student_seed{k}/metrics.json` here: the clearance students (their candidates' scores);
- `student_bar/levels.csv` here: `quadrl student-bar` of them (names c0, c1);
- the paired baseline: `../student_finetune_256robots/student_seed{k}/metrics.json` and
  `../student_finetune_256robots/student_bar/levels.csv` (names r0, r1).

    python reports/experiments/student_finetune_clearance/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
BASELINE = HERE.parent / "student_finetune_256robots"
SEEDS = (0, 1)
ALPHA = 0.05


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def scores(metrics: Path) -> list[float]:
    return [c["score"] for c in json.loads(metrics.read_text())["finetune_candidates"]]


def bar_rows(path: Path) -> list[dict]:
    with open(path) as handle:
        return list(csv.DictReader(handle))


def falls(rows: list[dict], levels: tuple[str, ...]) -> tuple[int, int]:
    chosen = [row for row in rows if row["level"] in levels]
    return sum(int(row["student_falls"]) for row in chosen), sum(int(row["episodes"]) for row in chosen)


def main() -> None:
    print("Candidates' scores (worst margin to the bar on the stage's check), 0, 0.5, ..., 2.5 M steps:")
    for seed in SEEDS:
        ours = scores(HERE / f"student_seed{seed}" / "metrics.json")
        theirs = scores(BASELINE / f"student_seed{seed}" / "metrics.json")
        same_start = "same" if ours[0] == theirs[0] else "DIFFERENT"
        print(f"  seed {seed}: clearance {', '.join(f'{s:+.3f}' for s in ours)}")
        print(f"          baseline  {', '.join(f'{s:+.3f}' for s in theirs)}; candidate at 0 steps: {same_start}")

    rows, baseline = bar_rows(HERE / "student_bar" / "levels.csv"), bar_rows(BASELINE / "student_bar" / "levels.csv")
    a, n = falls(rows, ("steep_slopes",))
    b, m = falls(baseline, ("steep_slopes",))
    p1 = fisher_less(a, n, b, m)
    rule1 = p1 < ALPHA
    print(f"Rule 1, steep-slope falls: clearance {a} of {n} vs baseline {b} of {m}; one-sided Fisher p = {p1:.4f}: "
          f"{'holds' if rule1 else 'does not hold'}")

    harm = False
    print("Rule 2, no harm elsewhere (harm: clearance falls more at one-sided p < 0.05):")
    for levels in (("hills_rough",), ("flat", "gentle_slopes")):
        a, n = falls(rows, levels)
        b, m = falls(baseline, levels)
        p = fisher_less(b, m, a, n)  # the baseline's rate below the clearance students'
        harm |= p < ALPHA
        print(f"  {' + '.join(levels)}: clearance {a} of {n} vs baseline {b} of {m}; p(more) = {p:.4f}"
              f"{': HARM' if p < ALPHA else ''}")
    print(f"  -> {'harm found' if harm else 'no harm found'}")

    print("Rule 3, the issue's bar (every level, both evaluation seeds):")
    for group in (rows, baseline):
        for name in sorted({row["student"] for row in group}):
            misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                      f"{100 * float(row['fall_rate_gap']):+.1f})" for row in group
                      if row["student"] == name and row["meets_bar"] != "True"]
            print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")

    verdict = "refuted" if not rule1 else "a trade" if harm else "supported"
    print(f"-> hypothesis {verdict}")


if __name__ == "__main__":
    main()
