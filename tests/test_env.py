"""Invariants of the batched Go2 task (pipeline/env): layout, finiteness, determinism, the SB3 VecEnv and
gymnasium contracts, curriculum, domain randomization, actions, parameter errors and spawning.

Everything runs on 8 m x 3 m terrains with 1-4 robots, so the module takes seconds.
"""

import warnings

import gymnasium
import mujoco
import numpy as np
import pytest
from env_fixtures import env_params, random_actions, terrains  # noqa: F401  (terrains is a fixture)

import pipeline.env  # noqa: F401  (registers quadrl/Go2Terrain-v0)
from pipeline import robot
from pipeline.env.core import LocomotionCore
from pipeline.env.curriculum import Curriculum
from pipeline.env.gym_env import Go2TerrainEnv
from pipeline.env.stance import zero_action_stance
from pipeline.env.stepping import SimulationUnstableError
from pipeline.errors import PipelineError
from pipeline.env.observations import privileged
from pipeline.env.vec_env import Go2VecEnv
from pipeline.params import LEVEL_NAMES, ParamsError, validate_params
from pipeline.params.env import (
    ActionParams,
    CurriculumParams,
    EnvParams,
    ObservationParams,
    RandomizationParams,
    TerminationParams,
)
from pipeline.scene import TERRAIN_GEOM, build_scene
from pipeline.terrain.heightfield import Heightfield
from pipeline.terrain.store import TerrainSet

# Written out here, independently of the code: the sizes of every observation field.
PROPRIO_SIZES = {"joint_pos": 12, "joint_vel": 12, "last_action": 12, "imu_gravity": 3, "imu_gyro": 3}
COMMAND_SIZES = {"yaw_rate": 1}
PRIVILEGED_SIZES = {
    "base_lin_vel": 3,
    "base_ang_vel": 3,
    "gravity": 3,
    "heading": 2,
    "base_height": 1,
    "course_offset": 1,
    "foot_contact": 4,
    "foot_force": 12,
    "foot_terrain": 4 * 9,  # 4 feet x (centre + ring of 8)
    "body_terrain": 6 * 3,  # 6 x 3 grid
    "physics": 3,
}
FOOT_RADIUS = 0.022  # m, assets/go2.xml
SPAWN_CLEARANCE = 0.005  # m, lowest foot above the ground at reset
GO2_MASS = 15.2  # kg, shared/reference/go2_facts.md
GO2_TORQUE_LIMITS = [23.7, 23.7, 45.43] * 4  # N*m, hip thigh calf per leg, shared/reference/go2_facts.md
GRAVITY = 9.81


def _rollout(venv: Go2VecEnv, actions: np.ndarray):
    """Step through `actions`; return stacked obs (T+1, N, D), rewards (T, N), dones (T, N) and the infos."""
    observations, rewards, dones, infos = [venv.reset()], [], [], []
    for action in actions:
        obs, reward, done, info = venv.step(action)
        observations.append(obs)
        rewards.append(reward)
        dones.append(done)
        infos.append(info)
    return np.array(observations), np.array(rewards), np.array(dones), infos


# --- 1. observation layout -----------------------------------------------------------------------


def test_teacher_layout_is_proprio_command_privileged_and_matches_the_space(terrains):
    venv = Go2VecEnv(env_params(2), terrains)
    layout = venv.layout
    assert layout.groups == ("proprio", "command", "privileged")
    expected = [
        (group, n, s) for group, sizes in (("proprio", PROPRIO_SIZES), ("command", COMMAND_SIZES),
                                           ("privileged", PRIVILEGED_SIZES)) for n, s in sizes.items()
    ]
    assert [(f.group, f.name, f.size) for f in layout.fields] == expected
    start = 0
    for field in layout.fields:  # contiguous, in order, each of its declared size
        assert layout.slices[f"{field.group}.{field.name}"] == slice(start, start + field.size)
        assert field.unit.strip() and len(field.description) > 10
        start += field.size
    assert start == layout.size == venv.observation_space.shape[0] == 42 + 1 + sum(PRIVILEGED_SIZES.values())
    assert layout.group_slice("proprio") == slice(0, 42)
    assert layout.group_slice("command") == slice(42, 43)
    assert layout.group_slice("privileged") == slice(43, layout.size)
    obs = venv.reset()
    assert obs.shape == (2, layout.size) and obs.dtype == np.float32
    assert venv.observation_space.contains(obs[0])
    # The privileged group the core computes has exactly the width the layout documents.
    width = privileged(venv.core.measurements, venv.core.physics).shape[1]
    assert width == sum(PRIVILEGED_SIZES.values()) == layout.group_slice("privileged").stop - 43
    assert [entry["key"] for entry in layout.as_dict()] == list(layout.slices)


@pytest.mark.parametrize(
    ("groups", "imu", "size"),
    [
        (("proprio",), True, 42),
        (("command", "proprio"), True, 43),
        (("proprio",), False, 36),
        (("privileged",), True, sum(PRIVILEGED_SIZES.values())),
        (("privileged", "proprio"), False, 36 + sum(PRIVILEGED_SIZES.values())),
    ],
)
def test_selected_groups_give_only_their_fields(terrains, groups, imu, size):
    venv = Go2VecEnv(env_params(2, observation=ObservationParams(groups=groups, imu_in_proprio=imu)), terrains)
    assert venv.layout.size == size == venv.observation_space.shape[0] == venv.reset().shape[1]
    assert {f.group for f in venv.layout.fields} == set(groups)
    names = [f.name for f in venv.layout.fields]
    assert ("imu_gyro" in names) == (imu and "proprio" in groups)
    assert venv.layout.group_slice(groups[0]).start == 0
    missing = {"proprio", "command", "privileged"} - set(groups)
    for group in missing:
        with pytest.raises(KeyError, match=group):
            venv.layout.group_slice(group)


