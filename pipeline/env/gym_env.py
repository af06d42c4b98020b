"""The same task as a plain single-robot `gymnasium.Env`, registered as `quadrl/Go2Terrain-v0`.

It is one copy of the batched core (N = 1), so under the same seed it gives exactly the observations and
rewards of robot 0 of `Go2VecEnv`.
"""

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from pipeline.env.core import LocomotionCore
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.env import EnvParams
from pipeline.terrain.store import TerrainSet, generate_terrain_set, load_terrains

from pipeline.env import ENV_ID  # noqa: F401  (registered there)


class Go2TerrainEnv(gymnasium.Env):
    """One Go2 on the curriculum terrains. Observation and action layout as in the batched env."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        params: EnvParams | None = None,
        terrains: TerrainSet | None = None,
        terrain_dir: str | Path | None = None,
        split: str = "train",
    ) -> None:
        """`terrains` or `terrain_dir` (the terrain stage's output); neither: the default terrains in memory."""
        params = (params or EnvParams()).model_copy(update={"num_envs": 1, "num_threads": 1})
        if terrains is None:
            terrains = load_terrains(terrain_dir, split) if terrain_dir else generate_terrain_set(Params().terrain, split)
        self.core = LocomotionCore(params, terrains, seed=0)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.core.layout.size,), np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (12,), np.float32)

    @property
    def layout(self):
        return self.core.layout

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.core.seed([seed])
        # An episode abandoned mid-way does not move the curriculum (as with Go2VecEnv.reset()).
        obs = self.core.reset()[0].copy()
        return obs, {"terrain_level": LEVEL_NAMES[self.core.model_levels[0]]}

    def step(self, action):
        result = self.core.step(np.asarray(action, dtype=np.float64)[None])
        terminated, truncated = bool(result.terminated[0]), bool(result.truncated[0])
        info: dict[str, Any] = {"terrain_level": LEVEL_NAMES[self.core.model_levels[0]]}
        info["terms"] = {name: float(value[0]) for name, value in result.terms.items()}
        if terminated or truncated:
            info["episode"] = self.core.finish_episodes(np.array([0]), result.terminated)[0]
        return result.obs[0].copy(), float(result.reward[0]), terminated, truncated, info
