"""The trained teacher as a plain function from raw observations to actions (and its critic)."""

from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize

from pipeline.errors import MissingInputError
from pipeline.files import sha256_of
from pipeline.teacher.checkpoints import MODEL_FILE, NORMALIZER_FILE
from pipeline.teacher.ppo import AdaptivePPO

class TeacherPolicy:
    """The teacher's network behind its saved observation normalization."""

    def __init__(self, model_dir: Path, deterministic: bool = True) -> None:
        model_dir = Path(model_dir)
        for name in (MODEL_FILE, NORMALIZER_FILE):
            if not (model_dir / name).is_file():
                raise MissingInputError(f"{model_dir / name}: teacher file missing (run `quadrl teacher` first)")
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


def teacher_model_hash(teacher_dir: Path) -> str:
    """Short hash of the teacher's model file (what its rollouts and students are tied to)."""
    return sha256_of(Path(teacher_dir) / MODEL_FILE)[:16]


class _ShapeOnlyEnv:
    """Just enough of a VecEnv for VecNormalize.load to check spaces."""

    def __init__(self, model: AdaptivePPO) -> None:
        self.observation_space = model.observation_space
        self.action_space = model.action_space
        self.num_envs = 1
        self.render_mode = None

    def get_attr(self, name, indices=None):
        return [None]
