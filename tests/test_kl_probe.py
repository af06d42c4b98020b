"""`quadrl kl-probe`: the KL it records is the adaptive rule's, grows with the rate, and bad options are named."""

import json
from pathlib import Path

import pandas as pd
import pytest
import torch
from pydantic import ValidationError
from typer.testing import CliRunner

from pipeline.params import validate_params
from pipeline.runs.kl_probe import KLProbeSettings, rollout_model, update_kls
from pipeline.terrain.store import generate_terrain_set
from stages.cli import app
from tests.conftest import TINY_PARAMS


@pytest.fixture(scope="module")
def tiny_model():
    params = validate_params(TINY_PARAMS)
    return rollout_model(params, generate_terrain_set(params.terrain, "train"), log_std=-1.0, warmup_iterations=1)


def test_the_first_step_sees_no_change_and_a_larger_rate_moves_the_policy_more(tiny_model):
    small, large = update_kls(tiny_model, 1e-5, 2, seed=0), update_kls(tiny_model, 1e-2, 2, seed=0)
    assert len(small) == len(large) == tiny_model.n_epochs * 2
    assert small[0] == pytest.approx(0.0, abs=1e-3) and large[0] == pytest.approx(0.0, abs=1e-3)
    assert large[-1] > small[-1] >= 0.0


def test_the_probe_leaves_the_model_as_it_was_and_repeats_itself(tiny_model):
    before = {name: value.clone() for name, value in tiny_model.policy.state_dict().items()}
    adam = tiny_model.policy.optimizer.state_dict()["state"]
    moments = {key: state["exp_avg"].clone() for key, state in adam.items()}
    assert moments  # the warm-up iteration trained: Adam has state to continue from
    first, second = update_kls(tiny_model, 1e-3, 2, seed=0), update_kls(tiny_model, 1e-3, 2, seed=0)
    assert first == second
    assert all((before[name] == value).all() for name, value in tiny_model.policy.state_dict().items())
    after = tiny_model.policy.optimizer.state_dict()["state"]
    assert all(torch.equal(moments[key], after[key]["exp_avg"]) for key in moments)


def test_settings_refuse_bad_values_by_name():
    with pytest.raises(ValidationError, match="learning rates must be positive"):
        KLProbeSettings(learning_rates=(1e-4, 0.0))
    with pytest.raises(ValidationError, match="minibatch counts must be >= 1"):
        KLProbeSettings(num_minibatches=(0,))
    with pytest.raises(ValidationError, match="warmup_iterations"):
        KLProbeSettings(warmup_iterations=-1)


def test_the_command_writes_one_row_per_setting(tmp_path: Path):
    params = tmp_path / "params.yaml"
    params.write_text(json.dumps(TINY_PARAMS))
    out = tmp_path / "kl"
    result = CliRunner().invoke(app, ["kl-probe", "--params", str(params), "--learning-rates", "1e-4,1e-3",
                                      "--log-stds", "-1.0", "--num-minibatches", "2,1", "--out", str(out)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "kl.csv")
    assert len(table) == 4 and set(table.minibatch_size) == {32, 64} and "KL before each step" in result.output
    assert ((table.kl_max >= table.kl_last) & (table.share_above_cut.between(0, 1))).all()
    bad = CliRunner().invoke(app, ["kl-probe", "--params", str(params), "--learning-rates", "fast"])
    assert bad.exit_code != 0 and "--learning-rates" in bad.output
