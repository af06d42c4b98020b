"""Trained policies as plain functions from raw observations to actions."""

from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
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

    def value(self, obs: np.ndarray) -> np.ndarray:
        """(N,) the critic's estimate, in the scaled-reward units it was trained on."""
        with torch.no_grad():
            tensor = torch.as_tensor(self.normalize(np.asarray(obs, dtype=np.float32)), dtype=torch.float32)
            return self.model.policy.predict_values(tensor).numpy()[:, 0]

    def scale_reward(self, reward: np.ndarray) -> np.ndarray:
        """Rewards as the critic saw them in training (divided by the running return std, clipped)."""
        return np.asarray(self.normalizer.normalize_reward(np.asarray(reward, dtype=np.float64)))


def load_student_policy(model_dir: Path, proprio_slice: slice) -> "StudentEnvPolicy":
    """The exported student (TorchScript file + its feature list and history length) as an env policy."""
    from pipeline.student.train import StudentDriver

    model_dir = Path(model_dir)
    for name in ("student.pt", "student_script.pt"):
        if not (model_dir / name).is_file():
            raise FileNotFoundError(f"{model_dir / name}: student file missing (run `quadrl student` first)")
    config = torch.load(model_dir / "student.pt", map_location="cpu", weights_only=True)["config"]
    network = torch.jit.load(str(model_dir / "student_script.pt"), map_location="cpu")
    features = np.asarray(config["features"], dtype=np.intp)
    return StudentDriver(network, features, int(config["history_steps"]), proprio_slice).policy()


class _ShapeOnlyEnv:
    """Just enough of a VecEnv for VecNormalize.load to check spaces."""

    def __init__(self, model: AdaptivePPO) -> None:
        self.observation_space = model.observation_space
        self.action_space = model.action_space
        self.num_envs = 1
        self.render_mode = None

    def get_attr(self, name, indices=None):
        return [None]
