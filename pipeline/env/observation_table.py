"""The observation table: every field of every group, declared once.

A row says which group the field belongs to, its name, size, unit and description, how its value is read
(from the measurements, the physical parameters or the last action) and which sensor noise it carries.
`pipeline.env.observations` derives the layout, the group values and the noise scales from this table.
"""

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from pipeline.env.randomization import PhysicalParameters
from pipeline.env.sensing import BODY_GRID_COLUMNS, BODY_GRID_REAR, BODY_GRID_ROWS, FOOT_RING, Measurements
from pipeline.params.env import NoiseParams, ObservationParams

GROUPS = ("proprio", "command", "privileged")
"""`proprio` is what a real Go2 measures (no absolute yaw: its IMU cannot hold that without drift); `command`
is what its operator asks for (the yaw-rate command, from the joystick on hardware); `privileged` is what
only the simulator knows."""
NOISY_GROUP = "proprio"
"""The only group with sensor noise (the privileged group is always exact)."""


@dataclass(frozen=True)
class Sources:
    """What the fields are read from at one instant, for N robots."""

    measurements: Measurements
    physics: PhysicalParameters | None = None
    """Needed by the privileged group only."""
    last_action: np.ndarray | None = None
    """(N, 12) the previous (clipped) action; needed by the proprio group only."""
    command: np.ndarray | None = None
    """(N,) the yaw-rate command (`pipeline.env.command`), rad/s; needed by the command group only."""


Reader = Callable[[Sources], np.ndarray]
"""Sources -> (N, size) float64 values of one field."""


@dataclass(frozen=True)
class Field:
    """One named slice of a group: one row of the table.

    In the table `description` may be a function of the observation parameters and `only_if` may name a
    boolean `ObservationParams` flag without which the field is absent; `resolve` turns a row into the
    field a layout shows (plain description).
    """

    group: str
    name: str
    size: int
    unit: str
    description: str | Callable[[ObservationParams], str]
    read: Reader
    noise: str | None = None
    """The `NoiseParams` attribute giving this field's per-element noise std; None: no noise."""
    only_if: str | None = None

    def __post_init__(self) -> None:
        if self.group not in GROUPS:
            raise ValueError(f"field {self.name!r}: unknown observation group {self.group!r} (groups: {list(GROUPS)})")
        if self.noise is not None and (self.group != NOISY_GROUP or self.noise not in NoiseParams.model_fields):
            raise ValueError(
                f"field {self.key!r}: noise {self.noise!r} must be a NoiseParams attribute "
                f"({list(NoiseParams.model_fields)}) on a {NOISY_GROUP!r} field"
            )
        if self.only_if is not None and self.only_if not in ObservationParams.model_fields:
            raise ValueError(f"field {self.key!r}: only_if {self.only_if!r} is not an ObservationParams flag")

    @property
    def key(self) -> str:
        """`group.name`, the field's key in a layout."""
        return f"{self.group}.{self.name}"

    def present(self, params: ObservationParams) -> bool:
        """Whether this field exists under `params`."""
        return self.only_if is None or bool(getattr(params, self.only_if))

    def resolve(self, params: ObservationParams) -> "Field":
        """This field with its description written out for `params`."""
        text = self.description if isinstance(self.description, str) else self.description(params)
        return replace(self, description=text)


def _body_terrain_description(params: ObservationParams) -> str:
    return (
        f"base height above the terrain on a {BODY_GRID_ROWS} x {len(BODY_GRID_COLUMNS)} grid "
        f"(x {BODY_GRID_REAR:g}..{params.terrain_reach:g}, y {BODY_GRID_COLUMNS[0]:g}..{BODY_GRID_COLUMNS[-1]:g} m, "
        "heading frame)"
    )


def _measured(attribute: str) -> Reader:
    """A reader of one (N, size) `Measurements` attribute, as it is."""
    return lambda s: getattr(s.measurements, attribute)


def _flat(attribute: str) -> Reader:
    """A reader of one (N, ...) `Measurements` attribute, flattened to (N, size)."""

    def read(s: Sources) -> np.ndarray:
        values = getattr(s.measurements, attribute)
        return values.reshape(len(values), -1)

    return read


_IMU = "imu_in_proprio"

TABLE: tuple[Field, ...] = (
    # proprio: what a real Go2 measures.
    Field("proprio", "joint_pos", 12, "rad", "joint encoder angles minus the home pose (actuator order)",
          _measured("joint_pos"), noise="joint_pos"),
    Field("proprio", "joint_vel", 12, "rad/s", "joint encoder velocities",
          _measured("joint_vel"), noise="joint_vel"),
    Field("proprio", "last_action", 12, "1", "the previous action, in [-1, 1]", lambda s: s.last_action),
    Field("proprio", "imu_gravity", 3, "1", "gravity direction in the IMU frame (from its orientation)",
          _measured("projected_gravity"), noise="gravity", only_if=_IMU),
    Field("proprio", "imu_gyro", 3, "rad/s", "IMU angular velocity",
          _measured("gyro"), noise="gyro", only_if=_IMU),
    # command: what the operator asks for (exact, no noise).
    Field("command", "yaw_rate", 1, "rad/s",
          "yaw-rate command clip(k x wrap(target heading - yaw), +-max) (env.command; on a Go2, the joystick)",
          lambda s: s.command[:, None]),
    # privileged: what only the simulator knows (exact, no noise).
    Field("privileged", "base_lin_vel", 3, "m/s", "true base linear velocity, body frame",
          _measured("base_lin_vel")),
    Field("privileged", "base_ang_vel", 3, "rad/s", "true base angular velocity, body frame",
          _measured("base_ang_vel")),
    Field("privileged", "gravity", 3, "1", "true gravity direction in the body frame (orientation)",
          _measured("projected_gravity")),
    Field("privileged", "heading", 2, "1", "cos and sin of the base's yaw relative to the walking direction +x",
          _measured("heading")),
    Field("privileged", "base_height", 1, "m", "base height above the terrain under it",
          _flat("base_height")),
    Field("privileged", "course_offset", 1, "m", "base y: sideways distance from the course's centre line",
          lambda s: s.measurements.base_pos[:, 1:2]),
    Field("privileged", "foot_contact", 4, "0/1", "foot touching the ground (FL FR RL RR)",
          lambda s: s.measurements.foot_contact.astype(np.float64)),
    Field("privileged", "foot_force", 12, "N", "ground reaction force on each foot, world frame",
          _flat("foot_force")),
    Field("privileged", "foot_terrain", 4 * len(FOOT_RING), "m",
          f"terrain height minus foot height at {len(FOOT_RING)} points within {FOOT_RING[1, 0]:g} m of each foot",
          _flat("foot_terrain")),
    Field("privileged", "body_terrain", BODY_GRID_ROWS * len(BODY_GRID_COLUMNS), "m", _body_terrain_description,
          _measured("body_terrain")),
    Field("privileged", "physics", 3, "1, kg, 1", "ground friction, added base mass, motor strength",
          lambda s: s.physics.as_array()),
)
"""Every field of every group, in layout order within each group."""
