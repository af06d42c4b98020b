"""On-disk format of the terrain stage and its validating reader.

Layout of the output folder:
  terrain.json            metadata: schema version, seeds, grid, spawn point, level names, file hashes, params
  train/<level>.npy       float32 heights (rows along y, columns along x), metres
  eval/<level>.npy        the separately seeded evaluation set

The metadata file is written last, so an interrupted write leaves no readable terrain set.
"""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.files import atomic_path, atomic_write_text, sha256_of
from pipeline.params import LEVEL_NAMES, TerrainParams
from pipeline.terrain.generate import spawn_x
from pipeline.terrain.heightfield import Heightfield
from pipeline.errors import PipelineError

SCHEMA_VERSION = 1
METADATA_FILE = "terrain.json"
SPLITS = ("train", "eval")


class TerrainFileError(PipelineError, ValueError):
    """A terrain folder that is missing, corrupted, or does not match what the reader expects."""


@dataclass(frozen=True)
class TerrainSet:
    """The curriculum levels of one split, with where robots spawn on them."""

    levels: dict[str, Heightfield]
    spawn_x: float
    """x of the spawn point on every level, metres (y = 0; the pad is flat at height 0)."""
    metadata: dict


def save_terrains(folder: Path, params: TerrainParams, splits: dict[str, dict[str, Heightfield]]) -> dict:
    """Write every split's levels and then the metadata; return the metadata."""
    files: dict[str, dict[str, dict[str, str]]] = {}
    for split, levels in splits.items():
        files[split] = {}
        for name, field in levels.items():
            relative = f"{split}/{name}.npy"
            with atomic_path(folder / relative) as temporary:
                np.save(temporary, field.heights, allow_pickle=False)
            files[split][name] = {"file": relative, "sha256": sha256_of(folder / relative)}
    shape = next(iter(next(iter(splits.values())).values())).heights.shape
    metadata = {
        "schema_version": SCHEMA_VERSION,
        "levels": list(LEVEL_NAMES),
        "seeds": {"train": params.seed, "eval": params.eval_seed},
        "resolution": params.resolution,
        "length": params.length,
        "width": params.width,
        "shape": list(shape),
        "spawn": {"x": spawn_x(params), "y": 0.0, "z": 0.0},
        "files": files,
        "params": params.model_dump(mode="json"),
    }
    atomic_write_text(folder / METADATA_FILE, json.dumps(metadata, indent=2) + "\n")
    return metadata


def read_metadata(folder: Path) -> dict:
    """The validated metadata of a terrain folder."""
    path = Path(folder) / METADATA_FILE
    if not path.is_file():
        raise TerrainFileError(f"{path}: terrain metadata not found (run `quadrl terrain` first)")
    try:
        metadata = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise TerrainFileError(f"{path}: not valid JSON ({error})") from None
    version = metadata.get("schema_version")
    if version != SCHEMA_VERSION:
        raise TerrainFileError(f"{path}: schema_version {version!r}, this code reads version {SCHEMA_VERSION}")
    if metadata.get("levels") != list(LEVEL_NAMES):
        raise TerrainFileError(f"{path}: levels {metadata.get('levels')!r}, expected {list(LEVEL_NAMES)}")
    return metadata


def load_terrains(folder: Path | str, split: str = "train") -> TerrainSet:
    """Read one split, checking every file's hash and shape against the metadata."""
    folder = Path(folder)
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    metadata = read_metadata(folder)
    levels = {}
    for name in LEVEL_NAMES:
        entry = metadata["files"][split][name]
        path = folder / entry["file"]
        if not path.is_file():
            raise TerrainFileError(f"{path}: heightfield of level {name!r} ({split}) is missing")
        if sha256_of(path) != entry["sha256"]:
            raise TerrainFileError(f"{path}: contents do not match the hash in {METADATA_FILE} (corrupted or edited)")
        heights = np.load(path, allow_pickle=False)
        if list(heights.shape) != metadata["shape"]:
            raise TerrainFileError(f"{path}: shape {list(heights.shape)}, metadata says {metadata['shape']}")
        levels[name] = Heightfield(heights, metadata["resolution"])
    return TerrainSet(levels=levels, spawn_x=metadata["spawn"]["x"], metadata=metadata)


def generate_terrain_set(params: TerrainParams, split: str = "train") -> TerrainSet:
    """The split's levels generated in memory, as `load_terrains` would read them after `quadrl terrain`."""
    from pipeline.terrain.generate import generate_terrains

    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    seed = params.seed if split == "train" else params.eval_seed
    return TerrainSet(levels=generate_terrains(params, seed), spawn_x=spawn_x(params), metadata={"seed": seed})
