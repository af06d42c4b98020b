"""Several exported students acting as one: the mean of their actions.

Students of one recipe that differ only by seed, or only by the last bits of their DAgger start (two CPU kinds),
pass or miss issue 16's bar about as often as a coin falls (`reports/experiments/student_finetune_hills/`): one
student's pass is a draw. Averaging the actions of several such students is the classic way to cut the variance
of a draw, and this module makes that ensemble a policy like any other student. Each member keeps its own
proprioceptive history, read through its own `StudentSpec`, so members of different history lengths or inputs
can be mixed; every member sees only what a student may see.
"""

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pipeline.env.observations import ObservationLayout
from pipeline.student.export import load_student_policy
from pipeline.student.train import StudentDriver, StudentEnvPolicy


class StudentEnsembleDriver:
    """The members' drivers stepped together on the same observations; the action is their mean."""

    def __init__(self, members: Sequence[StudentDriver]) -> None:
        if not members:
            raise ValueError("a student ensemble needs at least one member")
        self.members = tuple(members)

    def act(self, obs: np.ndarray, done: np.ndarray) -> np.ndarray:
        """Actions (N, 12): the mean over members of each member's action (each resets its own history)."""
        return np.stack([member.act(obs, done) for member in self.members]).mean(axis=0)

    __call__ = act

    def policy(self) -> StudentEnvPolicy:
        """This ensemble as a policy of full environment observations (for evaluation)."""
        return StudentEnvPolicy(self)  # type: ignore[arg-type]  # the policy only calls `act`


def load_student_ensemble_policy(model_dirs: Sequence[Path], layout: ObservationLayout) -> StudentEnvPolicy:
    """The students exported to `model_dirs` as one policy of full observations in `layout`: the mean of
    their actions. One folder gives that student's own actions, bit for bit."""
    if not model_dirs:
        raise ValueError("a student ensemble needs at least one model folder")
    return StudentEnsembleDriver([load_student_policy(Path(folder), layout).driver for folder in model_dirs]).policy()
