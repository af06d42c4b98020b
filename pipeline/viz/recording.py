"""Rerun recordings: opening a file-backed stream and logging terrains."""

from pathlib import Path

import rerun as rr

from pipeline.terrain.heightfield import Heightfield
from pipeline.viz.meshes import heightfield_mesh

APPLICATION_ID = "quadrl"


def open_recording(path: Path, recording_id: str) -> rr.RecordingStream:
    """A recording stream that writes to `path` (the caller flushes; the file is complete after `flush`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    recording = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=False)
    recording.save(str(path))
    return recording


def log_terrain(recording: rr.RecordingStream, entity: str, field: Heightfield, offset_y: float = 0.0) -> None:
    """Log a heightfield as a static mesh at `entity`, shifted by `offset_y` metres."""
    mesh = heightfield_mesh(field)
    mesh["vertex_positions"][:, 1] += offset_y
    recording.log(entity, rr.Mesh3D(**mesh), static=True)
