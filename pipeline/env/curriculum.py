"""Terrain level per robot: adaptive promotion/demotion, a fixed level, or the seed's staged schedule."""

import numpy as np

from pipeline.params import LEVEL_NAMES
from pipeline.params.env import CurriculumParams


class Curriculum:
    """Holds each robot's level index (0 = flat ... 3 = hills_rough) and moves it between episodes."""

    def __init__(self, params: CurriculumParams, num_envs: int) -> None:
        self.params = params
        self.levels = np.zeros(num_envs, dtype=np.intp)
        self.total_steps = 0
        """Environment steps so far, summed over robots (drives the staged schedule)."""

    def initial_levels(self, generators: list[np.random.Generator]) -> None:
        """Levels at the start of training: the fixed level, stage 0, or uniform up to `initial_level`."""
        if self.params.mode == "fixed":
            self.levels[:] = LEVEL_NAMES.index(self.params.level)
        elif self.params.mode == "staged":
            self.levels[:] = self.staged_level()
        else:
            highest = LEVEL_NAMES.index(self.params.initial_level)
            self.levels[:] = [generator.integers(0, highest + 1) for generator in generators]

    def staged_level(self) -> int:
        """The level of the staged schedule at the current total step count."""
        return int(np.searchsorted(self.params.stage_steps, self.total_steps, side="right"))

    def update(
        self, ids: np.ndarray, distances: np.ndarray, fell: np.ndarray,
        generators: list[np.random.Generator] | None = None,
    ) -> None:
        """Move robots `ids`, whose episodes just ended after walking `distances` metres forward (`fell`:
        the episode ended in a fall; a fall is never promoted). A robot that masters the top level
        restarts on a level drawn uniformly from its own generator (as legged_gym does), so the easier
        levels stay in the training mix."""
        if self.params.mode == "adaptive":
            top = len(LEVEL_NAMES) - 1
            promoted = (distances >= self.params.promote_distance) & ~fell
            step = promoted.astype(np.intp) - (distances < self.params.demote_distance)
            new = np.clip(self.levels[ids] + step, 0, top)
            if generators is not None:
                for k in np.flatnonzero(promoted & (self.levels[ids] == top)):
                    new[k] = generators[ids[k]].integers(0, top + 1)
            self.levels[ids] = new
        elif self.params.mode == "staged":
            self.levels[ids] = self.staged_level()

    def distribution(self) -> np.ndarray:
        """Fraction of robots on each level, (4,)."""
        return np.bincount(self.levels, minlength=len(LEVEL_NAMES)) / len(self.levels)
