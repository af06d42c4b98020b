"""Which feet move together: per episode, the share of control steps on which two feet are in the same contact
state (both on the ground or both in the air).

Contact fractions alone do not show a gait's symmetry: a policy can spend the same share of time on each foot
and still not trot. In a trot the diagonal pairs (FL-RR, FR-RL) are in step, 1, and the front pair (FL-FR) out
of step, 0; the committed teacher's FL and RR were in step on only 16-19 % of the steps while FR and RL were on
82-85 % (`reports/experiments/gait_pattern/`).
"""

import numpy as np

from pipeline.env.core import LocomotionCore, StepResult
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import EpisodeRecorder
from pipeline.robot import LEGS

FOOT_PAIRS = {"FL_RR": (0, 3), "FR_RL": (1, 2), "FL_FR": (0, 1)}
"""Pairs of feet (indices in `pipeline.robot.LEGS` order): the two diagonals and the front pair."""
IN_STEP_KEYS = tuple(f"in_step_{pair}" for pair in FOOT_PAIRS)


def in_step_shares(foot_contact: np.ndarray) -> dict[str, float]:
    """For (T, 4) contacts of one episode (T >= 1): `{in_step_<pair>: share of the T steps}` for `FOOT_PAIRS`."""
    contact = np.asarray(foot_contact, dtype=bool)
    if contact.ndim != 2 or contact.shape[1] != len(LEGS) or len(contact) == 0:
        raise ValueError(f"foot contacts must be (T >= 1, {len(LEGS)}) in {LEGS} order, got {contact.shape}")
    return {key: float(np.mean(contact[:, a] == contact[:, b]))
            for key, (a, b) in zip(IN_STEP_KEYS, FOOT_PAIRS.values(), strict=True)}


class InStepRecorder(EpisodeRecorder):
    """`run_episodes` recorder whose results are the environment's episode summaries plus each episode's
    `in_step_<pair>` shares, counted from the contacts after every control step of the robot's first episode
    (the step that ends it included), without keeping the steps."""

    def __init__(self) -> None:
        self._in_step: np.ndarray | None = None  # (N, pairs) steps in step so far
        self._steps: np.ndarray | None = None  # (N,) steps counted so far
        self._ended: np.ndarray | None = None  # (N,) bool: the first episode has ended

    def attach(self, env: Go2VecEnv) -> None:
        n = env.num_envs
        self._in_step, self._steps, self._ended = np.zeros((n, len(FOOT_PAIRS))), np.zeros(n), np.zeros(n, bool)
        env.core.step_observers.append(self._count)

    def _count(self, core: LocomotionCore, result: StepResult) -> None:
        contact = core.measurements.foot_contact
        live = ~self._ended
        self._in_step[live] += np.stack([contact[live, a] == contact[live, b] for a, b in FOOT_PAIRS.values()], 1)
        self._steps[live] += 1

    def episode_ended(self, index: int, info: dict) -> None:
        self._ended[index] = True

    def results(self, summaries: list[dict], steps: np.ndarray) -> list[dict]:
        if self._steps is None:
            raise RuntimeError("InStepRecorder.results before the recorder was attached to an environment")
        if not np.array_equal(self._steps, steps):
            raise RuntimeError(f"InStepRecorder counted {self._steps.tolist()} steps, the episodes lasted "
                               f"{np.asarray(steps).tolist()}")
        shares = self._in_step / self._steps[:, None]
        return [{**summary, **dict(zip(IN_STEP_KEYS, map(float, row), strict=True))}
                for summary, row in zip(summaries, shares, strict=True)]
