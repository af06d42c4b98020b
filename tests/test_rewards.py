"""Analytic tests of pipeline/env/rewards.py: each term against its formula computed here from chosen
numbers, the weighted sums of both reward sets, weight validation, and the torque term in the real env."""

import dataclasses

import mujoco
import numpy as np
import pytest
from env_fixtures import env_params, terrains  # noqa: F401  (terrains is a fixture)
from pydantic import ValidationError

from pipeline import robot
from pipeline.env.core import LocomotionCore
from pipeline.env.rewards import (
    TERMS,
    RewardFunction,
    RewardInputs,
    body_motion,
    forward_velocity,
    joint_torque,
    joint_velocity,
    leg_spread,
)
from pipeline.params.env import REWARD_SETS, REWARD_TERM_NAMES, ActionParams, RandomizationParams, RewardParams

N = 2


def make_inputs(**overrides) -> RewardInputs:
    """Two robots with hand-picked numbers; any field can be replaced."""
    values = dict(
        base_lin_vel=np.array([[2.5, 0.1, -0.2], [0.7, -0.3, 0.05]]),  # robot 0 above the 2 m/s cap
        base_ang_vel=np.array([[0.3, -0.4, 1.0], [-0.1, 0.2, -2.0]]),
        projected_gravity=np.array([[0.1, -0.05, -0.99], [0.0, 0.0, -1.0]]),
        base_height=np.array([0.31, 0.25]),
        joint_pos=np.linspace(-0.3, 0.3, 24).reshape(N, 12),
        joint_vel=np.linspace(-4.0, 6.0, 24).reshape(N, 12),
        joint_torque=np.linspace(-20.0, 30.0, 24).reshape(N, 12),
        torque_limits=np.asarray(robot.TORQUE_LIMITS),
        action=np.linspace(-1.0, 1.0, 24).reshape(N, 12),
        previous_action=np.linspace(1.0, -0.5, 24).reshape(N, 12),
        rear_hip_pos=np.array([[-0.1, 0.05], [0.2, -0.2]]),
        foot_height=np.array([[0.02, 0.05, 0.1, 0.03], [0.022, 0.022, 0.05, 0.2]]),
        foot_speed_xy=np.array([[0.0, 1.0, 0.5, 2.0], [0.0, 0.0, 1.5, 0.3]]),
        foot_contact=np.array([[True, False, False, True], [True, True, False, False]]),
        step_length=np.array([[0.2, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0]]),
        swing_time=np.array([[0.3, 0.0, 0.0, 0.0], [0.0, 0.2, 0.0, 0.0]]),
        air_time=np.array([[0.0, 0.7, 0.1, 0.0], [0.0, 0.0, 0.3, 0.9]]),
        heading_error=np.array([0.1, -0.4]),
        yaw_rate_command=np.array([0.0, -0.2]),
    )
    values.update(overrides)
    return RewardInputs(**_known(values))


def _known(values: dict) -> dict:
    """The values of RewardInputs' fields (a field this file does not fill raises in RewardInputs)."""
    return {f.name: values[f.name] for f in dataclasses.fields(RewardInputs) if f.name in values}


