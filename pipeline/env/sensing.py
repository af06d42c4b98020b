"""What the robot measures and what the simulator knows, computed for all robots from raw MuJoCo arrays.

Only numpy on (N, ...) arrays; ids are looked up by name once (`RobotIndices`).
"""

from dataclasses import dataclass

import mujoco
import numpy as np

from pipeline import robot
from pipeline.env.terrain_sampling import TerrainStack
from pipeline.scene import BODY_CONTACT_SENSORS, FOOT_CONTACT_SENSORS

FOOT_RING_RADIUS = 0.1
"""Radius of the ring of terrain samples around each foot, m."""
FOOT_RING = np.concatenate(
    [[[0.0, 0.0]], FOOT_RING_RADIUS * np.stack([np.cos(a := np.arange(8) * np.pi / 4), np.sin(a)], axis=1)]
)
"""(9, 2) horizontal offsets of the terrain samples around each foot (world-aligned), m."""
BODY_GRID_REAR = -0.2
"""x of the rearmost row of the terrain grid under the base, heading frame, m."""
BODY_GRID_COLUMNS = (-0.2, 0.0, 0.2)
"""y of the grid's columns, heading frame (left positive), m."""
BODY_GRID_ROWS = 6
"""Rows of the grid along x, evenly spaced from BODY_GRID_REAR to the reach."""


def body_grid(reach: float) -> np.ndarray:
    """(18, 2) terrain samples around the base in its heading frame (x forward, y left), m: 6 rows from
    x = -0.2 m to x = `reach` (> -0.2, checked by `ObservationParams`), 3 columns at y = -0.2, 0, 0.2 m."""
    rows = np.round(np.linspace(BODY_GRID_REAR, reach, BODY_GRID_ROWS), 9)  # 0.4, not 0.4000000000000001
    return np.array([[x, y] for x in rows for y in BODY_GRID_COLUMNS])


class RobotIndices:
    """Addresses into qpos, qvel and sensordata, looked up by name."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.joint_qpos = robot.joint_qpos_addresses(model)
        self.joint_dof = robot.joint_dof_addresses(model)
        self.gyro = robot.sensor_slice(model, robot.IMU_GYRO_SENSOR)
        self.foot_pos = np.stack([np.arange(3) + robot.sensor_slice(model, n).start for n in robot.FOOT_POS_SENSORS])
        self.foot_contact = np.array([robot.sensor_slice(model, n).start for n in FOOT_CONTACT_SENSORS])
        self.foot_force = self.foot_contact[:, None] + np.arange(1, 4)  # (4, 3) after the `found` flag
        self.body_contact = np.array([robot.sensor_slice(model, n).start for n in BODY_CONTACT_SENSORS])
        self.rear_hips = np.array([robot.ACTUATOR_NAMES.index(n) for n in ("RL_hip", "RR_hip")])


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) to (N, 3, 3) rotation matrices (body -> world)."""
    w, x, y, z = quat.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


@dataclass
class Measurements:
    """One instant of N robots, every field read from the same state (see pipeline/env/stepping.py), but the
    joint torques, which average the control step. Body frame = the base frame; world z up; feet FL FR RL RR."""

    base_pos: np.ndarray  # (N, 3) world, m
    rotation: np.ndarray  # (N, 3, 3) body -> world
    base_lin_vel: np.ndarray  # (N, 3) body frame, m/s
    base_ang_vel: np.ndarray  # (N, 3) body frame, rad/s
    projected_gravity: np.ndarray  # (N, 3) body frame, unit
    heading: np.ndarray  # (N, 2) cos, sin of the yaw of the base's x axis relative to the walking direction +x
    base_height: np.ndarray  # (N,) above the terrain under the base, m
    joint_pos: np.ndarray  # (N, 12) minus home pose, rad
    joint_vel: np.ndarray  # (N, 12) rad/s
    joint_torque: np.ndarray  # (N, 12) actuator torque at the joint, N*m: after a step, the mean over its
    # physics substeps (pipeline/env/stepping.py); at a reset, the servo's torque at the reset state
    gyro: np.ndarray  # (N, 3) IMU angular velocity, rad/s
    foot_pos: np.ndarray  # (N, 4, 3) world, m
    foot_height: np.ndarray  # (N, 4) above the terrain under the foot, m
    foot_contact: np.ndarray  # (N, 4) bool
    foot_force: np.ndarray  # (N, 4, 3) ground reaction force on each foot, world frame, N
    foot_terrain: np.ndarray  # (N, 4, 9) terrain height at the ring points minus foot height, m
    body_terrain: np.ndarray  # (N, G) base height above the terrain at the grid points, m
    body_contact: np.ndarray  # (N,) bool: base, a hip or a thigh touches the ground


