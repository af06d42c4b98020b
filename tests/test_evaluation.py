"""Evaluation traces and metrics: hand-built episodes with known answers, and traces of real episodes."""

import numpy as np
import pytest
from env_fixtures import env_params, terrains  # noqa: F401

from pipeline.evaluation.episodes import EpisodeRecorder, run_episodes, summarize
from pipeline.evaluation.metrics import (
    GRAVITY, discounted_returns, episode_metrics, level_metrics, mechanical_power, value_errors,
)
from pipeline.evaluation.trace import EpisodeTrace, collect_traces

DT = 0.02


def hand_built_trace(
    steps: int = 10, fell: bool = False, distance: float = 2.0, value=None, added_mass: float = 0.0
) -> EpisodeTrace:
    """Constant torque 2 N*m and velocity 3 rad/s on every joint, feet FL FR always down, RL RR never."""
    contact = np.zeros((steps, 4), bool)
    contact[:, :2] = True
    return EpisodeTrace(
        level="flat", control_dt=DT, term_names=["speed", "effort"],
        summary={"distance": distance, "fell": fell},
        reward=np.full(steps, 0.5), terms=np.tile([0.75, -0.25], (steps, 1)),
        forward_velocity=np.linspace(0.0, 2.0, steps), joint_torque=np.full((steps, 12), 2.0),
        joint_velocity=np.full((steps, 12), -3.0), joint_position=np.zeros((steps, 12)),
        foot_position=np.zeros((steps, 4, 3)), foot_force=np.zeros((steps, 4, 3)), foot_contact=contact,
        qpos=np.zeros((steps, 19)), added_mass=np.full(steps, added_mass), value=value,
    )


def test_discounted_returns_match_the_closed_form():
    returns = discounted_returns(np.ones(3), gamma=0.5, bootstrap=8.0)
    np.testing.assert_allclose(returns, [1 + 0.5 + 0.25 + 0.125 * 8, 1 + 0.5 + 0.25 * 8, 1 + 0.5 * 8])


def test_episode_metrics_of_a_hand_built_episode():
    trace = hand_built_trace()
    np.testing.assert_allclose(mechanical_power(trace), np.full(10, 12 * 6.0))
    metrics = episode_metrics(trace)
    assert metrics["forward_velocity"] == pytest.approx(1.0)
    assert metrics["reward_terms"] == pytest.approx({"speed": 0.75, "effort": -0.25})
    assert metrics["mean_squared_torque"] == pytest.approx(4.0)
    assert metrics["mechanical_work"] == pytest.approx(72.0 * 10 * DT)
    assert metrics["contact_fraction"] == [1.0, 1.0, 0.0, 0.0]


def test_level_metrics_pool_episodes_and_cost_of_transport():
    traces = [hand_built_trace(fell=True, distance=1.0), hand_built_trace(distance=3.0)]
    metrics = level_metrics(traces, mass=10.0)
    assert metrics["success_rate"] == 0.5 and metrics["fall_rate"] == 0.5
    assert metrics["distance"] == pytest.approx(2.0)
    assert metrics["mechanical_power"] == pytest.approx(72.0)
    assert metrics["cost_of_transport"] == pytest.approx(2 * 72.0 * 10 * DT / (10.0 * GRAVITY * 4.0))
    assert metrics["episode_length_s"] == pytest.approx(10 * DT)


def test_cost_of_transport_counts_the_randomized_base_mass():
    metrics = level_metrics([hand_built_trace(distance=2.0, added_mass=5.0)], mass=10.0)
    assert metrics["cost_of_transport"] == pytest.approx(72.0 * 10 * DT / (15.0 * GRAVITY * 2.0))


def test_no_cost_of_transport_without_forward_progress():
    assert level_metrics([hand_built_trace(distance=-1.0)], mass=10.0)["cost_of_transport"] is None


def test_level_metrics_refuse_no_episodes():
    with pytest.raises(ValueError, match="at least one episode"):
        level_metrics([], mass=1.0)


def test_value_errors_are_zero_for_a_perfect_critic_and_grow_with_bias():
    exact = discounted_returns(np.full(10, 0.5), 0.9)
    perfect = value_errors([hand_built_trace(value=exact)], 0.9, lambda r: r)
    assert perfect["value_l2_error"] == pytest.approx(0.0, abs=1e-12)
    assert perfect["value_explained_variance"] == pytest.approx(1.0)
    biased = value_errors([hand_built_trace(value=exact + 2.0)], 0.9, lambda r: r)
    assert biased["value_l2_error"] == pytest.approx(4.0) and biased["value_rmse"] == pytest.approx(2.0)


def test_value_errors_need_values():
    with pytest.raises(ValueError, match="value function"):
        value_errors([hand_built_trace()], 0.9, lambda r: r)


def _traces(terrains, seed: int = 7):  # noqa: F811
    params = env_params(termination={"episode_length_s": 0.3})
    return collect_traces(lambda obs: np.zeros((len(obs), 12)), params, terrains, "hills_rough", 3, seed,
                          value_function=lambda obs: obs[:, 0].astype(float))