def test_observation_fields_hold_what_they_document(terrains):
    """Last action, physics and foot contacts read back as documented; the stance carries the robot's weight."""
    params = env_params(2, randomization=RandomizationParams(enabled=False))
    venv = Go2VecEnv(params, terrains)
    venv.reset()
    layout = venv.layout
    for _ in range(60):  # settle on the ground in the home pose
        obs, *_ = venv.step(np.zeros((2, 12)))
    action = np.linspace(-0.5, 0.5, 12)[None].repeat(2, 0)
    obs, *_ = venv.step(action)
    np.testing.assert_allclose(obs[:, layout.slices["proprio.last_action"]], action, atol=1e-6)
    np.testing.assert_allclose(obs[:, layout.slices["privileged.physics"]], [[1.0, 0.0, 1.0]] * 2)
    contact = obs[:, layout.slices["privileged.foot_contact"]]
    assert set(np.unique(contact)) <= {0.0, 1.0}
    force_z = obs[:, layout.slices["privileged.foot_force"]].reshape(2, 4, 3)[:, :, 2]
    assert np.all(force_z >= -1e-6)  # the ground pushes up
    assert np.all((force_z > 1.0) == (contact > 0))
    np.testing.assert_allclose(force_z.sum(axis=1), GO2_MASS * GRAVITY, rtol=0.25)
    gravity = obs[:, layout.slices["privileged.gravity"]]
    np.testing.assert_allclose(np.linalg.norm(gravity, axis=1), 1.0, atol=1e-5)
    assert np.all(gravity[:, 2] < -0.95)  # standing upright


@pytest.mark.parametrize("reach", [0.8, 0.3])
def test_body_terrain_grid_reaches_as_far_as_the_parameter(reach):
    """On a uniform 0.1 ramp, each grid point reads the ramp's rise between it and the base: the rows lie
    evenly from 0.2 m behind the base to `reach` ahead of it, the columns at y = -0.2, 0, 0.2 m."""
    slope = 0.1
    x = np.arange(81) * 0.1 - 4.0
    ramp = Heightfield(np.tile(slope * x, (31, 1)), 0.1)
    ramp_terrains = TerrainSet({name: ramp for name in LEVEL_NAMES}, spawn_x=-3.0, metadata={})
    params = env_params(2, observation=ObservationParams(terrain_reach=reach))
    venv = Go2VecEnv(params, ramp_terrains)
    obs = venv.reset()
    layout = venv.layout
    rows, columns = np.linspace(-0.2, reach, 6), np.array([-0.2, 0.0, 0.2])
    cos, sin = obs[:, layout.slices["privileged.heading"]].T
    forward = cos[:, None] * np.repeat(rows, 3)[None] - sin[:, None] * np.tile(columns, 6)[None]
    base_height = obs[:, layout.slices["privileged.base_height"]]
    grid = obs[:, layout.slices["privileged.body_terrain"]]
    np.testing.assert_allclose(base_height - grid, slope * forward, atol=1e-4)
    description = next(f.description for f in layout.fields if f.name == "body_terrain")
    assert f"-0.2..{reach:g}" in description


def test_terrain_reach_behind_the_grid_is_refused():
    with pytest.raises(ParamsError, match="env.observation.terrain_reach"):
        validate_params({"env": {"observation": {"terrain_reach": -0.3}}}, "params.yaml")


# --- 2. finiteness and no constant element -----------------------------------------------------


def test_random_episode_is_finite_and_no_observation_element_is_constant(terrains):
    """4 robots on levels drawn among all four, random actions, default randomization."""
    params = env_params(4, curriculum=CurriculumParams(initial_level="hills_rough"))
    venv = Go2VecEnv(params, terrains, seed=1)
    observations, rewards, dones, _ = _rollout(venv, random_actions(0, 300, 4))
    assert np.all(np.isfinite(observations)) and np.all(np.isfinite(rewards))
    samples = observations.reshape(-1, observations.shape[-1])
    std = samples.std(axis=0)
    constant = [key for key, s in venv.layout.slices.items() if np.any(std[s] == 0.0)]
    assert constant == []  # no element is excluded: each one moves over (time, robot)
    physics = observations[0, :, venv.layout.slices["privileged.physics"]]
    assert np.all(physics.std(axis=0) > 0)  # randomized per robot from the first reset


# --- 3. determinism ----------------------------------------------------------------------------


def test_same_seed_same_trajectory_any_thread_count(terrains):
    actions = random_actions(3, 80, 4)
    short = TerminationParams(episode_length_s=0.5)  # episodes end and auto-reset inside the run
    runs = [
        _rollout(Go2VecEnv(env_params(4, num_threads=threads, termination=short), terrains, seed=7), actions)
        for threads in (2, 2, 1)
    ]
    assert runs[0][2].any()  # some episodes ended
    for other in runs[1:]:
        for a, b in zip(runs[0][:3], other[:3], strict=True):
            np.testing.assert_array_equal(a, b)


def test_different_seeds_give_different_resets(terrains):
    first = Go2VecEnv(env_params(3), terrains, seed=0).reset()
    second = Go2VecEnv(env_params(3), terrains, seed=100).reset()
    assert np.all(np.any(first != second, axis=1))
    # Within one env every robot starts differently (spawn y, yaw, joint noise, physics).
    assert len({row.tobytes() for row in first}) == 3


# --- 4. auto-reset (SB3 VecEnv contract) -------------------------------------------------------


