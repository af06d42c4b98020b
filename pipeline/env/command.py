"""The yaw-rate command that keeps the robot on course (legged_gym's heading command).

On a real Go2 the operator's joystick gives it; in simulation it is computed from the true heading (and,
optionally, the sideways offset), so the policy learns to follow a command instead of reading absolute yaw.
"""

import numpy as np

from pipeline.params.env import CommandParams


def wrap_to_pi(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped into [-pi, pi), rad."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def target_heading(course_offset: np.ndarray, params: CommandParams) -> np.ndarray:
    """(N,) heading to walk at, rad: 0 (+x), turned towards the centre line by `course_gain` x offset y, m."""
    limit = params.max_course_angle
    return -np.clip(params.course_gain * np.asarray(course_offset), -limit, limit)


def yaw_rate_command(heading: np.ndarray, course_offset: np.ndarray, params: CommandParams) -> np.ndarray:
    """(N,) clip(k x wrap_to_pi(target - yaw), +-max), rad/s, from `heading` (N, 2) = cos, sin of the yaw
    relative to +x and the sideways offset `course_offset` (N,), m."""
    yaw = np.arctan2(heading[:, 1], heading[:, 0])
    error = wrap_to_pi(target_heading(course_offset, params) - yaw)
    return np.clip(params.heading_gain * error, -params.max_yaw_rate, params.max_yaw_rate)
