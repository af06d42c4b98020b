"""Metrics of evaluation episodes: per episode from a trace, then per level over episodes (on top of
`pipeline.evaluation.episodes.summarize`, the per-level summary every stage shares).

Energy: mechanical power is sum_j |tau_j * qdot_j| (W); the cost of transport of a level is the total
mechanical work divided by the sum over its episodes of (mass x g x forward distance), with each episode's
mass including the base mass its domain randomization added, so that episodes which barely moved do not
dominate. The value error compares the critic's estimate at every visited state with
the discounted return observed after it, in the critic's own units (rewards scaled as during training),
bootstrapped with the critic's estimate where the time limit cut an episode off (0 after a fall):
`value_l2_error` is the mean squared error (PPO's value loss), `value_rmse` its square root. The policy is
the deterministic one the evaluation runs, while the critic learned the returns of the stochastic policy.
"""

from collections.abc import Callable

import numpy as np

from pipeline.evaluation.episodes import summarize
from pipeline.evaluation.trace import EpisodeTrace

GRAVITY = 9.81
"""m/s^2."""
MIN_DISTANCE_FOR_COT = 0.5
"""A level whose robots moved less than this in total (m) has no cost of transport (None)."""


def discounted_returns(rewards: np.ndarray, gamma: float, bootstrap: float = 0.0) -> np.ndarray:
    """G_t = r_t + gamma r_{t+1} + ... + gamma^(T-t) bootstrap, for every t of one episode."""
    returns = np.empty(len(rewards))
    running = bootstrap
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running
        returns[t] = running
    return returns


def mechanical_power(trace: EpisodeTrace) -> np.ndarray:
    """(T,) sum over joints of |torque x joint velocity|, W."""
    return np.abs(trace.joint_torque * trace.joint_velocity).sum(axis=1)


def episode_metrics(trace: EpisodeTrace) -> dict:
    """What one episode did (means over its steps; distance from the environment's summary), under the keys
    of the environment's episode summary where it has them (`l`: control steps), as `summarize` reads them."""
    return {
        "fell": trace.fell,
        "l": trace.steps,
        "distance": float(trace.summary["distance"]),
        "forward_velocity": float(trace.forward_velocity.mean()),
        "reward_per_step": float(trace.reward.mean()),
        "reward_terms": dict(zip(trace.term_names, trace.terms.mean(axis=0).tolist(), strict=True)),
        "mean_squared_torque": float(np.mean(trace.joint_torque**2)),
        "mechanical_work": float(mechanical_power(trace).sum() * trace.control_dt),
        "contact_fraction": trace.foot_contact.mean(axis=0).tolist(),
    }


def value_errors(
    traces: list[EpisodeTrace], gamma: float, scale_reward: Callable[[np.ndarray], np.ndarray]
) -> dict[str, float]:
    """Mean squared error and explained variance of the critic against observed discounted returns."""
    predicted, observed = [], []
    for trace in traces:
        if trace.value is None:
            raise ValueError("value_errors needs traces collected with a value function")
        predicted.append(trace.value)
        observed.append(discounted_returns(scale_reward(trace.reward), gamma, trace.bootstrap_value))
    predicted, observed = np.concatenate(predicted), np.concatenate(observed)
    error = float(np.mean((predicted - observed) ** 2))
    variance = float(np.var(observed))
    return {
        "value_l2_error": error,
        "value_rmse": float(np.sqrt(error)),
        "value_explained_variance": 1.0 - error / variance if variance > 0 else None,
        "mean_observed_return": float(observed.mean()),
    }


def level_metrics(traces: list[EpisodeTrace], mass: float) -> dict:
    """Means over the episodes of one policy on one level: `summarize` of their `episode_metrics` (episode
    length in seconds here) and what only traces give: reward per step and per term, mechanical power and
    cost of transport. `mass` is the robot's nominal mass, kg."""
    if not traces:
        raise ValueError("level_metrics needs at least one episode")
    episodes = [episode_metrics(trace) for trace in traces]
    summary = summarize(episodes)
    control_dt, term_names = traces[0].control_dt, traces[0].term_names
    distances = np.array([max(e["distance"], 0.0) for e in episodes])
    masses = mass + np.array([float(trace.added_mass[0]) if len(trace.added_mass) else 0.0 for trace in traces])
    total_work = sum(e["mechanical_work"] for e in episodes)
    weight_distance = float(np.sum(masses * GRAVITY * distances))
    cost_of_transport = total_work / weight_distance if distances.sum() >= MIN_DISTANCE_FOR_COT else None
    return {
        "episodes": summary["episodes"],
        "success_rate": summary["success_rate"],
        "fall_rate": summary["fall_rate"],
        "forward_velocity": summary["forward_velocity"],
        "distance": summary["distance"],
        "episode_length_s": summary["episode_length"] * control_dt,
        "reward_per_step": float(np.mean([e["reward_per_step"] for e in episodes])),
        "reward_terms": {name: float(np.mean([e["reward_terms"][name] for e in episodes])) for name in term_names},
        "mean_squared_torque": summary["mean_squared_torque"],
        "mechanical_power": total_work / sum(e["l"] * control_dt for e in episodes),
        "cost_of_transport": cost_of_transport,
        "contact_fraction": summary["contact_fraction"],
    }
