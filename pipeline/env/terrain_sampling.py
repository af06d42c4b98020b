"""Terrain heights under many points on many robots' levels at once (bilinear, vectorized)."""

import numpy as np

from pipeline.terrain.heightfield import Heightfield


class TerrainStack:
    """All levels' heightfields stacked as (levels, rows, cols); they share one grid."""

    def __init__(self, fields: list[Heightfield]) -> None:
        shapes = {field.heights.shape for field in fields}
        resolutions = {field.resolution for field in fields}
        if len(shapes) != 1 or len(resolutions) != 1:
            raise ValueError(f"levels must share one grid, got shapes {shapes} and resolutions {resolutions}")
        self.heights = np.stack([field.heights.astype(np.float64) for field in fields])
        self._flat = self.heights.ravel()
        self.resolution = fields[0].resolution
        self.length, self.width = fields[0].length, fields[0].width

    def height_at(self, level: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Height on each robot's level (level (N,)) at points x, y of shape (N, ...), metres."""
        _, nrow, ncol = self.heights.shape
        col = np.clip((x + self.length / 2) / self.resolution, 0.0, ncol - 1.000001)
        row = np.clip((y + self.width / 2) / self.resolution, 0.0, nrow - 1.000001)
        c0, r0 = col.astype(np.intp), row.astype(np.intp)
        fc, fr = col - c0, row - r0
        base = (level * (nrow * ncol)).reshape(level.shape + (1,) * (x.ndim - 1))
        corner = base + r0 * ncol + c0  # flat index of the lower-left grid point
        flat = self._flat
        top = flat[corner] * (1 - fc) + flat[corner + 1] * fc
        bottom = flat[corner + ncol] * (1 - fc) + flat[corner + ncol + 1] * fc
        return top * (1 - fr) + bottom * fr
