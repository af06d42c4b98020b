"""Domain randomization: per-robot physical parameters drawn at reset and written into its model."""

from dataclasses import dataclass

import mujoco
import numpy as np

from pipeline import robot
from pipeline.params.env import RandomizationParams
from pipeline.scene import TERRAIN_FRICTION, TERRAIN_GEOM


@dataclass
class PhysicalParameters:
    """Randomized values per robot, (N,) each; nominal values when randomization is off."""

    friction: np.ndarray  # ground sliding friction
    added_base_mass: np.ndarray  # kg
    motor_strength: np.ndarray  # factor on the actuator gains (and on the torque limit when below 1)

    @classmethod
    def nominal(cls, num_envs: int) -> "PhysicalParameters":
        return cls(np.full(num_envs, TERRAIN_FRICTION), np.zeros(num_envs), np.ones(num_envs))

    def as_array(self) -> np.ndarray:
        """(N, 3): friction, added base mass (kg), motor strength, as the privileged observation shows them."""
        return np.stack([self.friction, self.added_base_mass, self.motor_strength], axis=1)


def draw_physical_parameters(
    params: RandomizationParams, generator: np.random.Generator
) -> tuple[float, float, float]:
    """One robot's (friction, added base mass, motor strength)."""
    if not params.enabled:
        return TERRAIN_FRICTION, 0.0, 1.0
    return (
        float(generator.uniform(*params.friction)),
        float(generator.uniform(*params.added_base_mass)),
        float(generator.uniform(*params.motor_strength)),
    )


def force_limit_factor(motor_strength: float) -> float:
    """Factor on the hardware torque limit for a motor of this strength: weaker motors saturate earlier,
    stronger ones (higher gains) still saturate at the hardware limit."""
    return min(motor_strength, 1.0)


class ModelWriter:
    """Writes one robot's physical parameters into its own MjModel copy, by name.

    Friction goes on the terrain and on the feet (MuJoCo takes the larger of two geoms' frictions, so
    setting only one side would ignore draws below the other's value). Motor strength scales the
    actuator's gain and bias, which scales the joint torque in both action modes without moving a PD
    servo's target (scaling the gear would). The force limit is the Go2's hardware limit (23.7 / 45.43
    N*m): a strength below 1 (a weaker motor) scales it down too, one above 1 leaves it there, so no draw
    gives the robot more torque than the real motors have (`force_limit_factor`).
    """

    def __init__(self, template: mujoco.MjModel) -> None:
        self.friction_geoms = np.r_[template.geom(TERRAIN_GEOM).id, robot.foot_geom_ids(template)]
        self.base_body = template.body(robot.BASE_BODY).id
        self.actuators = robot.actuator_ids(template)
        self.nominal_base_mass = float(template.body_mass[self.base_body])
        self.nominal_gain = template.actuator_gainprm[self.actuators, 0].copy()
        self.nominal_bias = template.actuator_biasprm[self.actuators, 1:3].copy()
        self.nominal_forcerange = template.actuator_forcerange[self.actuators].copy()

    def write(self, model: mujoco.MjModel, friction: float, added_base_mass: float, motor_strength: float) -> None:
        model.geom_friction[self.friction_geoms, 0] = friction
        model.body_mass[self.base_body] = self.nominal_base_mass + added_base_mass
        model.actuator_gainprm[self.actuators, 0] = self.nominal_gain * motor_strength
        model.actuator_biasprm[self.actuators, 1:3] = self.nominal_bias * motor_strength
        model.actuator_forcerange[self.actuators] = self.nominal_forcerange * force_limit_factor(motor_strength)


def draw_pushes(
    params: RandomizationParams, generator: np.random.Generator, count: int
) -> np.ndarray:
    """(count, 2) horizontal velocity kicks, uniform in a disc of radius push_velocity, m/s."""
    if not params.enabled or params.push_velocity == 0 or count == 0:
        return np.zeros((count, 2))
    angle = generator.uniform(0, 2 * np.pi, count)
    speed = params.push_velocity * np.sqrt(generator.uniform(0, 1, count))
    return np.stack([speed * np.cos(angle), speed * np.sin(angle)], axis=1)