def random_inputs(seed: int, n: int = 64) -> RewardInputs:
    """Wide random inputs, including extreme ones."""
    rng = np.random.default_rng(seed)
    contact = rng.random((n, 4)) < 0.5
    gravity = rng.normal(size=(n, 3))
    touchdown = np.arange(4) == rng.integers(0, 4, (n, 1))  # one foot touches down per robot and step
    values = dict(
        base_lin_vel=rng.normal(0, 2, (n, 3)),
        base_ang_vel=rng.normal(0, 3, (n, 3)),
        projected_gravity=gravity / np.linalg.norm(gravity, axis=1, keepdims=True),
        base_height=rng.uniform(0.0, 0.6, n),
        joint_pos=rng.normal(0, 1, (n, 12)),
        joint_vel=rng.normal(0, 10, (n, 12)),
        joint_torque=rng.uniform(-1, 1, (n, 12)) * robot.TORQUE_LIMITS,
        torque_limits=np.asarray(robot.TORQUE_LIMITS),
        action=rng.uniform(-1, 1, (n, 12)),
        previous_action=rng.uniform(-1, 1, (n, 12)),
        rear_hip_pos=rng.uniform(-1.0, 1.0, (n, 2)),
        foot_height=rng.uniform(0.0, 0.3, (n, 4)),
        foot_speed_xy=rng.uniform(0.0, 3.0, (n, 4)),
        foot_contact=contact,
        step_length=np.where(touchdown, rng.uniform(-0.2, 0.6, (n, 1)), 0.0),
        swing_time=np.where(touchdown, rng.uniform(0.02, 1.0, (n, 1)), 0.0),
        air_time=np.where(contact, 0.0, rng.uniform(0.0, 1.0, (n, 4))),
        heading_error=rng.uniform(-np.pi, np.pi, n),
        yaw_rate_command=rng.uniform(-1.0, 1.0, n),
    )
    return RewardInputs(**_known(values))


# --- seed000 terms ---------------------------------------------------------------------------------


def test_seed000_terms_match_their_formulas():
    s = make_inputs()
    p = RewardParams()
    np.testing.assert_allclose(forward_velocity(s, p), [2.0, 0.7])  # min(vx, 2): 2.5 is capped
    np.testing.assert_allclose(
        forward_velocity(s, RewardParams(max_forward_velocity=0.5)), [0.5, 0.5]
    )
    expected_body = [
        1.25 * 0.2**2 + 0.4 * 0.3**2 + 0.4 * 0.4**2,
        1.25 * 0.05**2 + 0.4 * 0.1**2 + 0.4 * 0.2**2,
    ]  # yaw rate (1.0, -2.0) and vx, vy are not penalized
    np.testing.assert_allclose(body_motion(s, p), expected_body, rtol=1e-12)
    qd, tau = s.joint_vel, s.joint_torque
    expected_jv = [sum(float(v) ** 2 for v in qd[i]) for i in range(N)]
    expected_tau = [sum(float(t) ** 2 for t in tau[i]) for i in range(N)]
    np.testing.assert_allclose(joint_velocity(s, p), expected_jv, rtol=1e-12)
    np.testing.assert_allclose(joint_torque(s, p), expected_tau, rtol=1e-12)
    assert expected_tau[0] != expected_tau[1]


def test_seed000_total_is_the_seed_formula_with_signed_terms():
    s = make_inputs()
    reward = RewardFunction(RewardParams())
    total, terms = reward(s)
    r_v = np.minimum(s.base_lin_vel[:, 0], 2.0)
    r_b = 1.25 * s.base_lin_vel[:, 2] ** 2 + 0.4 * s.base_ang_vel[:, 0] ** 2 + 0.4 * s.base_ang_vel[:, 1] ** 2
    r_jv = (s.joint_vel**2).sum(axis=1)
    r_t = (s.joint_torque**2).sum(axis=1)
    # J = 0.4 r_v - 0.3 r_b - 3e-5 r_jv - 4e-5 r_T
    np.testing.assert_allclose(total, 0.4 * r_v - 0.3 * r_b - 3e-5 * r_jv - 4e-5 * r_t, rtol=1e-12)
    assert list(terms) == ["forward_velocity", "body_motion", "joint_velocity", "joint_torque"]
    np.testing.assert_allclose(terms["forward_velocity"], 0.4 * r_v, rtol=1e-12)
    np.testing.assert_allclose(terms["body_motion"], -0.3 * r_b, rtol=1e-12)
    np.testing.assert_allclose(terms["joint_velocity"], -3e-5 * r_jv, rtol=1e-12)
    np.testing.assert_allclose(terms["joint_torque"], -4e-5 * r_t, rtol=1e-12)
    assert np.all(terms["body_motion"] < 0) and np.all(terms["forward_velocity"] > 0)
    np.testing.assert_allclose(sum(terms.values()), total, rtol=1e-12)


