"""Reward terms: small pure functions of one step's measurements, combined as weights x terms.

Each term is registered with its kind. A `reward` adds weight x value, a `penalty` subtracts it, so every
weight is >= 0 and the seed document's J = 0.4 r_v - 0.3 r_b - 3e-5 r_jv - 4e-5 r_T reads directly as
weights {forward_velocity: 0.4, body_motion: 0.3, joint_velocity: 3e-5, joint_torque: 4e-5}.
Default weights per reward set are in `pipeline/params/env.py` (REWARD_SETS).
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from pipeline.params.env import REWARD_TERM_NAMES, RewardParams


@dataclass(frozen=True)
class RewardInputs:
    """What the terms may read, for N robots. Frames: body = the base frame; world z is up."""

    base_lin_vel: np.ndarray  # (N, 3) base linear velocity, body frame, m/s
    base_ang_vel: np.ndarray  # (N, 3) base angular velocity, body frame (roll, pitch, yaw rates), rad/s
    projected_gravity: np.ndarray  # (N, 3) unit gravity direction in the body frame
    heading_error: np.ndarray  # (N,) yaw of the base relative to the walking direction +x, rad
    yaw_rate_command: np.ndarray  # (N,) the yaw-rate command the policy is given, rad/s (pipeline/env/command.py)
    base_height: np.ndarray  # (N,) base height above the terrain under it, m
    joint_pos: np.ndarray  # (N, 12) joint angles minus the home pose, rad (actuator order)
    joint_vel: np.ndarray  # (N, 12) rad/s
    joint_torque: np.ndarray  # (N, 12) actuator torques at the joints averaged over the control step's
    # physics substeps, N*m (what the motors applied, not only the last substep's value)
    torque_limits: np.ndarray  # (12,) N*m
    action: np.ndarray  # (N, 12) this step's clipped action
    previous_action: np.ndarray  # (N, 12) the step before's
    rear_hip_pos: np.ndarray  # (N, 2) absolute abduction angles of RL, RR hips, rad (+ moves the foot to +y)
    foot_height: np.ndarray  # (N, 4) foot centre height above the terrain under it, m (FL FR RL RR)
    foot_speed_xy: np.ndarray  # (N, 4) horizontal foot speed, m/s
    foot_contact: np.ndarray  # (N, 4) bool
    step_length: np.ndarray  # (N, 4) forward distance covered by a foot's swing that ended this step, else 0, m
    swing_time: np.ndarray  # (N, 4) duration of a foot's swing that ended this step, else 0, s
    air_time: np.ndarray  # (N, 4) how long each foot has been in the air so far (0 in contact), s


Kind = Literal["reward", "penalty"]
TermFunction = Callable[[RewardInputs, RewardParams], np.ndarray]


@dataclass(frozen=True)
class Term:
    """A registered term: its function and whether it adds or subtracts."""

    function: TermFunction
    kind: Kind

    @property
    def sign(self) -> float:
        return 1.0 if self.kind == "reward" else -1.0


TERMS: dict[str, Term] = {}
"""Every term, by name. Weight keys must be among these names."""


def term(kind: Kind) -> Callable[[TermFunction], TermFunction]:
    """Register the decorated function as a term under its own name."""

    def register(function: TermFunction) -> TermFunction:
        TERMS[function.__name__] = Term(function, kind)
        return function

    return register


# --- seed000: the seed document's reward -------------------------------------------------------


@term("reward")
def forward_velocity(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """r_v = min(v_x, cap): forward speed, capped to avoid sprinting gaits."""
    return np.minimum(s.base_lin_vel[:, 0], p.max_forward_velocity)


@term("penalty")
def body_motion(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """r_b = 1.25 v_z^2 + 0.4 w_roll^2 + 0.4 w_pitch^2: bouncing and rocking."""
    return 1.25 * s.base_lin_vel[:, 2] ** 2 + 0.4 * s.base_ang_vel[:, 0] ** 2 + 0.4 * s.base_ang_vel[:, 1] ** 2


@term("penalty")
def joint_velocity(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """r_jv = sum of squared joint velocities."""
    return np.sum(s.joint_vel**2, axis=1)


@term("penalty")
def joint_torque(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """r_T = sum of squared joint torques, each the mean the motor applied over the control step's substeps."""
    return np.sum(s.joint_torque**2, axis=1)


# --- quadmove: the QuadMove report's ten terms (kernels in [0, 1]) ------------------------------


