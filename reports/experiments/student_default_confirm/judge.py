"""The pre-registered verdict of PREREGISTERED.md, check 2: the default student's bar on sets A and B.
Run from the repository root: python reports/experiments/student_default_confirm/judge.py"""

from pathlib import Path

import pandas as pd

from pipeline.reporting.stats import wilson_interval

HERE = Path(__file__).parent
SETS = {"A": "set_A", "B": "set_B"}


def main() -> None:
    confirmed = True
    for name, folder in SETS.items():
        levels = pd.read_csv(HERE / folder / "levels.csv")
        for row in levels.itertuples():
            low, high = wilson_interval(int(row.student_falls), int(row.episodes))
            print(f"set {name} (seed {row.eval_seed}) {row.level:14s} ratio {row.distance_ratio:.3f} | falls teacher "
                  f"{row.teacher_falls} / student {row.student_falls} of {row.episodes} ({100 * low:.0f}-{100 * high:.0f} %)"
                  f" | gap {100 * row.fall_rate_gap:+.1f} | bar {'yes' if row.meets_bar else 'NO'}")
        missed = levels.loc[~levels.meets_bar, "level"].tolist()
        print(f"set {name}: {'meets the bar on every level' if not missed else 'misses on ' + ', '.join(missed)}")
        confirmed = confirmed and not missed
    print("verdict:", "confirmed" if confirmed else "not confirmed")


if __name__ == "__main__":
    main()