# --- quadmove ----------------------------------------------------------------------------------------

QUADMOVE_TERMS = [
    "velocity_tracking", "posture", "height", "joint_deviation", "control",
    "smoothness", "lateral", "alive", "leg_spread", "step_length",
]  # fmt: skip


def test_quadmove_total_is_the_weighted_sum_of_its_ten_terms():
    params = RewardParams(set="quadmove")
    reward = RewardFunction(params)
    weights = REWARD_SETS["quadmove"]
    assert reward.term_names == list(weights) == QUADMOVE_TERMS
    # The QuadMove report's section 7.3, written out.
    assert weights == {
        "velocity_tracking": 0.32, "posture": 0.32, "height": 0.10, "joint_deviation": 0.02, "control": 0.017,
        "smoothness": 0.01, "lateral": 0.02, "alive": 0.05, "leg_spread": 0.12, "step_length": 0.02,
    }  # fmt: skip
    assert all(TERMS[name].kind == "reward" for name in QUADMOVE_TERMS)
    s = make_inputs()
    total, terms = reward(s)
    assert list(terms) == QUADMOVE_TERMS
    expected = sum(weights[name] * TERMS[name].function(s, params) for name in QUADMOVE_TERMS)
    np.testing.assert_allclose(total, expected, rtol=1e-12)
    for name in QUADMOVE_TERMS:
        np.testing.assert_allclose(terms[name], weights[name] * TERMS[name].function(s, params), rtol=1e-12)


def test_quadmove_kernels_match_their_formulas():
    s = make_inputs()
    p = RewardParams(set="quadmove", target_velocity=1.0, target_height=0.3)
    values = {name: TERMS[name].function(s, p) for name in QUADMOVE_TERMS}
    vx, vy = s.base_lin_vel[:, 0], s.base_lin_vel[:, 1]
    np.testing.assert_allclose(values["velocity_tracking"], np.exp(-((vx - 1.0) ** 2) / 0.25))
    gx, gy = s.projected_gravity[:, 0], s.projected_gravity[:, 1]
    np.testing.assert_allclose(values["posture"], np.exp(-(gx**2 + gy**2) / 0.05))
    np.testing.assert_allclose(values["height"], np.exp(-((s.base_height - 0.3) ** 2) / 0.005))
    np.testing.assert_allclose(values["lateral"], np.exp(-(vy**2) / 0.1))
    np.testing.assert_allclose(values["alive"], [1.0, 1.0])
    np.testing.assert_allclose(values["step_length"], [0.2 / 0.6, 0.1 / 0.6])
    # smoothness decreases with the action change; control with the torque
    still = make_inputs(previous_action=make_inputs().action)
    np.testing.assert_allclose(TERMS["smoothness"].function(still, p), 1.0)
    assert np.all(values["smoothness"] < 1.0)
    idle = make_inputs(joint_torque=np.zeros((N, 12)))
    np.testing.assert_allclose(TERMS["control"].function(idle, p), 1.0)
    at_limit = make_inputs(joint_torque=np.tile(robot.TORQUE_LIMITS, (N, 1)))
    np.testing.assert_allclose(TERMS["control"].function(at_limit, p), np.exp(-1.0 / 0.1))


@pytest.mark.parametrize("name", [n for n in QUADMOVE_TERMS if n != "step_length"])
def test_quadmove_kernels_lie_in_unit_interval(name):
    for seed in range(3):
        value = TERMS[name].function(random_inputs(seed), RewardParams(set="quadmove"))
        assert value.shape == (64,) and np.all((value >= 0) & (value <= 1))


def test_step_length_lies_in_unit_interval_for_a_trot_touchdown():
    trot = make_inputs(step_length=np.array([[0.3, 0.0, 0.0, 0.3], [0.0, 0.25, 0.25, 0.0]]))  # FL+RR, FR+RL
    value = TERMS["step_length"].function(trot, RewardParams(set="quadmove"))
    assert np.all((value >= 0) & (value <= 1))


