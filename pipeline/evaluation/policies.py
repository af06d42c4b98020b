"""Trained policies as plain functions from raw observations to actions."""

from collections.abc import Callable
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecNormalize

from pipeline.teacher.checkpoints import MODEL_FILE, NORMALIZER_FILE
from pipeline.teacher.ppo import AdaptivePPO

Policy = Callable[[np.ndarray], np.ndarray]
"""(N, D) raw observations -> (N, 12) actions."""


class TeacherPolicy:
    """The teacher's network behind its saved observation normalization."""

    def __init__(self, model_dir: Path, deterministic: bool = True) -> None:
        model_dir = Path(model_dir)
        for name in (MODEL_FILE, NORMALIZER_FILE):
            if not (model_dir / name).is_file():
                raise FileNotFoundError(f"{model_dir / name}: teacher file missing (run `quadrl teacher` first)")
        self.model = AdaptivePPO.load(model_dir / MODEL_FILE, device="cpu")
        self.normalizer = VecNormalize.load(str(model_dir / NORMALIZER_FILE), _ShapeOnlyEnv(self.model))
        self.normalizer.training = False
        self.deterministic = deterministic

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return self.normalizer.normalize_obs(obs)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        actions, _ = self.model.predict(self.normalize(obs), deterministic=self.deterministic)
        return actions


class _ShapeOnlyEnv:
    """Just enough of a VecEnv for VecNormalize.load to check spaces."""

    def __init__(self, model: AdaptivePPO) -> None:
        self.observation_space = model.observation_space
        self.action_space = model.action_space
        self.num_envs = 1
        self.render_mode = None

    def get_attr(self, name, indices=None):
        return [None]
