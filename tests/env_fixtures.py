"""Small terrains and environment builders shared by the environment and reward tests.

Import the fixture into a test module (`from env_fixtures import terrains  # noqa: F401`); pytest then builds
it once per module.
"""

import numpy as np
import pytest

from pipeline.params import TerrainParams
from pipeline.params.env import EnvParams
from pipeline.terrain.store import TerrainSet, generate_terrain_set

SMALL_TERRAIN = TerrainParams(seed=3, eval_seed=4, length=8.0, width=3.0, resolution=0.1, spawn_pad=1.5)
"""8 m x 3 m levels: every level builds in milliseconds."""


@pytest.fixture(scope="module")
def terrains() -> TerrainSet:
    """The four small training levels, in memory."""
    return generate_terrain_set(SMALL_TERRAIN, "train")


def env_params(num_envs: int = 2, num_threads: int = 2, **sections) -> EnvParams:
    """EnvParams built by the constructor (so nested sections are validated), few robots."""
    return EnvParams(num_envs=num_envs, num_threads=num_threads, **sections)


def random_actions(seed: int, steps: int, num_envs: int, scale: float = 1.0) -> np.ndarray:
    """(steps, num_envs, 12) uniform actions in [-scale, scale], reproducible."""
    return np.random.default_rng(seed).uniform(-scale, scale, (steps, num_envs, 12))
