"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs, all `quadrl student-bar` outputs:
- `bar_eval3/levels.csv`, `bar_eval4/levels.csv` here: f0, f1 (four fields per level) and s0, s1 (the baseline) on
  the fresh fields F;
- `student_bar/levels.csv` here: f0, f1 on B; the baseline's B rows: `../student_selection_depth/student_bar/`;
- `student_seed{k}/metrics.json` here (copied from the sweep) and the baseline's
  `../student_selection_depth/student_seed{k}/metrics.json`, for the pairing check.

    python reports/experiments/student_finetune_fields/judge.py
"""

import json
import math
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
DEPTH = HERE.parent / "student_selection_depth"
SEEDS = (0, 1)
BASELINE_B = {0: "s0_02506752", 1: "s1_01507328"}  # student_selection_depth's R32 picks = the default students
HARD, EASY = ("steep_slopes", "hills_rough"), ("flat", "gentle_slopes")
ALPHA, EASY_SLACK = 0.05, 5


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / math.comb(total, n1)


def falls(rows: pd.DataFrame, levels: tuple[str, ...]) -> tuple[int, int]:
    chosen = rows[rows.level.isin(levels)]
    return int(chosen.student_falls.sum()), int(chosen.episodes.sum())


def misses(rows: pd.DataFrame) -> str:
    bad = rows[~rows.meets_bar.astype(bool)]
    return "; ".join(f"{r.eval_seed} {r.level} {int(r.student_falls)}/{int(r.teacher_falls)} falls, ratio "
                     f"{r.distance_ratio:.2f}" for r in bad.itertuples()) or "none"


def candidate_zero(path: Path) -> float | None:
    return json.loads(path.read_text())["finetune_candidates"][0]["score"] if path.exists() else None


def main() -> None:
    fresh = pd.concat([pd.read_csv(HERE / name / "levels.csv") for name in ("bar_eval3", "bar_eval4")],
                      ignore_index=True)
    ours = fresh[fresh.student.isin([f"f{seed}" for seed in SEEDS])]
    theirs = fresh[fresh.student.isin([f"s{seed}" for seed in SEEDS])]
    print("Pairing: the candidate at 0 steps (the DAgger student) must score the same as the baseline's:")
    for seed in SEEDS:
        a = candidate_zero(HERE / f"student_seed{seed}" / "metrics.json")
        b = candidate_zero(DEPTH / f"student_seed{seed}" / "metrics.json")
        print(f"  seed {seed}: {a} vs {b}: {'same' if a == b else 'DIFFERENT'}")

    a, n = falls(ours, HARD)
    b, m = falls(theirs, HARD)
    p_fewer, p_more = fisher_less(a, n, b, m), fisher_less(b, m, a, n)
    rule1 = "SUPPORTED" if p_fewer < ALPHA else "REFUTED" if p_more < ALPHA else "not decided"
    print(f"Rule 1, hard-level falls on the fresh fields: four fields {a} of {n}, one field {b} of {m}; "
          f"p(fewer) = {p_fewer:.4f}, p(more) = {p_more:.4f}: {rule1}")
    for seed in SEEDS:
        for level in HARD:
            for field in sorted(fresh.eval_seed.unique()):
                cell = lambda name: fresh[(fresh.student == name) & (fresh.level == level)  # noqa: E731
                                          & (fresh.eval_seed == field)]
                row_ours, row_theirs = cell(f"f{seed}"), cell(f"s{seed}")
                print(f"  seed {seed} {level} (eval seed {field}): {int(row_ours.student_falls.sum())} vs "
                      f"{int(row_theirs.student_falls.sum())} of 64, teacher {int(row_ours.teacher_falls.sum())}")
    e, _ = falls(ours, EASY)
    f, _ = falls(theirs, EASY)
    rule2 = e <= f + EASY_SLACK
    print(f"Rule 2, flat + gentle slopes falls on the fresh fields: {e} vs {f} (at most {f + EASY_SLACK}): "
          f"{'holds' if rule2 else 'HARM'}")

    standard = pd.read_csv(HERE / "student_bar" / "levels.csv")
    depth = pd.read_csv(DEPTH / "student_bar" / "levels.csv")
    print("Rule 3, the issue's bar (every level): B = evaluation seeds 30000 and 31000, F = the fresh fields")
    clear_b = []
    for seed in SEEDS:
        rows_b, rows_f = standard[standard.student == f"f{seed}"], ours[ours.student == f"f{seed}"]
        base_b, base_f = depth[depth.student == BASELINE_B[seed]], theirs[theirs.student == f"s{seed}"]
        ok_b = bool(len(rows_b)) and bool(rows_b.meets_bar.astype(bool).all())
        clear_b.append(ok_b)
        print(f"  seed {seed}: four fields: B {'clears' if ok_b else 'misses: ' + misses(rows_b)}; "
              f"F {'clears' if rows_f.meets_bar.astype(bool).all() else 'misses: ' + misses(rows_f)}")
        print(f"          one field:   B {'clears' if base_b.meets_bar.astype(bool).all() else 'misses: ' + misses(base_b)}; "
              f"F {'clears' if base_f.meets_bar.astype(bool).all() else 'misses: ' + misses(base_f)}")
    go_on = rule1 == "SUPPORTED" and rule2 and all(clear_b)
    print(f"Seeds 2-4 next: {'yes' if go_on else 'no'}")


if __name__ == "__main__":
    main()
