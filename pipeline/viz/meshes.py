"""Triangle meshes of heightfields, for Rerun."""

import numpy as np
from matplotlib import colormaps

from pipeline.terrain.heightfield import Heightfield


def heightfield_mesh(field: Heightfield, max_vertices: int = 20_000) -> dict[str, np.ndarray]:
    """Vertices, triangles and height colours of a heightfield, subsampled to about `max_vertices`.

    Returns `vertex_positions` (V, 3) in world metres (grid centred on the origin), `triangle_indices`
    (T, 3) and `vertex_colors` (V, 3) uint8.
    """
    nrow, ncol = field.heights.shape
    stride = max(1, int(np.ceil(np.sqrt(nrow * ncol / max_vertices))))
    rows = np.unique(np.r_[np.arange(0, nrow, stride), nrow - 1])
    cols = np.unique(np.r_[np.arange(0, ncol, stride), ncol - 1])
    heights = field.heights[np.ix_(rows, cols)]
    xx, yy = np.meshgrid(cols * field.resolution - field.length / 2, rows * field.resolution - field.width / 2)
    positions = np.stack([xx, yy, heights], axis=-1).reshape(-1, 3).astype(np.float32)
    index = np.arange(rows.size * cols.size).reshape(rows.size, cols.size)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, :-1].ravel(), index[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.uint32)
    span = np.ptp(heights)
    normalised = (heights - heights.min()) / span if span > 0 else np.full_like(heights, 0.3)
    colors = (colormaps["terrain"](0.25 + 0.6 * normalised.ravel())[:, :3] * 255).astype(np.uint8)
    return {"vertex_positions": positions, "triangle_indices": triangles, "vertex_colors": colors}
