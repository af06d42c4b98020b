"""The critic's L2 error, measured the way the critic was trained.

SB3's PPO regresses the value network on the GAE(lambda) returns of the *stochastic* policy's rollouts:
R_t = A_t + V(s_t), with delta_t = r_t + gamma V(s_{t+1}) - V(s_t) and A_t = delta_t + gamma lambda A_{t+1}
(`RolloutBuffer.compute_returns_and_advantage`), on rewards scaled by `VecNormalize` and bootstrapped with
gamma V(s_T) where the time limit cut an episode off (0 after a fall). `measure_value_error` runs that policy
(actions sampled, torch seeded per level) for one episode per robot on every level, and compares the critic's
estimate at every visited state with that lambda-return target (`lambda_l2_error`, the value loss PPO
minimizes) and with the plain discounted return (`monte_carlo_l2_error`, lambda = 1, independent of the
critic's other estimates), in the critic's own units.
"""

from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from pipeline.evaluation.metrics import discounted_returns
from pipeline.evaluation.trace import EpisodeTrace, collect_traces
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams
from pipeline.params.teacher import PPOParams
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import TerrainSet


def lambda_returns(
    rewards: np.ndarray, values: np.ndarray, bootstrap: float, gamma: float, gae_lambda: float
) -> np.ndarray:
    """(T,) GAE(lambda) returns A_t + V(s_t) of one episode: `values[t]` is V(s_t), `bootstrap` V(s_T) (0 after a
    terminal state). With lambda = 1 they are the discounted returns, with lambda = 0 the one-step TD targets."""
    rewards, values = np.asarray(rewards, float), np.asarray(values, float)
    if rewards.shape != values.shape or rewards.ndim != 1:
        raise ValueError(f"rewards and values must be equal-length 1-D arrays, got {rewards.shape} and {values.shape}")
    if not (0.0 < gamma <= 1.0 and 0.0 <= gae_lambda <= 1.0):
        raise ValueError(f"need 0 < gamma <= 1 and 0 <= lambda <= 1, got gamma {gamma}, lambda {gae_lambda}")
    next_values = np.append(values[1:], bootstrap)
    deltas = rewards + gamma * next_values - values
    advantages = np.empty_like(rewards)
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = deltas[t] + gamma * gae_lambda * running
        advantages[t] = running
    return advantages + values


def value_error(
    traces: list[EpisodeTrace], gamma: float, gae_lambda: float, scale_reward: Callable[[np.ndarray], np.ndarray]
) -> dict[str, float | int]:
    """Mean squared error of the critic over every step of `traces` (collected with a value function) against
    its lambda-return target and against the discounted return, with the steps and episodes it covers."""
    if not traces:
        raise ValueError("value_error needs at least one episode")
    squared_lambda, squared_mc = [], []
    for trace in traces:
        if trace.value is None:
            raise ValueError("value_error needs traces collected with a value function")
        rewards = scale_reward(trace.reward)
        squared_lambda.append((trace.value - lambda_returns(rewards, trace.value, trace.bootstrap_value, gamma,
                                                            gae_lambda)) ** 2)
        squared_mc.append((trace.value - discounted_returns(rewards, gamma, trace.bootstrap_value)) ** 2)
    return {
        "lambda_l2_error": float(np.mean(np.concatenate(squared_lambda))),
        "monte_carlo_l2_error": float(np.mean(np.concatenate(squared_mc))),
        "steps": int(sum(len(s) for s in squared_lambda)),
        "episodes": len(traces),
    }


def measure_value_error(
    model_dir: Path, env_params: EnvParams, ppo: PPOParams, terrains: TerrainSet, episodes: int, seed: int
) -> dict:
    """The critic error of the teacher in `model_dir` under its stochastic policy: per level (level k: seed + k,
    which also seeds torch's action sampling) and the mean over levels (`lambda_l2_error`,
    `monte_carlo_l2_error`). `ppo` gives gamma and lambda (the variant's own)."""
    if episodes < 1:
        raise ValueError(f"episodes must be positive, got {episodes}")
    policy = TeacherPolicy(model_dir, deterministic=False)
    levels = {}
    for index, level in enumerate(LEVEL_NAMES):
        torch.manual_seed(seed + index)
        traces = collect_traces(policy, env_params, terrains, level, episodes, seed + index, policy.value)
        levels[level] = value_error(traces, ppo.gamma, ppo.gae_lambda, policy.scale_reward)
    return {
        "lambda_l2_error": float(np.mean([m["lambda_l2_error"] for m in levels.values()])),
        "monte_carlo_l2_error": float(np.mean([m["monte_carlo_l2_error"] for m in levels.values()])),
        "gamma": ppo.gamma,
        "gae_lambda": ppo.gae_lambda,
        "policy": "stochastic",
        "levels": levels,
    }