def test_time_limit_auto_reset_gives_terminal_observation_and_episode_summary(terrains):
    steps = 10
    short = env_params(3, termination=TerminationParams(episode_length_s=steps * 0.02))
    long = env_params(3, termination=TerminationParams(episode_length_s=1.0))
    venv, reference = Go2VecEnv(short, terrains, seed=4), Go2VecEnv(long, terrains, seed=4)
    venv.reset(), reference.reset()
    total = np.zeros(3)
    for k in range(1, steps + 1):
        obs, reward, done, infos = venv.step(np.zeros((3, 12)))
        ref_obs, ref_reward, _, _ = reference.step(np.zeros((3, 12)))
        total += reward
        assert done.dtype == bool and reward.dtype == np.float32
        if k < steps:
            assert not done.any() and all("terminal_observation" not in info for info in infos)
    assert done.all()
    np.testing.assert_array_equal(reward, ref_reward)  # the reward of the last step, before the reset
    assert venv.get_attr("episode_step") == [0, 0, 0]
    for i, info in enumerate(infos):
        # The terminal observation is the one an unreset run sees at that step; obs[i] is the reset's.
        np.testing.assert_array_equal(info["terminal_observation"], ref_obs[i])
        assert np.any(info["terminal_observation"] != obs[i])
        assert info["TimeLimit.truncated"] is True
        episode = info["episode"]
        assert {"r", "l", "terms", "distance", "fell", "level", "contact_fraction"} <= set(episode)
        assert episode["l"] == steps and episode["fell"] is False and episode["level"] in LEVEL_NAMES
        assert episode["r"] == pytest.approx(total[i], rel=1e-5, abs=1e-5)
        assert sum(episode["terms"].values()) == pytest.approx(episode["r"], rel=1e-9, abs=1e-9)
        assert set(episode["terms"]) == set(venv.core.reward_function.term_names)
        assert len(episode["contact_fraction"]) == 4 and all(0 <= c <= 1 for c in episode["contact_fraction"])
        assert np.isfinite(episode["distance"])
    # The returned rows are reset observations: their last action is zero again.
    last_action = obs[:, venv.layout.slices["proprio.last_action"]]
    np.testing.assert_array_equal(last_action, 0.0)


def test_fall_ends_the_episode_as_terminated_not_truncated(terrains):
    params = env_params(2, termination=TerminationParams(min_base_height=0.5))  # the base stands at ~0.3 m
    venv = Go2VecEnv(params, terrains)
    venv.reset()
    obs, reward, done, infos = venv.step(np.zeros((2, 12)))
    assert done.all()
    for info in infos:
        assert info["TimeLimit.truncated"] is False
        assert info["episode"]["fell"] is True and info["episode"]["l"] == 1
        assert "terminal_observation" in info
    assert venv.get_attr("episode_step") == [0, 0]


# --- 5. the gymnasium env ------------------------------------------------------------------------

ALLOWED_CHECKER_WARNINGS = ("infinity", "not having a spec")  # inf obs bounds; no render modes to test


def _only_allowed(caught) -> list[str]:
    return [str(w.message) for w in caught if not any(a in str(w.message) for a in ALLOWED_CHECKER_WARNINGS)]


def test_gymnasium_and_sb3_env_checkers_pass(terrains):
    from gymnasium.utils.env_checker import check_env as gymnasium_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    params = env_params(1, termination=TerminationParams(episode_length_s=0.5))
    for check in (gymnasium_check_env, sb3_check_env):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check(Go2TerrainEnv(params, terrains=terrains))
        assert _only_allowed(caught) == []


def test_gymnasium_make_builds_the_registered_env(terrains):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make("quadrl/Go2Terrain-v0", terrains=terrains)
        obs, info = env.reset(seed=3)
        obs2, reward, terminated, truncated, info2 = env.step(env.action_space.sample())
    assert _only_allowed(caught) == []
    assert isinstance(env.unwrapped, Go2TerrainEnv)
    assert obs.shape == env.observation_space.shape and np.isfinite(reward)
    assert info["terrain_level"] in LEVEL_NAMES and set(info2["terms"]) >= {"forward_velocity"}
    env.close()


def _assert_same_summary(batched: dict, single: dict) -> None:
    """Episode summaries equal; float sums to 1e-12 relative: numpy's row sums of an (N, 12) array round
    differently for N = 1 and N = 3 in the last bit (see the report), the trajectory itself is bitwise equal."""
    assert batched.keys() == single.keys()
    for key, value in batched.items():
        if key in ("terms", "r", "mean_squared_torque"):
            assert single[key] == pytest.approx(value, rel=1e-12, abs=1e-15)
        else:
            assert single[key] == value, key


def test_gym_env_equals_robot_0_of_the_vec_env_across_episode_ends(terrains):
    params = env_params(
        3, termination=TerminationParams(episode_length_s=0.5), curriculum=CurriculumParams(initial_level="hills_rough")
    )
    seed = 11
    venv = Go2VecEnv(params, terrains, seed=99)
    genv = Go2TerrainEnv(params, terrains=terrains)
    venv.seed(seed)
    vobs = venv.reset()
    gobs, _ = genv.reset(seed=seed)
    np.testing.assert_array_equal(vobs[0], gobs)
    ends = 0
    for action in random_actions(5, 200, 3):
        vobs, vreward, vdone, vinfos = venv.step(action)
        gobs, greward, terminated, truncated, ginfo = genv.step(action[0])
        assert np.float32(greward) == vreward[0]
        assert bool(vdone[0]) == (terminated or truncated)
        if vdone[0]:
            ends += 1
            np.testing.assert_array_equal(vinfos[0]["terminal_observation"], gobs)
            assert vinfos[0]["TimeLimit.truncated"] == truncated
            _assert_same_summary(vinfos[0]["episode"], ginfo["episode"])
            gobs, _ = genv.reset()
        np.testing.assert_array_equal(vobs[0], gobs)
    assert ends >= 7


# --- 6. seeding through VecEnv.seed ---------------------------------------------------------------


def test_vec_env_seed_applies_at_the_next_reset_only(terrains):
    venv = Go2VecEnv(env_params(3), terrains)
    venv.seed(5)
    first = venv.reset()
    venv.seed(5)
    again = venv.reset()
    np.testing.assert_array_equal(first, again)
    continued = venv.reset()  # the seed is consumed: the streams go on
    assert np.all(np.any(continued != first, axis=1))
    # Robot i got seed 5 + i: a fresh env seeded 6 starts its robot 0 like robot 1 here.
    other = Go2VecEnv(env_params(2), terrains)
    other.seed(6)
    np.testing.assert_array_equal(other.reset()[0], first[1])


# --- 7. get_attr / set_attr / env_method ---------------------------------------------------------


