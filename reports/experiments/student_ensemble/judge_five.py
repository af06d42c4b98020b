"""PREREGISTERED_FIVE.md's rule, applied to the ensembles of four disjoint students that have been judged so far.

    python reports/experiments/student_ensemble/judge_five.py
"""

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "student_finetune_hills"))
from judge import falls, misses  # noqa: E402

ENSEMBLES = 5
HARD, LEVELS = ("steep_slopes", "hills_rough"), ("flat", "gentle_slopes", "steep_slopes", "hills_rough")
B, F = (30000, 31000), (38000, 39000)
E0_BARS = [HERE / f"bar_{name}_E4" for name in ("B", "eval5", "eval6")]


def _read(folders: list[Path], name: str) -> pd.DataFrame:
    return pd.concat([pd.read_csv(folder / name) for folder in folders], ignore_index=True)


def _teacher(rows: pd.DataFrame) -> pd.DataFrame:
    rows = rows[rows.policy == "teacher"].drop_duplicates(["eval_seed", "level", "episode"])
    return rows.sort_values(["eval_seed", "level", "episode"]).reset_index(drop=True)


def same_teacher_episodes(new: list[Path]) -> bool:
    """The new bars' teacher episodes equal the ones En was judged against, on every evaluation seed they share."""
    theirs, mine = _teacher(_read(E0_BARS, "episodes.csv")), _teacher(_read(new, "episodes.csv"))
    theirs = theirs[theirs.eval_seed.isin(mine.eval_seed.unique())].reset_index(drop=True)
    return len(mine) > 0 and mine.equals(theirs)


def clears(rows: pd.DataFrame, seeds: tuple[int, ...]) -> bool | None:
    """Whether an ensemble clears every cell of a set; None when the set is not fully judged."""
    chosen = rows[rows.eval_seed.isin(seeds)].drop_duplicates(["eval_seed", "level"])
    if len(chosen) != len(seeds) * len(LEVELS):
        return None
    return bool(chosen.meets_bar.astype(bool).all())


def verdict(results: list[bool | None], need: int) -> str:
    """'holds', 'fails' or 'pending' for at least `need` passes among `results` (None = not yet judged)."""
    passed = sum(result is True for result in results)
    missed = sum(result is False for result in results)
    if passed >= need:
        return "holds"
    if len(results) - missed < need:
        return "fails"
    return "pending"


def main() -> None:
    e0 = _read(E0_BARS, "levels.csv")
    rows = {0: e0[e0.student == "En"].assign(student="E0")}
    new = sorted(folder for folder in HERE.glob("bar_five_*") if (folder / "levels.csv").exists())
    if new:
        print(f"Teacher episodes the same as En's: {same_teacher_episodes(new)}")
        judged = _read(new, "levels.csv")
        for s in range(1, ENSEMBLES):
            if (mine := judged[judged.student == f"E{s}"]).size:
                rows[s] = mine
    on_b = {s: clears(rows[s], B) if s in rows else None for s in range(ENSEMBLES)}
    for s in range(ENSEMBLES):
        if s not in rows:
            print(f"\nE{s} (seeds {4 * s}-{4 * s + 3}): not judged")
            continue
        mine = rows[s]
        print(f"\nE{s} (seeds {4 * s}-{4 * s + 3})")
        for label, seeds in (("B", B), ("F", F)):
            result = clears(mine, seeds)
            cells = mine[mine.eval_seed.isin(seeds)]
            if result is None:
                print(f"  {label}: not fully judged ({len(cells)} of {len(seeds) * len(LEVELS)} cells)")
                continue
            a, n = falls(cells, HARD)
            t = int(cells[cells.level.isin(HARD)].teacher_falls.sum())
            ratio = cells.groupby("level").distance_ratio.min()
            print(f"  {label}: {'clears' if result else 'misses: ' + misses(cells)}; hard-level falls {a} of {n} "
                  f"(teacher {t}); lowest distance ratio "
                  + ", ".join(f"{level} {ratio[level]:.2f}" for level in LEVELS))
    print("\nThe rule, on B:")
    results = [on_b[s] for s in range(ENSEMBLES)]
    print(f"  with E0: {sum(r is True for r in results)} clear, {sum(r is False for r in results)} miss, "
          f"{sum(r is None for r in results)} not judged; at least 4 of 5: {verdict(results, 4)}")
    print(f"  without E0: {sum(r is True for r in results[1:])} of E1-E4 clear, "
          f"{sum(r is False for r in results[1:])} miss; at least 3 of 4: {verdict(results[1:], 3)}")
    on_f = [clears(rows[s], F) if s in rows else None for s in range(ENSEMBLES)]
    print(f"  F (reported, not a rule): {sum(r is True for r in on_f)} clear, {sum(r is False for r in on_f)} miss, "
          f"{sum(r is None for r in on_f)} not judged")
    judged_all = [s for s in range(1, ENSEMBLES) if s in rows and clears(rows[s], B + F) is not None]
    if judged_all:
        pooled = pd.concat([rows[s] for s in judged_all])
        pooled = pooled[pooled.eval_seed.isin(B + F)]
        a, n = falls(pooled, HARD)
        t = int(pooled[pooled.level.isin(HARD)].teacher_falls.sum()) // len(judged_all)  # the same episodes each
        print(f"  pooled hard-level falls over B + F of E{', E'.join(map(str, judged_all))}: {a} of {n} "
              f"({100 * a / n:.1f} %); the teacher's, the same episodes for every ensemble: {t} of "
              f"{n // len(judged_all)}")

    members_addendum(rows)


def members_addendum(rows: dict[int, pd.DataFrame]) -> None:
    """Descriptive, not a rule (RUN_LOG, 03:56): each judged ensemble's members one by one (`bar_members_*`), their
    hard-level falls over B + F against the ensemble's, and how many clear B and F."""
    folders = sorted(folder for folder in HERE.glob("bar_members_*") if (folder / "levels.csv").exists())
    if not folders:
        return
    members = _read(folders, "levels.csv")
    print("\nAddendum (descriptive): the members one by one")
    for s in sorted(rows):
        names = [f"m{4 * s + j}" for j in range(4)]
        mine = members[members.student.isin(names)]
        if s == 0 or len(mine) != 4 * len(B + F) * len(LEVELS):
            continue
        ensemble = rows[s][rows[s].eval_seed.isin(B + F)]
        a, n = falls(ensemble, HARD)
        each = {name: falls(mine[mine.student == name], HARD)[0] for name in names}
        clear = {label: [name for name in names if clears(mine[mine.student == name], seeds)]
                 for label, seeds in (("B", B), ("F", F))}
        pooled = sum(each.values())
        print(f"  E{s}: hard-level falls over B + F: ensemble {a} of {n} ({100 * a / n:.1f} %); members "
              + ", ".join(f"{name} {count}" for name, count in each.items())
              + f" of {n} each, pooled {pooled} of {4 * n} ({100 * pooled / (4 * n):.1f} %); members clearing B: "
              f"{len(clear['B'])} of 4 ({', '.join(clear['B']) or 'none'}), F: {len(clear['F'])} of 4 "
              f"({', '.join(clear['F']) or 'none'})")


if __name__ == "__main__":
    main()
