"""PROBE.md's reading: the ensembles' B verdicts and the teacher's episodes on this (AVX2) kind against AVX-512's.

    python reports/experiments/student_ensemble/avx2/probe.py
"""

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent))
from judge_five import B, E0_BARS, HARD, _read, _teacher, clears, falls, misses  # noqa: E402

ENSEMBLES = ("E0", "E1", "E2", "E3")


def avx512_levels() -> pd.DataFrame:
    """The B rows as judged on AVX-512: En's (as E0) and E1-E3's `bar_five_B_*`."""
    e0 = pd.read_csv(E0_BARS[0] / "levels.csv")
    rows = [e0[e0.student == "En"].assign(student="E0")]
    rows += [pd.read_csv(HERE.parent / f"bar_five_B_{name}" / "levels.csv") for name in ENSEMBLES[1:]]
    return pd.concat(rows, ignore_index=True)


def main() -> None:
    bar = HERE / "bar_B"
    here, there = pd.read_csv(bar / "levels.csv"), avx512_levels()
    mine, theirs = _teacher(pd.read_csv(bar / "episodes.csv")), _teacher(_read([E0_BARS[0]], "episodes.csv"))
    key = ["eval_seed", "level", "episode"]
    paired = mine.merge(theirs, on=key, suffixes=("_avx2", "_avx512"))
    same = (paired.distance_avx2 == paired.distance_avx512) & (paired.fell_avx2 == paired.fell_avx512)
    print(f"Teacher: {len(paired)} episodes paired; equal to AVX-512's in {int(same.sum())}; "
          f"fall outcome equal in {int((paired.fell_avx2 == paired.fell_avx512).sum())}")
    hard = paired[paired.level.isin(HARD)]
    print(f"  hard-level falls on B: {int(hard.fell_avx2.sum())} of {len(hard)} here, "
          f"{int(hard.fell_avx512.sum())} of {len(hard)} on AVX-512")
    kept = 0
    for name in (*ENSEMBLES, "E4x"):
        rows = here[here.student == name]
        verdict = clears(rows, B)
        a, n = falls(rows, HARD)
        line = f"{name}: {'clears' if verdict else 'misses: ' + misses(rows)}; hard-level falls {a} of {n}"
        if name in ENSEMBLES:
            ref = there[there.student == name]
            before = clears(ref, B)
            kept += verdict == before
            b, _ = falls(ref, HARD)
            line += f" (AVX-512: {'clears' if before else 'misses'}, {b} of {n}; verdict {'kept' if verdict == before else 'FLIPPED'})"
        print(line)
    print(f"E0-E3 keeping their AVX-512 verdict on B: {kept} of {len(ENSEMBLES)}")


if __name__ == "__main__":
    main()
