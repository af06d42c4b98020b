"""A student ensemble acts as the mean of its members, each member driving its own history; one member is that
student bit for bit; an empty or missing member is named."""

import re
from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.errors import MissingInputError
from pipeline.params.env import ObservationParams
from pipeline.params.student import StudentParams
from pipeline.student.ensemble import StudentEnsembleDriver, load_student_ensemble_policy
from pipeline.student.export import export_student, load_student_policy
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec

ROBOTS, STEPS = 5, 12


def _export(folder: Path, layout: ObservationLayout, history_steps: int, seed: int) -> Path:
    torch.manual_seed(seed)
    settings = StudentParams(history_steps=history_steps)
    spec = StudentSpec.build(settings, layout)
    network = StudentNetwork(spec, "tcn", 4, (8,), 86, torch.randn(spec.input_dim), torch.rand(spec.input_dim) + 0.5)
    export_student(network, folder, settings.model_dump(mode="json"))
    return folder


@pytest.fixture(scope="module")
def members(tmp_path_factory) -> tuple[list[Path], ObservationLayout]:
    root = tmp_path_factory.mktemp("ensemble")
    layout = ObservationLayout(ObservationParams())
    return [_export(root / "a", layout, 4, 0), _export(root / "b", layout, 7, 1)], layout


def _drive(policy, observations: np.ndarray) -> np.ndarray:
    """Actions of `policy` over the steps of `observations` (STEPS, ROBOTS, obs); robots 1 and 3 start a new
    episode after step 5."""
    actions = []
    for step, obs in enumerate(observations):
        actions.append(policy(obs))
        if step == 5:
            policy.reset(np.array([1, 3]))
    return np.stack(actions)


def _observations(layout: ObservationLayout) -> np.ndarray:
    return np.random.default_rng(3).normal(size=(STEPS, ROBOTS, layout.size)).astype(np.float32)


def test_one_member_is_that_student_bit_for_bit(members):
    (first, _), layout = members
    obs = _observations(layout)
    alone = _drive(load_student_policy(first, layout), obs)
    assert np.array_equal(_drive(load_student_ensemble_policy([first], layout), obs), alone)
    assert np.isfinite(alone).all() and alone.shape == (STEPS, ROBOTS, 12)


def test_the_action_is_the_members_mean_with_their_own_histories(members):
    folders, layout = members
    obs = _observations(layout)
    each = [_drive(load_student_policy(folder, layout), obs) for folder in folders]
    assert not np.allclose(each[0], each[1])  # the members differ, so the mean is a test
    together = _drive(load_student_ensemble_policy(folders, layout), obs)
    np.testing.assert_allclose(together, (each[0] + each[1]) / 2, rtol=1e-6, atol=1e-7)
    assert np.array_equal(together, _drive(load_student_ensemble_policy(folders, layout), obs))  # deterministic


def test_an_empty_ensemble_or_a_missing_member_is_named(members, tmp_path: Path):
    folders, layout = members
    with pytest.raises(ValueError, match="at least one model folder"):
        load_student_ensemble_policy([], layout)
    with pytest.raises(ValueError, match="at least one member"):
        StudentEnsembleDriver([])
    missing = tmp_path / "gone"
    with pytest.raises(MissingInputError, match=re.escape(str(missing))):
        load_student_ensemble_policy([folders[0], missing], layout)
