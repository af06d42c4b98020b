"""Diagnosis beside PREREGISTERED.md (no rule): how much of the fine-tuning's falls the exploration noise makes.

Runs a trained student on the training terrains' hard levels (`data/terrain`, the terrains the fine-tuning
drives on) with Gaussian noise of standard deviation sigma added to its action and clipped to the action box
[-1, 1], as SB3's PPO does when it samples: sigma 0 (the deterministic student that is kept and judged),
exp(-1.4) and exp(-1.0) (this experiment's and the default's starting noise). 64 episodes per level and sigma,
the same robots and terrain seeds for every sigma (level k: seed 50000 + k, a seed no selection or bar uses),
the noise from its own seeded stream. Falls with 95 % Wilson intervals.

    nice -n 19 python reports/experiments/student_finetune_std/noise_probe.py \
        --student s0=data/student --student d3=data/default_seeds/seed3/model
"""

import argparse
import math
from pathlib import Path

import numpy as np
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.reporting.stats import wilson_interval
from pipeline.student.export import load_student_policy
from pipeline.terrain.store import load_terrains

LEVELS = ("steep_slopes", "hills_rough")
SIGMAS = (0.0, math.exp(-1.4), math.exp(-1.0))
SEED = 50000


class NoisyPolicy:
    """`policy`'s action plus N(0, sigma^2) noise, clipped to [-1, 1]; `reset` passes through."""

    def __init__(self, policy, sigma: float, seed: int) -> None:
        self.policy, self.sigma, self.rng = policy, sigma, np.random.default_rng(seed)
        self.reset = getattr(policy, "reset", None)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        action = self.policy(obs)
        if self.sigma:
            action = action + self.sigma * self.rng.standard_normal(action.shape)
        return np.clip(action, -1.0, 1.0).astype(np.float32)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--student", action="append", required=True, help="name=model folder")
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--terrain", type=Path, default=Path("data/terrain"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = load_params(args.params)
    terrains = load_terrains(args.terrain)
    layout = ObservationLayout(params.env.observation)
    print(f"falls of {args.episodes} episodes per level (training terrains, seed {SEED} + level index)")
    for spec in args.student:
        name, folder = spec.split("=", 1)
        for sigma in SIGMAS:
            cells = []
            for level in LEVELS:
                policy = NoisyPolicy(load_student_policy(Path(folder), layout), sigma, seed=SEED)
                episodes = run_episodes(policy, params.env, terrains, level, args.episodes,
                                        SEED + LEVEL_NAMES.index(level))
                falls = sum(bool(e["fell"]) for e in episodes)
                low, high = wilson_interval(falls, args.episodes)
                distance = np.mean([e["distance"] for e in episodes])
                cells.append(f"{level} {falls:2d} ({100 * falls / args.episodes:3.0f} % [{100 * low:.0f}-"
                             f"{100 * high:.0f}]), {distance:.1f} m")
            print(f"{name} sigma {sigma:.3f}: " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main()