@term("reward")
def velocity_tracking(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Forward speed near the target: exp(-(v_x - v*)^2 / 0.25)."""
    return np.exp(-((s.base_lin_vel[:, 0] - p.target_velocity) ** 2) / 0.25)


@term("reward")
def posture(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Level base (no roll or pitch): exp(-|g_xy|^2 / 0.05)."""
    return np.exp(-np.sum(s.projected_gravity[:, :2] ** 2, axis=1) / 0.05)


@term("reward")
def height(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Base height near the target: exp(-(h - h*)^2 / 0.005)."""
    return np.exp(-((s.base_height - p.target_height) ** 2) / 0.005)


@term("reward")
def joint_deviation(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """No extreme joint angles: exp(-|q - q_home|^2 / 2)."""
    return np.exp(-np.sum(s.joint_pos**2, axis=1) / 2.0)


@term("reward")
def control(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Small torques: exp(-mean((tau / tau_max)^2) / 0.1), tau the control step's mean torque per joint."""
    return np.exp(-np.mean((s.joint_torque / s.torque_limits) ** 2, axis=1) / 0.1)


@term("reward")
def smoothness(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Gradual action changes: exp(-|a - a_prev|^2 / 2)."""
    return np.exp(-np.sum((s.action - s.previous_action) ** 2, axis=1) / 2.0)


@term("reward")
def lateral(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Little side-to-side drift: exp(-v_y^2 / 0.1)."""
    return np.exp(-(s.base_lin_vel[:, 1] ** 2) / 0.1)


@term("reward")
def alive(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """1 for every step the robot has not fallen."""
    return np.ones(s.base_height.shape)


@term("reward")
def leg_spread(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Rear hips not collapsed inward (RL inward is negative, RR inward positive): exp(-inward^2 / 0.01)."""
    inward = np.minimum(s.rear_hip_pos[:, 0], 0.0) ** 2 + np.maximum(s.rear_hip_pos[:, 1], 0.0) ** 2
    return np.exp(-inward / 0.01)


@term("reward")
def step_length(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Longer steps: forward distance of the swings that ended this step, each capped at 0.3 m, summed and
    divided by 0.6 (a trot lands two feet at once), at most 1."""
    return np.minimum(np.sum(np.clip(s.step_length, 0.0, 0.3), axis=1) / 0.6, 1.0)


# --- extra terms (weight 0 unless set) -----------------------------------------------------------


@term("penalty")
def foot_clearance(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Swinging feet below the clearance height, weighted by their speed (the seed's future work)."""
    shortfall = np.maximum(p.foot_clearance_height - s.foot_height, 0.0) ** 2
    return np.sum(shortfall * s.foot_speed_xy * ~s.foot_contact, axis=1)


@term("reward")
def feet_air_time(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """legged_gym's stepping reward: at each touchdown, swing duration (credited up to `air_time_max`)
    minus the target (may be negative)."""
    credited = np.minimum(s.swing_time, p.air_time_max) - p.air_time_target
    return np.sum(np.where(s.swing_time > 0, credited, 0.0), axis=1)


@term("penalty")
def long_swing(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Feet held in the air longer than `air_time_max` (three-legged gaits): seconds beyond it, summed."""
    return np.sum(np.maximum(s.air_time - p.air_time_max, 0.0), axis=1)


@term("penalty")
def action_rate(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Squared change of the action between steps."""
    return np.sum((s.action - s.previous_action) ** 2, axis=1)


@term("penalty")
def yaw_rate(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Squared error of the yaw rate to the yaw-rate command, (w_z - w_cmd)^2, (rad/s)^2: legged_gym's
    tracking_ang_vel as a penalty. Near the walking direction the command is about 0, so this is the plain
    w_z^2 penalty there; away from it, it rewards turning back as commanded instead of fighting the command."""
    return (s.base_ang_vel[:, 2] - s.yaw_rate_command) ** 2


@term("penalty")
def heading(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Squared heading error: the base's yaw away from the walking direction +x, rad^2."""
    return s.heading_error**2


@term("penalty")
def lateral_velocity(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Squared sideways speed v_y^2 (body frame): crabbing off the course."""
    return s.base_lin_vel[:, 1] ** 2


@term("penalty")
def orientation(s: RewardInputs, p: RewardParams) -> np.ndarray:
    """Squared tilt of the base: |g_xy|^2."""
    return np.sum(s.projected_gravity[:, :2] ** 2, axis=1)


def _check_registry() -> None:
    """The functions defined here are exactly the names params validates against, in the same order."""
    if tuple(TERMS) != REWARD_TERM_NAMES:
        raise RuntimeError(f"reward terms defined {list(TERMS)} differ from params' REWARD_TERM_NAMES "
                           f"{list(REWARD_TERM_NAMES)}")


_check_registry()


class RewardFunction:
    """The weighted sum of the active terms (weight > 0); returns the total and each weighted term."""

    def __init__(self, params: RewardParams) -> None:
        self.params = params
        self.weights = {name: w for name, w in params.resolved_weights().items() if w > 0}
        if not self.weights:
            raise ValueError("reward: every term has weight 0")

    @property
    def term_names(self) -> list[str]:
        return list(self.weights)

    def __call__(self, inputs: RewardInputs) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        weighted = {
            name: TERMS[name].sign * weight * TERMS[name].function(inputs, self.params)
            for name, weight in self.weights.items()
        }
        return sum(weighted.values()), weighted
