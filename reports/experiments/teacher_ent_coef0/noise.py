"""Action-noise std, update size and training falls over a teacher's training, from its training.csv. Prints two
markdown tables, one row per run: the std at fixed step counts, and the mean approximate KL and clip fraction per
update early (1-2 M steps) and late (the last 1 M).

    python reports/experiments/teacher_ent_coef0/noise.py name=path/to/training.csv ...
"""

import sys

import pandas as pd

MARKS = (1_000_000, 2_000_000, 4_000_000, 7_000_000)
COLUMNS = ("timesteps", "std", "fall_rate", "forward_velocity", "approx_kl", "clip_fraction")


def read_log(path: str) -> pd.DataFrame:
    log = pd.read_csv(path)
    missing = [column for column in COLUMNS if column not in log.columns]
    if missing:
        raise SystemExit(f"{path}: no column {', '.join(missing)} (expected a teacher's training.csv)")
    return log


def std_row(name: str, path: str, log: pd.DataFrame) -> str:
    cells = []
    for mark in MARKS:
        at = log[log["timesteps"] <= mark]
        if at.empty:
            raise SystemExit(f"{path}: no row at or before {mark} steps")
        cells.append(f"{at['std'].iloc[-1]:.2f}")
    last = log[log["timesteps"] > log["timesteps"].iloc[-1] - 500_000]
    return (f"| {name} | " + " | ".join(cells) + f" | {last['fall_rate'].mean():.2f} | "
            f"{last['forward_velocity'].mean():.2f} |")


def update_row(name: str, log: pd.DataFrame) -> str:
    early = log[(log["timesteps"] > 1_000_000) & (log["timesteps"] <= 2_000_000)]
    late = log[log["timesteps"] > log["timesteps"].iloc[-1] - 1_000_000]
    return (f"| {name} | {early['approx_kl'].mean():.3f} | {early['clip_fraction'].mean():.2f} | "
            f"{late['approx_kl'].mean():.3f} | {late['clip_fraction'].mean():.2f} | {late['fall_rate'].mean():.2f} |")


def main(args: list[str]) -> None:
    if not args or any("=" not in a for a in args):
        raise SystemExit("usage: noise.py name=training.csv ...")
    runs = [(name, path, read_log(path)) for name, path in (arg.split("=", 1) for arg in args)]
    print("| run | std at 1 M | 2 M | 4 M | 7 M | training falls, last 0.5 M | velocity, last 0.5 M (m/s) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, path, log in runs:
        print(std_row(name, path, log))
    print()
    print("| run | KL, 1-2 M steps | clip fraction, 1-2 M | KL, last 1 M | clip fraction, last 1 M |"
          " training falls, last 1 M |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, _, log in runs:
        print(update_row(name, log))


if __name__ == "__main__":
    main(sys.argv[1:])
