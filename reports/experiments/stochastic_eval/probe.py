"""Does a teacher fall less when it acts with its exploration noise than with its mean action? (issue 16)

`quadrl evaluate` runs the teacher deterministically (the Gaussian's mean), as the rollouts stage does, while
PPO trained it on actions sampled from that Gaussian. This runs each named teacher both ways on the
evaluation's episodes of the given levels (level k on seed + k, as `quadrl evaluate` numbers them) and writes
the falls and velocities to a JSON file. With deterministic actions the counts equal the evaluation's.

    python reports/experiments/stochastic_eval/probe.py OUT.json NAME=TEACHER_DIR ... \
        [--levels steep_slopes,hills_rough] [--episodes 64] [--seed 30000] [--params params.yaml]
"""

import argparse
import json
from pathlib import Path

import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.files import atomic_write_text
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.reporting.stats import wilson_interval
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

NOISE_SEED = 0
"""Seed of torch's generator, from which the stochastic actions are sampled."""


def named_teacher(text: str) -> tuple[str, Path]:
    name, sep, folder = text.partition("=")
    if not sep or not name or not folder:
        raise argparse.ArgumentTypeError(f"expected NAME=TEACHER_DIR, got {text!r}")
    if not Path(folder).is_dir():
        raise argparse.ArgumentTypeError(f"teacher folder {folder!r} (of {name!r}) does not exist")
    return name, Path(folder)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("teachers", nargs="+", type=named_teacher)
    parser.add_argument("--levels", default="steep_slopes,hills_rough")
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--seed", type=int, default=30000)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--terrain", type=Path, default=Path("data/terrain"))
    args = parser.parse_args()
    levels = args.levels.split(",")
    unknown = [level for level in levels if level not in LEVEL_NAMES]
    if unknown:
        parser.error(f"unknown level(s) {unknown}; levels: {list(LEVEL_NAMES)}")
    torch.set_num_threads(1)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    params = load_params(args.params)
    terrains = load_terrains(args.terrain, "eval")
    layout = ObservationLayout(params.env.observation)
    rows = []
    for name, folder in args.teachers:
        policy = TeacherPolicy(folder, layout=layout)
        for deterministic in (True, False):
            policy.deterministic = deterministic
            for level in levels:
                torch.manual_seed(NOISE_SEED)
                seed = args.seed + LEVEL_NAMES.index(level)
                episodes = run_episodes(policy, params.env, terrains, level, args.episodes, seed)
                falls = sum(bool(episode["fell"]) for episode in episodes)
                low, high = wilson_interval(falls, args.episodes)
                row = {"teacher": name, "actions": "mean" if deterministic else "sampled", "level": level,
                       "seed": seed, "episodes": args.episodes, "falls": falls, "fall_interval": [low, high],
                       "velocity": round(summarize(episodes)["forward_velocity"], 3)}
                rows.append(row)
                print(f"{name:28s} {row['actions']:8s} {level:14s} falls {falls:2d}/{args.episodes} "
                      f"({100 * low:.0f}-{100 * high:.0f} %)  v {row['velocity']:.2f} m/s", flush=True)
                # after every row, so that a probe stopped early keeps what it measured
                atomic_write_text(args.out, json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
