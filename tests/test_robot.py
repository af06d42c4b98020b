"""Tests for assets/go2.xml and pipeline/robot.py: names, facts, standing, actuator modes."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from pipeline import robot

GRAVITY = 9.81  # m/s^2
STAND_KP = 40.0  # N*m/rad
STAND_KD = 1.0  # N*m*s/rad
STAND_TIME = 10.0  # s

# Facts from shared/reference/go2_facts.md, written out independently of pipeline/robot.py.
FACT_TORQUE = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}  # N*m
FACT_RANGE = {
    "hip": (-1.0472, 1.0472),
    "front_thigh": (-1.5708, 3.4907),
    "rear_thigh": (-0.5236, 4.5379),
    "calf": (-2.7227, -0.83776),
}  # rad


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return robot.load_robot_spec().compile()


@pytest.fixture(scope="module")
def ground_model() -> mujoco.MjModel:
    return robot.flat_ground_spec().compile()


def _name(model, obj, i) -> str:
    return mujoco.mj_id2name(model, obj, int(i))


# --- structure and facts -------------------------------------------------------------------------


def test_actuators_in_documented_order(model):
    names = tuple(_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu))
    assert names == robot.ACTUATOR_NAMES
    assert robot.ACTUATOR_NAMES[:3] == ("FR_hip", "FR_thigh", "FR_calf")
    driven = tuple(
        _name(model, mujoco.mjtObj.mjOBJ_JOINT, model.actuator_trnid[i, 0]) for i in range(model.nu)
    )
    assert driven == robot.JOINT_NAMES
    np.testing.assert_array_equal(robot.actuator_ids(model), np.arange(12))


def test_total_mass(model):
    assert model.nbody == 14  # world, base, 4 x (hip, thigh, calf)
    assert model.body_subtreemass[model.body(robot.BASE_BODY).id] == pytest.approx(15.2, abs=0.3)


def test_options(model):
    assert model.opt.timestep == pytest.approx(0.005)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert model.opt.impratio == pytest.approx(1.0)


def test_home_keyframe(model):
    key = model.key(robot.HOME_KEYFRAME)
    np.testing.assert_allclose(key.qpos[:7], [0, 0, robot.HOME_BASE_HEIGHT, 1, 0, 0, 0])
    assert robot.HOME_BASE_HEIGHT == pytest.approx(0.27)
    np.testing.assert_allclose(key.qpos[robot.joint_qpos_addresses(model)], robot.HOME_JOINT_POSITIONS)
    np.testing.assert_allclose(robot.HOME_JOINT_POSITIONS, [0.0, 0.9, -1.8] * 4)
    root = model.joint(robot.ROOT_JOINT)
    assert root.type == mujoco.mjtJoint.mjJNT_FREE
    assert model.jnt_qposadr[root.id] == 0


def test_named_elements_exist(ground_model):
    m = ground_model
    obj = mujoco.mjtObj
    groups = [
        (obj.mjOBJ_BODY, [robot.BASE_BODY] + [f"{l}_{p}" for l in robot.LEGS for p in ("hip", "thigh", "calf")]),
        (obj.mjOBJ_JOINT, (robot.ROOT_JOINT,) + robot.JOINT_NAMES),
        (obj.mjOBJ_GEOM, robot.FOOT_GEOMS + robot.BODY_CONTACT_GEOMS + robot.CALF_GEOMS + (robot.FLOOR_GEOM,)),
        (obj.mjOBJ_SITE, robot.FOOT_SITES + (robot.IMU_SITE,)),
        (obj.mjOBJ_SENSOR, robot.IMU_SENSORS + robot.FOOT_TOUCH_SENSORS + robot.FOOT_POS_SENSORS),
        (obj.mjOBJ_KEY, [robot.HOME_KEYFRAME]),
    ]
    for kind, names in groups:
        for name in names:
            assert mujoco.mj_name2id(m, kind, name) >= 0, f"{kind.name} {name!r} missing"
    assert not set(robot.FOOT_GEOMS) & set(robot.BODY_CONTACT_GEOMS)
    assert not set(robot.CALF_GEOMS) & set(robot.BODY_CONTACT_GEOMS)


def test_sensors_are_attached_where_documented(model):
    s = mujoco.mjtSensor
    imu = model.site(robot.IMU_SITE).id
    expected = {
        robot.IMU_QUAT_SENSOR: (s.mjSENS_FRAMEQUAT, imu, 4),
        robot.IMU_GYRO_SENSOR: (s.mjSENS_GYRO, imu, 3),
        robot.IMU_ACC_SENSOR: (s.mjSENS_ACCELEROMETER, imu, 3),
        robot.IMU_LINVEL_SENSOR: (s.mjSENS_VELOCIMETER, imu, 3),
    }
    for site, touch, pos in zip(robot.FOOT_SITES, robot.FOOT_TOUCH_SENSORS, robot.FOOT_POS_SENSORS):
        expected[touch] = (s.mjSENS_TOUCH, model.site(site).id, 1)
        expected[pos] = (s.mjSENS_FRAMEPOS, model.site(site).id, 3)
    for name, (kind, obj_id, dim) in expected.items():
        sensor = model.sensor(name)
        assert sensor.type[0] == kind, name
        assert sensor.objid[0] == obj_id, name
        assert sensor.dim[0] == dim, name
        sl = robot.sensor_slice(model, name)
        assert sl.stop - sl.start == dim, name


def test_imu_site_and_feet_geometry(model):
    imu = model.site(robot.IMU_SITE)
    assert model.body(int(imu.bodyid[0])).name == robot.BASE_BODY
    np.testing.assert_allclose(imu.pos, [-0.02557, 0.0, 0.04232])
    for geom, site in zip(robot.FOOT_GEOMS, robot.FOOT_SITES):
        g, st = model.geom(geom), model.site(site)
        assert g.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and g.size[0] == pytest.approx(0.022)
        np.testing.assert_allclose(g.friction, [0.8, 0.02, 0.01])
        np.testing.assert_allclose(st.pos, g.pos)
        assert st.bodyid[0] == g.bodyid[0] and st.size[0] > g.size[0]


def test_contact_filtering(ground_model):
    m = ground_model
    floor = m.geom(robot.FLOOR_GEOM).id
    robot_geoms = [i for i in range(m.ngeom) if i != floor]
    assert all(m.geom_contype[i] == 1 and m.geom_conaffinity[i] == 0 for i in robot_geoms)
    assert m.geom_contype[floor] == 0 and m.geom_conaffinity[floor] == 1
    assert m.geom_friction[floor][0] == pytest.approx(1.0)


def test_joint_ranges_and_torque_limits_match_facts(model):
    for i, name in enumerate(robot.ACTUATOR_NAMES):
        leg, part = name.split("_")
        key = part if part != "thigh" else ("front_thigh" if leg[0] == "F" else "rear_thigh")
        np.testing.assert_allclose(robot.JOINT_RANGES[i], FACT_RANGE[key], err_msg=name)
        assert robot.TORQUE_LIMITS[i] == pytest.approx(FACT_TORQUE[part]), name
    jnt = robot.joint_ids(model)
    np.testing.assert_allclose(model.jnt_range[jnt], robot.JOINT_RANGES)
    assert np.all(model.jnt_limited[jnt])
    act = robot.actuator_ids(model)
    limits = np.stack([-robot.TORQUE_LIMITS, robot.TORQUE_LIMITS], axis=1)
    np.testing.assert_allclose(model.actuator_ctrlrange[act], limits)
    np.testing.assert_allclose(model.actuator_forcerange[act], limits)
    assert np.all(model.actuator_ctrllimited[act]) and np.all(model.actuator_forcelimited[act])
    np.testing.assert_allclose(model.actuator_gear[act, 0], 1.0)
    dof = robot.joint_dof_addresses(model)
    np.testing.assert_allclose(model.dof_damping[dof], 2.0)
    np.testing.assert_allclose(model.dof_armature[dof], 0.01)


# Mass properties from the facts: principal moments (kg*m^2) and the principal axes' quaternion (w x y z) in
# the body frame. Left and right legs mirror each other.
_HIP_MOMENTS = (0.00088403, 0.000596003, 0.000479967)
_THIGH_MOMENTS = (0.00594973, 0.00584149, 0.000878787)
_CALF_MOMENTS = (0.0014901, 0.00146356, 5.31397e-05)
_LEFT_THIGH_QUAT = (0.829533, 0.0847635, -0.0200632, 0.551623)
_RIGHT_THIGH_QUAT = (0.551623, -0.0200632, 0.0847635, 0.829533)
_LEFT_CALF_QUAT = (0.710672, 0.00154099, -0.00450087, 0.703508)
_RIGHT_CALF_QUAT = (0.703508, -0.00450087, 0.00154099, 0.710672)
FACT_INERTIA = {
    "base": ((0.107027, 0.0980771, 0.0244531), (-0.000543471, 0.713435, -0.00173769, 0.700719)),
    "FL_hip": (_HIP_MOMENTS, (0.497014, 0.499245, 0.505462, 0.498237)),
    "FR_hip": (_HIP_MOMENTS, (0.498237, 0.505462, 0.499245, 0.497014)),
    "RL_hip": (_HIP_MOMENTS, (0.505462, 0.498237, 0.497014, 0.499245)),
    "RR_hip": (_HIP_MOMENTS, (0.499245, 0.497014, 0.498237, 0.505462)),
    "FL_thigh": (_THIGH_MOMENTS, _LEFT_THIGH_QUAT),
    "RL_thigh": (_THIGH_MOMENTS, _LEFT_THIGH_QUAT),
    "FR_thigh": (_THIGH_MOMENTS, _RIGHT_THIGH_QUAT),
    "RR_thigh": (_THIGH_MOMENTS, _RIGHT_THIGH_QUAT),
    "FL_calf": (_CALF_MOMENTS, _LEFT_CALF_QUAT),
    "RL_calf": (_CALF_MOMENTS, _LEFT_CALF_QUAT),
    "FR_calf": (_CALF_MOMENTS, _RIGHT_CALF_QUAT),
    "RR_calf": (_CALF_MOMENTS, _RIGHT_CALF_QUAT),
}
# The whole robot's roll, pitch and yaw moments about its centre of mass at the home pose (the inertia issue:
# about 0.173 / 0.483 / 0.534 kg*m^2; with the moments on the body axes it was 0.255 / 0.483 / 0.451).
HOME_ROLL_PITCH_YAW = (0.173, 0.483, 0.534)  # kg*m^2


def _rotation(quat) -> np.ndarray:
    q = np.asarray(quat, dtype=float)
    matrix = np.zeros(9)
    mujoco.mju_quat2Mat(matrix, q / np.linalg.norm(q))
    return matrix.reshape(3, 3)


def _body_frame_inertia(moments, quat) -> np.ndarray:
    """3x3 inertia tensor about the body's centre of mass, in the body frame: R diag(moments) R^T."""
    rotation = _rotation(quat)
    return rotation @ np.diag(moments) @ rotation.T


