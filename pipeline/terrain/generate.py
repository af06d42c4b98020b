"""Deterministic generation of the curriculum levels from a seed.

Each level is the sum of three components, each optional: ramps that alternate up and down along +x,
rolling hills (a few random plane waves), and small random bumps. A flat pad at x = -length/2 is where
robots spawn; the hills and bumps fade in over one metre after it.
"""

import numpy as np

from pipeline.params import LEVEL_NAMES, LevelParams, TerrainParams
from pipeline.params.terrain import Levels
from pipeline.terrain.heightfield import Heightfield

HILL_COMPONENTS = 3
"""Number of plane waves summed into the rolling hills."""


def grid_axes(params: TerrainParams) -> tuple[np.ndarray, np.ndarray]:
    """World x (columns) and y (rows) coordinates of the grid points, metres."""
    ncol = round(params.length / params.resolution) + 1
    nrow = round(params.width / params.resolution) + 1
    x = -params.length / 2 + np.arange(ncol) * params.resolution
    y = -params.width / 2 + np.arange(nrow) * params.resolution
    return x, y


def spawn_x(params: TerrainParams) -> float:
    """x coordinate of the spawn point (middle of the flat pad), metres."""
    return -params.length / 2 + params.spawn_pad / 2


def ramp_profile(x: np.ndarray, start: float, level: LevelParams, rng: np.random.Generator) -> np.ndarray:
    """Heights along x of ramps alternating up and down, flat before `start`."""
    knots_x, knots_h, sign = [start], [0.0], 1.0
    while knots_x[-1] < x[-1]:
        run = rng.uniform(level.ramp_length_min, level.ramp_length_max)
        angle = np.radians(rng.uniform(level.slope_deg_min, level.slope_deg_max))
        knots_x.append(knots_x[-1] + run)
        knots_h.append(knots_h[-1] + sign * run * np.tan(angle))
        sign = -sign
    return np.interp(x, knots_x, knots_h, left=0.0)


def rolling_hills(x: np.ndarray, y: np.ndarray, level: LevelParams, rng: np.random.Generator) -> np.ndarray:
    """Sum of plane waves of the level's wavelength in random directions, peak scaled to the amplitude."""
    xx, yy = np.meshgrid(x, y)
    hills = np.zeros_like(xx)
    for _ in range(HILL_COMPONENTS):
        direction = rng.uniform(0, 2 * np.pi)
        wavelength = level.hill_wavelength * rng.uniform(0.8, 1.25)
        phase = rng.uniform(0, 2 * np.pi)
        along = xx * np.cos(direction) + yy * np.sin(direction)
        hills += np.sin(2 * np.pi * along / wavelength + phase)
    peak = np.max(np.abs(hills))
    return level.hill_amplitude * hills / peak if peak > 0 else hills


def random_bumps(x: np.ndarray, y: np.ndarray, level: LevelParams, rng: np.random.Generator) -> np.ndarray:
    """Uniform noise in [-roughness, roughness] on a `roughness_cell` grid, bilinearly interpolated."""
    coarse_x = np.arange(x[0], x[-1] + level.roughness_cell, level.roughness_cell)
    coarse_y = np.arange(y[0], y[-1] + level.roughness_cell, level.roughness_cell)
    coarse = rng.uniform(-level.roughness, level.roughness, size=(coarse_y.size, coarse_x.size))
    along_x = np.stack([np.interp(x, coarse_x, row) for row in coarse])
    return np.stack([np.interp(y, coarse_y, column) for column in along_x.T], axis=1)


def generate_level(params: TerrainParams, level: LevelParams, rng: np.random.Generator) -> Heightfield:
    """One level's heightfield; the spawn pad is flat at height 0."""
    x, y = grid_axes(params)
    pad_end = -params.length / 2 + params.spawn_pad
    heights = np.tile(ramp_profile(x, pad_end, level, rng), (y.size, 1))
    fade_in = np.clip(x - pad_end, 0.0, 1.0)[None, :]
    if level.hill_amplitude > 0:
        heights += fade_in * rolling_hills(x, y, level, rng)
    if level.roughness > 0:
        heights += fade_in * random_bumps(x, y, level, rng)
    return Heightfield(heights.astype(np.float32), params.resolution)


def generate_terrains(params: TerrainParams, seed: int, levels: Levels | None = None) -> dict[str, Heightfield]:
    """All curriculum levels (`levels`, default `params.levels`), each from its own child stream of `seed` (so
    levels are independent)."""
    streams = np.random.SeedSequence(seed).spawn(len(LEVEL_NAMES))
    return {
        name: generate_level(params, level, np.random.default_rng(stream))
        for (name, level), stream in zip((levels or params.levels).items(), streams, strict=True)
    }


def generate_split(params: TerrainParams, split: str) -> dict[str, Heightfield]:
    """The levels of one split: the training terrains (`seed`, `training_levels()`) or the evaluation terrains
    (`eval_seed`, `levels`)."""
    if split == "train":
        return generate_terrains(params, params.seed, params.training_levels())
    if split == "eval":
        return generate_terrains(params, params.eval_seed, params.levels)
    raise ValueError(f"split must be 'train' or 'eval', got {split!r}")
