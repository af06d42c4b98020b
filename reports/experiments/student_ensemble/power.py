"""How likely is the issue's "4 of 5" for students of a given hard-level fall rate? (planning, for NEXT.md)

A student whose falls on each hard level are independent with rate r per episode clears a cell of 64 episodes when its
falls are at most the teacher's + 5 points (`pipeline.evaluation.comparison`); the teacher's falls per cell are B's
(evaluation seeds 30000 and 31000, `bar_B_E4/episodes.csv`). It clears B when it clears all four hard cells (the easy
levels and the distance ratio are taken as passed: no ensemble missed there). Prints P(clear B) and P(at least 4 of 5
clear B) for a range of r, beside the rates measured per ensemble size.

    python reports/experiments/student_ensemble/power.py
"""

import math
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
EPISODES, GAP = 64, 0.05
HARD = ("steep_slopes", "hills_rough")


def binomial_cdf(k: int, n: int, p: float) -> float:
    return sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(0, k + 1))


def allowed_falls(teacher_falls: int) -> int:
    """The most student falls of 64 that keep the gap within 5 points (the same float test as the bar's)."""
    return max(k for k in range(EPISODES + 1) if k / EPISODES - teacher_falls / EPISODES <= GAP + 1e-12)


def main() -> None:
    episodes = pd.read_csv(HERE / "bar_B_E4" / "episodes.csv")
    teacher = episodes[(episodes.policy == "teacher") & episodes.level.isin(HARD)]
    cells = teacher.groupby(["eval_seed", "level"]).fell.sum().astype(int)
    print("teacher falls per hard cell of B: " + ", ".join(f"{s} {lv} {n}" for (s, lv), n in cells.items()))
    print("| hard-level fall rate | P(clear B) | P(at least 4 of 5 clear B) |")
    print("|---:|---:|---:|")
    for rate in (0.01, 0.015, 0.018, 0.02, 0.025, 0.03, 0.04, 0.05, 0.06):
        p = math.prod(binomial_cdf(allowed_falls(int(n)), EPISODES, rate) for n in cells)
        four_of_five = p ** 5 + 5 * p ** 4 * (1 - p)
        print(f"| {100 * rate:.1f} % | {p:.2f} | {four_of_five:.2f} |")


if __name__ == "__main__":
    main()
