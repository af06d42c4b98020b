"""A terrain heightfield on a regular grid, and what can be measured on it.

Grid convention (MuJoCo's): `heights[row, col]`, rows along y, columns along x, centred on the origin:
x = -length/2 + col * resolution, y = -width/2 + row * resolution.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Heightfield:
    """Terrain heights in metres on a grid of spacing `resolution` metres."""

    heights: np.ndarray
    resolution: float

    def __post_init__(self) -> None:
        if self.heights.ndim != 2 or min(self.heights.shape) < 2:
            raise ValueError(f"heights must be a 2-D grid of at least 2x2, got shape {self.heights.shape}")
        if not np.all(np.isfinite(self.heights)):
            raise ValueError("heights contain NaN or inf")

    @property
    def length(self) -> float:
        """Extent along x, metres."""
        return (self.heights.shape[1] - 1) * self.resolution

    @property
    def width(self) -> float:
        """Extent along y, metres."""
        return (self.heights.shape[0] - 1) * self.resolution

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinearly interpolated height at world points (x, y); points off the grid take the edge height."""
        col = np.clip((np.asarray(x) + self.length / 2) / self.resolution, 0.0, self.heights.shape[1] - 1.000001)
        row = np.clip((np.asarray(y) + self.width / 2) / self.resolution, 0.0, self.heights.shape[0] - 1.000001)
        c0, r0 = col.astype(np.intp), row.astype(np.intp)
        fc, fr = col - c0, row - r0
        h = self.heights
        top = h[r0, c0] * (1 - fc) + h[r0, c0 + 1] * fc
        bottom = h[r0 + 1, c0] * (1 - fc) + h[r0 + 1, c0 + 1] * fc
        return top * (1 - fr) + bottom * fr


def slope_angles_deg(heights: np.ndarray, resolution: float, smoothing: float = 1.0) -> np.ndarray:
    """Per-cell ground inclination in degrees, optionally after a box blur of `smoothing` metres."""
    if smoothing > 0:
        heights = box_blur(heights, max(1, round(smoothing / resolution)))
    d_row, d_col = np.gradient(heights, resolution)
    return np.degrees(np.arctan(np.hypot(d_row, d_col)))


def box_blur(heights: np.ndarray, radius_cells: int) -> np.ndarray:
    """Mean over a (2r+1) x (2r+1) window, edges padded by replication."""
    size = 2 * radius_cells + 1
    padded = np.pad(heights, radius_cells, mode="edge")
    integral = np.pad(padded.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    window = integral[size:, size:] - integral[:-size, size:] - integral[size:, :-size] + integral[:-size, :-size]
    return window / size**2


def roughness(heights: np.ndarray, resolution: float, scale: float = 0.4) -> float:
    """Standard deviation of the heights around their `scale`-metre running mean, metres."""
    return float(np.std(heights - box_blur(heights, max(1, round(scale / 2 / resolution)))))
