"""One episode per robot on a pinned level: run a policy and collect the episode summaries."""

from collections.abc import Callable

import numpy as np

from pipeline.env.vec_env import Go2VecEnv
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import CurriculumParams, EnvParams
from pipeline.terrain.store import TerrainSet

Policy = Callable[[np.ndarray], np.ndarray]
"""(N, D) raw observations -> (N, 12) actions. A stateful policy may also have `reset(ids)`, called with the
robots whose episodes just ended."""


def pinned_env_params(env: EnvParams, level: str, num_envs: int) -> EnvParams:
    """`env` with every robot fixed on `level` (validated: bad level names raise)."""
    curriculum = CurriculumParams.model_validate({**env.curriculum.model_dump(), "mode": "fixed", "level": level})
    return env.model_copy(update={"curriculum": curriculum, "num_envs": num_envs})


def run_episodes(
    policy: Policy, env_params: EnvParams, terrains: TerrainSet, level: str, episodes: int, seed: int
) -> list[dict]:
    """Exactly one full episode (up to the time limit) for each of `episodes` robots on `level`."""
    env = Go2VecEnv(pinned_env_params(env_params, level, episodes), terrains, seed=seed)
    env.seed(seed)
    obs = env.reset()
    summaries: list[dict | None] = [None] * episodes
    reset = getattr(policy, "reset", None)  # stateful policies (the student's history) forget ended episodes
    while any(summary is None for summary in summaries):
        obs, _, done, infos = env.step(policy(obs))
        if reset is not None:
            reset(np.flatnonzero(done))
        for i in np.flatnonzero(done):
            if summaries[i] is None:
                summaries[i] = infos[i]["episode"]
    return summaries  # type: ignore[return-value]


def summarize(episodes: list[dict]) -> dict[str, float | list[float]]:
    """Means over episodes of what the bars and reports use."""
    return {
        "episodes": len(episodes),
        "forward_velocity": float(np.mean([e["forward_velocity"] for e in episodes])),
        "distance": float(np.mean([e["distance"] for e in episodes])),
        "fall_rate": float(np.mean([e["fell"] for e in episodes])),
        "success_rate": float(np.mean([not e["fell"] for e in episodes])),
        "episode_length": float(np.mean([e["l"] for e in episodes])),
        "contact_fraction": np.mean([e["contact_fraction"] for e in episodes], axis=0).round(4).tolist(),
        "mean_squared_torque": float(np.mean([e["mean_squared_torque"] for e in episodes])),
    }


def evaluate_levels(
    policy: Policy, env_params: EnvParams, terrains: TerrainSet, episodes: int, seed: int
) -> dict[str, dict]:
    """`summarize(run_episodes(...))` on every level, in curriculum order (level k: seed + k)."""
    return {
        level: summarize(run_episodes(policy, env_params, terrains, level, episodes, seed + index))
        for index, level in enumerate(LEVEL_NAMES)
    }