def test_get_attr_set_attr_env_method(terrains):
    params = env_params(3, curriculum=CurriculumParams(mode="fixed", level="gentle_slopes"))
    venv = Go2VecEnv(params, terrains)
    venv.reset()
    assert venv.get_attr("level") == ["gentle_slopes"] * 3
    venv.env_method("set_level", "steep_slopes", indices=[1])
    assert venv.get_attr("level", [1]) == ["gentle_slopes"]  # from its next episode on
    venv.reset()
    assert venv.get_attr("level") == ["gentle_slopes", "steep_slopes", "gentle_slopes"]
    # Robot 1 really simulates on the steep heightfield.
    steep = venv.core.level_models[LEVEL_NAMES.index("steep_slopes")]
    np.testing.assert_array_equal(venv.core.batch.get_model(1).hfield_data, steep.hfield_data)
    assert not np.array_equal(venv.core.batch.get_model(0).hfield_data, steep.hfield_data)
    # In fixed mode the level survives auto-resets.
    short = env_params(2, termination=TerminationParams(episode_length_s=0.04), curriculum=params.curriculum)
    venv = Go2VecEnv(short, terrains)
    venv.reset()
    venv.env_method("set_level", "hills_rough", indices=0)
    for _ in range(4):
        venv.step(np.zeros((2, 12)))
    assert venv.get_attr("level") == ["hills_rough", "gentle_slopes"]

    with pytest.raises(ValueError, match="'nope'"):
        venv.env_method("set_level", "nope", indices=[0])
    with pytest.raises(ValueError, match="'nope'"):
        venv.set_attr("level", "nope", indices=[0])
    physics = venv.get_attr("physics")
    assert len(physics) == 2 and set(physics[0]) == {"friction", "added_base_mass", "motor_strength"}
    assert physics[1]["friction"] == venv.core.physics.friction[1]
    assert venv.env_is_wrapped(gymnasium.Wrapper) == [False, False]


def test_env_method_reset_restarts_only_the_addressed_robot(terrains):
    venv = Go2VecEnv(env_params(3, randomization=RandomizationParams(push_velocity=0.0)), terrains)
    venv.reset()
    for _ in range(3):
        venv.step(np.zeros((3, 12)))
    qpos = venv.core.qpos.copy()
    (obs,) = venv.env_method("reset", indices=[1])
    assert venv.get_attr("episode_step") == [3, 0, 3]
    np.testing.assert_array_equal(venv.core.qpos[[0, 2]], qpos[[0, 2]])
    assert not np.array_equal(venv.core.qpos[1], qpos[1])
    assert obs.shape == (venv.core.layout.size,)
    np.testing.assert_array_equal(obs, venv.get_attr("obs", 1)[0])


def test_get_attr_obs_is_the_robots_own_row(terrains):
    venv = Go2VecEnv(env_params(3), terrains)
    observations = venv.reset()
    (first,) = venv.get_attr("obs", 0)
    assert first.shape == (venv.core.layout.size,)
    np.testing.assert_array_equal(first, observations[0])
    np.testing.assert_array_equal(np.stack(venv.get_attr("obs")), observations)


def test_set_attr_level_addresses_only_the_given_robots(terrains):
    venv = Go2VecEnv(env_params(3, curriculum=CurriculumParams(mode="fixed", level="flat")), terrains)
    venv.reset()
    venv.set_attr("level", "steep_slopes", indices=[2])
    venv.reset()
    assert venv.get_attr("level") == ["flat", "flat", "steep_slopes"]


@pytest.mark.parametrize("name", ["batch", "obs_history", "_core", "step"])
def test_unknown_robot_attributes_are_refused_with_what_is_supported(terrains, name):
    venv = Go2VecEnv(env_params(2), terrains)
    venv.reset()
    with pytest.raises(AttributeError, match=rf"no attribute '{name}'.*'level'.*'obs'.*methods.*'set_level', 'reset'"):
        venv.get_attr(name)
    assert not venv.has_attr(name) and venv.has_attr("level")
    with pytest.raises(AttributeError, match=rf"no method '{name}'.*'set_level', 'reset'"):
        venv.env_method(name, indices=[0])
    with pytest.raises(AttributeError, match=rf"'{name}' cannot be set; settable: \['level'\]"):
        venv.set_attr(name, 1, indices=[0])


def test_read_only_robot_attributes_and_properties_are_refused_where_they_do_not_apply(terrains):
    venv = Go2VecEnv(env_params(2), terrains)
    venv.reset()
    with pytest.raises(AttributeError, match=r"'physics' cannot be set; settable: \['level'\]"):
        venv.set_attr("physics", {"friction": 2.0})
    with pytest.raises(AttributeError, match="no method 'level'"):
        venv.env_method("level")  # an attribute, not a method


# --- 8. curriculum -------------------------------------------------------------------------------


def test_adaptive_curriculum_promotes_demotes_and_clips():
    curriculum = Curriculum(CurriculumParams(promote_distance=10.0, demote_distance=2.0), 12)
    curriculum.levels[:] = [0, 1, 2, 3] * 3
    distances = np.array([10.0] * 4 + [1.99] * 4 + [2.0, 5.0, 9.99, 9.99])
    curriculum.update(np.arange(12), distances, np.zeros(12, dtype=bool))
    assert curriculum.levels.tolist() == [1, 2, 3, 3] + [0, 0, 1, 2] + [0, 1, 2, 3]
    curriculum.update(np.array([3, 4]), np.array([0.0, 50.0]), np.zeros(2, dtype=bool))  # only these move
    assert curriculum.levels.tolist() == [1, 2, 3, 2] + [1, 0, 1, 2] + [0, 1, 2, 3]
    distribution = curriculum.distribution()
    assert distribution.tolist() == [2 / 12, 4 / 12, 4 / 12, 2 / 12]
    curriculum.update(np.array([0, 1]), np.array([50.0, 50.0]), np.array([True, False]))  # a fall never promotes
    assert curriculum.levels[:2].tolist() == [1, 3]


