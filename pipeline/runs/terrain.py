"""The work of the `terrain` stage: generate both splits, store them, draw previews, record meshes."""

from dataclasses import dataclass
from pathlib import Path

from pipeline.files import ensure_writable
from pipeline.params import TerrainParams
from pipeline.terrain.generate import generate_split
from pipeline.terrain.preview import save_level_preview
from pipeline.terrain.store import save_terrains
from pipeline.viz.terrains import record_terrains


@dataclass(frozen=True)
class TerrainOutputs:
    """Where the terrain stage writes."""

    data_dir: Path
    """Heightfield arrays and metadata (read by later stages)."""
    preview_dir: Path
    """One PNG per level of the training split."""
    recording: Path
    """Rerun recording of every level of both splits as meshes."""


def run(params: TerrainParams, outputs: TerrainOutputs) -> dict:
    """Generate, store, preview and record the curriculum; return the stored metadata."""
    ensure_writable(files=(outputs.recording,), folders=(outputs.data_dir, outputs.preview_dir))
    splits = {split: generate_split(params, split) for split in ("train", "eval")}
    metadata = save_terrains(outputs.data_dir, params, splits)
    for name, field in splits["train"].items():
        save_level_preview(outputs.preview_dir / f"{name}.png", name, field, getattr(params.training_levels(), name))
    record_terrains(outputs.recording, splits, recording_id=f"terrain-seed{params.seed}-eval{params.eval_seed}",
                    title=f"terrains: training (seed {params.seed}) and evaluation (seed {params.eval_seed})")
    return metadata
