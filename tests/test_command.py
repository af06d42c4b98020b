"""The yaw-rate command (pipeline/env/command.py) and what proprioception holds: the command's formula, clip
and wrap; `proprio` holds no absolute yaw (rotating a robot about the vertical leaves it unchanged while the
command changes); both policies read the command.

Two robots on the small terrains; the module takes a few seconds.
"""

import mujoco
import numpy as np
import pytest
from env_fixtures import env_params, random_actions, terrains  # noqa: F401  (terrains is a fixture)

from pipeline.env.command import target_heading, wrap_to_pi, yaw_rate_command
from pipeline.env.core import LocomotionCore
from pipeline.env.observations import ObservationLayout
from pipeline.params import ParamsError, validate_params
from pipeline.params.env import CommandParams, ObservationParams
from pipeline.params.student import StudentParams
from pipeline.student.spec import StudentSpec


def _heading(yaw) -> np.ndarray:
    yaw = np.asarray(yaw, dtype=float)
    return np.stack([np.cos(yaw), np.sin(yaw)], axis=1)


def test_wrap_to_pi_folds_angles_into_minus_pi_to_pi():
    np.testing.assert_allclose(wrap_to_pi([0.0, 1.5 * np.pi, -1.5 * np.pi, 2 * np.pi + 0.3]),
                               [0.0, -0.5 * np.pi, 0.5 * np.pi, 0.3], atol=1e-12)
    assert np.all(wrap_to_pi(np.linspace(-20, 20, 101)) < np.pi)


def test_command_is_the_clipped_heading_error_times_the_gain():
    params = CommandParams(heading_gain=0.5, max_yaw_rate=1.0)
    yaw = np.array([0.0, 0.4, -0.4, 1.0, -3.0, 3.0])
    command = yaw_rate_command(_heading(yaw), np.zeros(6), params)
    # 0.5 x (0 - yaw), clipped to +-1 rad/s; -3 rad and 3 rad lie 3 rad from 0 the short way round
    np.testing.assert_allclose(command, [0.0, -0.2, 0.2, -0.5, 1.0, -1.0], atol=1e-12)
    # The error wraps: a yaw of 3.5 rad is -2.78 rad, so the short way back to 0 is a left turn (+2.78 rad)
    wide = yaw_rate_command(_heading([3.5]), np.zeros(1), CommandParams(heading_gain=1.0, max_yaw_rate=10.0))
    np.testing.assert_allclose(wide, [2 * np.pi - 3.5])


def test_course_gain_aims_back_at_the_centre_line_within_its_limit():
    assert np.all(target_heading(np.array([-2.0, 0.0, 2.0]), CommandParams()) == 0.0)  # default: plain heading
    params = CommandParams(course_gain=0.2, max_course_angle=0.3)
    np.testing.assert_allclose(target_heading(np.array([-0.5, 0.5, 5.0]), params), [0.1, -0.1, -0.3])
    # walking straight 0.5 m left of the line: turn right (negative yaw rate)
    assert yaw_rate_command(_heading([0.0]), np.array([0.5]), params)[0] == pytest.approx(0.5 * -0.1)


def _rotated_about_z(core: LocomotionCore, angle: float) -> np.ndarray:
    """The core's observation after turning every robot by `angle` about the world vertical through its base
    (joints, body-frame rates and everything the robot feels stay the same)."""
    qpos, qvel = core.qpos.copy(), core.qvel.copy()
    turn = np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])
    for i in range(core.num_envs):
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, turn, qpos[i, 3:7])
        qpos[i, 3:7] = quat
        c, s = np.cos(angle), np.sin(angle)
        qvel[i, :2] = [c * qvel[i, 0] - s * qvel[i, 1], s * qvel[i, 0] + c * qvel[i, 1]]  # world-frame velocity
    core.qpos[:], core.qvel[:] = qpos, qvel
    core.batch.forward(np.arange(core.num_envs))
    return core._observe(core._measure(), np.arange(core.num_envs))


def test_proprio_holds_no_yaw_and_the_command_does(terrains):
    core = LocomotionCore(env_params(2), terrains, seed=5)
    core.reset()
    for action in random_actions(1, 5, 2, scale=0.3):
        core.step(action)
    core.noise_scales = np.zeros_like(core.noise_scales)  # compare the sensors' values, not their noise
    layout = core.layout
    proprio, command = layout.group_slice("proprio"), layout.group_slice("command")
    before = _rotated_about_z(core, 0.0)
    after = _rotated_about_z(core, 0.6)
    np.testing.assert_allclose(after[:, proprio], before[:, proprio], atol=1e-4)
    assert np.all(np.abs(after[:, command] - before[:, command]) > 1e-3)
    heading = after[:, layout.slices["privileged.heading"]]
    np.testing.assert_allclose(after[:, command][:, 0], yaw_rate_command(heading, after[:, layout.slices[
        "privileged.course_offset"]][:, 0], core.params.command), atol=1e-6)
    assert not [f.key for f in layout.fields if f.group == "proprio" and "heading" in f.name]


@pytest.mark.parametrize("imu", [True, False])
def test_teacher_and_student_inputs_include_the_command(imu):
    layout = ObservationLayout(ObservationParams(imu_in_proprio=imu))
    assert "command.yaw_rate" in layout.slices  # the teacher reads every group of the layout
    spec = StudentSpec.build(StudentParams(imu=imu), layout)
    proprio = ["proprio.joint_pos", "proprio.joint_vel", "proprio.last_action"]
    imu_fields = ["proprio.imu_gravity", "proprio.imu_gyro"] if imu else []
    assert spec.names == tuple(proprio + imu_fields + ["command.yaw_rate"])
    assert spec.input_dim == 36 + (6 if imu else 0) + 1
    observation = np.arange(2 * layout.size, dtype=np.float32).reshape(2, -1)
    assert spec.select_observation(observation)[:, -1].tolist() == observation[:, layout.slices["command.yaw_rate"]][:, 0].tolist()


def test_the_student_needs_the_command_group():
    with pytest.raises(ParamsError, match="must include 'command'"):
        validate_params({"env": {"observation": {"groups": ["proprio", "privileged"]}}})
