"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs:
- `student_seed{k}/metrics.json` and `finetune.csv` here: the 5 M-step students (candidates, training episodes);
- `student_bar/levels.csv` here: `quadrl student-bar` of them (names l0, l1, l2);
- the baseline, `../student_finetune_clearance_decay/`: `student_seed{k}/`, `student_bar/levels.csv` (k0, k1) and
  `student_bar_seed2/levels.csv` (k2).

    python reports/experiments/student_finetune_long/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
BASELINE = HERE.parent / "student_finetune_clearance_decay"
BASELINE_BARS = (BASELINE / "student_bar" / "levels.csv", BASELINE / "student_bar_seed2" / "levels.csv")
SEEDS = (0, 1, 2)
HARD_LEVELS = ("steep_slopes", "hills_rough")
ALPHA = 0.05
LAST_STEPS = 500_000


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    centre, half = p + z * z / (2 * n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)


def candidates(metrics: Path) -> tuple[list[tuple[int, float]], int]:
    data = json.loads(metrics.read_text())
    return [(c["timesteps"], c["score"]) for c in data["finetune_candidates"]], data["finetune_kept_timesteps"]


def late_fall_rate(log: Path) -> tuple[float, int]:
    """Fall rate of the training episodes that ended in the last LAST_STEPS steps of the fine-tuning."""
    with open(log) as handle:
        rows = [row for row in csv.DictReader(handle) if int(row["episodes"]) > 0]
    end = int(rows[-1]["timesteps"])
    late = [row for row in rows if int(row["timesteps"]) > end - LAST_STEPS]
    episodes = sum(int(row["episodes"]) for row in late)
    return sum(float(row["fall_rate"]) * int(row["episodes"]) for row in late) / episodes, episodes


def bar_rows(paths) -> list[dict]:
    rows = []
    for path in paths:
        with open(path) as handle:
            rows += list(csv.DictReader(handle))
    return rows


def falls(rows: list[dict], levels: tuple[str, ...]) -> tuple[int, int]:
    chosen = [row for row in rows if row["level"] in levels]
    return sum(int(row["student_falls"]) for row in chosen), sum(int(row["episodes"]) for row in chosen)


def main() -> None:
    ours_all = bar_rows([HERE / "student_bar" / "levels.csv"])
    finished = [seed for seed in SEEDS if any(row["student"] == f"l{seed}" for row in ours_all)]
    print(f"finished seeds: {finished} of {list(SEEDS)}")
    ours = [row for row in ours_all if row["student"] in {f"l{s}" for s in finished}]
    theirs = [row for row in bar_rows(BASELINE_BARS) if row["student"] in {f"k{s}" for s in finished}]

    print("Candidates (timesteps: score), kept, training-episode fall rate of the last 0.5 M steps:")
    for seed in finished:
        for label, folder in (("5 M  ", HERE), ("2.5 M", BASELINE)):
            cands, kept = candidates(folder / f"student_seed{seed}" / "metrics.json")
            rate, episodes = late_fall_rate(folder / f"student_seed{seed}" / "finetune.csv")
            print(f"  seed {seed} {label}: {', '.join(f'{t / 1e6:.1f}M {s:+.3f}' for t, s in cands)}; kept "
                  f"{kept / 1e6:.1f} M; late fall rate {rate:.3f} of {episodes}")
        same = candidates(HERE / f"student_seed{seed}" / "metrics.json")[0][0][1] == \
            candidates(BASELINE / f"student_seed{seed}" / "metrics.json")[0][0][1]
        print(f"          candidate at 0 steps {'the same' if same else 'DIFFERENT (not paired)'}")

    a, n = falls(ours, HARD_LEVELS)
    b, m = falls(theirs, HARD_LEVELS)
    p_fewer = fisher_less(a, n, b, m)
    rule1 = p_fewer < ALPHA
    lo, hi = wilson(a, n)
    blo, bhi = wilson(b, m)
    print(f"Rule 1, hard-level falls: 5 M {a} of {n} ({100 * a / n:.1f} % [{100 * lo:.1f}-{100 * hi:.1f}]) vs "
          f"2.5 M {b} of {m} ({100 * b / m:.1f} % [{100 * blo:.1f}-{100 * bhi:.1f}]); one-sided p(fewer) = "
          f"{p_fewer:.4f}: {'holds' if rule1 else 'does not hold'}")
    for level in HARD_LEVELS + ("flat", "gentle_slopes"):
        (x, k), (y, _) = falls(ours, (level,)), falls(theirs, (level,))
        print(f"  {level}: 5 M {x}, 2.5 M {y} (of {k} each)")

    print("Rule 2, the issue's bar (every level, both evaluation seeds):")
    missing = 0
    for group in (ours, theirs):
        for name in sorted({row["student"] for row in group}):
            misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                      f"{100 * float(row['fall_rate_gap']):+.1f})" for row in group
                      if row["student"] == name and row["meets_bar"] != "True"]
            missing += bool(misses) and group is ours
            print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")

    print(f"-> hypothesis {'supported' if rule1 else 'not supported'}")
    print(f"-> toward 4 of 5: {missing} of {len(finished)} seeds miss; " + (
        "the recipe is ruled out" if missing >= 2 else
        "seeds 3 and 4 come next" if missing == 0 else "not decided (one miss allowed in five)"))


if __name__ == "__main__":
    main()
