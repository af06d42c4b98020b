"""The default recipe's five-seed record (PLAN.md): seeds 0-2 from ../student_selection_depth/ (the stage's own
choice, R32), seeds 3-4 from student_bar/ here. Falls per level pooled over both evaluation seeds (128 episodes
per seed and level), with 95 % Wilson intervals. Run from the repository root:
python reports/experiments/student_default_seeds/record.py"""

from pathlib import Path

import pandas as pd

from pipeline.reporting.stats import wilson_interval

HERE = Path(__file__).parent
DEPTH = HERE.parent / "student_selection_depth"
KEPT = {"s0": "s0_02506752", "s1": "s1_01507328", "s2": "s2_02007040"}  # that experiment's R32 picks


def levels() -> pd.DataFrame:
    depth = pd.read_csv(DEPTH / "student_bar" / "levels.csv")
    depth = depth[depth.student.isin(KEPT.values())].replace({"student": {v: k for k, v in KEPT.items()}})
    return pd.concat([depth, pd.read_csv(HERE / "student_bar" / "levels.csv")], ignore_index=True)


def main() -> None:
    table = levels()
    for student, rows in table.groupby("student", sort=True):
        cells = [f"{level} {int(r.student_falls.sum())}/{int(r.teacher_falls.sum())}"
                 for level, r in rows.groupby("level", sort=False)]
        print(f"{student}: falls student/teacher of 128 per level: {', '.join(cells)}; bar on every level and "
              f"seed: {'yes' if rows.meets_bar.all() else 'no'}")
    clear = sum(rows.meets_bar.all() for _, rows in table.groupby("student"))
    print(f"clear the bar: {clear} of {table.student.nunique()}")
    for level, rows in table.groupby("level", sort=False):
        falls, episodes = int(rows.student_falls.sum()), int(rows.episodes.sum())
        low, high = wilson_interval(falls, episodes)
        print(f"{level:14s} students {falls} of {episodes} ({100 * falls / episodes:.1f} % [{100 * low:.1f}-"
              f"{100 * high:.1f}]), teacher {int(rows.teacher_falls.sum())} of {episodes}")


if __name__ == "__main__":
    main()
