"""The batched task as a stable-baselines3 `VecEnv`: auto-reset, terminal observations, seeding, attributes."""

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from pipeline.env.core import LocomotionCore
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams
from pipeline.terrain.store import TerrainSet


class RobotView:
    """Robot i of the batch, as the object `get_attr`, `set_attr` and `env_method` address.

    It has exactly the public members defined here (`ROBOT_ATTRIBUTES`, `ROBOT_METHODS`; `level` is the
    one attribute `set_attr` may write); any other name raises an AttributeError that lists them, so no
    call reaches the whole batch by accident.
    """

    def __init__(self, core: LocomotionCore, index: int) -> None:
        object.__setattr__(self, "_core", core)
        object.__setattr__(self, "_index", index)

    render_mode = None

    @property
    def level(self) -> str:
        """Name of the terrain level this robot walks on now. Setting it = `set_level`."""
        return LEVEL_NAMES[self._core.model_levels[self._index]]

    @level.setter
    def level(self, level: str) -> None:
        self.set_level(level)

    @property
    def level_distribution(self) -> np.ndarray:
        """Fraction of all robots on each level (the same for every robot)."""
        return self._core.curriculum.distribution()

    @property
    def episode_step(self) -> int:
        """Control steps of this robot's current episode."""
        return int(self._core.episode_step[self._index])

    @property
    def physics(self) -> dict[str, float]:
        """This robot's randomized physical parameters."""
        values = self._core.physics.as_array()[self._index]
        return dict(zip(("friction", "added_base_mass", "motor_strength"), values.tolist(), strict=True))

    @property
    def obs(self) -> np.ndarray:
        """This robot's latest observation, (D,) float32 (a copy)."""
        return self._core.obs[self._index].copy()

    def set_level(self, level: str) -> None:
        """Put this robot on `level` from its next episode on."""
        if level not in LEVEL_NAMES:
            raise ValueError(f"unknown level {level!r}; levels: {list(LEVEL_NAMES)}")
        self._core.curriculum.levels[self._index] = LEVEL_NAMES.index(level)

    def reset(self) -> np.ndarray:
        """Start a new episode for this robot only and return its observation (D,). As with
        `Go2VecEnv.reset()`, the abandoned episode does not move the curriculum."""
        return self._core.reset(np.array([self._index]))[self._index].copy()

    def __getattr__(self, name: str) -> Any:
        raise unknown_member(name, "attribute")

    def __setattr__(self, name: str, value: Any) -> None:
        if name not in ROBOT_SETTABLE:
            raise AttributeError(
                f"robot attribute {name!r} cannot be set; settable: {list(ROBOT_SETTABLE)} "
                f"(methods for env_method: {list(ROBOT_METHODS)})"
            )
        object.__setattr__(self, name, value)


_MEMBERS = {name: member for name, member in vars(RobotView).items() if not name.startswith("_")}
ROBOT_METHODS = tuple(name for name, member in _MEMBERS.items() if callable(member))
"""What `env_method` may call on robot i."""
ROBOT_ATTRIBUTES = tuple(name for name, member in _MEMBERS.items() if not callable(member))
"""What `get_attr` may read from robot i."""
ROBOT_SETTABLE = tuple(name for name, member in _MEMBERS.items() if isinstance(member, property) and member.fset)
"""What `set_attr` may write on robot i."""


def unknown_member(name: str, kind: str) -> AttributeError:
    """The error for a name robots do not have, listing what they have."""
    return AttributeError(
        f"Go2VecEnv robots have no {kind} {name!r}; attributes (get_attr): {list(ROBOT_ATTRIBUTES)}, "
        f"settable (set_attr): {list(ROBOT_SETTABLE)}, methods (env_method): {list(ROBOT_METHODS)}"
    )


class Go2VecEnv(VecEnv):
    """N Go2 robots on the curriculum terrains, one SB3 `VecEnv`. See `LocomotionCore` for the task."""

    def __init__(self, params: EnvParams, terrains: TerrainSet, seed: int = 0) -> None:
        self.core = LocomotionCore(params, terrains, seed=seed)
        self.views = [RobotView(self.core, i) for i in range(params.num_envs)]
        observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.core.layout.size,), np.float32)
        action_space = gymnasium.spaces.Box(-1.0, 1.0, (12,), np.float32)
        super().__init__(params.num_envs, observation_space, action_space)
        self._actions: np.ndarray | None = None

    @property
    def layout(self):
        """Named slices of the observation vector."""
        return self.core.layout

    def reset(self) -> VecEnvObs:
        if any(seed is not None for seed in self._seeds):
            base = [seed if seed is not None else int(np.random.randint(2**31)) for seed in self._seeds]
            self.core.seed(base)
        self._reset_seeds()
        self._reset_options()
        obs = self.core.reset().copy()
        self.reset_infos = [{"terrain_level": view.level} for view in self.views]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        result = self.core.step(self._actions)
        done = result.terminated | result.truncated
        distribution = self.core.curriculum.distribution()
        levels = self.core.model_levels
        infos: list[dict] = [
            {"terrain_level": LEVEL_NAMES[levels[i]], "level_distribution": distribution} for i in range(self.num_envs)
        ]
        obs = result.obs.copy()
        ended = np.flatnonzero(done)
        if ended.size:
            terminal = obs[ended].copy()
            episodes = self.core.finish_episodes(ended, result.terminated[ended])
            obs = self.core.reset(ended).copy()
            for k, i in enumerate(ended):
                infos[i]["terminal_observation"] = terminal[k]
                infos[i]["TimeLimit.truncated"] = bool(result.truncated[i])
                infos[i]["episode"] = episodes[k]
                if result.sim_failed[i]:
                    infos[i]["simulation_error"] = self.core.batch.error(int(i))
        return obs, result.reward.astype(np.float32), done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attribute `attr_name` of each robot in `indices` (one of ROBOT_ATTRIBUTES or ROBOT_METHODS)."""
        if attr_name not in ROBOT_ATTRIBUTES + ROBOT_METHODS:
            raise unknown_member(attr_name, "attribute")
        return [getattr(self.views[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set `attr_name` (one of ROBOT_SETTABLE) of each robot in `indices`."""
        for i in self._get_indices(indices):
            setattr(self.views[i], attr_name, value)

    def env_method(self, method_name: str, *args, indices: VecEnvIndices = None, **kwargs) -> list[Any]:
        """Call `method_name` (one of ROBOT_METHODS) on each robot in `indices`, in turn."""
        if method_name not in ROBOT_METHODS:
            raise unknown_member(method_name, "method")
        return [getattr(self.views[i], method_name)(*args, **kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
