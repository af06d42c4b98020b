"""The simulated world: the Go2 standing on one curriculum heightfield, compiled into an MjModel."""

import mujoco
import numpy as np

from pipeline.robot import load_robot_spec
from pipeline.terrain.heightfield import Heightfield

TERRAIN_GEOM = "terrain"
"""Name of the heightfield geom (and asset) every scene has."""
TERRAIN_FRICTION = 1.0
"""Sliding friction of the ground before randomization."""
HFIELD_BASE_THICKNESS = 0.5
"""Depth of the solid box under the heightfield surface, metres."""
MIN_ELEVATION_RANGE = 1e-3
"""MuJoCo needs a positive elevation range; a flat level gets this (its data are all zero)."""


def add_heightfield(spec: mujoco.MjSpec, field: Heightfield) -> None:
    """Add `field` to `spec` as the hfield asset and geom `terrain`, centred on the origin."""
    lowest, highest = float(field.heights.min()), float(field.heights.max())
    elevation_range = max(highest - lowest, MIN_ELEVATION_RANGE)
    normalised = (field.heights.astype(np.float64) - lowest) / elevation_range
    nrow, ncol = field.heights.shape
    spec.add_hfield(
        name=TERRAIN_GEOM,
        nrow=nrow,
        ncol=ncol,
        size=[field.length / 2, field.width / 2, elevation_range, HFIELD_BASE_THICKNESS],
        userdata=normalised.ravel().tolist(),
    )
    spec.worldbody.add_geom(
        name=TERRAIN_GEOM,
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=TERRAIN_GEOM,
        pos=[0.0, 0.0, lowest],
        contype=0,
        conaffinity=1,
        friction=[TERRAIN_FRICTION, 0.005, 0.0001],
        rgba=[0.55, 0.5, 0.4, 1.0],
    )
    spec.worldbody.add_light(
        name="sun", pos=[0.0, 0.0, 5.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )


def build_scene(field: Heightfield) -> mujoco.MjModel:
    """Compile the Go2 on `field`."""
    spec = load_robot_spec()
    add_heightfield(spec, field)
    return spec.compile()
