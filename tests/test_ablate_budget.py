"""The ablation budget probe: its settings, the first budget reaching the target, one tiny probe, the table."""

import numpy as np
import pandas as pd
import pytest
from pydantic import ValidationError
from typer.testing import CliRunner

from pipeline.cluster import pack_folder
from pipeline.params import validate_params
from pipeline.runs.ablate_budget import (
    COLUMNS, BudgetSettings, default_cell, first_budget_reaching, format_table, probe_seed,
)
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from stages.cli import app
from tests.conftest import TINY_PARAMS

TINY = validate_params(TINY_PARAMS)


@pytest.fixture(scope="module")
def tiny_terrain(tmp_path_factory):
    folder = tmp_path_factory.mktemp("terrain")
    build_terrains(TINY.terrain, TerrainOutputs(folder / "data", folder / "previews", folder / "t.rrd"))
    return folder / "data"


def test_settings_list_the_budgets_and_refuse_bad_ones():
    assert BudgetSettings(max_timesteps=1000, every=400).budgets == [400, 800]
    with pytest.raises(ValidationError, match=r"every \(2000\) must not exceed max_timesteps \(1000\)"):
        BudgetSettings(max_timesteps=1000, every=2000)
    with pytest.raises(ValidationError, match="seeds must be distinct non-negative integers"):
        BudgetSettings(seeds=[1, 1])
    with pytest.raises(ValidationError, match="max_timesteps"):
        BudgetSettings(max_timesteps=0)


def test_first_budget_reaching_the_target_per_seed():
    table = pd.DataFrame({"seed": [0, 0, 0, 1, 1], "timesteps": [1, 2, 3, 1, 2],
                          "distance_m": [3.0, 16.0, 14.0, 2.0, 5.0]})
    assert first_budget_reaching(table, 15.0) == {0: 2, 1: None}


def test_default_cell_is_the_teachers_schedule_and_entropy():
    params = validate_params({"teacher": {"ppo": {"schedule": "adaptive", "ent_coef": 0.02}}})
    assert default_cell(params) == ("adaptive", 0.02)


def test_one_tiny_probe_evaluates_after_every_segment(tiny_terrain):
    settings = BudgetSettings(seeds=[0], max_timesteps=128, every=64, episodes=2, bootstrap_resamples=100)
    result = probe_seed(TINY.model_dump(mode="json"), 0, settings.model_dump(mode="json"), pack_folder(tiny_terrain))
    rows = pd.DataFrame(result["rows"])
    assert list(rows.timesteps) == [64, 128] and set(rows.episodes) == {2} and set(rows.seed) == {0}
    assert np.isfinite(rows[["distance_m", "distance_low_m", "distance_high_m", "fall_rate"]].to_numpy()).all()
    assert (rows.distance_low_m <= rows.distance_m).all() and (rows.distance_m <= rows.distance_high_m).all()
    assert rows.wall_time_s.is_monotonic_increasing and "host" in result["node"]
    import ray

    assert not ray.is_initialized() and result["node"]["ray_node_id"] is None  # outside Ray: Ray not started
    again = probe_seed(TINY.model_dump(mode="json"), 0, settings.model_dump(mode="json"), pack_folder(tiny_terrain))
    assert [row["distance_m"] for row in again["rows"]] == list(rows.distance_m)  # seeded: the same run
    curriculum = settings.model_copy(update={"penalty_start_scale": 0.0, "penalty_ramp_steps": 128})
    scaled = probe_seed(TINY.model_dump(mode="json"), 0, curriculum.model_dump(mode="json"), pack_folder(tiny_terrain))
    assert [row["distance_m"] for row in scaled["rows"]] != list(rows.distance_m)  # another reward, another policy
    table = rows.assign(host="h", ray_node_id="n")[list(COLUMNS)]
    text = format_table(table, settings.model_copy(update={"target_distance_m": 1e6}), ("fixed", 0.01))
    assert "| 0 | 128 |" in text and "seed 0: none probed" in text and "Penalty curriculum" not in text
    with_curriculum = settings.model_copy(update={"penalty_start_scale": 0.3, "penalty_ramp_steps": 500_000})
    assert "penalties x 0.3 at step 0, rising to x 1 at 500,000 steps" in format_table(table, with_curriculum,
                                                                                       ("fixed", 0.01))


def test_cli_names_the_bad_option(tiny_params_file):
    result = CliRunner().invoke(app, ["ablate-budget", "--params", str(tiny_params_file), "--every", "10",
                                      "--max-timesteps", "5"])
    assert result.exit_code == 2 and "every (10) must not exceed max_timesteps (5)" in result.output
    result = CliRunner().invoke(app, ["ablate-budget", "--params", str(tiny_params_file), "--penalty-start-scale", "2"])
    assert result.exit_code == 2 and "penalty_start_scale" in result.output and "less than or equal to 1" in result.output
