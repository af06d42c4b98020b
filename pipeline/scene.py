"""The simulated world: the Go2 standing on one curriculum heightfield, compiled into an MjModel."""

import mujoco
import numpy as np

from pipeline import robot
from pipeline.terrain.heightfield import Heightfield

TERRAIN_GEOM = "terrain"
"""Name of the heightfield geom (and asset) every scene has."""
TERRAIN_FRICTION = 1.0
"""Sliding friction of the ground before randomization."""
HFIELD_BASE_THICKNESS = 0.5
"""Depth of the solid box under the heightfield surface, metres."""
MIN_ELEVATION_RANGE = 1e-3
"""MuJoCo needs a positive elevation range; a flat level gets this (its data are all zero)."""
FOOT_CONTACT_SENSORS = tuple(f"{leg}_foot_contact" for leg in robot.LEGS)
"""Per foot: [found (0/1), net force (3, world frame, N) exerted by the foot on the terrain]."""
BODY_CONTACT_BODIES = ("base",) + tuple(f"{leg}_{part}" for leg in robot.LEGS for part in ("hip", "thigh"))
"""Bodies whose touching the terrain counts as a fall."""
BODY_CONTACT_SENSORS = tuple(f"{body}_ground_contact" for body in BODY_CONTACT_BODIES)
"""Per body in BODY_CONTACT_BODIES: [found (0/1)]."""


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


def add_ground_contact_sensors(spec: mujoco.MjSpec) -> None:
    """Contact sensors between the terrain and each foot (with force) and each fall-detecting body."""
    field = mujoco.mjtConDataField
    for leg, name in zip(robot.LEGS, FOOT_CONTACT_SENSORS, strict=True):
        spec.add_sensor(
            name=name,
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_GEOM,
            objname=f"{leg}_foot",
            reftype=mujoco.mjtObj.mjOBJ_GEOM,
            refname=TERRAIN_GEOM,
            intprm=[(1 << int(field.mjCONDATA_FOUND)) | (1 << int(field.mjCONDATA_FORCE)), 3, 1],  # data, reduce=netforce, num
        )
    for body, name in zip(BODY_CONTACT_BODIES, BODY_CONTACT_SENSORS, strict=True):
        spec.add_sensor(
            name=name,
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            objname=body,
            reftype=mujoco.mjtObj.mjOBJ_GEOM,
            refname=TERRAIN_GEOM,
            intprm=[1 << int(field.mjCONDATA_FOUND), 0, 1],
        )


def build_scene(field: Heightfield) -> mujoco.MjModel:
    """Compile the Go2 on `field`, with ground contact sensors."""
    spec = robot.load_robot_spec()
    add_heightfield(spec, field)
    add_ground_contact_sensors(spec)
    return spec.compile()
