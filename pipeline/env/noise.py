"""Per-robot random streams that stay independent of how many robots run together.

Robot i's draws come only from its own generator, so robot 0 of a batch sees exactly what a single-robot
environment with the same seed sees. Step noise is drawn in blocks to keep Python off the hot path.
"""

import numpy as np

NOISE_BLOCK_STEPS = 64
"""Steps of Gaussian noise drawn per robot per refill."""


def robot_generators(seeds: list[int]) -> tuple[list[np.random.Generator], list[np.random.Generator]]:
    """Two independent generators per robot seed: (for resets, for step noise)."""
    resets, noise = [], []
    for seed in seeds:
        reset_stream, noise_stream = np.random.SeedSequence(seed).spawn(2)
        resets.append(np.random.default_rng(reset_stream))
        noise.append(np.random.default_rng(noise_stream))
    return resets, noise


class BlockNoise:
    """Standard normal noise of width `dim`, one row per robot per draw, refilled per robot in blocks.

    Each robot has its own cursor, so drawing for some robots leaves the others' streams untouched.
    """

    def __init__(self, generators: list[np.random.Generator], dim: int) -> None:
        self.generators, self.dim = generators, dim
        self._block = np.empty((len(generators), NOISE_BLOCK_STEPS, dim))
        self._cursor = np.full(len(generators), NOISE_BLOCK_STEPS)

    def next(self, ids: np.ndarray) -> np.ndarray:
        """(len(ids), dim) standard normals for robots `ids`."""
        for i in ids[self._cursor[ids] == NOISE_BLOCK_STEPS]:
            self._block[i] = self.generators[i].standard_normal((NOISE_BLOCK_STEPS, self.dim))
            self._cursor[i] = 0
        sample = self._block[ids, self._cursor[ids]]
        self._cursor[ids] += 1
        return sample
