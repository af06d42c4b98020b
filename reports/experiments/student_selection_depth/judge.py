"""Apply PREREGISTERED.md's rules to this experiment's outputs and print the verdicts.

Written before any result of the run existed (its commit is the record). Inputs, all in this folder:
- `student_seed{k}/metrics.json`: the in-run candidates (32-episode scores) and the kept one (R32);
- `scores128_seed{k}.csv`: `select_depth.py --episodes 128` of seed k's saved candidates (R128);
- `scores32_check_seed0.csv`: `select_depth.py --episodes 32` of seed 0's, against the in-run scores;
- `student_bar/levels.csv`: `quadrl student-bar` of every fine-tuned candidate, names `s<seed>_<steps>`.

    python reports/experiments/student_selection_depth/judge.py
"""

import csv
import json
import math
from pathlib import Path

HERE = Path(__file__).parent
SEEDS = (0, 1, 2)
HARD_LEVELS = ("steep_slopes", "hills_rough")
EVAL_SEEDS = ("30000", "31000")
ALPHA = 0.05


def fisher_less(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact p-value that group 1's rate (a of n1) is below group 2's (b of n2)."""
    total, falls = n1 + n2, a + b
    denominator = math.comb(total, n1)
    return sum(math.comb(falls, k) * math.comb(total - falls, n1 - k)
               for k in range(max(0, n1 - (total - falls)), a + 1)) / denominator


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    centre, half = p + z * z / (2 * n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)


def ranks(values: list[float]) -> list[float]:
    """Ranks from 1, ties sharing their mean rank."""
    order = sorted(range(len(values)), key=lambda i: values[i])
    result = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            result[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return result


def spearman(x: list[float], y: list[float]) -> float:
    rx, ry = ranks(x), ranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    cov = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    return cov / math.sqrt(sum((a - mx) ** 2 for a in rx) * sum((b - my) ** 2 for b in ry))


def read_csv(path: Path) -> list[dict]:
    with open(path) as handle:
        return list(csv.DictReader(handle))


def best(scored: dict[int, tuple[float, float]]) -> int:
    """The stage's rule: the highest (score, mean margin); the earliest candidate among exact ties, as the
    stage keeps the first it saw."""
    top = max(scored.values())
    return min(steps for steps, value in scored.items() if value == top)


def name(seed: int, steps: int) -> str:
    return f"s{seed}_{steps:08d}"


def main() -> None:
    bar = read_csv(HERE / "student_bar" / "levels.csv")
    by_student: dict[str, list[dict]] = {}
    for row in bar:
        by_student.setdefault(row["student"], []).append(row)

    def hard_falls(student: str) -> tuple[int, int]:
        rows = [r for r in by_student[student] if r["level"] in HARD_LEVELS]
        return sum(int(r["student_falls"]) for r in rows), sum(int(r["episodes"]) for r in rows)

    def clears(student: str, seeds=EVAL_SEEDS) -> bool:
        return all(r["meets_bar"] == "True" for r in by_student[student] if r["eval_seed"] in seeds)

    print("Check: select_depth.py --episodes 32 on seed 0's saved candidates against the in-run scores")
    in_run0 = {c["timesteps"]: (c["score"], c["mean_margin"])
               for c in json.loads((HERE / "student_seed0" / "metrics.json").read_text())["finetune_candidates"]}
    check = {int(r["timesteps"]): (float(r["score"]), float(r["mean_margin"]))
             for r in read_csv(HERE / "scores32_check_seed0.csv")}
    same = all(in_run0.get(steps) == value for steps, value in check.items()) and set(check) == set(in_run0)
    print(f"  {'equal' if same else 'DIFFERENT'}: in run {in_run0}\n  again  {check}")

    picks, rows_128, rows_32, rows_falls = {}, [], [], []
    for seed in SEEDS:
        metrics = json.loads((HERE / f"student_seed{seed}" / "metrics.json").read_text())
        scored32 = {c["timesteps"]: (c["score"], c["mean_margin"]) for c in metrics["finetune_candidates"]}
        kept32 = metrics["finetune_kept_timesteps"]
        scored128 = {int(r["timesteps"]): (float(r["score"]), float(r["mean_margin"]))
                     for r in read_csv(HERE / f"scores128_seed{seed}.csv")}
        kept128 = best(scored128)
        picks[seed] = (kept32, kept128)
        print(f"\nseed {seed}: R32 keeps {kept32} (stage), R128 keeps {kept128}")
        for steps in sorted(scored128):
            student = name(seed, steps)
            falls = hard_falls(student) if student in by_student else None
            verdict = ("clears" if clears(student) else "misses") if student in by_student else "not evaluated"
            print(f"  {steps:>9}: 32-ep {scored32.get(steps, (float('nan'),) * 2)[0]:+.4f} "
                  f"128-ep {scored128[steps][0]:+.4f} (mean {scored128[steps][1]:+.4f}) | evaluation hard-level "
                  f"falls {falls[0] if falls else '-'} of {falls[1] if falls else '-'} | bar on both seeds: {verdict}")
            if student in by_student:
                rows_32.append(scored32[steps][0])
                rows_128.append(scored128[steps][0])
                rows_falls.append(falls[0])
        fine_tuned = [name(seed, s) for s in sorted(scored128) if name(seed, s) in by_student]
        print(f"  fine-tuned candidates that clear the bar on both evaluation seeds: "
              f"{sum(clears(s) for s in fine_tuned)} of {len(fine_tuned)}")
        on_30000 = {}
        for student in fine_tuned:
            margins = [float(r["margin"]) for r in by_student[student] if r["eval_seed"] == EVAL_SEEDS[0]]
            on_30000[student] = (min(margins), sum(margins) / len(margins))
        pick = max(on_30000, key=lambda s: on_30000[s])
        print(f"  evaluation-terrain pick (best on seed 30000; diagnosis only): {pick}, "
              f"bar on seed 31000: {'clears' if clears(pick, (EVAL_SEEDS[1],)) else 'misses'}")

    print("\nRule 1: hard-level falls of R128's students against R32's, pooled over the seeds")
    if all(kept32 == kept128 for kept32, kept128 in picks.values()):
        print("  R128 and R32 keep the same candidate on every seed: NO DIFFERENCE")
    else:
        missing = [name(s, p) for s, pair in picks.items() for p in pair if name(s, p) not in by_student]
        if missing:
            print(f"  not evaluated: {missing}")
        else:
            a = [hard_falls(name(s, picks[s][1])) for s in SEEDS]
            b = [hard_falls(name(s, picks[s][0])) for s in SEEDS]
            fa, na, fb, nb = sum(x[0] for x in a), sum(x[1] for x in a), sum(x[0] for x in b), sum(x[1] for x in b)
            p = fisher_less(fa, na, fb, nb)
            la, ha = wilson(fa, na)
            lb, hb = wilson(fb, nb)
            print(f"  R128 {fa} of {na} ({100 * fa / na:.1f} % [{100 * la:.1f}-{100 * ha:.1f}]) against R32 {fb} of "
                  f"{nb} ({100 * fb / nb:.1f} % [{100 * lb:.1f}-{100 * hb:.1f}]), one-sided Fisher p = {p:.3f}: "
                  f"{'SUPPORTED' if p < ALPHA else 'NOT SUPPORTED'}")

    print("\nRule 2: the issue's bar per seed (every level, both evaluation seeds)")
    for seed, (kept32, kept128) in picks.items():
        for label, steps in (("R32 ", kept32), ("R128", kept128)):
            student = name(seed, steps)
            verdict = ("clears" if clears(student) else "misses") if student in by_student else "not evaluated"
            print(f"  seed {seed} {label} ({steps}): {verdict}")

    print(f"\nSpearman rank correlation over the {len(rows_falls)} evaluated candidates, training-terrain score "
          f"against evaluation hard-level falls (negative: the score predicts fewer falls):")
    print(f"  32 episodes: {spearman(rows_32, rows_falls):+.2f}; 128 episodes: {spearman(rows_128, rows_falls):+.2f}")


if __name__ == "__main__":
    main()
