"""PROBE.md's reading: the ensembles' verdicts and the teacher's episodes on this (AVX2) kind against AVX-512's,
on B and (once both of its bars exist) on F.

    python reports/experiments/student_ensemble/avx2/probe.py
"""

import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent))
from judge_five import B, E0_BARS, F, HARD, _read, _teacher, clears, falls, misses  # noqa: E402

ENSEMBLES = ("E0", "E1", "E2", "E3")
SETS = {"B": (("B",), B), "F": (("eval5", "eval6"), F)}
"""Each set's bar folder names (bar_<name>/ here, bar_<name>_E4/ and bar_five_<name>_E<s>/ there) and seeds."""


def avx512_levels(names: tuple[str, ...]) -> pd.DataFrame:
    """A set's rows as judged on AVX-512: En's (as E0) and E1-E3's `bar_five_<name>_*`."""
    e0 = _read([HERE.parent / f"bar_{name}_E4" for name in names], "levels.csv")
    rows = [e0[e0.student == "En"].assign(student="E0")]
    rows += [_read([HERE.parent / f"bar_five_{name}_{e}" for name in names], "levels.csv") for e in ENSEMBLES[1:]]
    return pd.concat(rows, ignore_index=True)


def report(label: str, names: tuple[str, ...], seeds: tuple[int, ...]) -> None:
    bars = [HERE / f"bar_{name}" for name in names]
    if not all((bar / "levels.csv").exists() for bar in bars):
        print(f"\n{label}: not run here")
        return
    here, there = _read(bars, "levels.csv"), avx512_levels(names)
    theirs = _teacher(_read([bar for bar in E0_BARS if bar.name.split("_")[1] in names], "episodes.csv"))
    paired = _teacher(_read(bars, "episodes.csv")).merge(theirs, on=["eval_seed", "level", "episode"],
                                                          suffixes=("_avx2", "_avx512"))
    same = (paired.distance_avx2 == paired.distance_avx512) & (paired.fell_avx2 == paired.fell_avx512)
    print(f"\n{label} (evaluation seeds {', '.join(map(str, seeds))})")
    print(f"  teacher: {len(paired)} episodes paired; equal to AVX-512's in {int(same.sum())}; fall outcome "
          f"equal in {int((paired.fell_avx2 == paired.fell_avx512).sum())}")
    hard = paired[paired.level.isin(HARD)]
    print(f"  teacher's hard-level falls: {int(hard.fell_avx2.sum())} of {len(hard)} here, "
          f"{int(hard.fell_avx512.sum())} of {len(hard)} on AVX-512")
    kept = 0
    for name in (*ENSEMBLES, "E4x"):
        rows = here[here.student == name]
        verdict = clears(rows, seeds)
        a, n = falls(rows, HARD)
        line = f"  {name}: {'clears' if verdict else 'misses: ' + misses(rows)}; hard-level falls {a} of {n}"
        if name in ENSEMBLES:
            ref = there[there.student == name]
            before = clears(ref, seeds)
            kept += verdict == before
            b, _ = falls(ref, HARD)
            line += (f" (AVX-512: {'clears' if before else 'misses'}, {b} of {n}; "
                     f"verdict {'kept' if verdict == before else 'FLIPPED'})")
        print(line)
    print(f"  E0-E3 keeping their AVX-512 verdict on {label}: {kept} of {len(ENSEMBLES)}")


def main() -> None:
    for label, (names, seeds) in SETS.items():
        report(label, names, seeds)


if __name__ == "__main__":
    main()
