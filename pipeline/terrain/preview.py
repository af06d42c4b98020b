"""PNG previews of the curriculum levels: a height map and the centre-line profile."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pipeline.files import atomic_path  # noqa: E402
from pipeline.params.terrain import LevelParams  # noqa: E402
from pipeline.terrain.heightfield import Heightfield, roughness, slope_angles_deg  # noqa: E402


def preview_title(name: str, field: Heightfield, level: LevelParams) -> str:
    """The preview's title: the steepest slope measured, and the bumps as the params set them (amplitude,
    `terrain.levels.<name>.roughness`) beside what they measure (height std around the 0.4 m running mean,
    smaller than the amplitude because the noise is uniform and interpolated between grid points)."""
    title = f"{name}: max slope {float(slope_angles_deg(field.heights, field.resolution).max()):.1f} deg (1 m scale)"
    if level.roughness > 0:
        title += (f", bumps ±{level.roughness * 100:.1f} cm every {level.roughness_cell:g} m "
                  f"(measured roughness {roughness(field.heights, field.resolution) * 100:.1f} cm std)")
    return title


def save_level_preview(path: Path, name: str, field: Heightfield, level: LevelParams) -> None:
    """Write a PNG with the top view (colour = height) and the height profile along y = 0; `level` is the
    level's params (its title states the bumps' amplitude)."""
    extent = (-field.length / 2, field.length / 2, -field.width / 2, field.width / 2)
    figure, (top, side) = plt.subplots(2, 1, figsize=(10, 4.2), height_ratios=(1.3, 1), constrained_layout=True)
    image = top.imshow(field.heights, origin="lower", extent=extent, cmap="terrain", aspect="auto")
    figure.colorbar(image, ax=top, label="height (m)")
    top.set_title(preview_title(name, field, level))
    top.set_ylabel("y (m)")
    centre = field.heights.shape[0] // 2
    x = [extent[0] + i * field.resolution for i in range(field.heights.shape[1])]
    side.plot(x, field.heights[centre], color="saddlebrown", lw=1)
    side.set_xlim(extent[0], extent[1])
    side.set_xlabel("x, walking direction (m)")
    side.set_ylabel("height at y=0 (m)")
    side.grid(alpha=0.3)
    with atomic_path(path) as temporary:
        figure.savefig(temporary, dpi=90, format="png", metadata={"Software": None})
    plt.close(figure)
