"""Unitree Go2: MJCF names, robot facts and model-loading helpers.

Everything that other modules need to know about the robot model lives here, as names
(never hard-coded indices). Look ids up once per compiled model with the helpers below.

Two orders are used:
  * actuator order (Menagerie): FR FL RR RL, each (hip, thigh, calf). All 12-vectors here
    (joint targets, torque limits, joint ranges) are in this order.
  * leg order for feet: FL FR RL RR (``LEGS``). Per-foot quantities (contacts, touch forces,
    foot positions) are reported in this order.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
ASSET_PATH: Path = REPO_ROOT / "assets" / "go2.xml"

# --- names -----------------------------------------------------------------------------------

BASE_BODY = "base"
ROOT_JOINT = "root"  # free joint of the base
HOME_KEYFRAME = "home"
FLOOR_GEOM = "floor"  # added by flat_ground_spec

LEGS = ("FL", "FR", "RL", "RR")  # order for every per-foot quantity
FOOT_GEOMS = tuple(f"{leg}_foot" for leg in LEGS)
FOOT_SITES = tuple(f"{leg}_foot_site" for leg in LEGS)
FOOT_TOUCH_SENSORS = tuple(f"{leg}_foot_touch" for leg in LEGS)  # normal force, N
FOOT_POS_SENSORS = tuple(f"{leg}_foot_pos" for leg in LEGS)  # world position, m

ACTUATOR_LEGS = ("FR", "FL", "RR", "RL")  # Menagerie actuator order
_PARTS = ("hip", "thigh", "calf")
ACTUATOR_NAMES = tuple(f"{leg}_{part}" for leg in ACTUATOR_LEGS for part in _PARTS)
JOINT_NAMES = tuple(f"{name}_joint" for name in ACTUATOR_NAMES)

IMU_SITE = "imu"
IMU_QUAT_SENSOR = "imu_quat"  # framequat, world -> imu site, (w, x, y, z)
IMU_GYRO_SENSOR = "imu_gyro"  # angular velocity in the imu frame, rad/s
IMU_ACC_SENSOR = "imu_acc"  # linear acceleration (incl. gravity) in the imu frame, m/s^2
IMU_LINVEL_SENSOR = "imu_linvel"  # linear velocity in the imu frame, m/s
IMU_SENSORS = (IMU_QUAT_SENSOR, IMU_GYRO_SENSOR, IMU_ACC_SENSOR, IMU_LINVEL_SENSOR)

BASE_GEOMS = ("base_box", "head", "head_bottom")
HIP_GEOMS = tuple(f"{leg}_hip_geom" for leg in LEGS)
THIGH_GEOMS = tuple(f"{leg}_thigh_geom" for leg in LEGS)
CALF_GEOMS = tuple(f"{leg}_{g}" for leg in LEGS for g in ("calf_geom", "calf_lower_geom"))
# Ground contact of any of these counts as a fall: the base (trunk and head), the hip
# cylinders (they sit at trunk height, so touching the ground means lying on the side) and the
# thighs (the robot is down on its knees or belly). Calves and feet are excluded: a calf may
# brush a step edge during normal walking.
BODY_CONTACT_GEOMS = BASE_GEOMS + HIP_GEOMS + THIGH_GEOMS

# --- facts (actuator order) --------------------------------------------------------------------

HOME_BASE_HEIGHT = 0.27  # m, base height in keyframe "home"
_HOME_LEG = (0.0, 0.9, -1.8)  # rad, (hip, thigh, calf)
HOME_JOINT_POSITIONS: np.ndarray = np.tile(_HOME_LEG, 4)  # rad, (12,)

_TORQUE_LIMIT = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}  # N*m
TORQUE_LIMITS: np.ndarray = np.array(
    [_TORQUE_LIMIT[part] for _ in ACTUATOR_LEGS for part in _PARTS]
)  # N*m, (12,)

_HIP_RANGE = (-1.0472, 1.0472)  # rad
_THIGH_RANGE = {"F": (-1.5708, 3.4907), "R": (-0.5236, 4.5379)}  # rad, front / rear legs
_CALF_RANGE = (-2.7227, -0.83776)  # rad
JOINT_RANGES: np.ndarray = np.array(
    [
        r
        for leg in ACTUATOR_LEGS
        for r in (_HIP_RANGE, _THIGH_RANGE[leg[0]], _CALF_RANGE)
    ]
)  # rad, (12, 2): [low, high]

for _a in (HOME_JOINT_POSITIONS, TORQUE_LIMITS, JOINT_RANGES):
    _a.flags.writeable = False

# --- loading ---------------------------------------------------------------------------------


def load_robot_spec() -> mujoco.MjSpec:
    """Parse assets/go2.xml into an editable MjSpec (robot only, no floor)."""
    if not ASSET_PATH.is_file():
        raise FileNotFoundError(f"Go2 model not found at {ASSET_PATH}")
    return mujoco.MjSpec.from_file(str(ASSET_PATH))


def flat_ground_spec() -> mujoco.MjSpec:
    """Robot spec plus an infinite plane ``floor`` (friction 1) and a directional light."""
    spec = load_robot_spec()
    spec.worldbody.add_geom(
        name=FLOOR_GEOM,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 0.05],  # infinite plane; 0.05 m grid spacing for rendering
        contype=0,
        conaffinity=1,
        friction=[1.0, 0.005, 0.0001],
        rgba=[0.45, 0.5, 0.55, 1.0],
    )
    spec.worldbody.add_light(
        name="sun",
        pos=[0.0, 0.0, 3.0],
        dir=[0.0, 0.0, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    return spec


# --- lookups by name ---------------------------------------------------------------------------


def name_ids(model: mujoco.MjModel, obj: mujoco.mjtObj, names) -> np.ndarray:
    """Ids of the named objects of type ``obj``, in the order given; KeyError if one is missing."""
    ids = []
    for name in names:
        i = mujoco.mj_name2id(model, obj, name)
        if i < 0:
            kind = obj.name.removeprefix("mjOBJ_").lower()
            raise KeyError(f"{kind} '{name}' not found in model")
        ids.append(i)
    return np.array(ids, dtype=int)


def actuator_ids(model: mujoco.MjModel) -> np.ndarray:
    """Actuator ids in ACTUATOR_NAMES order, (12,)."""
    return name_ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, ACTUATOR_NAMES)


def joint_ids(model: mujoco.MjModel) -> np.ndarray:
    """Leg joint ids in actuator order, (12,)."""
    return name_ids(model, mujoco.mjtObj.mjOBJ_JOINT, JOINT_NAMES)


def joint_qpos_addresses(model: mujoco.MjModel) -> np.ndarray:
    """Indices into qpos of the leg joints, actuator order, (12,)."""
    return model.jnt_qposadr[joint_ids(model)].astype(int)


def joint_dof_addresses(model: mujoco.MjModel) -> np.ndarray:
    """Indices into qvel / qfrc of the leg joints, actuator order, (12,)."""
    return model.jnt_dofadr[joint_ids(model)].astype(int)


def geom_ids(model: mujoco.MjModel, names) -> np.ndarray:
    """Geom ids for the given names, in that order."""
    return name_ids(model, mujoco.mjtObj.mjOBJ_GEOM, names)


def site_ids(model: mujoco.MjModel, names) -> np.ndarray:
    """Site ids for the given names, in that order."""
    return name_ids(model, mujoco.mjtObj.mjOBJ_SITE, names)


def foot_geom_ids(model: mujoco.MjModel) -> np.ndarray:
    """Foot geom ids in LEGS order, (4,)."""
    return geom_ids(model, FOOT_GEOMS)


def sensor_slice(model: mujoco.MjModel, name: str) -> slice:
    """Slice of ``data.sensordata`` holding the named sensor."""
    (i,) = name_ids(model, mujoco.mjtObj.mjOBJ_SENSOR, [name])
    adr = int(model.sensor_adr[i])
    return slice(adr, adr + int(model.sensor_dim[i]))


# --- actuator modes ---------------------------------------------------------------------------


def _per_actuator(value, what: str) -> np.ndarray:
    """Broadcast a scalar or (12,) gain to (12,) and check it is finite and positive."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(len(ACTUATOR_NAMES), float(arr))
    if arr.shape != (len(ACTUATOR_NAMES),):
        raise ValueError(
            f"{what} must be a scalar or have shape ({len(ACTUATOR_NAMES)},), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{what} must be finite and > 0, got {arr.tolist()}")
    return arr


