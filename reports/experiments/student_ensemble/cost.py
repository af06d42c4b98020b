"""What an ensemble costs at run time: control steps per second of the evaluation (64 robots on hills_rough, the
environment stepping included) driven by one student, by two and by four, as ratios measured in one run; and one
member's forward pass for a single robot (batch 1), the cost per member on a robot.

    python reports/experiments/student_ensemble/cost.py [--steps 300]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import pinned_env_params
from pipeline.params import load_params
from pipeline.student.ensemble import load_student_ensemble_policy
from pipeline.terrain.store import load_terrains

ROOT = Path(__file__).resolve().parents[3]
WARMUP = 20
MEMBERS = [ROOT / f"reports/experiments/student_finetune_std/student_seed{seed}/model" for seed in range(4)]


def steps_per_second(policy, env: Go2VecEnv, steps: int) -> tuple[float, float]:
    """(control steps per second of the whole loop, share of the time spent in the policy)."""
    obs = env.reset()
    for _ in range(WARMUP):  # TorchScript optimizes a function in its first calls
        obs, _, done, _ = env.step(policy(obs))
        policy.reset(np.flatnonzero(done))
    in_policy, start = 0.0, time.perf_counter()
    for _ in range(steps):
        before = time.perf_counter()
        action = policy(obs)
        in_policy += time.perf_counter() - before
        obs, _, done, _ = env.step(action)
        policy.reset(np.flatnonzero(done))
    total = time.perf_counter() - start
    return steps / total, in_policy / total


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=300)
    steps = parser.parse_args().steps
    torch.set_num_threads(1)
    params = load_params(ROOT / "params.yaml")
    layout = ObservationLayout(params.env.observation)
    terrains = load_terrains(ROOT / "data/terrain", "eval")
    env = Go2VecEnv(pinned_env_params(params.env, "hills_rough", 64), terrains, seed=0)
    print(f"{steps} control steps of 64 robots on hills_rough, 1 torch thread")
    print("| members | steps/s | share in the policy | policy ms per step (64 robots) | time per step vs one student |")
    print("|---:|---:|---:|---:|---:|")
    base = None
    for size in (1, 2, 4, 1):  # one student again last, so drift of a shared machine shows
        rate, share = steps_per_second(load_student_ensemble_policy(MEMBERS[:size], layout), env, steps)
        base = base or rate
        print(f"| {size} | {rate:.1f} | {share:.2f} | {1000 * share / rate:.1f} | {base / rate:.2f} |")
    print(f"\none member, one robot (batch 1): {one_robot_forward_ms(MEMBERS[0]):.2f} ms per forward pass")


def one_robot_forward_ms(model_dir: Path, calls: int = 500) -> float:
    """Milliseconds of one TorchScript forward pass of the student in `model_dir` on one robot's history."""
    network = torch.jit.load(str(model_dir / "student_script.pt"), map_location="cpu")
    stats = json.loads((model_dir / "normalization.json").read_text())
    window = torch.randn(1, stats["history_steps"], len(stats["mean"]))
    with torch.no_grad():
        for _ in range(50):
            network(window)
        start = time.perf_counter()
        for _ in range(calls):
            network(window)
    return 1000 * (time.perf_counter() - start) / calls


if __name__ == "__main__":
    main()
