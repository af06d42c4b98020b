"""The left-right mirror maps (pipeline/env/mirror.py) against MuJoCo: the observation of a mirrored state on a
mirrored terrain is the mirror of the observation."""

import mujoco
import numpy as np
import pytest
import torch

from pipeline import robot
from pipeline.env.mirror import ACTION_MIRROR, FIELD_RULES, SignedPermutation, observation_mirror
from pipeline.env.observation_table import TABLE, Sources
from pipeline.env.observations import ObservationLayout
from pipeline.env.randomization import PhysicalParameters
from pipeline.env.sensing import RobotIndices, body_grid, measure
from pipeline.env.terrain_sampling import TerrainStack
from pipeline.params.env import ObservationParams
from pipeline.scene import TERRAIN_GEOM, add_ground_contact_sensors, build_scene
from pipeline.terrain.heightfield import Heightfield

VECTOR = np.array([1.0, -1.0, 1.0])
PSEUDOVECTOR = np.array([-1.0, 1.0, -1.0])


def symmetric_terrain() -> Heightfield:
    """Relief along x and across y, even in y, so that the world is its own mirror image and a foot off the
    centre line sees different heights on its left and right."""
    resolution = 0.05
    x = np.arange(-40, 41) * resolution
    y = np.arange(-20, 21) * resolution
    xx, yy = np.meshgrid(x, y)
    heights = 0.03 * np.cos(2 * np.pi * xx / 1.1) + 0.2 * yy**2 + 0.02 * np.cos(2 * np.pi * xx / 0.7) * np.cos(
        2 * np.pi * yy / 0.5)
    return Heightfield(heights - heights.min(), resolution)


def mirrored_state(qpos: np.ndarray, qvel: np.ndarray, indices: RobotIndices) -> tuple[np.ndarray, np.ndarray]:
    """The state reflected in the world's x-z plane (the free joint's linear velocity is in the world frame,
    its angular velocity in the body frame)."""
    qpos, qvel = qpos.copy(), qvel.copy()
    qpos[:3] *= VECTOR
    qpos[3:7] *= np.array([1.0, -1.0, 1.0, -1.0])  # (w, x, y, z): the reflected rotation
    home = robot.HOME_JOINT_POSITIONS
    qpos[indices.joint_qpos] = ACTION_MIRROR.apply(qpos[indices.joint_qpos] - home) + home
    qvel[:3] *= VECTOR
    qvel[3:6] *= PSEUDOVECTOR
    qvel[indices.joint_dof] = ACTION_MIRROR.apply(qvel[indices.joint_dof])
    return qpos, qvel


def observe(model, qpos, qvel, indices, stack, params, last_action, command) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
    measurements = measure(data.qpos[None], data.qvel[None], data.sensordata[None], data.qfrc_actuator[None],
                           indices, stack, np.zeros(1, dtype=np.intp), body_grid(params.terrain_reach))
    physics = PhysicalParameters(np.array([0.8]), np.array([1.5]), np.array([0.9]))
    sources = Sources(measurements, physics=physics, last_action=last_action[None], command=np.array([command]))
    layout = ObservationLayout(params)
    return np.concatenate([layout.values(group, sources) for group in layout.groups], axis=1)[0]


def plane_scene() -> mujoco.MjModel:
    """The Go2 on an infinite plane named like the terrain geom, with the ground contact sensors."""
    spec = robot.load_robot_spec()
    spec.worldbody.add_geom(name=TERRAIN_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5.0, 5.0, 0.1], contype=0,
                            conaffinity=1)
    add_ground_contact_sensors(spec)
    return spec.compile()


def random_states(model: mujoco.MjModel, indices: RobotIndices, count: int, seed: int):
    """`count` (qpos, qvel, last action, command): a tilted base, bent legs, the lowest foot 5 mm into z = 0."""
    generator = np.random.default_rng(seed)
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) for name in robot.FOOT_GEOMS]
    for _ in range(count):
        qpos = model.qpos0.copy()
        qpos[:3] = (generator.uniform(-0.5, 0.5), generator.uniform(0.05, 0.3), 0.33)
        quat = np.array([1.0, *generator.normal(0, 0.1, 3)])
        qpos[3:7] = quat / np.linalg.norm(quat)
        qpos[indices.joint_qpos] = robot.HOME_JOINT_POSITIONS + generator.normal(0, 0.15, 12)
        data = mujoco.MjData(model)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        qpos[2] -= min(data.geom_xpos[feet, 2] - model.geom_size[feet, 0]) + 0.005
        yield qpos, generator.normal(0, 0.5, model.nv), generator.uniform(-1, 1, 12), generator.uniform(-0.5, 0.5)


