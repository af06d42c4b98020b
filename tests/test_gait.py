"""Pair synchrony of the feet: the share of steps on which two feet are in the same contact state, per
episode, from a whole trace and from the counting recorder."""

from types import SimpleNamespace

import numpy as np
import pytest
from env_fixtures import env_params, terrains  # noqa: F401

from pipeline.evaluation.episodes import run_episodes
from pipeline.evaluation.gait import IN_STEP_KEYS, InStepRecorder, in_step_shares
from pipeline.evaluation.trace import collect_traces

LEVEL = "hills_rough"


def test_a_trot_has_both_diagonals_in_step_and_the_front_pair_out_of_step():
    trot = np.array([[1, 0, 0, 1], [0, 1, 1, 0]] * 5, bool)
    assert in_step_shares(trot) == {"in_step_FL_RR": 1.0, "in_step_FR_RL": 1.0, "in_step_FL_FR": 0.0}
    limp = trot.copy()
    limp[:, 3] = ~limp[:, 0]  # RR on the ground with FR and RL: FL and RR never in step
    assert in_step_shares(limp)["in_step_FL_RR"] == 0.0 and in_step_shares(limp)["in_step_FR_RL"] == 1.0


@pytest.mark.parametrize("shape", [(5, 3), (0, 4), (4,)])
def test_contacts_of_the_wrong_shape_are_named(shape):
    with pytest.raises(ValueError, match=r"\(T >= 1, 4\) in \('FL', 'FR', 'RL', 'RR'\) order, got"):
        in_step_shares(np.ones(shape, bool))


def _policy(obs: np.ndarray) -> np.ndarray:
    """Deterministic actions that depend on the state, so that the feet lift at different times."""
    return np.tanh(3 * obs[:, :12])


def test_the_recorder_counts_what_the_whole_trace_shows(terrains):  # noqa: F811
    params = env_params(termination={"episode_length_s": 0.6})
    summaries = run_episodes(_policy, params, terrains, LEVEL, 3, seed=4, recorder=InStepRecorder())
    traces = collect_traces(_policy, params, terrains, LEVEL, 3, seed=4)
    for summary, trace in zip(summaries, traces, strict=True):
        assert summary["distance"] == trace.summary["distance"]
        expected = in_step_shares(trace.foot_contact)
        assert {key: summary[key] for key in IN_STEP_KEYS} == pytest.approx(expected, abs=1e-12)
    assert len({tuple(in_step_shares(t.foot_contact).values()) for t in traces}) > 1, "every robot the same"


def test_the_recorder_stops_counting_a_robot_at_the_end_of_its_first_episode():
    recorder = InStepRecorder()
    core = SimpleNamespace(step_observers=[], measurements=None)
    recorder.attach(SimpleNamespace(num_envs=2, core=core))
    for contact in ([[1, 0, 0, 1]] * 2, [[1, 1, 0, 0]] * 2, [[1, 1, 0, 0]] * 2):
        core.measurements = SimpleNamespace(foot_contact=np.array(contact, bool))
        core.step_observers[0](core, None)
        if not recorder._ended[0]:
            recorder.episode_ended(0, {})  # robot 0's episode is its first step; robot 1 runs all three
    [first, second] = recorder.results([{"l": 1}, {"l": 3}], np.array([1, 3]))
    assert first["in_step_FL_RR"] == 1.0 and first["in_step_FL_FR"] == 0.0 and first["l"] == 1
    assert second["in_step_FL_RR"] == pytest.approx(1 / 3) and second["in_step_FL_FR"] == pytest.approx(2 / 3)
    with pytest.raises(RuntimeError, match=r"counted \[1.0, 3.0\] steps, the episodes lasted \[1, 2\]"):
        recorder.results([{}, {}], np.array([1, 2]))
    with pytest.raises(RuntimeError, match="before the recorder was attached"):
        InStepRecorder().results([], np.array([]))
