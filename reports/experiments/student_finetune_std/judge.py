"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs:
- `student_bar/levels.csv` here: `quadrl student-bar` of the students at log std -1.4 (names n0-n4);
- `data/finetune_std/seed{k}/metrics.json`, copied to `student_seed{k}/metrics.json` here (candidate scores);
- the baseline, the default recipe's five seeds: `../student_default_seeds/record.py`'s table (names s0-s2, d3, d4),
  and the candidates at 0 steps of `../student_selection_depth/student_seed{0,1,2}/metrics.json` and
  `../student_default_seeds/student_seed{3,4}/metrics.json`.

    python reports/experiments/student_finetune_std/judge.py
"""

import importlib.util
import json
import math
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
EXPERIMENTS = HERE.parent
SEEDS = (0, 1, 2, 3, 4)
BASELINE_NAME = {0: "s0", 1: "s1", 2: "s2", 3: "d3", 4: "d4"}
BASELINE_METRICS = {0: EXPERIMENTS / "student_selection_depth" / "student_seed0",
                    1: EXPERIMENTS / "student_selection_depth" / "student_seed1",
                    2: EXPERIMENTS / "student_selection_depth" / "student_seed2",
                    3: EXPERIMENTS / "student_default_seeds" / "student_seed3",
                    4: EXPERIMENTS / "student_default_seeds" / "student_seed4"}
HARD, EASY = ("steep_slopes", "hills_rough"), ("flat", "gentle_slopes")
NEEDED, ALPHA, EASY_SLACK = 4, 0.05, 5


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / math.comb(total, n1)


def baseline_table() -> pd.DataFrame:
    spec = importlib.util.spec_from_file_location("record", EXPERIMENTS / "student_default_seeds" / "record.py")
    record = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(record)
    return record.levels()


def metrics_file(folder: Path) -> Path:
    candidates = [folder / "metrics.json", folder / "model" / "metrics.json"]
    return next((path for path in candidates if path.exists()), candidates[0])


def first_candidate(folder: Path) -> float | None:
    path = metrics_file(folder)
    return json.loads(path.read_text())["finetune_candidates"][0]["score"] if path.exists() else None


def falls(table: pd.DataFrame, levels: tuple[str, ...]) -> tuple[int, int]:
    rows = table[table.level.isin(levels)]
    return int(rows.student_falls.sum()), int(rows.episodes.sum())


def misses(rows: pd.DataFrame) -> str:
    bad = rows[~rows.meets_bar.astype(bool)]
    return "; ".join(f"{r.eval_seed} {r.level} {int(r.student_falls)}/{int(r.teacher_falls)} falls, ratio "
                     f"{r.distance_ratio:.2f}" for r in bad.itertuples()) or "none"


def main() -> None:
    ours_all = pd.read_csv(HERE / "student_bar" / "levels.csv")
    theirs_all = baseline_table()
    finished = [seed for seed in SEEDS if f"n{seed}" in set(ours_all.student)]
    print(f"finished seeds: {finished} of {list(SEEDS)}")

    print("Pairing: the candidate at 0 steps (the DAgger student) must score the same as the baseline's:")
    for seed in finished:
        ours, theirs = first_candidate(HERE / f"student_seed{seed}"), first_candidate(BASELINE_METRICS[seed])
        print(f"  seed {seed}: {ours} vs {theirs}: {'same' if ours == theirs else 'DIFFERENT'}")

    print("Rule 1, the issue's bar on every level and both evaluation seeds (64 episodes each):")
    clear = 0
    for seed in SEEDS:
        ours = ours_all[ours_all.student == f"n{seed}"]
        theirs = theirs_all[theirs_all.student == BASELINE_NAME[seed]]
        passed = bool(len(ours)) and bool(ours.meets_bar.astype(bool).all())
        clear += passed
        state = "not finished (a miss)" if ours.empty else ("clears" if passed else f"misses: {misses(ours)}")
        print(f"  seed {seed}: log std -1.4 {state}")
        print(f"          baseline {'clears' if theirs.meets_bar.astype(bool).all() else 'misses: ' + misses(theirs)}")
    rule1 = clear >= NEEDED
    print(f"  -> {clear} of {len(SEEDS)} clear (needed {NEEDED}): {'SUPPORTED' if rule1 else 'not supported'}")

    theirs = theirs_all[theirs_all.student.isin([BASELINE_NAME[seed] for seed in finished])]
    a, n = falls(ours_all, HARD)
    b, m = falls(theirs, HARD)
    p_fewer, p_more = fisher_less(a, n, b, m), fisher_less(b, m, a, n)
    rule2 = "helps" if p_fewer < ALPHA else "harms" if p_more < ALPHA else "not decided"
    print(f"Rule 2, hard-level falls over the finished seeds: {a} of {n} vs baseline {b} of {m}; "
          f"p(fewer) = {p_fewer:.4f}, p(more) = {p_more:.4f}: {rule2}")
    for level in HARD:
        print(f"  {level}: {falls(ours_all, (level,))[0]} vs {falls(theirs, (level,))[0]} of {n // 2}")
    e, _ = falls(ours_all, EASY)
    f, _ = falls(theirs, EASY)
    rule3 = e <= f + EASY_SLACK
    print(f"Rule 3, flat + gentle slopes falls: {e} vs baseline {f} (at most {f + EASY_SLACK}): "
          f"{'holds' if rule3 else 'HARM'}")
    baseline_clear = sum(theirs_all[theirs_all.student == name].meets_bar.astype(bool).all()
                         for name in BASELINE_NAME.values())
    adopt = rule1 or (rule2 == "helps" and rule3 and clear >= baseline_clear)
    print(f"Adoption as main's default: {'yes' if adopt else 'no'} ({clear} clear against the baseline's "
          f"{baseline_clear})")


if __name__ == "__main__":
    main()
