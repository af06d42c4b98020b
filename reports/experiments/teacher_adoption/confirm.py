"""The pre-registered confirmation (PREREGISTERED.md): each candidate's falls, speeds and contact spread on the
confirmation sets A (data/terrain, evaluation seed 32000) and B (terrain eval_seed 2, evaluation seed 33000), and
the verdict. Run from the repository root: python reports/experiments/teacher_adoption/confirm.py"""

from pathlib import Path

import pandas as pd

from pipeline.reporting.stats import wilson_interval

HERE = Path(__file__).parent
CANDIDATES = (1, 4)
SETS = ("A", "B")
MAX_FALL_RATE, MIN_FLAT, MIN_HILLS = 0.10, 1.3, 1.1


def rows(seed: int, name: str) -> pd.DataFrame:
    table = pd.read_csv(HERE / f"seed{seed}_{name}" / "metrics.csv")
    return table[table.policy == "teacher"].set_index("level")


def passes(table: pd.DataFrame) -> bool:
    return bool((table.fall_rate <= MAX_FALL_RATE).all() and table.loc["flat", "forward_velocity"] >= MIN_FLAT
                and table.loc["hills_rough", "forward_velocity"] >= MIN_HILLS)


def main() -> None:
    adopted = None
    for seed in CANDIDATES:
        verdicts = []
        for name in SETS:
            table = rows(seed, name)
            verdicts.append(passes(table))
            print(f"teacher seed {seed}, set {name}: {'passes' if verdicts[-1] else 'fails'}")
            for level, row in table.iterrows():
                falls = round(row.fall_rate * row.episodes)
                low, high = wilson_interval(falls, int(row.episodes))
                contact = [row[f"contact_{foot}"] for foot in ("FL", "FR", "RL", "RR")]
                print(f"  {level:14s} falls {falls:2d}/{int(row.episodes)} ({row.fall_rate:4.0%} [{low:.0%}-{high:.0%}])"
                      f"  v {row.forward_velocity:.2f} m/s  contact {' '.join(f'{c:.3f}' for c in contact)}"
                      f"  spread {max(contact) - min(contact):.3f}")
        if adopted is None and all(verdicts):
            adopted = seed
    print(f"adopted: teacher seed {adopted}" if adopted is not None else "adopted: none")


if __name__ == "__main__":
    main()
