"""Rerun recording of the curriculum terrains: both splits, each level a labelled strip.

Entity paths: `terrain/<split>/<level>` (the level's mesh, static), `terrain/<split>/labels` (an outline
and a label per strip: "<n>. <level>, <split>"), `description` (Markdown). The blueprint shows the
training and the evaluation split in two 3-D views side by side, with the description below.
"""

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline.terrain.heightfield import Heightfield
from pipeline.viz.meshes import heightfield_mesh
from pipeline.viz.recording import write_recording

STRIP_GAP = 2.0
"""Gap between neighbouring levels laid side by side (along y), metres."""
LABEL_COLOR = (255, 255, 255)


def strip_offsets(levels: dict[str, Heightfield]) -> dict[str, float]:
    """y offset of each level's strip, in curriculum order from y = 0."""
    offsets, y = {}, 0.0
    for name, field in levels.items():
        offsets[name] = y
        y += field.width + STRIP_GAP
    return offsets


def terrain_blueprint(splits: dict[str, dict[str, Heightfield]]) -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(*(rrb.Spatial3DView(name=f"{split} terrains", origin=f"/terrain/{split}")
                             for split in splits)),
            rrb.TextDocumentView(name="levels", origin="/description"),
            row_shares=[5, 1],
        ),
        collapse_panels=True,
    )


def record_terrains(path: Path, splits: dict[str, dict[str, Heightfield]], recording_id: str, title: str) -> Path:
    """Write every level of every split (`{split: {level: field}}`) to the Rerun file `path`."""

    def log(recording: rr.RecordingStream) -> None:
        recording.log("terrain", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for split, levels in splits.items():
            offsets = strip_offsets(levels)
            centers, sizes, labels = [], [], []
            for number, (name, field) in enumerate(levels.items(), start=1):
                mesh = heightfield_mesh(field)
                mesh["vertex_positions"][:, 1] += offsets[name]
                recording.log(f"terrain/{split}/{name}", rr.Mesh3D(**mesh), static=True)
                top = float(field.heights.max())
                centers.append([0.0, offsets[name], top / 2])
                sizes.append([field.length / 2, field.width / 2, max(top, 0.01) / 2 + 0.05])
                labels.append(f"{number}. {name}, {split}")
            recording.log(f"terrain/{split}/labels", rr.Boxes3D(
                centers=np.array(centers), half_sizes=np.array(sizes), labels=labels, colors=LABEL_COLOR,
                show_labels=True, radii=0.03,
            ), static=True)
        recording.log("description", rr.TextDocument(_describe(splits, title), media_type="text/markdown"),
                      static=True)

    return write_recording(path, recording_id=recording_id, name=title, blueprint=terrain_blueprint(splits),
                           log=log)


def _describe(splits: dict[str, dict[str, Heightfield]], title: str) -> str:
    lines = [f"# {title}", "", "Each strip is one curriculum level, walked along +x from the flat pad at "
             "x = -length/2; the levels lie side by side along +y, easiest first.", ""]
    for split, levels in splits.items():
        strips = ", ".join(f"{k}. `{name}` (y = {offset:g} m)"
                           for k, (name, offset) in enumerate(strip_offsets(levels).items(), start=1))
        lines.append(f"- **{split}**: {strips}")
    return "\n".join(lines)
