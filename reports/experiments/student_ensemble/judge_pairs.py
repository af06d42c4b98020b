"""PAIRS.md's reading: hard-level falls and passes by ensemble size K, per recipe (descriptive).

    python reports/experiments/student_ensemble/judge_pairs.py
"""

import importlib.util
import re
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
_spec = importlib.util.spec_from_file_location("ensemble_judge", HERE / "judge.py")
_judge = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_judge)  # this folder's judge.py (its own import of `judge` is the hills folder's)
B, F, HARD, MEMBER_BARS, MEMBERS = _judge.B, _judge.F, _judge.HARD, _judge.MEMBER_BARS, _judge.MEMBERS
_read, clears, falls = _judge._read, _judge.clears, _judge.falls


def size_of(name: str, recipe: str) -> int | None:
    """Members in the ensemble called `name` (E<r> 4, E<r>-k 3, E<r>ab 2), or 1 for a member."""
    if name in MEMBERS[recipe]:
        return 1
    if name == f"E{recipe}":
        return 4
    if re.fullmatch(rf"E{recipe}-[0-3]", name):
        return 3
    if re.fullmatch(rf"E{recipe}[0-3][0-3]", name):
        return 2
    return None


def main() -> None:
    ours = sorted(folder for folder in HERE.glob("bar_*") if (folder / "levels.csv").exists())
    rows = pd.concat([_read(MEMBER_BARS, "levels.csv"), _read(ours, "levels.csv")], ignore_index=True)
    rows = rows.drop_duplicates(["student", "eval_seed", "level"])
    for recipe in MEMBERS:
        print(f"Recipe {recipe}: hard-level falls over B + F (of 512 per ensemble), and passes")
        for size in (1, 2, 3, 4):
            names = sorted(name for name in rows.student.unique() if size_of(name, recipe) == size)
            complete = [name for name in names if len(rows[(rows.student == name)
                                                             & rows.eval_seed.isin(B + F)]) == 16]
            if not complete:
                print(f"  K = {size}: not run on B and F")
                continue
            counts = {name: falls(rows[(rows.student == name) & rows.eval_seed.isin(B + F)], HARD)[0]
                      for name in complete}
            on_b = sum(bool(clears(rows, name, B)) for name in complete)
            on_f = sum(bool(clears(rows, name, F)) for name in complete)
            values = list(counts.values())
            print(f"  K = {size}: {len(complete)} ensembles, falls mean {sum(values) / len(values):.1f} "
                  f"(range {min(values)}-{max(values)}); clear B {on_b}, clear F {on_f}, both "
                  f"{sum(bool(clears(rows, n, B)) and bool(clears(rows, n, F)) for n in complete)} | "
                  + ", ".join(f"{name} {count}" for name, count in counts.items()))
        splits = [((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2))]
        for split in splits:
            names = [f"E{recipe}{a}{b}" for a, b in split]
            if all(name in rows.student.values for name in names):
                print(f"  disjoint split {' + '.join(names)}: clear B "
                      f"{[bool(clears(rows, name, B)) for name in names]}, F {[bool(clears(rows, name, F)) for name in names]}")


if __name__ == "__main__":
    main()
