"""Action-noise std and training falls over a teacher's training, from its training.csv (columns `std`,
`fall_rate`, `forward_velocity`). Prints a markdown table, one row per run.

    python reports/experiments/teacher_ent_coef0/noise.py name=path/to/training.csv ...
"""

import sys

import pandas as pd

MARKS = (1_000_000, 2_000_000, 4_000_000, 7_000_000)


def row(name: str, path: str) -> str:
    log = pd.read_csv(path)
    cells = []
    for mark in MARKS:
        at = log[log["timesteps"] <= mark]
        if at.empty:
            raise SystemExit(f"{path}: no row at or before {mark} steps")
        cells.append(f"{at['std'].iloc[-1]:.2f}")
    last = log[log["timesteps"] > log["timesteps"].iloc[-1] - 500_000]
    return (f"| {name} | " + " | ".join(cells) + f" | {last['fall_rate'].mean():.2f} | "
            f"{last['forward_velocity'].mean():.2f} |")


def main(args: list[str]) -> None:
    if not args or any("=" not in a for a in args):
        raise SystemExit("usage: noise.py name=training.csv ...")
    print("| run | std at 1 M | 2 M | 4 M | 7 M | training falls, last 0.5 M | velocity, last 0.5 M (m/s) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for arg in args:
        name, path = arg.split("=", 1)
        print(row(name, path))


if __name__ == "__main__":
    main(sys.argv[1:])