def test_adaptive_initial_levels_are_uniform_up_to_initial_level():
    generators = [np.random.default_rng(i) for i in range(200)]
    for highest in LEVEL_NAMES:
        curriculum = Curriculum(CurriculumParams(initial_level=highest), 200)
        curriculum.initial_levels(generators)
        assert set(curriculum.levels.tolist()) == set(range(LEVEL_NAMES.index(highest) + 1))


def test_fixed_curriculum_pins_every_robot():
    curriculum = Curriculum(CurriculumParams(mode="fixed", level="steep_slopes"), 5)
    curriculum.initial_levels([np.random.default_rng(i) for i in range(5)])
    assert curriculum.levels.tolist() == [2] * 5
    curriculum.update(np.arange(5), np.array([0.0, 1.0, 20.0, 100.0, -5.0]), np.zeros(5, dtype=bool))
    assert curriculum.levels.tolist() == [2] * 5


def test_staged_curriculum_follows_total_steps():
    curriculum = Curriculum(CurriculumParams(mode="staged", stage_steps=(100, 200, 300)), 2)
    curriculum.initial_levels([np.random.default_rng(0)] * 2)
    assert curriculum.levels.tolist() == [0, 0]
    for total, level in [(99, 0), (100, 1), (199, 1), (200, 2), (299, 2), (300, 3), (10**7, 3)]:
        curriculum.total_steps = total
        curriculum.update(np.array([1]), np.array([0.0]), np.array([False]))
        assert curriculum.levels[1] == level
    assert curriculum.levels[0] == 0  # robot 0's episode has not ended


def test_staged_curriculum_in_the_env(terrains):
    """2 robots, 5-step episodes: 10 total steps per episode end, so each episode starts one stage higher."""
    params = env_params(
        2,
        termination=TerminationParams(episode_length_s=0.1),
        curriculum=CurriculumParams(mode="staged", stage_steps=(10, 20, 30)),
    )
    venv = Go2VecEnv(params, terrains)
    venv.reset()
    levels = []
    for _ in range(20):
        _, _, done, infos = venv.step(np.zeros((2, 12)))
        distribution = infos[0]["level_distribution"]
        assert len(distribution) == 4 and distribution.sum() == pytest.approx(1.0)
        if done[0]:
            levels.append(infos[0]["episode"]["level"])
    assert levels == list(LEVEL_NAMES)
    assert venv.get_attr("level") == ["hills_rough", "hills_rough"]


def test_level_distribution_counts_the_robots_levels(terrains):
    params = env_params(4, curriculum=CurriculumParams(initial_level="hills_rough"))
    venv = Go2VecEnv(params, terrains, seed=2)
    venv.reset()
    _, _, _, infos = venv.step(np.zeros((4, 12)))
    counts = np.array([venv.get_attr("level").count(name) for name in LEVEL_NAMES])
    for info in infos:
        np.testing.assert_allclose(info["level_distribution"], counts / 4)


# --- 9. domain randomization ---------------------------------------------------------------------


def _nominal_base_mass(terrains) -> float:
    model = build_scene(terrains.levels["flat"])
    return float(model.body_mass[model.body(robot.BASE_BODY).id])


def test_randomization_off_gives_nominal_physics(terrains):
    venv = Go2VecEnv(env_params(3, randomization=RandomizationParams(enabled=False)), terrains)
    obs = venv.reset()
    assert venv.get_attr("physics") == [{"friction": 1.0, "added_base_mass": 0.0, "motor_strength": 1.0}] * 3
    np.testing.assert_array_equal(obs[:, venv.layout.slices["privileged.physics"]], [[1.0, 0.0, 1.0]] * 3)
    mass = _nominal_base_mass(terrains)
    for i in range(3):
        model = venv.core.batch.get_model(i)
        assert model.geom_friction[model.geom(TERRAIN_GEOM).id, 0] == 1.0
        assert model.body_mass[model.body(robot.BASE_BODY).id] == mass


def test_randomized_physics_lie_in_range_and_reach_the_simulation(terrains):
    """Torque mode: the actuator torque at the joints is action x limit x motor strength."""
    ranges = RandomizationParams(friction=(0.9, 1.3), added_base_mass=(-0.5, 2.0), motor_strength=(0.8, 1.2))
    params = env_params(4, randomization=ranges, action=ActionParams(mode="torque"))
    venv = Go2VecEnv(params, terrains)
    mass = _nominal_base_mass(terrains)
    seen = []
    for _ in range(3):  # values are redrawn at every reset
        obs = venv.reset()
        action = np.full((4, 12), 0.2)
        venv.step(action)
        for i, physics in enumerate(venv.get_attr("physics")):
            seen.append(tuple(physics.values()))
            assert ranges.friction[0] <= physics["friction"] <= ranges.friction[1]
            assert ranges.added_base_mass[0] <= physics["added_base_mass"] <= ranges.added_base_mass[1]
            assert ranges.motor_strength[0] <= physics["motor_strength"] <= ranges.motor_strength[1]
            np.testing.assert_allclose(
                obs[i, venv.layout.slices["privileged.physics"]], list(physics.values()), rtol=1e-6
            )
            for model in (venv.core.models[i], venv.core.batch.get_model(i)):
                assert model.geom_friction[model.geom(TERRAIN_GEOM).id, 0] == physics["friction"]
                assert model.body_mass[model.body(robot.BASE_BODY).id] == pytest.approx(
                    mass + physics["added_base_mass"], abs=1e-12
                )
            data = venv.core.batch.get_data(i)
            torque = data.qfrc_actuator[robot.joint_dof_addresses(venv.core.models[i])]
            np.testing.assert_allclose(torque, 0.2 * robot.TORQUE_LIMITS * physics["motor_strength"], rtol=1e-9)
    assert len(set(seen)) == len(seen)  # every robot and every reset drew its own values