def mirrored_pairs(model, field: Heightfield, params: ObservationParams, seed: int):
    """Per random state: (observation of the mirrored state, mirror of the observation), and the layout."""
    indices, stack, layout = RobotIndices(model), TerrainStack([field]), ObservationLayout(params)
    mirror = observation_mirror(layout)
    pairs = []
    for qpos, qvel, last_action, command in random_states(model, indices, 6, seed):
        observed = observe(model, qpos, qvel, indices, stack, params, last_action, command)
        twin_qpos, twin_qvel = mirrored_state(qpos, qvel, indices)
        twin = observe(model, twin_qpos, twin_qvel, indices, stack, params, ACTION_MIRROR.apply(last_action), -command)
        pairs.append((twin, mirror.apply(observed)))
    return pairs, layout


@pytest.mark.parametrize("imu", [True, False])
def test_mirrored_state_on_mirrored_relief_observes_the_mirrored_observation(imu: bool) -> None:
    """Every field but the contact forces. MuJoCo splits each heightfield cell into two triangles along one
    diagonal, which the reflection does not map onto itself: a foot and its mirror image can touch different
    numbers of triangles (measured: forces 0.4-3 N apart of 8-56 N, even on a flat heightfield), so forces are
    checked on a plane below."""
    pairs, layout = mirrored_pairs(build_scene(symmetric_terrain()), symmetric_terrain(),
                                   ObservationParams(imu_in_proprio=imu), seed=7)
    exact = np.ones(layout.size, dtype=bool)
    exact[layout.slices["privileged.foot_force"]] = False
    for twin, expected in pairs:
        np.testing.assert_allclose(twin[exact], expected[exact], atol=1e-6)
    contacts = layout.slices["privileged.foot_contact"]
    assert any(twin[contacts].any() for twin, _ in pairs), "no foot touched the ground: contacts went untested"


def test_mirrored_state_on_a_plane_feels_the_mirrored_contact_forces() -> None:
    flat = Heightfield(np.zeros_like(symmetric_terrain().heights), symmetric_terrain().resolution)
    pairs, layout = mirrored_pairs(plane_scene(), flat, ObservationParams(), seed=8)
    forces = layout.slices["privileged.foot_force"]
    for twin, expected in pairs:  # the solver stops after a few iterations: forces agree to about 0.01 N
        np.testing.assert_allclose(twin, expected, atol=0.05)
    assert max(np.abs(twin[forces]).max() for twin, _ in pairs) > 5.0, "no contact force: forces went untested"


def test_maps_are_involutions() -> None:
    layout = ObservationLayout(ObservationParams())
    for mirror in (ACTION_MIRROR, observation_mirror(layout)):
        values = np.random.default_rng(0).normal(size=(3, mirror.size))
        np.testing.assert_array_equal(mirror.apply(mirror.apply(values)), values)
        tensor = torch.as_tensor(values, dtype=torch.float32)
        np.testing.assert_allclose(mirror.apply(tensor).numpy(), mirror.apply(values).astype(np.float32))


def test_the_action_mirror_swaps_legs_and_negates_hips() -> None:
    names = robot.ACTUATOR_NAMES
    fl_hip, fr_hip, fl_thigh, fr_thigh = (names.index(n) for n in ("FL_hip", "FR_hip", "FL_thigh", "FR_thigh"))
    assert ACTION_MIRROR.source[fl_hip] == fr_hip and ACTION_MIRROR.sign[fl_hip] == -1
    assert ACTION_MIRROR.source[fl_thigh] == fr_thigh and ACTION_MIRROR.sign[fl_thigh] == 1


def test_every_table_field_has_a_rule() -> None:
    assert {field.key for field in TABLE} == set(FIELD_RULES)


def test_a_field_without_a_rule_is_named(monkeypatch) -> None:
    monkeypatch.delitem(FIELD_RULES, "privileged.heading")
    with pytest.raises(KeyError, match="privileged.heading"):
        observation_mirror(ObservationLayout(ObservationParams()))


def test_bad_permutations_and_shapes_are_refused() -> None:
    with pytest.raises(ValueError, match="not a signed permutation"):
        SignedPermutation(np.array([0, 0]), np.ones(2))
    with pytest.raises(ValueError, match="signs must be"):
        SignedPermutation(np.array([1, 0]), np.array([1.0, 0.5]))
    with pytest.raises(ValueError, match="12 columns"):
        ACTION_MIRROR.apply(np.zeros((2, 11)))
