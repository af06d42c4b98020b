"""Apply PREREGISTERED.md's three rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs, all in this folder:
- `eval30000/metrics.csv`, `eval31000/metrics.csv`: `quadrl evaluate` of this teacher, 64 episodes per level
  (the teacher's rows; the student beside it there does not enter the teacher bars);
- `student_bar*/levels.csv`: `quadrl student-bar` of the students trained on this teacher (any subset of seeds,
  in one or more folders).

    python reports/experiments/teacher_foot_rings/judge.py
"""

import csv
import math
from pathlib import Path

from pipeline.reporting.stats import wilson_interval

HERE = Path(__file__).parent
EVAL_SEEDS = (30000, 31000)
HARD_LEVELS = ("steep_slopes", "hills_rough")
# The stage's student (seed 0) on today's teacher, reports/experiments/student_bar_recipe/levels.csv:
# steep 8 + 11, hills_rough 8 + 16 falls of 128 episodes each.
BASELINE_HARD_FALLS, BASELINE_HARD_EPISODES = 43, 256
# The no-look-ahead teacher's seed-0 student, ../teacher_no_lookahead/student_bar/levels.csv: 27 of 256.
NO_LOOKAHEAD_HARD_FALLS = 27
MAX_TEACHER_FALL_RATE = 0.10
MIN_VELOCITY = {"flat": 1.3, "hills_rough": 1.1}


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def teacher_rows() -> list[dict]:
    rows = []
    for seed in EVAL_SEEDS:
        with open(HERE / f"eval{seed}" / "metrics.csv") as handle:
            for row in csv.DictReader(handle):
                if row["policy"] == "teacher":
                    episodes = int(row["episodes"])
                    rows.append({"seed": seed, "level": row["level"], "episodes": episodes,
                                 "falls": round(float(row["fall_rate"]) * episodes),
                                 "velocity": float(row["forward_velocity"])})
    return rows


def judge_teacher(rows: list[dict]) -> bool:
    print("Rule 1, teacher bars (falls <= 10 % on every level; flat >= 1.3, hills_rough >= 1.1 m/s; both seeds):")
    passed = True
    for row in rows:
        low, high = wilson_interval(row["falls"], row["episodes"])
        ok = row["falls"] / row["episodes"] <= MAX_TEACHER_FALL_RATE
        ok &= row["velocity"] >= MIN_VELOCITY.get(row["level"], -math.inf)
        passed &= ok
        print(f"  {row['seed']} {row['level']:<14} {row['velocity']:.2f} m/s, falls {row['falls']:>2} of "
              f"{row['episodes']} ({100 * low:.0f}-{100 * high:.0f} %) {'ok' if ok else 'MISSES'}")
    print(f"  -> teacher {'passes' if passed else 'fails'} the bars")
    return passed


def student_rows() -> list[dict]:
    rows = []
    for path in sorted(HERE.glob("student_bar*/levels.csv")):
        with open(path) as handle:
            rows.extend(csv.DictReader(handle))
    return rows


def judge_students(rows: list[dict]) -> None:
    students = sorted({row["student"] for row in rows})
    print("Rule 2, student bar (distance >= 0.9 x, falls <= teacher + 5 points, every level, both seeds):")
    cleared = [name for name in students if all(row["meets_bar"] == "True" for row in rows if row["student"] == name)]
    for name in students:
        misses = [f"{row['eval_seed']} {row['level']} (ratio {float(row['distance_ratio']):.3f}, gap "
                  f"{100 * float(row['fall_rate_gap']):+.1f})" for row in rows
                  if row["student"] == name and row["meets_bar"] != "True"]
        print(f"  {name}: {'clears' if not misses else 'misses ' + '; '.join(misses)}")
    print(f"  -> {len(cleared)} of {len(students)} students clear it (adoption needs 4 of 5)")
    if "s0" in students:
        hard = [row for row in rows if row["student"] == "s0" and row["level"] in HARD_LEVELS]
        falls, episodes = sum(int(row["student_falls"]) for row in hard), sum(int(row["episodes"]) for row in hard)
        p = fisher_less(falls, episodes, BASELINE_HARD_FALLS, BASELINE_HARD_EPISODES)
        print(f"Rule 3, hypothesis: student s0 hard-level falls {falls} of {episodes} vs the stage student's "
              f"{BASELINE_HARD_FALLS} of {BASELINE_HARD_EPISODES}; one-sided Fisher p = {p:.4f} -> "
              f"{'supported' if p < 0.05 else 'not supported by this run'}")
        p_nolook = fisher_less(falls, episodes, NO_LOOKAHEAD_HARD_FALLS, BASELINE_HARD_EPISODES)
        print(f"  beside it (not judged): vs the no-look-ahead teacher's s0, {NO_LOOKAHEAD_HARD_FALLS} of "
              f"{BASELINE_HARD_EPISODES}: one-sided Fisher p = {p_nolook:.4f}")
    others = [row for row in rows if row["student"] != "s0" and row["level"] in HARD_LEVELS]
    if others:
        falls, episodes = sum(int(row["student_falls"]) for row in others), sum(int(row["episodes"]) for row in others)
        print(f"  beside it (not judged): the other seeds' hard-level falls {falls} of {episodes} "
              f"({100 * falls / episodes:.1f} %)")


if __name__ == "__main__":
    judge_teacher(teacher_rows())
    judge_students(student_rows())
