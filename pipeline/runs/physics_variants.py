"""Cheaper physics settings a teacher can be trained under, for the transfer check (`quadrl transfer-check`).

Each variant changes the MuJoCo model of every level after the environment has configured it (timestep,
actuators), the way the field speeds up legged simulation: fewer colliding geoms, fewer solver iterations.
`trained_under(name)` applies one for the duration of a `with` block by wrapping
`LocomotionCore._configured`; outside the block the environment is today's. The pipeline's stages never
import this module: a variant that passes its transfer check would become an `env` parameter instead.
"""

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco

from pipeline.env.core import LocomotionCore
from pipeline.robot import LEGS, geom_ids

SHIN_GEOMS = tuple(f"{leg}_{part}" for leg in LEGS for part in ("calf_geom", "calf_lower_geom"))
"""The calf (shin) capsules. The feet, thighs, hips and base keep colliding: a body or hip contact ends an
episode as a fall (`env.termination`), so those must stay."""


def _no_shin_collisions(model: mujoco.MjModel) -> None:
    model.geom_contype[geom_ids(model, SHIN_GEOMS)] = 0


def _fewer_solver_iterations(model: mujoco.MjModel) -> None:
    model.opt.iterations = 3
    model.opt.ls_iterations = 4


@dataclass(frozen=True)
class PhysicsVariant:
    description: str
    apply: Callable[[mujoco.MjModel], None]


VARIANTS = {
    "no_shin_collisions": PhysicsVariant(
        "the calf capsules collide with nothing (feet, thighs, hips and base still collide)", _no_shin_collisions),
    "fewer_solver_iterations": PhysicsVariant(
        "constraint solver capped at 3 iterations and 4 line-search iterations (today 6 and 8)",
        _fewer_solver_iterations),
}


def variant(name: str) -> PhysicsVariant:
    if name not in VARIANTS:
        raise ValueError(f"unknown physics variant {name!r}; variants: {list(VARIANTS)}")
    return VARIANTS[name]


@contextmanager
def trained_under(name: str) -> Iterator[PhysicsVariant]:
    """Every LocomotionCore built inside the block simulates with variant `name`."""
    chosen = variant(name)
    original = LocomotionCore._configured

    def configured(self: LocomotionCore, model: mujoco.MjModel) -> mujoco.MjModel:
        model = original(self, model)
        chosen.apply(model)
        return model

    LocomotionCore._configured = configured
    try:
        yield chosen
    finally:
        LocomotionCore._configured = original