def test_motor_strength_in_pd_mode_scales_the_torque_not_the_target(terrains):
    params = env_params(
        2, randomization=RandomizationParams(motor_strength=(0.9, 0.9), initial_joint_noise=0.0, push_velocity=0.0)
    )
    venv = Go2VecEnv(params, terrains)
    venv.reset()  # joints exactly at home, at rest, PD target = home: the servo must push nothing
    for i in range(2):
        data = venv.core.batch.get_data(i)
        dof = robot.joint_dof_addresses(venv.core.models[i])
        np.testing.assert_allclose(data.qfrc_actuator[dof], 0.0, atol=1e-9)


@pytest.mark.parametrize("strength", [0.6, 1.0, 1.7])
def test_motor_strength_scales_the_gains_but_never_lifts_the_hardware_torque_limit(terrains, strength):
    for mode in ("pd", "torque"):
        randomization = RandomizationParams(motor_strength=(strength, strength), push_velocity=0.0)
        core = LocomotionCore(env_params(2, action=ActionParams(mode=mode), randomization=randomization), terrains)
        core.reset()
        nominal = core.level_models[0]
        limit = np.array(GO2_TORQUE_LIMITS) * min(strength, 1.0)  # weaker motors saturate earlier
        for i in range(2):
            model = core.batch.get_model(i)
            act = robot.actuator_ids(model)
            np.testing.assert_allclose(model.actuator_gainprm[act, 0], strength * nominal.actuator_gainprm[act, 0])
            np.testing.assert_allclose(model.actuator_biasprm[act, 1:3], strength * nominal.actuator_biasprm[act, 1:3])
            np.testing.assert_allclose(model.actuator_forcerange[act], np.stack([-limit, limit], axis=1))
            np.testing.assert_array_equal(model.actuator_ctrlrange[act], nominal.actuator_ctrlrange[act])
    # Torque mode: half an action gives half the limit x strength; a full one saturates at the limit.
    dof = robot.joint_dof_addresses(core.models[0])
    core.step(np.full((2, 12), 0.5))
    np.testing.assert_allclose(core.measurements.joint_torque, np.tile(0.5 * strength * robot.TORQUE_LIMITS, (2, 1)))
    core.step(np.ones((2, 12)))
    np.testing.assert_allclose(core.measurements.joint_torque, np.tile(limit, (2, 1)))
    assert np.all(np.abs(core.qfrc_actuator[:, dof]) <= np.array(GO2_TORQUE_LIMITS) + 1e-12)


def test_randomized_friction_is_the_foot_ground_contact_friction(terrains):
    params = env_params(2, randomization=RandomizationParams(friction=(0.6, 0.7), push_velocity=0.0))
    venv = Go2VecEnv(params, terrains)
    venv.reset()
    for _ in range(10):
        venv.step(np.zeros((2, 12)))
    for i in range(2):
        data = venv.core.batch.get_data(i)
        assert data.ncon > 0
        np.testing.assert_allclose(data.contact.friction[: data.ncon, 0], venv.core.physics.friction[i])


def test_pushes_kick_the_base_at_the_push_interval(terrains):
    def run(push_velocity: float, enabled: bool = True) -> tuple[np.ndarray, Go2VecEnv]:
        randomization = RandomizationParams(enabled=enabled, push_interval_s=0.1, push_velocity=push_velocity)
        venv = Go2VecEnv(env_params(2, randomization=randomization), terrains, seed=8)
        venv.reset()
        velocities = []
        for _ in range(6):
            venv.step(np.zeros((2, 12)))
            velocities.append(venv.core.qvel[:, :2].copy())  # world-frame horizontal base velocity
        return np.array(velocities), venv

    pushed, venv = run(1.0)
    calm, _ = run(0.0)
    np.testing.assert_array_equal(pushed[:5], calm[:5])  # push_every = 5 steps: nothing before the 6th step
    kicks = venv.core.pushes[:, 0]
    assert np.all(np.linalg.norm(kicks, axis=1) <= 1.0) and np.all(np.linalg.norm(kicks, axis=1) > 0.05)
    jump = pushed[5] - calm[5]
    cosine = np.sum(jump * kicks, axis=1) / (np.linalg.norm(jump, axis=1) * np.linalg.norm(kicks, axis=1))
    assert np.all(cosine > 0.9)
    assert np.all(np.linalg.norm(jump, axis=1) > 0.5 * np.linalg.norm(kicks, axis=1))
    disabled, _ = run(1.0, enabled=False)  # randomization off: no pushes
    off, _ = run(0.0, enabled=False)
    np.testing.assert_array_equal(disabled, off)


# --- 10. actions ----------------------------------------------------------------------------------


def test_torque_mode_ctrl_is_clipped_action_times_limit(terrains):
    venv = Go2VecEnv(env_params(2, action=ActionParams(mode="torque")), terrains)
    venv.reset()
    action = np.linspace(-1.0, 1.0, 24).reshape(2, 12)
    venv.step(action)
    np.testing.assert_allclose(venv.core.ctrl, action * robot.TORQUE_LIMITS, rtol=1e-12)
    big = np.full((2, 12), 3.0)
    big[1] = -1.5
    venv.step(big)
    np.testing.assert_allclose(venv.core.ctrl, np.sign(big) * robot.TORQUE_LIMITS, rtol=1e-12)


def test_pd_mode_ctrl_is_home_plus_scaled_clipped_action(terrains):
    venv = Go2VecEnv(env_params(2, action=ActionParams(mode="pd", scale=0.4)), terrains)
    venv.reset()
    np.testing.assert_allclose(venv.core.ctrl, np.tile(robot.HOME_JOINT_POSITIONS, (2, 1)))
    action = np.linspace(-2.0, 2.0, 24).reshape(2, 12)
    obs, *_ = venv.step(action)
    clipped = np.clip(action, -1, 1)
    np.testing.assert_allclose(venv.core.ctrl, robot.HOME_JOINT_POSITIONS + 0.4 * clipped, rtol=1e-12)
    np.testing.assert_allclose(obs[:, venv.layout.slices["proprio.last_action"]], clipped, atol=1e-7)


