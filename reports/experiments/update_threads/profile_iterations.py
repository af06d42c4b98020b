"""Seconds per teacher PPO iteration in each phase (simulation, policy and buffer, GAE, update) on `params.yaml`'s
teacher settings (`teacher.num_envs` robots, the mirror loss): the bench's `iteration_profile` with the teacher's
environment instead of `env.num_envs`.

Run from the repository root, with `data/terrain` built:
    .venv/bin/python reports/experiments/update_threads/profile_iterations.py 10
"""

import sys
from pathlib import Path

import torch

from pipeline.params import load_params
from pipeline.runs.bench import format_profile, iteration_profile
from pipeline.teacher.train import teacher_env_params
from pipeline.terrain.store import load_terrains

if __name__ == "__main__":
    torch.set_num_threads(1)
    params = load_params(Path("params.yaml"))
    params = params.model_copy(update={"env": teacher_env_params(params)})
    profile = iteration_profile(params, load_terrains(Path("data/terrain"), "train"), int(sys.argv[1]))
    print(format_profile(profile))
    rollout = profile["simulation"] + profile["policy_and_buffer"] + profile["gae"]
    print(f"\nrollout {rollout:.2f} s of {sum(profile.values()):.2f} s per iteration of "
          f"{params.env.num_envs * params.teacher.ppo.n_steps:,} steps")
