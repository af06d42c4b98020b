"""On-disk format of the terrain stage and its validating reader.

Layout of the output folder:
  terrain.json            metadata: schema version, seeds, grid, spawn point, level names, file hashes, params
  train/<level>.npy       float32 heights (rows along y, columns along x), metres
  eval/<level>.npy        the separately seeded evaluation set

The metadata file is written last, so an interrupted write leaves no readable terrain set.
"""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.files import atomic_path, atomic_write_text, sha256_of
from pipeline.loading import load_or_name, read_json_object, require_keys
from pipeline.params import LEVEL_NAMES, TerrainParams
from pipeline.terrain.generate import spawn_x
from pipeline.terrain.heightfield import Heightfield
from pipeline.errors import PipelineError

SCHEMA_VERSION = 1
METADATA_FILE = "terrain.json"
SPLITS = ("train", "eval")
ADVICE = "rerun `quadrl terrain` (the stage that writes it)"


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
    metadata = read_json_object(path, TerrainFileError, ADVICE)
    version = metadata.get("schema_version")
    if version != SCHEMA_VERSION:
        raise TerrainFileError(f"{path}: schema_version {version!r}, this code reads version {SCHEMA_VERSION}")
    if metadata.get("levels") != list(LEVEL_NAMES):
        raise TerrainFileError(f"{path}: levels {metadata.get('levels')!r}, expected {list(LEVEL_NAMES)}")
    _check_fields(path, metadata)
    return metadata


def _check_fields(path: Path, metadata: dict) -> None:
    """What the reader uses of the metadata: the grid spacing, the shape, the spawn point and every level's
    file entry."""
    require_keys(metadata, ("files", "resolution", "shape", "spawn"), path, TerrainFileError, ADVICE)
    resolution, shape, spawn = metadata["resolution"], metadata["shape"], metadata["spawn"]
    problems = []
    if not _is_number(resolution) or not resolution > 0:
        problems.append(f"resolution {resolution!r}, expected a positive grid spacing in metres")
    if not (isinstance(shape, list) and len(shape) == 2 and all(isinstance(n, int) and n >= 2 for n in shape)):
        problems.append(f"shape {shape!r}, expected [rows, columns] of at least 2 each")
    if not (isinstance(spawn, dict) and _is_number(spawn.get("x"))):
        problems.append(f"spawn {spawn!r}, expected an object with a number x")
    for split in SPLITS:
        for name in LEVEL_NAMES:
            entry = _lookup(metadata, "files", split, name)
            if not (isinstance(entry, dict) and all(isinstance(entry.get(key), str) for key in ("file", "sha256"))):
                problems.append(f"files.{split}.{name} {entry!r}, expected an object with file and sha256")
    if problems:
        raise TerrainFileError(f"{path}: {'; '.join(problems)}; {ADVICE}")


def _lookup(content, *keys):
    """`content[k1][k2]...`, or None where a level is missing or not an object."""
    for key in keys:
        content = content.get(key) if isinstance(content, dict) else None
    return content


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _read_heights(path: Path, resolution: float) -> Heightfield:
    return Heightfield(np.load(path, allow_pickle=False), resolution)


def load_terrains(folder: Path | str, split: str = "train") -> TerrainSet:
    """Read one split, checking every file's hash, contents and shape against the metadata."""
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
        field = load_or_name(path, lambda p: _read_heights(p, metadata["resolution"]), TerrainFileError, ADVICE,
                             "not a heightfield of finite numbers")
        if list(field.heights.shape) != metadata["shape"]:
            raise TerrainFileError(f"{path}: shape {list(field.heights.shape)}, metadata says {metadata['shape']}")
        levels[name] = field
    return TerrainSet(levels=levels, spawn_x=metadata["spawn"]["x"], metadata=metadata)


def generate_terrain_set(params: TerrainParams, split: str = "train") -> TerrainSet:
    """The split's levels generated in memory, as `load_terrains` would read them after `quadrl terrain`."""
    from pipeline.terrain.generate import generate_split

    levels = generate_split(params, split)
    seed = params.seed if split == "train" else params.eval_seed
    return TerrainSet(levels=levels, spawn_x=spawn_x(params), metadata={"seed": seed})
