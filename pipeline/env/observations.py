"""Observation groups and their documented layout.

`proprio` is what a real Go2 measures; `privileged` is what only the simulator knows. The policy input is
the concatenation of the groups named in `env.observation.groups`, each group laid out as below.
"""

from dataclasses import dataclass

import numpy as np

from pipeline.env.randomization import PhysicalParameters
from pipeline.env.sensing import BODY_GRID_COLUMNS, BODY_GRID_REAR, BODY_GRID_ROWS, FOOT_RING, Measurements
from pipeline.params.env import NoiseParams, ObservationParams


@dataclass(frozen=True)
class Field:
    """One named slice of a group."""

    group: str
    name: str
    size: int
    unit: str
    description: str


def group_fields(params: ObservationParams) -> list[Field]:
    """Every field of both groups, in layout order."""
    imu_in_proprio = params.imu_in_proprio
    columns, rows = len(BODY_GRID_COLUMNS), BODY_GRID_ROWS
    proprio = [
        Field("proprio", "joint_pos", 12, "rad", "joint encoder angles minus the home pose (actuator order)"),
        Field("proprio", "joint_vel", 12, "rad/s", "joint encoder velocities"),
        Field("proprio", "last_action", 12, "1", "the previous action, in [-1, 1]"),
    ]
    if imu_in_proprio:
        proprio += [
            Field("proprio", "imu_gravity", 3, "1", "gravity direction in the IMU frame (from its orientation)"),
            Field("proprio", "imu_gyro", 3, "rad/s", "IMU angular velocity"),
            Field("proprio", "imu_heading", 2, "1", "cos and sin of the IMU's yaw relative to the walking direction"),
        ]
    privileged = [
        Field("privileged", "base_lin_vel", 3, "m/s", "true base linear velocity, body frame"),
        Field("privileged", "base_ang_vel", 3, "rad/s", "true base angular velocity, body frame"),
        Field("privileged", "gravity", 3, "1", "true gravity direction in the body frame (orientation)"),
        Field("privileged", "heading", 2, "1", "cos and sin of the base's yaw relative to the walking direction +x"),
        Field("privileged", "base_height", 1, "m", "base height above the terrain under it"),
        Field("privileged", "course_offset", 1, "m", "base y: sideways distance from the course's centre line"),
        Field("privileged", "foot_contact", 4, "0/1", "foot touching the ground (FL FR RL RR)"),
        Field("privileged", "foot_force", 12, "N", "ground reaction force on each foot, world frame"),
        Field(
            "privileged", "foot_terrain", 4 * len(FOOT_RING), "m",
            f"terrain height minus foot height at {len(FOOT_RING)} points within {FOOT_RING[1, 0]:g} m of each foot",
        ),
        Field(
            "privileged", "body_terrain", rows * columns, "m",
            f"base height above the terrain on a {rows} x {columns} grid (x {BODY_GRID_REAR:g}..{params.terrain_reach:g}, "
            f"y {BODY_GRID_COLUMNS[0]:g}..{BODY_GRID_COLUMNS[-1]:g} m, heading frame)",
        ),
        Field("privileged", "physics", 3, "1, kg, 1", "ground friction, added base mass, motor strength"),
    ]
    return proprio + privileged


class ObservationLayout:
    """Named slices of the policy input for the selected groups."""

    def __init__(self, params: ObservationParams) -> None:
        self.groups = params.groups
        self.fields = [f for g in params.groups for f in group_fields(params) if f.group == g]
        self.slices: dict[str, slice] = {}
        start = 0
        for field in self.fields:
            self.slices[f"{field.group}.{field.name}"] = slice(start, start + field.size)
            start += field.size
        self.size = start

    def group_slice(self, group: str) -> slice:
        """The contiguous slice of one group."""
        members = [s for key, s in self.slices.items() if key.startswith(f"{group}.")]
        if not members:
            raise KeyError(f"observation group {group!r} is not in this layout (groups: {list(self.groups)})")
        return slice(members[0].start, members[-1].stop)

    def as_dict(self) -> list[dict]:
        """The layout as plain data (for manifests and docs)."""
        return [
            {"key": f"{f.group}.{f.name}", "start": self.slices[f"{f.group}.{f.name}"].start, "size": f.size,
             "unit": f.unit, "description": f.description}
            for f in self.fields
        ]


def proprio_noise_scales(params: ObservationParams) -> np.ndarray:
    """Per-element noise std of `proprio` (zero on the previous action)."""
    noise: NoiseParams = params.noise
    scales = [np.full(12, noise.joint_pos), np.full(12, noise.joint_vel), np.zeros(12)]
    if params.imu_in_proprio:
        scales += [np.full(3, noise.gravity), np.full(3, noise.gyro), np.full(2, noise.heading)]
    return np.concatenate(scales)


def proprio(m: Measurements, last_action: np.ndarray, imu: bool) -> np.ndarray:
    """The noise-free proprioceptive group, (N, 36 or 44)."""
    parts = [m.joint_pos, m.joint_vel, last_action]
    if imu:
        parts += [m.projected_gravity, m.gyro, m.heading]
    return np.concatenate(parts, axis=1)


def privileged(m: Measurements, physics: PhysicalParameters) -> np.ndarray:
    """The privileged group, (N, 86)."""
    n = len(m.base_height)
    return np.concatenate(
        [
            m.base_lin_vel,
            m.base_ang_vel,
            m.projected_gravity,
            m.heading,
            m.base_height[:, None],
            m.base_pos[:, 1:2],
            m.foot_contact.astype(np.float64),
            m.foot_force.reshape(n, 12),
            m.foot_terrain.reshape(n, -1),
            m.body_terrain,
            physics.as_array(),
        ],
        axis=1,
    )
