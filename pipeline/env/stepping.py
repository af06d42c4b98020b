"""One control step of the batch: the physics substeps, the torque they applied, and readings of one state.

`mj_step` computes the derived fields (sensors, contacts, contact forces, actuator forces) *before* it
integrates, so after a plain step they describe the state one substep earlier than `qpos` and `qvel`.
`advance` therefore ends every control step with a forward pass at the final state: every sensor, contact
flag and contact force the measurements read then belongs to the same state as the positions and
velocities. In a persistent batch the next step continues from that pass instead of recomputing its
position and velocity stages, so the extra cost is the acceleration stage (constraint solve and
acceleration sensors) once per control step.

The forward pass recomputes the actuator forces at the final state, which is not the torque the robot
applied; `advance` instead returns the actuator torque of every substep averaged over the control step.

When a simulation blows up, MuJoCo prints a warning ("Nan, Inf or huge value in QACC"), resets that robot
to its model's default pose and goes on, which would silently corrupt training. `instability_counts` before
and `check_stable` after a control step turn its per-simulation warning counters into a
`SimulationUnstableError` that names the robot, the step and the robot's randomized physics.
"""

import mujoco
import numpy as np
from mujoco.batch import Batch, SimulationError

from pipeline.env.randomization import PhysicalParameters
from pipeline.errors import PipelineError

_KEEP_STAGES = mujoco.mjtStage.mjSTAGE_VEL
"""Stage of all but the last substep: the next substep continues from it, at no extra cost."""


def _run(call, ids: np.ndarray | None, failed: np.ndarray) -> None:
    """`call(ids)`, marking in `failed` the simulations in which MuJoCo raised."""
    try:
        call(ids)
    except SimulationError as error:
        failed[error.ids] = True


def _alive(failed: np.ndarray) -> np.ndarray | None:
    """The simulations that have not failed yet (None: all of them)."""
    return None if not failed.any() else np.flatnonzero(~failed)


def advance(batch: Batch, substeps: int, qfrc_actuator: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Step every simulation of `batch` by `substeps` calls to mj_step under its current ctrl.

    `qfrc_actuator` is the batch's bound (N, nv) output of that field. Returns the actuator force at every
    dof averaged over the substeps, (N, nv) (N*m at the leg joints: the mean torque the motors applied during
    the control step), and which simulations MuJoCo raised in, (N,) bool. A simulation that raised keeps
    the state it had before the failing substep and takes no further substeps; its mean torque is not
    meaningful. Afterwards every derived field of the others describes their final state (mj_forward there,
    under the ctrl just applied).
    """
    failed = np.zeros(batch.nsim, dtype=bool)
    total = np.zeros(qfrc_actuator.shape)
    for k in range(substeps):
        stage = _KEEP_STAGES if k < substeps - 1 else mujoco.mjtStage.mjSTAGE_NONE
        _run(lambda ids: batch.step(ids, nstep=1, stage=stage), _alive(failed), failed)
        total += qfrc_actuator  # this substep's actuator forces, computed before it integrated
    _run(lambda ids: batch.forward(ids, stage=mujoco.mjtStage.mjSTAGE_ACC), _alive(failed), failed)
    return total / substeps, failed


INSTABILITY_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQPOS: "qpos",
    mujoco.mjtWarning.mjWARN_BADQVEL: "qvel",
    mujoco.mjtWarning.mjWARN_BADQACC: "qacc",
}
"""MuJoCo's warnings that mean a NaN, inf or huge value in the state (after each, MuJoCo reset the data)."""
_WARNING_IDS = np.array([int(w) for w in INSTABILITY_WARNINGS])


class SimulationUnstableError(PipelineError):
    """A robot's simulation produced NaN, inf or huge values, so MuJoCo reset it and its results are invalid."""


def instability_counts(batch: Batch) -> np.ndarray:
    """(N, 3) how often each of INSTABILITY_WARNINGS fired in each simulation since its last reset."""
    return batch.warning[:, _WARNING_IDS, 1].copy()


def _describe(batch: Batch, before: np.ndarray, i: int, episode_step: int, physics: PhysicalParameters) -> str:
    """One robot's instability: which values, at which dof, in which step, under which physics."""
    rose = np.flatnonzero(batch.warning[i, _WARNING_IDS, 1] > before[i])
    fields = ", ".join(
        f"{list(INSTABILITY_WARNINGS.values())[k]} (dof {batch.warning[i, _WARNING_IDS[k], 0]})" for k in rose
    )
    return (
        f"robot {i} in step {episode_step} of its episode: NaN, inf or huge values in {fields}; its physics: "
        f"friction {physics.friction[i]:.4g}, added base mass {physics.added_base_mass[i]:+.4g} kg, "
        f"motor strength {physics.motor_strength[i]:.4g}"
    )


def check_stable(batch: Batch, before: np.ndarray, episode_step: np.ndarray, physics: PhysicalParameters) -> None:
    """Raise SimulationUnstableError if an instability warning fired since `before` (`instability_counts`).

    `episode_step` (N,) is each robot's step count including the step just taken."""
    unstable = np.flatnonzero(np.any(instability_counts(batch) > before, axis=1))
    if unstable.size:
        robots = "; ".join(_describe(batch, before, int(i), int(episode_step[i]), physics) for i in unstable[:5])
        more = f" (and {unstable.size - 5} more robots)" if unstable.size > 5 else ""
        raise SimulationUnstableError(
            f"the simulation became unstable (MuJoCo reset the robots concerned, so this run is invalid): "
            f"{robots}{more}. "
            "Check the action gains (env.action) and the randomization ranges (env.randomization)."
        )
