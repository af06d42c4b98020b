"""Teacher rollouts on disk: one documented format, a manifest, and a validating reader.

Layout of a rollouts folder:
  manifest.json     schema version, array shapes/dtypes/hashes, observation layout, params and teacher hashes
  <name>.npy        one array per field, time-major (T, R, ...): T control steps of R robot streams

Fields: proprio (T, R, P) float32 as the robot's sensors give it (with noise), command (T, R, C) float32 the
yaw-rate command the robot was given, privileged (T, R, Q) float32,
action (T, R, 12) float32 the teacher's action (the label), reward (T, R) float32, done / terminated
(T, R) bool (the episode ended after this step), level (R,) int8 (one level per stream), episode (T, R)
int32 (ids unique within the dataset).
"""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.files import atomic_path, atomic_write_text, sha256_of
from pipeline.errors import PipelineError
from pipeline.loading import load_or_name, read_json_object, require_keys

SCHEMA_VERSION = 2
"""2: adds `command` (the yaw-rate command group); `proprio` holds no absolute yaw any more."""
MANIFEST_FILE = "manifest.json"
REQUIRED_KEYS = ("arrays", "teacher_model_hash")
"""What every manifest holds beside its schema version (the student checks the teacher hash)."""
ADVICE = "rerun `quadrl rollouts` (the stage that writes it)"
FIELDS = {
    "proprio": np.float32,
    "command": np.float32,
    "privileged": np.float32,
    "action": np.float32,
    "reward": np.float32,
    "done": np.bool_,
    "terminated": np.bool_,
    "level": np.int8,
    "episode": np.int32,
}


class DatasetError(PipelineError, ValueError):
    """A rollouts folder that is missing, truncated, corrupted or does not match what the reader expects."""


@dataclass
class Rollouts:
    """Robot streams of (proprio, command, privileged, teacher action, ...), time-major."""

    proprio: np.ndarray
    command: np.ndarray
    privileged: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    terminated: np.ndarray
    level: np.ndarray
    episode: np.ndarray

    def __post_init__(self) -> None:
        steps, robots = self.reward.shape
        for name in FIELDS:
            array = getattr(self, name)
            expected = (robots,) if name == "level" else (steps, robots)
            if array.shape[: len(expected)] != expected:
                raise DatasetError(f"field {name!r} has shape {array.shape}, expected to start with {expected}")

    @property
    def num_samples(self) -> int:
        return self.reward.size

    @staticmethod
    def concatenate(parts: list["Rollouts"]) -> "Rollouts":
        """Streams side by side (all parts must have the same number of steps) with episode ids kept unique."""
        offset, episodes = 0, []
        for part in parts:
            episodes.append(part.episode + offset)
            offset += int(part.episode.max()) + 1
        merged = {name: np.concatenate([getattr(p, name) for p in parts], axis=0 if name == "level" else 1)
                  for name in FIELDS if name != "episode"}
        return Rollouts(**merged, episode=np.concatenate(episodes, axis=1))


def save_rollouts(folder: Path, rollouts: Rollouts, metadata: dict) -> dict:
    """Write every field, then the manifest (so an interrupted write has no manifest). `metadata` must hold
    `teacher_model_hash`, which every reader checks."""
    folder = Path(folder)
    if "teacher_model_hash" not in metadata:
        raise ValueError("rollouts metadata needs the teacher_model_hash of the teacher that recorded them")
    arrays = {}
    for name, dtype in FIELDS.items():
        array = np.ascontiguousarray(getattr(rollouts, name), dtype=dtype)
        with atomic_path(folder / f"{name}.npy") as temporary:
            np.save(temporary, array, allow_pickle=False)
        arrays[name] = {"file": f"{name}.npy", "shape": list(array.shape), "dtype": str(array.dtype),
                        "sha256": sha256_of(folder / f"{name}.npy")}
    manifest = {"schema_version": SCHEMA_VERSION, "arrays": arrays, **metadata}
    atomic_write_text(folder / MANIFEST_FILE, json.dumps(manifest, indent=2) + "\n")
    return manifest


def read_manifest(folder: Path) -> dict:
    """The manifest of a rollouts folder, with what the readers use of it: the arrays' entries and the hash of
    the teacher that recorded them (`teacher_model_hash`)."""
    path = Path(folder) / MANIFEST_FILE
    if not path.is_file():
        raise DatasetError(f"{path}: rollouts manifest not found (run `quadrl rollouts` first)")
    manifest = read_json_object(path, DatasetError, ADVICE)
    if manifest.get("schema_version") != SCHEMA_VERSION:
        raise DatasetError(
            f"{path}: schema_version {manifest.get('schema_version')!r}, this code reads version {SCHEMA_VERSION}"
        )
    require_keys(manifest, REQUIRED_KEYS, path, DatasetError, ADVICE)
    arrays = manifest["arrays"]
    if not isinstance(arrays, dict):
        raise DatasetError(f"{path}: arrays is {type(arrays).__name__}, expected an object of fields; {ADVICE}")
    for name, entry in arrays.items():
        if not (isinstance(entry, dict) and {"shape", "dtype", "sha256"} <= set(entry)):
            raise DatasetError(f"{path}: arrays.{name} {entry!r}, expected an object with shape, dtype and sha256; "
                               f"{ADVICE}")
    return manifest


def load_rollouts(folder: Path, expected_layout: list[dict] | None = None) -> tuple[Rollouts, dict]:
    """Read and check a rollouts folder: manifest, every file's size, shape, dtype and hash, the layout."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    if expected_layout is not None and manifest.get("observation_layout") != expected_layout:
        raise DatasetError(
            f"{folder / MANIFEST_FILE}: observation layout differs from this configuration's "
            "(the rollouts were collected with other observation settings; rerun `quadrl rollouts`)"
        )
    arrays = {}
    for name in FIELDS:
        entry = manifest["arrays"].get(name)
        path = folder / f"{name}.npy"
        if entry is None or not path.is_file():
            raise DatasetError(f"{path}: field {name!r} is missing")
        array = load_or_name(path, lambda p: np.load(p, allow_pickle=False), DatasetError, ADVICE,
                             "unreadable or truncated")
        if list(array.shape) != entry["shape"] or str(array.dtype) != entry["dtype"]:
            raise DatasetError(
                f"{path}: shape {list(array.shape)} {array.dtype}, manifest says {entry['shape']} {entry['dtype']}"
            )
        if sha256_of(path) != entry["sha256"]:
            raise DatasetError(f"{path}: contents do not match the hash in {MANIFEST_FILE} (corrupted)")
        arrays[name] = array
    return Rollouts(**arrays), manifest
