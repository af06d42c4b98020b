"""Do the members fall in the same episodes? Per hard-level episode of B + F, how many of a recipe's four members
fell, and how often the ensemble of all four fell there (descriptive).

    python reports/experiments/student_ensemble/overlap.py
"""

import importlib.util
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
_spec = importlib.util.spec_from_file_location("ensemble_judge", HERE / "judge.py")
_judge = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_judge)
KEY = ["eval_seed", "level", "episode"]


def independent_counts(rates: list[float]) -> list[float]:
    """P(exactly k of the members fall) if each fell on its own, at its own rate (Poisson binomial)."""
    distribution = [1.0]
    for rate in rates:
        distribution = [(distribution[k] if k < len(distribution) else 0.0) * (1 - rate)
                        + (distribution[k - 1] * rate if k > 0 else 0.0) for k in range(len(distribution) + 1)]
    return distribution


def main() -> None:
    members = _judge.member_episodes()
    ours = _judge._read(sorted(f for f in HERE.glob("bar_*_E4") if (f / "episodes.csv").exists()), "episodes.csv")
    rows = pd.concat([members, ours], ignore_index=True).drop_duplicates(["policy", *KEY])
    rows = rows[rows.level.isin(_judge.HARD) & rows.eval_seed.isin(_judge.B + _judge.F)]
    for recipe, names in _judge.MEMBERS.items():
        fell = rows[rows.policy.isin(names)].pivot_table(index=KEY, columns="policy", values="fell", aggfunc="first")
        if fell.shape[1] != 4:
            print(f"recipe {recipe}: members' episodes incomplete")
            continue
        count = fell.astype(int).sum(axis=1).rename("members_fell")
        ensemble = rows[rows.policy == f"E{recipe}"].set_index(KEY).fell.astype(bool).rename("ensemble_fell")
        table = pd.concat([count, ensemble], axis=1).dropna()
        teacher = rows[rows.policy == "teacher"].set_index(KEY).fell.astype(bool)
        print(f"Recipe {recipe}: {len(table)} hard-level episodes; member falls in all: {int(count.sum())}")
        expected = independent_counts(fell.astype(float).mean(axis=0).tolist())
        for k in range(5):
            chosen = table[table.members_fell == k]
            print(f"  {k} of 4 members fell: {len(chosen):3d} episodes (independent falls at each member's rate: "
                  f"{len(table) * expected[k]:5.1f}); E{recipe} fell in {int(chosen.ensemble_fell.sum())}")
        both = table.join(teacher.rename("teacher_fell"), how="left")
        print(f"  the teacher fell in {int(both.teacher_fell.sum())} of them; E{recipe} fell in "
              f"{int((both.ensemble_fell & both.teacher_fell).sum())} of the teacher's")


if __name__ == "__main__":
    main()
