"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs, all `quadrl student-bar` outputs:
- `student_bar/levels.csv` here: h0-h3 (steeper fine-tuning hills) on B, evaluation seeds 30000 and 31000; the
  baseline's B rows: `../student_finetune_std/student_bar/levels.csv` (n0-n3);
- `bar_eval5/levels.csv`, `bar_eval6/levels.csv` here: h0-h3 and n0-n3 on the fresh fields F;
- `student_seed{k}/metrics.json` here (copied from the sweep) and the baseline's
  `../student_finetune_std/student_seed{k}/metrics.json`, for the pairing check.

    python reports/experiments/student_finetune_hills/judge.py
"""

import json
import math
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
BASELINE = HERE.parent / "student_finetune_std"
SEEDS = (0, 1, 2, 3)
ALPHA, EASY_SLACK = 0.05, 5
EASY = ("flat", "gentle_slopes")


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
    fresh = pd.concat([pd.read_csv(HERE / name / "levels.csv") for name in ("bar_eval5", "bar_eval6")],
                      ignore_index=True)
    standard = pd.concat([pd.read_csv(HERE / "student_bar" / "levels.csv"),
                          pd.read_csv(BASELINE / "student_bar" / "levels.csv")], ignore_index=True)
    rows = pd.concat([standard, fresh], ignore_index=True)
    ours = rows[rows.student.isin([f"h{seed}" for seed in SEEDS])]
    theirs = rows[rows.student.isin([f"n{seed}" for seed in SEEDS])]
    print("Pairing: the candidate at 0 steps (the DAgger student) must score the same as the baseline's:")
    for seed in SEEDS:
        a = candidate_zero(HERE / f"student_seed{seed}" / "metrics.json")
        b = candidate_zero(BASELINE / f"student_seed{seed}" / "metrics.json")
        print(f"  seed {seed}: {a} vs {b}: {'same' if a == b else 'DIFFERENT'}")
    print(f"Episodes a side: {int(ours.episodes.sum())} (ours), {int(theirs.episodes.sum())} (baseline)")

    a, n = falls(ours, ("hills_rough",))
    b, m = falls(theirs, ("hills_rough",))
    p_fewer, p_more = fisher_less(a, n, b, m), fisher_less(b, m, a, n)
    rule1 = "SUPPORTED" if p_fewer < ALPHA else "REFUTED" if p_more < ALPHA else "not decided"
    print(f"Rule 1, hills_rough falls on B and F: steeper hills {a} of {n}, baseline {b} of {m}; "
          f"p(fewer) = {p_fewer:.4f}, p(more) = {p_more:.4f}: {rule1}")
    for seed in SEEDS:
        for field in sorted(rows.eval_seed.unique()):
            cell = lambda name: rows[(rows.student == name) & (rows.level == "hills_rough")  # noqa: E731
                                     & (rows.eval_seed == field)]
            print(f"  seed {seed} hills_rough (eval seed {field}): {int(cell(f'h{seed}').student_falls.sum())} vs "
                  f"{int(cell(f'n{seed}').student_falls.sum())} of 64, teacher {int(cell(f'h{seed}').teacher_falls.sum())}")

    s, n = falls(ours, ("steep_slopes",))
    t, m = falls(theirs, ("steep_slopes",))
    steep_p_more = fisher_less(t, m, s, n)
    e, _ = falls(ours, EASY)
    f, _ = falls(theirs, EASY)
    rule2 = steep_p_more >= ALPHA and e <= f + EASY_SLACK
    print(f"Rule 2, steep slopes {s} of {n} against {t} of {m} (p(more) = {steep_p_more:.4f}); flat + gentle slopes "
          f"{e} against {f} (at most {f + EASY_SLACK}): {'holds' if rule2 else 'HARM'}")

    print("Rule 3, the issue's bar (every level): B = evaluation seeds 30000 and 31000, F = the fresh fields")
    clear = {"h": 0, "n": 0}
    for seed in SEEDS:
        for side, label in (("h", "steeper hills"), ("n", "baseline")):
            rows_b = standard[standard.student == f"{side}{seed}"]
            rows_f = fresh[fresh.student == f"{side}{seed}"]
            ok_b = bool(len(rows_b)) and bool(rows_b.meets_bar.astype(bool).all())
            ok_f = bool(len(rows_f)) and bool(rows_f.meets_bar.astype(bool).all())
            clear[side] += ok_b
            print(f"  seed {seed} {label:13s}: B {'clears' if ok_b else 'misses: ' + misses(rows_b)}; "
                  f"F {'clears' if ok_f else 'misses: ' + misses(rows_f)}")
    print(f"  seeds clearing B: steeper hills {clear['h']} of {len(SEEDS)}, baseline {clear['n']} of {len(SEEDS)}")
    adopt = rule1 == "SUPPORTED" and rule2 and clear["h"] >= clear["n"]
    print(f"Adopted: {'yes' if adopt else 'no'}")


if __name__ == "__main__":
    main()
