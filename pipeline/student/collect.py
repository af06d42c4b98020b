"""Driving robots on a pinned level and recording what the student needs: teacher rollouts and DAgger data."""

from collections.abc import Callable, Mapping

import numpy as np

from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import pinned_env_params
from pipeline.evaluation.episodes import Policy
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams
from pipeline.seeds import derive
from pipeline.student.dataset import Rollouts
from pipeline.terrain.store import TerrainSet

Driver = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(full observations (N, D), done flags of the previous step (N,)) -> actions (N, 12)."""
RECORDED_GROUPS = ("proprio", "command", "privileged")
"""The observation groups stored per step, each under its own name."""


def collect(
    env_params: EnvParams, terrains: TerrainSet, level: str, num_envs: int, steps: int, seed: int,
    teacher: Policy, driver: Driver | None = None,
) -> Rollouts:
    """`steps` control steps of `num_envs` robots on `level`, labelled with the teacher's actions.

    The teacher drives when `driver` is None (behaviour-cloning data); otherwise `driver` (the student)
    drives and the teacher only labels the states it visits (DAgger data).
    """
    env = Go2VecEnv(pinned_env_params(env_params, level, num_envs), terrains, seed=seed)
    layout = env.layout
    slices = {group: layout.group_slice(group) for group in RECORDED_GROUPS}
    env.seed(seed)
    obs = env.reset()
    shape = (steps, num_envs)
    record = {
        **{group: np.empty(shape + (part.stop - part.start,), np.float32) for group, part in slices.items()},
        "action": np.empty(shape + (12,), np.float32),
        "reward": np.empty(shape, np.float32),
        "done": np.empty(shape, bool),
        "terminated": np.empty(shape, bool),
        "episode": np.empty(shape, np.int32),
    }
    episode = np.arange(num_envs, dtype=np.int32)
    next_episode = num_envs
    done = np.ones(num_envs, dtype=bool)
    for t in range(steps):
        label = np.clip(teacher(obs), -1.0, 1.0)
        action = label if driver is None else driver(obs, done)
        for group, part in slices.items():
            record[group][t] = obs[:, part]
        record["action"][t], record["episode"][t] = label, episode
        obs, reward, done, infos = env.step(action)
        record["reward"][t], record["done"][t] = reward, done
        record["terminated"][t] = done & ~np.array([info.get("TimeLimit.truncated", False) for info in infos])
        ended = np.flatnonzero(done)
        episode[ended] = next_episode + np.arange(len(ended))
        next_episode += len(ended)
    return Rollouts(**record, level=np.full(num_envs, LEVEL_NAMES.index(level), np.int8))


def collect_all_levels(
    env_params: EnvParams, terrains: TerrainSet, robots: Mapping[str, int], steps: int, seed: int,
    teacher: Policy, driver_factory: Callable[[], Driver] | None = None,
) -> Rollouts:
    """`collect` on every level with `robots[level]` robots (see `robots_per_level`), streams side by side."""
    parts = []
    for index, level in enumerate(LEVEL_NAMES):
        driver = driver_factory() if driver_factory is not None else None
        parts.append(collect(env_params, terrains, level, robots[level], steps, derive(seed, "collection.level", index), teacher, driver))
    return Rollouts.concatenate(parts)


def robots_per_level(num_envs: int, weights: Mapping[str, float]) -> dict[str, int]:
    """`num_envs` x each level's weight (1 where none is given), at least one robot."""
    return {level: max(1, round(num_envs * weights.get(level, 1.0))) for level in LEVEL_NAMES}
