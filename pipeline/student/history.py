"""Proprioceptive history: windows of the last H steps, zero before an episode's first step.

The same rule holds in training (windows cut from stored streams) and at run time (`HistoryBuffer`), so a
student sees at deployment exactly the kind of input it was trained on.
"""

import numpy as np


def history_windows(proprio: np.ndarray, episode: np.ndarray, steps: np.ndarray, robots: np.ndarray, length: int) -> np.ndarray:
    """(B, length, P) windows ending at (steps[b], robots[b]); entries from before the episode are zero."""
    offsets = np.arange(length - 1, -1, -1)  # oldest first
    times = steps[:, None] - offsets
    clipped = np.clip(times, 0, None)
    same_episode = (times >= 0) & (episode[clipped, robots[:, None]] == episode[steps, robots][:, None])
    return proprio[clipped, robots[:, None]] * same_episode[..., None]


class HistoryBuffer:
    """The last H proprioceptive observations of N robots, oldest first; a reset robot's history is zero."""

    def __init__(self, num_envs: int, length: int, dim: int) -> None:
        self.buffer = np.zeros((num_envs, length, dim), dtype=np.float32)

    def push(self, obs: np.ndarray) -> np.ndarray:
        """Append this step's (N, P) observations; return the (N, H, P) windows."""
        self.buffer[:, :-1] = self.buffer[:, 1:]
        self.buffer[:, -1] = obs
        return self.buffer

    def reset(self, ids: np.ndarray) -> None:
        """Forget the history of robots `ids` (their episodes ended)."""
        self.buffer[ids] = 0.0
