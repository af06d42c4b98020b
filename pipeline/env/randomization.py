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
    motor_strength: np.ndarray  # factor on joint torques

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


class ModelWriter:
    """Writes one robot's physical parameters into its own MjModel copy, by name."""

    def __init__(self, template: mujoco.MjModel) -> None:
        self.terrain_geom = template.geom(TERRAIN_GEOM).id
        self.base_body = template.body(robot.BASE_BODY).id
        self.actuators = robot.actuator_ids(template)
        self.nominal_base_mass = float(template.body_mass[self.base_body])
        self.nominal_gear = template.actuator_gear[self.actuators, 0].copy()

    def write(self, model: mujoco.MjModel, friction: float, added_base_mass: float, motor_strength: float) -> None:
        model.geom_friction[self.terrain_geom, 0] = friction
        model.body_mass[self.base_body] = self.nominal_base_mass + added_base_mass
        model.actuator_gear[self.actuators, 0] = self.nominal_gear * motor_strength


def draw_pushes(
    params: RandomizationParams, generator: np.random.Generator, count: int
) -> np.ndarray:
    """(count, 2) horizontal velocity kicks, uniform in a disc of radius push_velocity, m/s."""
    if not params.enabled or params.push_velocity == 0 or count == 0:
        return np.zeros((count, 2))
    angle = generator.uniform(0, 2 * np.pi, count)
    speed = params.push_velocity * np.sqrt(generator.uniform(0, 1, count))
    return np.stack([speed * np.cos(angle), speed * np.sin(angle)], axis=1)