def set_pd_actuators(model: mujoco.MjModel, kp, kd) -> None:
    """Make every actuator a PD position servo, in place.

    Torque = kp * (ctrl - q) - kd * qdot, still clipped by forcerange (the torque limit).
    ctrl becomes a joint target (rad) and ctrlrange becomes the joint range.
    kp (N*m/rad) and kd (N*m*s/rad): scalars or (12,) arrays in ACTUATOR_NAMES order.
    """
    kp = _per_actuator(kp, "kp")
    kd = _per_actuator(kd, "kd")
    act = actuator_ids(model)
    jnt = joint_ids(model)
    model.actuator_gaintype[act] = mujoco.mjtGain.mjGAIN_FIXED
    model.actuator_biastype[act] = mujoco.mjtBias.mjBIAS_AFFINE
    model.actuator_gainprm[act, :] = 0.0
    model.actuator_gainprm[act, 0] = kp
    model.actuator_biasprm[act, :] = 0.0
    model.actuator_biasprm[act, 1] = -kp
    model.actuator_biasprm[act, 2] = -kd
    model.actuator_ctrlrange[act] = model.jnt_range[jnt]
    model.actuator_ctrllimited[act] = 1
    model.actuator_forcerange[act] = np.stack([-TORQUE_LIMITS, TORQUE_LIMITS], axis=1)
    model.actuator_forcelimited[act] = 1


def set_torque_actuators(model: mujoco.MjModel) -> None:
    """Make every actuator a direct torque motor (ctrl in N*m, ctrlrange = +-limit), in place."""
    act = actuator_ids(model)
    limits = np.stack([-TORQUE_LIMITS, TORQUE_LIMITS], axis=1)
    model.actuator_gaintype[act] = mujoco.mjtGain.mjGAIN_FIXED
    model.actuator_biastype[act] = mujoco.mjtBias.mjBIAS_NONE
    model.actuator_gainprm[act, :] = 0.0
    model.actuator_gainprm[act, 0] = 1.0
    model.actuator_biasprm[act, :] = 0.0
    model.actuator_ctrlrange[act] = limits
    model.actuator_ctrllimited[act] = 1
    model.actuator_forcerange[act] = limits
    model.actuator_forcelimited[act] = 1
