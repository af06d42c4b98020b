"""FOLLOWUP_PAIRED.md's reading: judge.py's counts with seeds 1 and 2 replaced by their AVX-512 reruns (h1x, h2x).

Descriptive; it does not reopen the pre-registered verdict (`judge.txt`). Written before the reruns finished.

    python reports/experiments/student_finetune_hills/judge_paired.py
"""

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
from judge import ALPHA, BASELINE, EASY, EASY_SLACK, candidate_zero, falls, fisher_less, misses  # noqa: E402

SETS = ("student_bar", "bar_eval5", "bar_eval6")
RERUN = {1: "h1x", 2: "h2x"}


def main() -> None:
    rows = pd.concat([pd.read_csv(HERE / name / "levels.csv") for name in SETS]
                     + [pd.read_csv(HERE / "avx512" / name / "levels.csv") for name in SETS]
                     + [pd.read_csv(BASELINE / "student_bar" / "levels.csv")], ignore_index=True)
    ours_names = {seed: RERUN.get(seed, f"h{seed}") for seed in (0, 1, 2, 3)}
    print("Pairing of the reruns (candidate at 0 steps, against the baseline's):")
    paired = True
    for seed in RERUN:
        a = candidate_zero(HERE / "avx512" / f"student_seed{seed}" / "metrics.json")
        b = candidate_zero(BASELINE / f"student_seed{seed}" / "metrics.json")
        paired &= a == b
        print(f"  seed {seed}: {a} vs {b}: {'same' if a == b else 'DIFFERENT'}")
    if not paired:
        print("The pairing does not hold: FOLLOWUP_PAIRED.md stops here.")
        return
    ours = rows[rows.student.isin(ours_names.values())]
    theirs = rows[rows.student.isin([f"n{seed}" for seed in ours_names])]
    print(f"Episodes a side: {int(ours.episodes.sum())} (ours), {int(theirs.episodes.sum())} (baseline)")
    for level in ("hills_rough", "steep_slopes"):
        a, n = falls(ours, (level,))
        b, m = falls(theirs, (level,))
        print(f"{level}, all four seeds paired: steeper hills {a} of {n}, baseline {b} of {m}; "
              f"p(fewer) = {fisher_less(a, n, b, m):.4f}, p(more) = {fisher_less(b, m, a, n):.4f}")
    for seed, name in ours_names.items():
        cell = lambda who, level: int(rows[(rows.student == who) & (rows.level == level)].student_falls.sum())  # noqa: E731
        print(f"  seed {seed} ({name} / n{seed}), falls of 256: hills_rough {cell(name, 'hills_rough')} / "
              f"{cell(f'n{seed}', 'hills_rough')}, steep slopes {cell(name, 'steep_slopes')} / "
              f"{cell(f'n{seed}', 'steep_slopes')}")
    e, _ = falls(ours, EASY)
    f, _ = falls(theirs, EASY)
    print(f"Flat + gentle slopes {e} against {f} (the plan's limit: {f + EASY_SLACK}); alpha {ALPHA}")
    standard = rows[rows.eval_seed.isin([30000, 31000])]
    fresh = rows[rows.eval_seed.isin([38000, 39000])]
    clear = 0
    for seed, name in ours_names.items():
        rows_b, rows_f = standard[standard.student == name], fresh[fresh.student == name]
        ok_b = bool(rows_b.meets_bar.astype(bool).all())
        clear += ok_b
        print(f"  {name}: B {'clears' if ok_b else 'misses: ' + misses(rows_b)}; "
              f"F {'clears' if rows_f.meets_bar.astype(bool).all() else 'misses: ' + misses(rows_f)}")
    print(f"  seeds clearing B: {clear} of 4 (baseline 2 of 4)")


if __name__ == "__main__":
    main()
