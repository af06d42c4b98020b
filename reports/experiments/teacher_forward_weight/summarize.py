"""The teacher-length check's reading (PREREGISTERED.md): per teacher seed, falls per level pooled over both
evaluation seeds with 95 % Wilson intervals, beside the committed teacher's (the reference) from the same run, and
whether the candidate's interval lies wholly above the reference's.

    PYTHONPATH=. python reports/experiments/teacher_forward_weight/summarize.py \
        reports/experiments/teacher_forward_weight/seed0 reports/experiments/teacher_forward_weight/seed1
"""

import argparse
from pathlib import Path

import pandas as pd

from pipeline.reporting.stats import wilson_interval


def pooled_falls(levels: pd.DataFrame, policy: str) -> pd.DataFrame:
    """Falls and episodes per level of one policy, summed over the evaluation seeds, with the mean velocity."""
    rows = levels[levels.policy == policy]
    return rows.groupby("level", sort=False).agg(falls=("falls", "sum"), episodes=("episodes", "sum"),
                                                 velocity=("forward_velocity", "mean"))


def interval_text(falls: int, episodes: int) -> str:
    low, high = wilson_interval(falls, episodes)
    return f"{falls}/{episodes} = {100 * falls / episodes:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, help="gait-check output folders, one per teacher seed")
    args = parser.parse_args()
    print("| teacher seed | level | velocity (m/s) | falls, candidate | falls, committed teacher | candidate worse "
          "beyond chance |")
    print("|---|---|---:|---:|---:|---|")
    for run in args.runs:
        levels = pd.read_csv(run / "levels.csv")
        candidate, reference = pooled_falls(levels, "candidate"), pooled_falls(levels, "reference")
        for level, row in candidate.iterrows():
            ref = reference.loc[level]
            worse = wilson_interval(row.falls, row.episodes)[0] > wilson_interval(ref.falls, ref.episodes)[1]
            print(f"| {run.name} | {level} | {row.velocity:.2f} | {interval_text(int(row.falls), int(row.episodes))} | "
                  f"{interval_text(int(ref.falls), int(ref.episodes))} | {'yes' if worse else 'no'} |")


if __name__ == "__main__":
    main()
