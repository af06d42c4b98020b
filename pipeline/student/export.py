"""The student's exported files: their names, the writer and the reader.

- `student.pt`: the weights and the configuration (the validated `student` params, the indices of the
  proprioceptive features the network reads, their count and the privileged observation's size);
- `student_script.pt`: TorchScript, runnable without this package: raw history (B, H, P) -> actions (B, 12);
- `normalization.json`: the input normalization and the history length.
"""

import json
import warnings
from pathlib import Path

import numpy as np
import torch

from pipeline.errors import MissingInputError
from pipeline.files import atomic_path, atomic_write_text
from pipeline.student.network import StudentNetwork
from pipeline.student.train import StudentDriver, StudentEnvPolicy

WEIGHTS_FILE = "student.pt"
SCRIPT_FILE = "student_script.pt"
NORMALIZATION_FILE = "normalization.json"
STUDENT_FILES = (WEIGHTS_FILE, SCRIPT_FILE, NORMALIZATION_FILE)


def export_student(network: StudentNetwork, history: int, input_dim: int, folder: Path, config: dict) -> None:
    """Weights with their configuration, and a TorchScript module that runs without this package."""
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_path(folder / WEIGHTS_FILE) as temporary:
        torch.save({"state_dict": network.state_dict(), "config": config}, temporary)
    with warnings.catch_warnings():  # the GRU's shape checks are traced as constants; the test checks batches
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        scripted = torch.jit.trace(network.eval(), torch.zeros(2, history, input_dim))
    with atomic_path(folder / SCRIPT_FILE) as temporary:
        scripted.save(str(temporary))
    stats = {"mean": network.mean.tolist(), "std": network.std.tolist(), "history_steps": history}
    atomic_write_text(folder / NORMALIZATION_FILE, json.dumps(stats) + "\n")


def load_student_policy(model_dir: Path, proprio_slice: slice) -> StudentEnvPolicy:
    """The exported student (TorchScript file + its feature list and history length) as an env policy."""
    model_dir = Path(model_dir)
    for name in (WEIGHTS_FILE, SCRIPT_FILE):
        if not (model_dir / name).is_file():
            raise MissingInputError(f"{model_dir / name}: student file missing (run `quadrl student` first)")
    config = torch.load(model_dir / WEIGHTS_FILE, map_location="cpu", weights_only=True)["config"]
    network = torch.jit.load(str(model_dir / SCRIPT_FILE), map_location="cpu")
    features = np.asarray(config["features"], dtype=np.intp)
    return StudentDriver(network, features, int(config["history_steps"]), proprio_slice).policy()