def test_every_body_inertia_tensor_matches_the_facts_in_its_body_frame(model):
    assert len(FACT_INERTIA) == model.nbody - 1
    for name, (moments, quat) in FACT_INERTIA.items():
        body = model.body(name)
        tensor = _body_frame_inertia(body.inertia, body.iquat)
        np.testing.assert_allclose(tensor, _body_frame_inertia(moments, quat), atol=1e-6, err_msg=name)


def test_base_roll_moment_is_its_smallest(model):
    """The trunk is long along x, so it turns most easily about x (facts: about 0.0245, 0.0981, 0.1070)."""
    base = model.body(robot.BASE_BODY)
    xx, yy, zz = np.diag(_body_frame_inertia(base.inertia, base.iquat))
    assert xx < yy < zz
    np.testing.assert_allclose([xx, yy, zz], [0.0245, 0.0981, 0.1070], atol=2e-4)


def test_whole_robot_inertia_about_its_centre_of_mass_at_home(model):
    """MuJoCo's com-based inertias (cinert: xx yy zz xy xz yz, mass x offset, mass) summed over the bodies are
    the robot's inertia about its centre of mass, in the world frame (= the base frame at home)."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(robot.HOME_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    total = data.cinert[1:].sum(axis=0)
    np.testing.assert_allclose(total[6:9], 0.0, atol=1e-9)  # first moment about the centre of mass
    np.testing.assert_allclose(total[:3], HOME_ROLL_PITCH_YAW, rtol=0.03)


# --- standing on flat ground ---------------------------------------------------------------------


@dataclass(frozen=True)
class StandRun:
    min_height: float  # m
    min_upright: float  # z-component of the base z-axis (1 = upright)
    base_drift: float  # m, horizontal base displacement over the whole run
    base_drift_settled: float  # m, horizontal base displacement after the first 2 s
    max_foot_slip: float  # m, horizontal displacement of the worst foot
    touch: np.ndarray  # N, final foot touch forces in LEGS order
    weight: float  # N


@pytest.fixture(scope="module")
def stand_run() -> StandRun:
    m = robot.flat_ground_spec().compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(robot.HOME_KEYFRAME).id)
    robot.set_pd_actuators(m, STAND_KP, STAND_KD)
    d.ctrl[robot.actuator_ids(m)] = robot.HOME_JOINT_POSITIONS
    mujoco.mj_forward(m, d)
    base = m.body(robot.BASE_BODY).id
    feet = robot.site_ids(m, robot.FOOT_SITES)
    feet0, base0 = d.site_xpos[feet, :2].copy(), d.xpos[base, :2].copy()
    min_height = min_upright = np.inf
    steps = int(round(STAND_TIME / m.opt.timestep))
    settle = int(round(2.0 / m.opt.timestep))
    for k in range(steps):
        mujoco.mj_step(m, d)
        min_height = min(min_height, d.xpos[base, 2])
        min_upright = min(min_upright, d.xmat[base, 8])
        if k + 1 == settle:
            base_settled = d.xpos[base, :2].copy()
    touch = np.array([d.sensordata[robot.sensor_slice(m, s)][0] for s in robot.FOOT_TOUCH_SENSORS])
    return StandRun(
        min_height=float(min_height),
        min_upright=float(min_upright),
        base_drift=float(np.linalg.norm(d.xpos[base, :2] - base0)),
        base_drift_settled=float(np.linalg.norm(d.xpos[base, :2] - base_settled)),
        max_foot_slip=float(np.linalg.norm(d.site_xpos[feet, :2] - feet0, axis=1).max()),
        touch=touch,
        weight=float(m.body_subtreemass[base] * GRAVITY),
    )


def test_stands_at_height(stand_run):
    assert stand_run.min_height > 0.2


def test_stands_upright(stand_run):
    assert stand_run.min_upright > 0.9


def test_stands_in_place(stand_run):
    # Under kp = 40 the legs sag ~3 cm in the first second, which shifts the base ~6 cm back
    # relative to the feet; after that the robot must stay put and the feet must not slide.
    assert stand_run.base_drift < 0.08
    assert stand_run.base_drift_settled < 0.03
    assert stand_run.max_foot_slip < 0.04


def test_all_feet_carry_the_weight(stand_run):
    assert np.all(stand_run.touch > 0), stand_run.touch
    assert stand_run.touch.sum() == pytest.approx(stand_run.weight, rel=0.2)


# --- actuator modes ------------------------------------------------------------------------------


def test_pd_actuator_force_law():
    m = robot.flat_ground_spec().compile()
    d = mujoco.MjData(m)
    kp = np.linspace(20.0, 42.0, 12)
    kd = np.linspace(0.5, 1.6, 12)
    robot.set_pd_actuators(m, kp, kd)
    act, jq, jv = robot.actuator_ids(m), robot.joint_qpos_addresses(m), robot.joint_dof_addresses(m)
    np.testing.assert_allclose(m.actuator_ctrlrange[act], robot.JOINT_RANGES)
    mujoco.mj_resetDataKeyframe(m, d, m.key(robot.HOME_KEYFRAME).id)
    rng = np.random.default_rng(0)
    d.qvel[jv] = rng.normal(scale=0.5, size=12)
    d.ctrl[act] = robot.HOME_JOINT_POSITIONS + rng.normal(scale=0.05, size=12)
    mujoco.mj_forward(m, d)
    expected = kp * (d.ctrl[act] - d.qpos[jq]) - kd * d.qvel[jv]
    np.testing.assert_allclose(d.actuator_force[act], expected, rtol=1e-9, atol=1e-9)
    # a far target saturates at the torque limit
    d.qvel[:] = 0
    d.ctrl[act] = robot.JOINT_RANGES[:, 1]
    mujoco.mj_forward(m, d)
    assert np.all(np.abs(d.actuator_force[act]) <= robot.TORQUE_LIMITS + 1e-9)
    thigh = robot.ACTUATOR_NAMES.index("FL_thigh")
    assert d.actuator_force[act][thigh] == pytest.approx(robot.TORQUE_LIMITS[thigh])


def test_torque_mode_collapses():
    m = robot.flat_ground_spec().compile()
    d = mujoco.MjData(m)
    robot.set_pd_actuators(m, STAND_KP, STAND_KD)
    robot.set_torque_actuators(m)
    act = robot.actuator_ids(m)
    np.testing.assert_allclose(m.actuator_ctrlrange[act, 1], robot.TORQUE_LIMITS)
    mujoco.mj_resetDataKeyframe(m, d, m.key(robot.HOME_KEYFRAME).id)
    d.ctrl[:] = 0.0
    mujoco.mj_step(m, d, nstep=int(round(2.0 / m.opt.timestep)))
    assert d.xpos[m.body(robot.BASE_BODY).id, 2] < 0.15
    # torque mode passes ctrl straight through
    d.ctrl[act] = 0.5 * robot.TORQUE_LIMITS
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.actuator_force[act], 0.5 * robot.TORQUE_LIMITS)


@pytest.mark.parametrize(
    ("kp", "kd", "match"),
    [
        (-35.0, 1.0, "kp must be finite and > 0"),
        (35.0, 0.0, "kd must be finite and > 0"),
        (np.full(12, 35.0), np.nan, "kd must be finite"),
        (np.full(11, 35.0), 1.0, r"kp must be a scalar or have shape \(12,\)"),
    ],
)
def test_set_pd_actuators_rejects_bad_gains(kp, kd, match):
    m = robot.load_robot_spec().compile()
    with pytest.raises(ValueError, match=match):
        robot.set_pd_actuators(m, kp, kd)


def test_missing_names_raise_key_error():
    spec = robot.load_robot_spec()
    spec.actuator("FL_calf").name = "renamed"
    spec.joint("RR_thigh_joint").name = "renamed_joint"
    spec.actuator("RR_thigh").target = "renamed_joint"
    m = spec.compile()
    with pytest.raises(KeyError, match="actuator 'FL_calf'"):
        robot.actuator_ids(m)
    with pytest.raises(KeyError, match="joint 'RR_thigh_joint'"):
        robot.joint_qpos_addresses(m)
    with pytest.raises(KeyError, match="geom 'nope'"):
        robot.geom_ids(m, ["nope"])
    with pytest.raises(KeyError, match="actuator 'FL_calf'"):
        robot.set_pd_actuators(m, STAND_KP, STAND_KD)


def test_missing_asset_file(monkeypatch, tmp_path):
    missing = tmp_path / "nope.xml"
    monkeypatch.setattr(robot, "ASSET_PATH", missing)
    with pytest.raises(FileNotFoundError, match="nope.xml"):
        robot.load_robot_spec()


def _inertia_tensor(model, body: int) -> np.ndarray:
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, model.body_iquat[body])
    rotation = rotation.reshape(3, 3)
    return rotation @ np.diag(model.body_inertia[body]) @ rotation.T


@pytest.mark.parametrize("left, right", [("FL", "FR"), ("RL", "RR")])
def test_left_and_right_legs_mirror_each_other(model, left, right):
    """No asymmetry in the model can explain a lopsided gait: each right-leg body, joint and geom is its left
    twin mirrored in the sagittal plane (y -> -y; the inertia tensor's xy and yz products flip sign)."""
    mirror = np.diag([1.0, -1.0, 1.0])
    for part in ("hip", "thigh", "calf"):
        a, b = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_{part}") for leg in (left, right))
        np.testing.assert_allclose(model.body_pos[b], mirror @ model.body_pos[a], atol=1e-9, err_msg=part)
        np.testing.assert_allclose(model.body_ipos[b], mirror @ model.body_ipos[a], atol=1e-9, err_msg=part)
        np.testing.assert_allclose(_inertia_tensor(model, b), mirror @ _inertia_tensor(model, a) @ mirror,
                                   atol=1e-9, err_msg=part)
        assert model.body_mass[a] == model.body_mass[b]
        ja, jb = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{part}_joint") for leg in (left, right))
        np.testing.assert_array_equal(model.jnt_range[ja], model.jnt_range[jb])
        geoms_a = np.flatnonzero(model.geom_bodyid == a)
        geoms_b = np.flatnonzero(model.geom_bodyid == b)
        assert len(geoms_a) == len(geoms_b)
        for ga, gb in zip(geoms_a, geoms_b, strict=True):
            np.testing.assert_allclose(model.geom_pos[gb], mirror @ model.geom_pos[ga], atol=1e-9)
            np.testing.assert_array_equal(model.geom_size[ga], model.geom_size[gb])
            np.testing.assert_array_equal(model.geom_friction[ga], model.geom_friction[gb])
    for index in range(model.nu):  # actuators: same limits on both sides
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, index)
        if name.startswith(left):
            twin = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, right + name[len(left):])
            np.testing.assert_array_equal(model.actuator_forcerange[index], model.actuator_forcerange[twin])
