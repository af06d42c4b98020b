"""The critic's error measured as the critic was trained: GAE(lambda) targets under the stochastic policy."""

import math
from pathlib import Path

import numpy as np
import pytest

from pipeline.evaluation.metrics import discounted_returns
from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.teacher.value_error import lambda_returns, measure_value_error
from pipeline.terrain.store import load_terrains
from tests.conftest import TINY_PARAMS


def test_lambda_returns_span_td_and_monte_carlo():
    rewards, values = np.array([1.0, 0.5, 2.0]), np.array([0.3, 0.2, 0.1])
    np.testing.assert_allclose(lambda_returns(rewards, values, 4.0, 0.9, 1.0), discounted_returns(rewards, 0.9, 4.0))
    np.testing.assert_allclose(lambda_returns(rewards, values, 4.0, 0.9, 0.0),
                               rewards + 0.9 * np.array([0.2, 0.1, 4.0]))  # one-step TD targets
    # by hand for lambda 0.5: R_2 = 2 + 0.9*4; R_1 = 0.5 + 0.9 (0.5 R_2 + 0.5 V_2); R_0 likewise
    r2 = 2.0 + 0.9 * 4.0
    r1 = 0.5 + 0.9 * (0.5 * r2 + 0.5 * 0.1)
    r0 = 1.0 + 0.9 * (0.5 * r1 + 0.5 * 0.2)
    np.testing.assert_allclose(lambda_returns(rewards, values, 4.0, 0.9, 0.5), [r0, r1, r2])


def test_lambda_returns_refuse_bad_input():
    with pytest.raises(ValueError, match="equal-length 1-D arrays"):
        lambda_returns(np.zeros(3), np.zeros(2), 0.0, 0.9, 0.95)
    with pytest.raises(ValueError, match="0 < gamma <= 1"):
        lambda_returns(np.zeros(3), np.zeros(3), 0.0, 0.0, 0.95)


def test_value_error_of_a_tiny_teacher(tmp_path: Path):
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(tmp_path / "terrain", tmp_path / "previews", tmp_path / "t.rrd"))
    train_teacher(params, tmp_path / "terrain",
                  TeacherOutputs(tmp_path / "model", tmp_path / "checkpoints", tmp_path / "training.csv"),
                  show_progress=False)
    terrains = load_terrains(tmp_path / "terrain", "eval")
    measure = lambda seed: measure_value_error(tmp_path / "model", params.env, params.teacher.ppo, terrains, 2, seed)  # noqa: E731
    result = measure(7)
    assert set(result["levels"]) == set(LEVEL_NAMES) and result["policy"] == "stochastic"
    for level in result["levels"].values():
        assert level["episodes"] == 2 and level["steps"] >= 2
        assert math.isfinite(level["lambda_l2_error"]) and level["lambda_l2_error"] >= 0
        assert math.isfinite(level["monte_carlo_l2_error"])
    assert result["lambda_l2_error"] == pytest.approx(np.mean([m["lambda_l2_error"] for m in result["levels"].values()]))
    assert measure(7) == result  # seeded: the same episodes and the same sampled actions
    with pytest.raises(ValueError, match="episodes must be positive"):
        measure_value_error(tmp_path / "model", params.env, params.teacher.ppo, terrains, 0, 7)
