"""The trained teacher as a plain function from raw observations to actions (and its critic)."""

from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize

from pipeline.env.observations import ObservationLayout
from pipeline.errors import MissingInputError, PipelineError
from pipeline.files import sha256_of
from pipeline.loading import load_or_name, read_json_object
from pipeline.teacher.checkpoints import MANIFEST_FILE, MODEL_FILE, NORMALIZER_FILE
from pipeline.teacher.ppo import AdaptivePPO

ADVICE = "rerun `quadrl teacher` (the stage that writes it)"


class TeacherFileError(PipelineError, ValueError):
    """A teacher file that is damaged, or a teacher trained for another observation layout."""


class TeacherPolicy:
    """The teacher's network behind its saved observation normalization.

    With `layout`, the teacher must have been trained for it: its manifest's `observation_layout` and its
    network's input width are compared with `layout` and a difference is refused, naming the fields."""

    def __init__(self, model_dir: Path, deterministic: bool = True, layout: ObservationLayout | None = None) -> None:
        model_dir = Path(model_dir)
        for name in (MODEL_FILE, NORMALIZER_FILE) + ((MANIFEST_FILE,) if layout is not None else ()):
            if not (model_dir / name).is_file():
                raise MissingInputError(f"{model_dir / name}: teacher file missing (run `quadrl teacher` first)")
        if layout is not None:
            check_layout(model_dir / MANIFEST_FILE, layout)
        self.model = load_or_name(model_dir / MODEL_FILE, _load_model, TeacherFileError, ADVICE)
        if layout is not None:
            check_input_width(model_dir / MODEL_FILE, self.model, layout)
        self.normalizer = load_or_name(model_dir / NORMALIZER_FILE,
                                       lambda path: VecNormalize.load(str(path), _ShapeOnlyEnv(self.model)),
                                       TeacherFileError, ADVICE)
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


def _load_model(path: Path) -> AdaptivePPO:
    return AdaptivePPO.load(path, device="cpu")


def layout_difference(trained: list[dict], expected: list[dict]) -> str:
    """What differs between two layouts (`ObservationLayout.as_dict()`): fields only in one, other sizes, order."""
    sizes = {entry["key"]: entry["size"] for entry in trained}
    wanted = {entry["key"]: entry["size"] for entry in expected}
    parts = []
    if only := [key for key in sizes if key not in wanted]:
        parts.append(f"fields only the teacher reads {only}")
    if only := [key for key in wanted if key not in sizes]:
        parts.append(f"fields only this configuration has {only}")
    if other := [f"{key} ({sizes[key]} in the teacher, {wanted[key]} here)" for key in sizes
                 if key in wanted and sizes[key] != wanted[key]]:
        parts.append(f"other sizes: {', '.join(other)}")
    if not parts and trained != expected:
        parts.append("the same fields in another order or with other units")
    return "; ".join(parts)


def check_layout(manifest_path: Path, layout: ObservationLayout) -> None:
    """The teacher's manifest records the observation layout `layout` describes, or `TeacherFileError` says
    what differs."""
    manifest = read_json_object(manifest_path, TeacherFileError, ADVICE, required=("observation_layout",))
    trained = manifest["observation_layout"]
    if not isinstance(trained, list) or not all(isinstance(e, dict) and {"key", "size"} <= set(e) for e in trained):
        raise TeacherFileError(f"{manifest_path}: observation_layout is not a list of fields with key and size; "
                               f"{ADVICE}")
    if trained != layout.as_dict():
        raise TeacherFileError(
            f"{manifest_path}: the teacher was trained with another observation layout "
            f"({layout_difference(trained, layout.as_dict())}); retrain it with these settings (`quadrl "
            "teacher`) or use the `env.observation` params it was trained with"
        )


def check_input_width(model_path: Path, model: AdaptivePPO, layout: ObservationLayout) -> None:
    """The network reads as many values as `layout` lays out, or `TeacherFileError` gives both widths."""
    shape = tuple(model.observation_space.shape)
    if shape != (layout.size,):
        raise TeacherFileError(
            f"{model_path}: the network reads observations of shape {shape}, this configuration's layout has "
            f"{layout.size} values (a model.zip of another teacher?); {ADVICE}"
        )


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