def test_step_length_caps_each_swing_and_ignores_backward_steps():
    s = make_inputs(step_length=np.array([[0.5, 0.0, 0.0, 0.0], [-0.2, 0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(TERMS["step_length"].function(s, RewardParams()), [0.5, 0.0])


def test_leg_spread_penalizes_only_inward_rear_hips():
    p = RewardParams(set="quadmove")
    # columns: RL, RR. RL inward = negative angle, RR inward = positive angle.
    neutral = leg_spread(make_inputs(rear_hip_pos=np.zeros((N, 2))), p)
    np.testing.assert_allclose(neutral, 1.0)
    inward = leg_spread(make_inputs(rear_hip_pos=np.array([[-0.2, 0.0], [0.0, 0.2]])), p)
    np.testing.assert_allclose(inward, np.exp(-(0.2**2) / 0.01))
    outward = leg_spread(make_inputs(rear_hip_pos=np.array([[0.2, 0.0], [0.0, -0.2]])), p)
    np.testing.assert_allclose(outward, 1.0)
    both = leg_spread(make_inputs(rear_hip_pos=np.array([[-0.1, 0.1], [0.3, -0.3]])), p)
    np.testing.assert_allclose(both, [np.exp(-(0.1**2 + 0.1**2) / 0.01), 1.0])


def test_leg_spread_sign_convention_matches_the_robot():
    """A positive hip angle moves the foot to +y on both rear legs: inward is - for RL (left), + for RR."""
    model = robot.flat_ground_spec().compile()
    data = mujoco.MjData(model)
    feet = robot.site_ids(model, robot.FOOT_SITES)
    qpos = robot.joint_qpos_addresses(model)
    y = {}
    for angle in (-0.2, 0.0, 0.2):
        data.qpos[:] = model.key(robot.HOME_KEYFRAME).qpos
        for leg in ("RL", "RR"):
            data.qpos[qpos[robot.ACTUATOR_NAMES.index(f"{leg}_hip")]] = angle
        mujoco.mj_kinematics(model, data)
        y[angle] = {leg: data.site_xpos[feet[robot.LEGS.index(leg)], 1] for leg in ("RL", "RR")}
    base_y = data.xpos[model.body(robot.BASE_BODY).id, 1]
    for leg in ("RL", "RR"):
        assert y[-0.2][leg] < y[0.0][leg] < y[0.2][leg]
    assert y[0.0]["RL"] > base_y > y[0.0]["RR"]  # RL is the left leg (+y), RR the right


# --- weights -------------------------------------------------------------------------------------------


def test_weight_override_activates_an_extra_term():
    s = make_inputs()
    params = RewardParams(weights={"foot_clearance": 0.5})
    total, terms = RewardFunction(params)(s)
    assert "foot_clearance" in terms and TERMS["foot_clearance"].kind == "penalty"
    # swinging feet below 0.08 m: robot 0 FR (0.05 m at 1 m/s); robot 1 RL (0.05 m at 1.5 m/s)
    expected = np.array([0.03**2 * 1.0, 0.03**2 * 1.5])
    np.testing.assert_allclose(terms["foot_clearance"], -0.5 * expected, rtol=1e-12)
    base_total, _ = RewardFunction(RewardParams())(s)
    np.testing.assert_allclose(total, base_total - 0.5 * expected, rtol=1e-12)


def test_zero_weight_removes_a_term():
    reward = RewardFunction(RewardParams(weights={"joint_torque": 0.0}))
    assert reward.term_names == ["forward_velocity", "body_motion", "joint_velocity"]
    with pytest.raises(ValueError, match="weight 0"):
        RewardFunction(RewardParams(weights={name: 0.0 for name in REWARD_SETS["seed000"]}))


@pytest.mark.parametrize(
    ("weights", "fragment"), [({"nope": 1.0}, "nope"), ({"alive": -1.0}, ">= 0"), ({"alive": -1.0}, "alive")]
)
def test_bad_weights_are_rejected(weights, fragment):
    with pytest.raises(ValidationError, match=fragment):
        RewardParams(weights=weights)


def test_every_reward_set_names_registered_terms():
    for name, weights in REWARD_SETS.items():
        assert set(weights) <= set(TERMS), name
        assert all(w > 0 for w in weights.values())
        assert RewardFunction(RewardParams(set=name)).term_names == list(weights)


# --- the torque term in the real env -------------------------------------------------------------


def test_joint_torque_term_uses_the_actuator_torques_of_the_simulation(terrains):
    params = env_params(
        2, action=ActionParams(mode="torque"), randomization=RandomizationParams(enabled=False)
    )
    core = LocomotionCore(params, terrains, seed=3)
    core.reset()
    rng = np.random.default_rng(0)
    for _ in range(3):
        action = rng.uniform(-1.0, 1.0, (2, 12))
        result = core.step(action)
        for i in range(2):
            data = core.batch.get_data(i)
            tau = data.qfrc_actuator[robot.joint_dof_addresses(core.models[i])]
            np.testing.assert_allclose(tau, action[i] * robot.TORQUE_LIMITS * 1.0, rtol=1e-9)  # strength 1
            assert result.terms["joint_torque"][i] == pytest.approx(-4e-5 * np.sum(tau**2), rel=1e-12)
            qd = data.qvel[robot.joint_dof_addresses(core.models[i])]
            assert result.terms["joint_velocity"][i] == pytest.approx(-3e-5 * np.sum(qd**2), rel=1e-12)


def test_feet_air_time_credits_swings_up_to_the_cap_and_long_swing_penalizes_beyond():
    params = RewardParams(air_time_target=0.25, air_time_max=0.5)
    s = make_inputs(swing_time=np.array([[0.3, 0.0, 0.0, 0.9], [0.1, 0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(TERMS["feet_air_time"].function(s, params), [0.05 + 0.25, -0.15])
    s = make_inputs(air_time=np.array([[0.0, 0.7, 0.1, 0.0], [0.0, 0.0, 0.3, 0.9]]))
    np.testing.assert_allclose(TERMS["long_swing"].function(s, params), [0.2, 0.4])


def test_straight_course_terms():
    s = make_inputs()
    np.testing.assert_allclose(TERMS["yaw_rate"].function(s, RewardParams()), [1.0, 1.8**2])  # w_z - command
    np.testing.assert_allclose(TERMS["lateral_velocity"].function(s, RewardParams()), s.base_lin_vel[:, 1] ** 2)
    np.testing.assert_allclose(TERMS["heading"].function(s, RewardParams()), [0.01, 0.16])
    assert TERMS["yaw_rate"].kind == TERMS["lateral_velocity"].kind == TERMS["heading"].kind == "penalty"


def test_action_rate_is_the_squared_change_of_the_action_and_a_penalty():
    """legged_gym's action-rate term: sum over joints of (a_t - a_{t-1})^2, subtracted when weighted."""
    inputs = make_inputs()
    expected = np.sum((inputs.action - inputs.previous_action) ** 2, axis=1)
    np.testing.assert_allclose(TERMS["action_rate"].function(inputs, RewardParams()), expected)
    assert TERMS["action_rate"].sign == -1
    still = make_inputs(previous_action=make_inputs().action)
    np.testing.assert_array_equal(TERMS["action_rate"].function(still, RewardParams()), np.zeros(N))
    total, terms = RewardFunction(RewardParams(set="seed000", weights={"action_rate": 0.5}))(inputs)
    np.testing.assert_allclose(terms["action_rate"], -0.5 * expected)


def test_params_declare_exactly_the_registered_terms():
    assert tuple(TERMS) == REWARD_TERM_NAMES