def test_traces_of_real_episodes_have_consistent_shapes_and_agree_with_the_env(terrains):  # noqa: F811
    traces = _traces(terrains)
    assert len(traces) == 3
    for trace in traces:
        steps = trace.steps
        assert steps == 15 and trace.qpos.shape == (steps, 19) and trace.foot_force.shape == (steps, 4, 3)
        assert trace.value.shape == (steps,) and trace.terms.shape == (steps, len(trace.term_names))
        for name in ("reward", "terms", "joint_torque", "foot_position", "qpos", "value"):
            assert np.all(np.isfinite(getattr(trace, name))), name
        np.testing.assert_allclose(trace.terms.sum(axis=1), trace.reward, atol=1e-6)
        assert trace.reward.sum() == pytest.approx(trace.summary["r"], abs=1e-5)
        assert trace.forward_velocity.mean() == pytest.approx(trace.summary["forward_velocity"], abs=1e-9)
        np.testing.assert_allclose(trace.foot_contact.mean(0), trace.summary["contact_fraction"])
        assert trace.bootstrap_value != 0.0  # cut off by the time limit: bootstrapped from the critic


def test_traces_are_deterministic_under_a_seed(terrains):  # noqa: F811
    first, second = _traces(terrains), _traces(terrains)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a.qpos, b.qpos)
        np.testing.assert_array_equal(a.reward, b.reward)


def _crouch_first_robot(obs: np.ndarray) -> np.ndarray:
    actions = np.zeros((len(obs), 12))
    actions[0] = np.tile([0.0, 1.0, -1.0], 4)
    return actions


UNEQUAL = {"termination": {"episode_length_s": 1.0, "min_base_height": 0.22}}
"""Robot 0 of `_crouch_first_robot` falls early, the others run to the time limit."""


def test_traces_of_unequal_episodes_keep_each_robots_own_steps_and_values(terrains):  # noqa: F811
    """Robot 0 crouches and falls early; its trace stops there, and every value is that of the state acted in."""
    seen: list[np.ndarray] = []

    def crouch_first_robot(obs: np.ndarray) -> np.ndarray:
        seen.append(obs.copy())
        return _crouch_first_robot(obs)

    traces = collect_traces(crouch_first_robot, env_params(**UNEQUAL), terrains, "flat", 3, seed=7,
                            value_function=lambda obs: obs[:, 5].astype(float))
    fallen, standing = traces[0], traces[1:]
    assert fallen.fell and fallen.steps < 50 and fallen.bootstrap_value == 0.0
    assert all(not trace.fell and trace.steps == 50 for trace in standing)
    for robot, trace in enumerate(traces):
        np.testing.assert_array_equal(trace.value, [obs[robot, 5] for obs in seen[: trace.steps]])
        assert trace.reward.sum() == pytest.approx(trace.summary["r"], abs=1e-5)


def test_the_trace_recorder_keeps_the_plain_loops_summaries(terrains):  # noqa: F811
    params = env_params(**UNEQUAL)
    plain = run_episodes(_crouch_first_robot, params, terrains, "flat", 3, seed=7)
    traces = collect_traces(_crouch_first_robot, params, terrains, "flat", 3, seed=7, value_function=lambda o: o[:, 0])
    assert [trace.summary for trace in traces] == plain
    assert [trace.steps for trace in traces] == [summary["l"] for summary in plain]


def test_the_loop_calls_each_recorder_hook_as_documented(terrains):  # noqa: F811
    class Counting(EpisodeRecorder):
        def __init__(self):
            self.attached, self.steps, self.ended = 0, 0, []

        def attach(self, env):
            self.attached += 1

        def before_step(self, obs):
            self.steps += 1

        def episode_ended(self, index, info):
            self.ended.append((index, info["episode"]["l"]))

        def results(self, summaries, steps):
            return list(zip(summaries, steps.tolist(), strict=True))

    recorder = Counting()
    results = run_episodes(_crouch_first_robot, env_params(**UNEQUAL), terrains, "flat", 3, 7, recorder)
    assert recorder.attached == 1 and recorder.steps == max(steps for _, steps in results) == 50
    assert sorted(recorder.ended) == [(robot, steps) for robot, (_, steps) in enumerate(results)]
    assert all(summary["l"] == steps for summary, steps in results)


def test_summarize_means_the_episodes():
    episodes = [{"distance": 1.0, "fell": True, "l": 10, "forward_velocity": 0.5, "contact_fraction": [1, 0, 0, 1],
                 "mean_squared_torque": 4.0},
                {"distance": 3.0, "fell": False, "l": 30, "forward_velocity": 1.5, "contact_fraction": [0, 0, 1, 1],
                 "mean_squared_torque": 2.0}]
    assert summarize(episodes) == {"episodes": 2, "forward_velocity": 1.0, "distance": 2.0, "fall_rate": 0.5,
                                   "success_rate": 0.5, "episode_length": 20.0,
                                   "contact_fraction": [0.5, 0.0, 0.5, 1.0], "mean_squared_torque": 3.0}


def test_level_metrics_of_real_episodes_agree_with_the_summary_of_the_envs_own(terrains):  # noqa: F811
    """The per-level summary of the traces' metrics and that of the environment's running sums agree (up to
    rounding: the environment sums step by step)."""
    traces = collect_traces(_crouch_first_robot, env_params(**UNEQUAL), terrains, "flat", 3, seed=7)
    metrics, summary = level_metrics(traces, mass=15.0), summarize([trace.summary for trace in traces])
    for key in ("episodes", "fall_rate", "success_rate", "distance", "forward_velocity", "mean_squared_torque"):
        assert metrics[key] == pytest.approx(summary[key], rel=1e-9), key
    assert metrics["contact_fraction"] == pytest.approx(summary["contact_fraction"], abs=1e-4)
    assert metrics["episode_length_s"] == pytest.approx(summary["episode_length"] * DT)
