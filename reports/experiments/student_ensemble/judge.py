"""PREREGISTERED.md's rules, applied to the ensembles' bars and the members' committed bars.

    python reports/experiments/student_ensemble/judge.py
"""

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
EXPERIMENTS = HERE.parent
sys.path.insert(0, str(EXPERIMENTS / "student_finetune_hills"))
from judge import falls, fisher_less, misses  # noqa: E402

ALPHA, EASY_SLACK = 0.05, 2
HARD, EASY = ("steep_slopes", "hills_rough"), ("flat", "gentle_slopes")
B, F = (30000, 31000), (38000, 39000)
MEMBERS = {"n": ("n0", "n1", "n2", "n3"), "h": ("h0", "h1x", "h2x", "h3")}
HILLS = EXPERIMENTS / "student_finetune_hills"
MEMBER_BARS = [EXPERIMENTS / "student_finetune_std" / "student_bar", EXPERIMENTS / "student_finetune_std" / "student_bar_n01",
               EXPERIMENTS / "student_finetune_std" / "student_bar_n23", HILLS / "student_bar", HILLS / "bar_eval5",
               HILLS / "bar_eval6", HILLS / "avx512" / "student_bar", HILLS / "avx512" / "bar_eval5",
               HILLS / "avx512" / "bar_eval6"]


def _read(folders: list[Path], name: str) -> pd.DataFrame:
    return pd.concat([pd.read_csv(folder / name) for folder in folders], ignore_index=True)


def member_episodes() -> pd.DataFrame:
    """Every episode of the members' bars that kept theirs (some folders hold levels.csv only)."""
    return _read([folder for folder in MEMBER_BARS if (folder / "episodes.csv").exists()], "episodes.csv")


def same_teacher_episodes(ours: list[Path]) -> bool:
    """The ensembles' teacher episodes equal the ones the members were judged against."""
    def teacher(rows):
        rows = rows[rows.policy == "teacher"].drop_duplicates(["eval_seed", "level", "episode"])
        return rows.sort_values(["eval_seed", "level", "episode"]).reset_index(drop=True)
    theirs, mine = teacher(member_episodes()), teacher(_read(ours, "episodes.csv"))
    theirs = theirs[theirs.eval_seed.isin(mine.eval_seed.unique())].reset_index(drop=True)
    return len(mine) > 0 and mine.equals(theirs)


def clears(rows: pd.DataFrame, name: str, seeds: tuple[int, ...]) -> bool | None:
    chosen = rows[(rows.student == name) & rows.eval_seed.isin(seeds)]
    if len(chosen) != len(seeds) * 4:
        return None
    return bool(chosen.meets_bar.astype(bool).all())


def main() -> None:
    ours = sorted(folder for folder in HERE.glob("bar_*") if (folder / "levels.csv").exists())
    if not ours:
        print("No ensemble bars yet.")
        return
    print(f"Teacher episodes the same as the members': {same_teacher_episodes(ours)}")
    members = _read(MEMBER_BARS, "levels.csv").drop_duplicates(["student", "eval_seed", "level"])
    ensembles = _read(ours, "levels.csv")
    everything = pd.concat([members, ensembles], ignore_index=True)
    on_all = list(B + F)
    for recipe, names in MEMBERS.items():
        whole = f"E{recipe}"
        mine = ensembles[(ensembles.student == whole) & ensembles.eval_seed.isin(on_all)]
        theirs = members[members.student.isin(names) & members.eval_seed.isin(on_all)]
        print(f"\nRecipe {recipe}: {whole} = {'+'.join(names)}")
        if len(mine) != 16 or len(theirs) != 64:
            print(f"  incomplete: {len(mine)} of 16 ensemble rows, {len(theirs)} of 64 member rows")
            continue
        a, n = falls(mine, HARD)
        b, m = falls(theirs, HARD)
        p = fisher_less(a, n, b, m)
        rule1 = a / n <= 0.5 * b / m and p < ALPHA
        print(f"  rule 1, hard levels over B + F: {whole} {a} of {n} ({100 * a / n:.1f} %), members {b} of {m} "
              f"({100 * b / m:.1f} %); one-sided Fisher p = {p:.4g}: {'supported' if rule1 else 'not supported'}")
        for level in HARD:
            x, nx = falls(mine, (level,))
            y, ny = falls(theirs, (level,))
            each = ", ".join(f"{name} {falls(theirs[theirs.student == name], (level,))[0]}" for name in names)
            print(f"    {level}: {whole} {x} of {nx}; members {y} of {ny} ({each})")
        e, ne = falls(mine, EASY)
        f, _ = falls(theirs, EASY)
        rule2 = e <= f / 4 + EASY_SLACK
        print(f"  rule 2, flat + gentle slopes: {whole} {e} of {ne}, members' mean {f / 4:.2f} (limit "
              f"{f / 4 + EASY_SLACK:.2f}): {'holds' if rule2 else 'fails'}")
        ratio = mine.groupby("level").distance_ratio.mean()
        print("  distance ratio to the teacher, mean over the 4 seeds: "
              + ", ".join(f"{level} {ratio[level]:.3f}" for level in ("flat", "gentle_slopes", *HARD)))
        for label, seeds in (("B", B), ("F", F)):
            ok = clears(ensembles, whole, seeds)
            detail = "" if ok else ": " + misses(mine[mine.eval_seed.isin(seeds)])
            print(f"  rule 3, {whole} on {label}: {'clears' if ok else 'misses'}{detail}")
        for label, seeds in (("B", B), ("F", F)):
            member_count = sum(bool(clears(members, name, seeds)) for name in names)
            outs = [f"{whole}-{k}" for k in range(4)]
            results = [clears(everything, name, seeds) for name in outs]
            if any(result is None for result in results):
                print(f"  rule 3, leave-one-out on {label}: not run ({sum(r is not None for r in results)} of 4); "
                      f"members clear {member_count} of 4")
                continue
            print(f"  rule 3, leave-one-out on {label}: {sum(results)} of 4 clear "
                  f"({', '.join(name for name, r in zip(outs, results) if r) or 'none'}); members clear "
                  f"{member_count} of 4")


if __name__ == "__main__":
    main()
