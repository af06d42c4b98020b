"""Resumable training checkpoints, written atomically and tied to a configuration hash.

Layout of the checkpoint folder (declared `persist: true` in dvc.yaml so a killed run can resume):
  state.json              the latest complete checkpoint: config hash, timesteps, folder name
  step_<timesteps>/       model.zip, vecnormalize.pkl, log.csv (the training log up to that point)

A checkpoint folder is written under a temporary name and renamed when complete; state.json is replaced
atomically afterwards. A checkpoint whose hash differs from the current configuration is never resumed, and
neither is a finished training: `finish()` removes the checkpoints and marks the state finished, so a forced
or repeated run starts from scratch and only a run that was killed resumes.
"""

import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from pipeline.files import atomic_write_text
from pipeline.errors import PipelineError
from pipeline.loading import load_or_name

STATE_FILE = "state.json"
MODEL_FILE = "model.zip"
NORMALIZER_FILE = "vecnormalize.pkl"
LOG_FILE = "log.csv"
MANIFEST_FILE = "manifest.json"
"""Beside the final model (not in a checkpoint): what the training wrote about it, `observation_layout` among
others."""
T = TypeVar("T")


class CheckpointError(PipelineError, RuntimeError):
    """A checkpoint folder whose state file or checkpoint files cannot be read."""


@dataclass(frozen=True)
class Checkpoint:
    folder: Path
    timesteps: int
    state: dict

    @property
    def model(self) -> Path:
        return self.folder / MODEL_FILE

    @property
    def normalizer(self) -> Path:
        return self.folder / NORMALIZER_FILE

    @property
    def log(self) -> Path:
        return self.folder / LOG_FILE

    def load(self, path: Path, load: Callable[[Path], T]) -> T:
        """`load(path)` of one of this checkpoint's files; missing or damaged, a `CheckpointError` naming it
        and the checkpoint folder to delete (a resumed run would train on from a broken state)."""
        advice = f"delete {self.folder.parent} to train from scratch"
        if not path.is_file():
            raise CheckpointError(f"{path}: missing from the checkpoint {self.folder}; {advice}")
        return load_or_name(path, load, CheckpointError, advice, "damaged checkpoint file")


class CheckpointStore:
    """The checkpoints of one training configuration in `root`."""

    def __init__(self, root: Path, config_hash: str) -> None:
        self.root, self.config_hash = Path(root), config_hash

    def latest(self) -> Checkpoint | None:
        """The newest complete checkpoint of this configuration, or None (other configurations are ignored)."""
        path = self.root / STATE_FILE
        if path.exists() and not path.is_file():
            raise CheckpointError(f"{path}: not a file; delete {self.root} to train from scratch")
        if not path.is_file():
            return None
        try:
            state = json.loads(path.read_text())
            if state.get("finished") is True:
                return None
            folder, digest, timesteps = self.root / state["folder"], state["config_hash"], int(state["timesteps"])
        except (json.JSONDecodeError, KeyError, TypeError, ValueError, AttributeError, OSError) as error:
            # state.json is replaced atomically, so this is outside damage: refuse rather than train over it
            raise CheckpointError(
                f"{path}: unreadable checkpoint state ({type(error).__name__}: {error}); delete {self.root} "
                "to train from scratch"
            ) from None
        if digest != self.config_hash or not (folder / MODEL_FILE).is_file():
            return None
        return Checkpoint(folder, timesteps, state)

    def save(self, timesteps: int, write_files, extra: dict | None = None) -> Checkpoint:
        """Call `write_files(folder)` on a fresh temporary folder, then publish it as the latest checkpoint."""
        self.root.mkdir(parents=True, exist_ok=True)
        name = f"step_{timesteps:012d}"
        temporary = Path(tempfile.mkdtemp(dir=self.root, prefix=f".{name}."))
        try:
            write_files(temporary)
            final = self.root / name
            shutil.rmtree(final, ignore_errors=True)
            temporary.rename(final)
        finally:
            shutil.rmtree(temporary, ignore_errors=True)
        state = {"config_hash": self.config_hash, "timesteps": timesteps, "folder": name, **(extra or {})}
        atomic_write_text(self.root / STATE_FILE, json.dumps(state, indent=2) + "\n")
        self._remove_all_but(name)
        return Checkpoint(final, timesteps, state)

    def finish(self, timesteps: int) -> None:
        """The training finished: drop its checkpoints, so that no later run resumes it."""
        self.root.mkdir(parents=True, exist_ok=True)
        state = {"config_hash": self.config_hash, "timesteps": timesteps, "folder": None, "finished": True}
        atomic_write_text(self.root / STATE_FILE, json.dumps(state, indent=2) + "\n")
        self._remove_all_but(None)

    def _remove_all_but(self, keep: str | None) -> None:
        for child in self.root.iterdir():
            if child.is_dir() and child.name != keep:
                shutil.rmtree(child, ignore_errors=True)
