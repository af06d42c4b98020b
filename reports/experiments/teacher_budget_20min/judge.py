"""Apply PREREGISTERED.md's rules to this probe's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs, all in this folder:
`eval30000/metrics.csv`, `eval31000/metrics.csv` (`quadrl evaluate`, 64 episodes per level; the teacher's rows) and
`timing.json` (the teacher stage's wall times).

    python reports/experiments/teacher_budget_20min/judge.py
"""

import csv
import json
import math
from pathlib import Path

from pipeline.reporting.stats import wilson_interval

HERE = Path(__file__).parent
EVAL_SEEDS = (30000, 31000)
MAX_TEACHER_FALL_RATE = 0.10
MIN_VELOCITY = {"flat": 1.3, "hills_rough": 1.1}
MAX_MINUTES, ABOUT_MINUTES = 20.0, 22.0


def teacher_bars() -> bool:
    print("Rule 1, teacher bars (falls <= 10 % on every level; flat >= 1.3, hills_rough >= 1.1 m/s; both seeds):")
    passed = True
    for seed in EVAL_SEEDS:
        with open(HERE / f"eval{seed}" / "metrics.csv") as handle:
            for row in csv.DictReader(handle):
                if row["policy"] != "teacher":
                    continue
                episodes = int(row["episodes"])
                falls, velocity = round(float(row["fall_rate"]) * episodes), float(row["forward_velocity"])
                low, high = wilson_interval(falls, episodes)
                ok = falls / episodes <= MAX_TEACHER_FALL_RATE and velocity >= MIN_VELOCITY.get(row["level"], -math.inf)
                passed &= ok
                print(f"  {seed} {row['level']:<14} {velocity:.2f} m/s, falls {falls:>2} of {episodes} "
                      f"({100 * low:.0f}-{100 * high:.0f} %) {'ok' if ok else 'MISSES'}")
    print(f"  -> teacher {'passes' if passed else 'fails'} the bars")
    return passed


def wall_time() -> bool:
    timing = json.loads((HERE / "timing.json").read_text())
    minutes = timing["training_wall_time_s"] / 60
    verdict = "within 20 min" if minutes <= MAX_MINUTES else "about 20 min" if minutes <= ABOUT_MINUTES else "MISSES"
    print(f"Rule 2, wall time: training {minutes:.1f} min -> {verdict}")
    return minutes <= ABOUT_MINUTES


if __name__ == "__main__":
    bars, time_ok = teacher_bars(), wall_time()
    print(f"Rule 3: {'the recipe meets the bars in the issue time on teacher seed 1' if bars and time_ok else 'not met'}"
          " (one teacher seed)")