def test_zero_action_stance_of_the_stand_gains_is_near_home(terrains):
    """Action 0 means "hold the home pose": Unitree's stand gains (kp 50, kd 1) hold it on flat ground
    (at kp 30 the base sinks to 0.22 m, pitched 8 deg nose-up, rear knees 20 deg below home)."""
    stance = zero_action_stance(EnvParams(action=ActionParams(kp=50.0, kd=1.0)), terrains)
    assert stance.base_height > TerminationParams().min_base_height + 0.08  # far from the fall threshold
    assert stance.base_height == pytest.approx(robot.HOME_BASE_HEIGHT, abs=0.02)
    assert abs(stance.pitch_deg) < 3.0 and abs(stance.roll_deg) < 1.0
    name, offset = stance.largest_joint_offset()
    assert abs(np.degrees(offset)) < 10.0, f"{name} settles {np.degrees(offset):+.1f} deg from home"
    assert set(stance.joint_offset) == set(robot.ACTUATOR_NAMES)


def test_the_default_gains_stand_clear_of_the_fall_threshold(terrains):
    stance = zero_action_stance(EnvParams(), terrains)
    assert TerminationParams().min_base_height + 0.05 < stance.base_height < robot.HOME_BASE_HEIGHT
    assert 0.0 < stance.pitch_deg < 12.0


def test_stance_reports_the_settled_pose_nose_up_positive(terrains):
    """Weak gains let the rear knees sag more than the front ones: the base pitches nose-up (positive)."""
    stance = zero_action_stance(EnvParams(action=ActionParams(kp=20.0, kd=0.5)), terrains, seconds=1.0)
    assert stance.pitch_deg > 2.0
    assert stance.joint_offset["RL_calf"] < stance.joint_offset["FL_calf"] < 0.0
    assert stance.base_height < robot.HOME_BASE_HEIGHT - 0.04


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_actions_raise_naming_the_robot(terrains, bad):
    venv = Go2VecEnv(env_params(3), terrains)
    venv.reset()
    action = np.zeros((3, 12))
    action[1, 4] = bad
    with pytest.raises(ValueError, match=r"robots \[1\]"):
        venv.step(action)


# --- 11. parameter errors --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("env", "fragments"),
    [
        ({"num_envs": 0}, ["env.num_envs"]),
        ({"reward": {"weights": {"nope": 1.0}}}, ["env.reward", "nope"]),
        ({"reward": {"weights": {"alive": -1.0}}}, ["env.reward", "must be >= 0", "alive"]),
        ({"physics_dt": 0.003}, ["env:", "physics_dt", "control_dt"]),
        ({"randomization": {"friction": [1.2, 0.6]}}, ["env.randomization", "friction"]),
        ({"curriculum": {"mode": "sometimes"}}, ["env.curriculum.mode"]),
        ({"observation": {"groups": ["proprio", "proprio"]}}, ["env.observation"]),
        ({"termination": {"episode_lenght_s": 3}}, ["env.termination.episode_lenght_s", "unknown key"]),
    ],
)
def test_bad_env_params_name_the_dotted_key(env, fragments):
    with pytest.raises(ParamsError) as error:
        validate_params({"env": env}, "params.yaml")
    message = str(error.value)
    assert message.startswith("params.yaml:")
    for fragment in fragments:
        assert fragment in message


# --- 12. spawn ------------------------------------------------------------------------------------


@pytest.mark.parametrize("level", LEVEL_NAMES)
def test_spawn_puts_the_lowest_foot_just_above_the_ground_upright(terrains, level):
    params = env_params(4, curriculum=CurriculumParams(mode="fixed", level=level))
    venv = Go2VecEnv(params, terrains, seed=LEVEL_NAMES.index(level))
    obs = venv.reset()
    m = venv.core.measurements
    lowest = m.foot_height.min(axis=1)
    assert np.all((lowest > 0.02) & (lowest < 0.04))
    np.testing.assert_allclose(lowest, FOOT_RADIUS + SPAWN_CLEARANCE, atol=1e-9)
    np.testing.assert_array_equal(obs[:, venv.layout.slices["privileged.foot_contact"]], 0.0)
    upright = obs[:, venv.layout.slices["privileged.gravity"]]
    assert np.all(upright[:, 2] < -0.999)
    yaw = np.arctan2(m.rotation[:, 1, 0], m.rotation[:, 0, 0])
    assert np.all(np.abs(yaw) <= 0.15 + 1e-9)
    assert np.all(np.abs(m.base_pos[:, 1]) <= 0.75 + 1e-9)  # |y| <= min(1, width / 4)
    for i in range(4):
        # Independently of the terrain sampler: MuJoCo's own foot geoms, and its contacts (none yet).
        data = venv.core.batch.get_data(i)
        model = venv.core.batch.get_model(i)
        mujoco.mj_forward(model, data)
        assert data.ncon == 0
        feet_z = data.geom_xpos[robot.foot_geom_ids(model), 2]
        # spawn pad is flat at height 0
        assert feet_z.min() - FOOT_RADIUS == pytest.approx(SPAWN_CLEARANCE, abs=1e-6)
    assert venv.get_attr("level") == [level] * 4


def test_heading_and_course_offset_are_the_true_yaw_and_y(terrains):
    venv = Go2VecEnv(env_params(3), terrains, seed=4)
    obs = venv.reset()
    for _ in range(5):
        obs, *_ = venv.step(random_actions(2, 1, 3)[0])
    layout, qpos = venv.layout, venv.core.qpos
    w, x, y, z = qpos[:, 3:7].T
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    heading = obs[:, layout.slices["privileged.heading"]]
    np.testing.assert_allclose(heading, np.stack([np.cos(yaw), np.sin(yaw)], 1), atol=0.02)  # pitch/roll small
    np.testing.assert_allclose(obs[:, layout.slices["privileged.course_offset"]][:, 0], qpos[:, 1], atol=1e-5)