def measure(
    qpos: np.ndarray,
    qvel: np.ndarray,
    sensordata: np.ndarray,
    qfrc_actuator: np.ndarray,
    indices: RobotIndices,
    terrain: TerrainStack,
    levels: np.ndarray,
    grid: np.ndarray,
) -> Measurements:
    """Everything observations, rewards and terminations need, from the raw per-robot arrays.

    `qfrc_actuator` (N, nv) gives the joint torques (the core passes the substeps' mean after a step).

    `grid` is the (G, 2) terrain grid under the base in its heading frame (`body_grid`)."""
    rotation = quat_to_matrix(qpos[:, 3:7])
    base_pos = qpos[:, :3]
    foot_pos = sensordata[:, indices.foot_pos]
    n = len(base_pos)
    heading = rotation[:, :2, 0] / np.linalg.norm(rotation[:, :2, 0], axis=1, keepdims=True).clip(1e-9)
    # One terrain lookup for every point: base (1), feet (4), foot rings (4 x 9), body grid (G).
    ring_x = (foot_pos[:, :, 0, None] + FOOT_RING[:, 0]).reshape(n, -1)
    ring_y = (foot_pos[:, :, 1, None] + FOOT_RING[:, 1]).reshape(n, -1)
    grid_x = base_pos[:, 0, None] + heading[:, 0, None] * grid[:, 0] - heading[:, 1, None] * grid[:, 1]
    grid_y = base_pos[:, 1, None] + heading[:, 1, None] * grid[:, 0] + heading[:, 0, None] * grid[:, 1]
    points_x = np.concatenate([base_pos[:, 0:1], foot_pos[:, :, 0], ring_x, grid_x], axis=1)
    points_y = np.concatenate([base_pos[:, 1:2], foot_pos[:, :, 1], ring_y, grid_y], axis=1)
    ground = terrain.height_at(levels, points_x, points_y)
    ground_under_base, ground_under_feet = ground[:, 0], ground[:, 1:5]
    ground_rings = ground[:, 5 : 5 + ring_x.shape[1]].reshape(n, 4, -1)
    ground_grid = ground[:, 5 + ring_x.shape[1] :]
    return Measurements(
        base_pos=base_pos,
        rotation=rotation,
        base_lin_vel=np.einsum("nji,nj->ni", rotation, qvel[:, :3]),
        base_ang_vel=qvel[:, 3:6],
        projected_gravity=-rotation[:, 2, :],
        heading=heading,
        base_height=base_pos[:, 2] - ground_under_base,
        joint_pos=qpos[:, indices.joint_qpos] - robot.HOME_JOINT_POSITIONS,
        joint_vel=qvel[:, indices.joint_dof],
        joint_torque=qfrc_actuator[:, indices.joint_dof],
        gyro=sensordata[:, indices.gyro],
        foot_pos=foot_pos,
        foot_height=foot_pos[:, :, 2] - ground_under_feet,
        foot_contact=sensordata[:, indices.foot_contact] > 0,
        foot_force=-sensordata[:, indices.foot_force],
        foot_terrain=ground_rings - foot_pos[:, :, 2, None],
        body_terrain=base_pos[:, 2, None] - ground_grid,
        body_contact=np.any(sensordata[:, indices.body_contact] > 0, axis=1),
    )
