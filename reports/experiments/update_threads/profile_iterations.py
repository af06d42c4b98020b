"""Seconds per teacher PPO iteration in the rollout (`collect_rollouts`: simulation and policy) and the update
(`train`), on `params.yaml`'s teacher settings (256 robots, the mirror loss), from scratch (env and PPO seeded
with 1: it times the work, it does not retrain the stage's teacher).

Run from the repository root, with `data/terrain` built:
    .venv/bin/python reports/experiments/update_threads/profile_iterations.py 10
It printed, on 25 December 2026 on the AVX2 machine, with main's code (the update on one torch thread):
    {'collect': 17.217655505999574, 'train': 14.341725470998426} total 31.632394277999992 steps/s 2589.750218717226
A second argument (any) prints cProfile's 45 most expensive calls as well.
"""
import time, sys, cProfile, pstats
import torch
from pathlib import Path
from stable_baselines3.common.vec_env import VecNormalize
from pipeline.params import load_params
from pipeline.env.vec_env import Go2VecEnv
from pipeline.teacher.train import teacher_env_params, OBSERVATION_CLIP
from pipeline.teacher.algorithm import make_ppo
from pipeline.terrain.store import load_terrains
torch.set_num_threads(1)
params = load_params(Path("params.yaml"))
terrains = load_terrains(Path("data/terrain"), "train")
env = Go2VecEnv(teacher_env_params(params), terrains, seed=1)
norm = VecNormalize(env, norm_obs=True, norm_reward=True, clip_obs=OBSERVATION_CLIP, gamma=params.teacher.ppo.gamma)
model = make_ppo(norm, params.teacher, 1)
times = {"collect": 0.0, "train": 0.0}
orig_collect, orig_train = model.collect_rollouts, model.train
def collect(*a, **k):
    t = time.perf_counter(); r = orig_collect(*a, **k); times["collect"] += time.perf_counter() - t; return r
def train():
    t = time.perf_counter(); orig_train(); times["train"] += time.perf_counter() - t
model.collect_rollouts = collect; model.train = train
n = int(sys.argv[1])
prof = cProfile.Profile() if len(sys.argv) > 2 else None
t0 = time.perf_counter()
if prof: prof.enable()
model.learn(total_timesteps=8192 * n)
if prof:
    prof.disable(); pstats.Stats(prof).sort_stats("cumulative").print_stats(45)
total = time.perf_counter() - t0
print(times, "total", total, "steps/s", 8192 * n / total)