def test_a_robot_that_masters_the_top_level_restarts_on_a_random_level():
    curriculum = Curriculum(CurriculumParams(promote_distance=10.0, demote_distance=2.0), 200)
    curriculum.levels[:] = 3
    generators = [np.random.default_rng(i) for i in range(200)]
    curriculum.update(np.arange(200), np.full(200, 20.0), np.zeros(200, dtype=bool), generators)
    assert set(curriculum.levels.tolist()) == {0, 1, 2, 3}
    curriculum.levels[:] = 3
    curriculum.update(np.arange(200), np.full(200, 20.0), np.ones(200, dtype=bool), generators)
    assert set(curriculum.levels.tolist()) == {3}  # a fall never counts as mastering


# --- 13. every reading from one state ------------------------------------------------------------


def _copy_of_robot(core: LocomotionCore, i: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Robot i's model and a fresh MjData holding robot i's integration state (qpos, qvel, ctrl, warm start)
    as the batch has it now, with no derived field computed yet."""
    model = core.models[i]
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, core.batch.state[i], mujoco.mjtState.mjSTATE_INTEGRATION)
    return model, data


def _feet_on_terrain(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Per foot (FL FR RL RR): whether it touches the terrain, and the summed world-frame force the terrain
    exerts on it, from MuJoCo's contact list and mj_contactForce at the data's state."""
    feet, terrain = list(robot.foot_geom_ids(model)), model.geom(TERRAIN_GEOM).id
    touching, force = np.zeros(4, dtype=bool), np.zeros((4, 3))
    for c in range(data.ncon):
        contact = data.contact[c]
        pair = (int(contact.geom1), int(contact.geom2))
        if terrain not in pair or not set(pair) & set(feet):
            continue
        local = np.zeros(6)
        mujoco.mj_contactForce(model, data, c, local)
        on_geom2 = contact.frame.reshape(3, 3).T @ local[:3]  # the frame's x (normal) points from geom1 to geom2
        foot = pair[1] if pair[0] == terrain else pair[0]
        touching[feet.index(foot)] = True
        force[feet.index(foot)] += on_geom2 if foot == pair[1] else -on_geom2
    return touching, force


def test_foot_contacts_and_forces_describe_the_current_state(terrains):
    params = env_params(2, randomization=RandomizationParams(push_velocity=0.0))
    core = LocomotionCore(params, terrains, seed=1)
    core.reset()
    actions = random_actions(5, 25, 2, scale=0.4)
    for action in actions:
        core.step(action)
        m = core.measurements
        for i in range(2):
            model, data = _copy_of_robot(core, i)
            mujoco.mj_forward(model, data)
            touching, force = _feet_on_terrain(model, data)
            np.testing.assert_array_equal(m.foot_contact[i], touching)
            np.testing.assert_allclose(m.foot_force[i], force, atol=1e-6)
            np.testing.assert_allclose(m.foot_pos[i], data.site_xpos[robot.site_ids(model, robot.FOOT_SITES)],
                                       atol=1e-12)
    assert m.foot_contact.any() and np.all(m.foot_force[m.foot_contact][:, 2] > 0)  # the ground pushes up


def test_torque_reading_is_the_mean_of_the_substep_torques(terrains):
    params = env_params(2, randomization=RandomizationParams(push_velocity=0.0))
    core = LocomotionCore(params, terrains, seed=2)
    core.reset()
    for action in random_actions(6, 6, 2, scale=0.5):
        before = [_copy_of_robot(core, i) for i in range(2)]
        result = core.step(action)
        for i, (model, data) in enumerate(before):
            data.ctrl[:] = core.ctrl[i]  # this step's joint targets
            dof = robot.joint_dof_addresses(model)
            substep_torques = []
            for _ in range(params.substeps):
                mujoco.mj_step(model, data)
                substep_torques.append(data.qfrc_actuator[dof].copy())
            np.testing.assert_allclose(data.qpos, core.qpos[i], atol=1e-12)  # the same trajectory
            mean = np.mean(substep_torques, axis=0)
            np.testing.assert_allclose(core.measurements.joint_torque[i], mean, rtol=1e-9, atol=1e-9)
            assert np.abs(substep_torques[-1] - mean).max() > 1e-3  # the last substep alone is another number
            assert result.terms["joint_torque"][i] == pytest.approx(-4e-5 * np.sum(mean**2), rel=1e-12)



# --- 14. instability is an error -----------------------------------------------------------------


def _physics_text(core: LocomotionCore, i: int) -> str:
    p = core.physics
    return (f"friction {p.friction[i]:.4g}, added base mass {p.added_base_mass[i]:+.4g} kg, "
            f"motor strength {p.motor_strength[i]:.4g}")


def test_a_blown_up_velocity_raises_naming_the_robot_the_step_and_its_physics(terrains):
    core = LocomotionCore(env_params(3), terrains, seed=0)
    core.reset()
    core.step(np.zeros((3, 12)))
    qvel = core.qvel[1].copy()
    qvel[6:] = 1e12  # rad/s: MuJoCo flags the state and resets the robot
    core.qvel[1] = qvel
    with pytest.raises(SimulationUnstableError) as raised:
        core.step(np.zeros((3, 12)))
    message = str(raised.value)
    assert isinstance(raised.value, PipelineError)
    assert "robot 1 in step 2 of its episode" in message and "qvel" in message
    assert _physics_text(core, 1) in message
    assert "robot 0" not in message and "robot 2" not in message


def test_an_absurd_gain_on_the_model_raises_instead_of_a_silent_reset(terrains):
    """params refuse motor_strength > 2, so the absurd gain is written on robot 2's model directly."""
    core = LocomotionCore(env_params(3), terrains, seed=0)
    core.reset()
    model = core.models[2]
    act = robot.actuator_ids(model)
    model.actuator_gainprm[act, 0] *= 1e9
    model.actuator_biasprm[act, 1:3] *= 1e9
    model.actuator_forcerange[act] *= 1e9
    core.batch.set_models(core.models)
    with pytest.raises(SimulationUnstableError, match=r"robot 2 in step 1 of its episode: NaN, inf or huge values in qacc"):
        core.step(np.full((3, 12), 0.5))
    core.reset()  # rewrites every robot's actuators from its randomized physics and clears the counters
    assert core.models[2].actuator_gainprm[act, 0].max() < 100.0
    core.step(np.zeros((3, 12)))
