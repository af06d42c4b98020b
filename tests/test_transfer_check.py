"""`quadrl transfer-check`: the physics variants reach the simulation and leave it as it was, the judging rule,
the options refuse bad values by name, and a tiny run writes every file."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pydantic import ValidationError
from typer.testing import CliRunner

from env_fixtures import env_params, terrains  # noqa: F401  (terrains is a fixture)
from pipeline.env.core import LocomotionCore
from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.robot import geom_ids
from pipeline.runs.physics_variants import SHIN_GEOMS, VARIANTS, trained_under, variant
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.runs.transfer_check import TransferOptions, judge
from pipeline.teacher.train import TeacherOutputs, train_teacher
from stages.cli import app
from tests.conftest import TINY_PARAMS


def test_each_variant_changes_the_models_only_inside_its_block(terrains):  # noqa: F811
    params = env_params(num_envs=2)
    before = LocomotionCore(params, terrains).level_models[0]
    shins = geom_ids(before, SHIN_GEOMS)
    assert (before.geom_contype[shins] == 1).all() and before.opt.iterations == 6
    with trained_under("no_shin_collisions"):
        cheaper = LocomotionCore(params, terrains)
        for model in cheaper.level_models + cheaper.models:
            assert (model.geom_contype[shins] == 0).all()
            feet = geom_ids(model, ("FL_foot", "RR_foot", "FL_thigh_geom", "FL_hip_geom", "base_box"))
            assert (model.geom_contype[feet] == 1).all()
    with trained_under("fewer_solver_iterations"):
        model = LocomotionCore(params, terrains).level_models[3]
        assert (model.opt.iterations, model.opt.ls_iterations) == (3, 4)
    after = LocomotionCore(params, terrains).level_models[0]
    assert (after.geom_contype[shins] == 1).all() and (after.opt.iterations, after.opt.ls_iterations) == (6, 8)


def test_a_variant_is_undone_when_the_block_raises(terrains):  # noqa: F811
    with pytest.raises(RuntimeError, match="inside"):
        with trained_under("fewer_solver_iterations"):
            raise RuntimeError("inside")
    assert LocomotionCore(env_params(num_envs=1), terrains).level_models[0].opt.iterations == 6


def test_an_unknown_variant_is_named_with_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown physics variant 'no_feet'; variants: \['no_shin_collisions'"):
        variant("no_feet")
    with pytest.raises(ValidationError, match="unknown physics variant 'no_feet'"):
        TransferOptions(variant="no_feet")
    with pytest.raises(ValidationError, match="eval_seeds must be distinct"):
        TransferOptions(variant="no_shin_collisions", eval_seeds=(1, 1))
    with pytest.raises(ValidationError, match="distance_kept"):
        TransferOptions(variant="no_shin_collisions", distance_kept=1.5)
    assert set(VARIANTS) == {"no_shin_collisions", "fewer_solver_iterations"}


def _episodes(candidate_distance: float, candidate_falls: int, reference_falls: int = 1) -> pd.DataFrame:
    rows = []
    for policy, distance, falls in (("reference", 10.0, reference_falls), ("candidate", candidate_distance, candidate_falls)):
        for seed in (1, 2):
            for level in LEVEL_NAMES:
                for episode in range(4):
                    fell = seed == 1 and episode < falls
                    rows.append({"policy": policy, "eval_seed": seed, "level": level, "episode": episode,
                                 "distance": distance + 0.1 * episode, "fell": fell})
    return pd.DataFrame(rows)


def test_a_level_is_kept_with_95_percent_of_the_distance_and_no_more_falls():
    options = TransferOptions(variant="no_shin_collisions", bootstrap_resamples=200)
    kept = judge(_episodes(9.8, 1), options)
    assert kept.kept.all() and list(kept.level) == list(LEVEL_NAMES)
    assert np.allclose(kept.distance_ratio, 9.95 / 10.15) and (kept.ratio_low <= kept.distance_ratio).all()
    assert (kept.episodes == 8).all() and (kept.candidate_falls == 1).all()
    assert not judge(_episodes(9.0, 1), options).kept.any()  # 0.89 of the distance
    assert not judge(_episodes(10.0, 2), options).kept.any()  # one fall more
    with pytest.raises(ValueError, match="no candidate episodes on level 'flat'"):
        table = _episodes(10.0, 0)
        judge(table[~((table.policy == "candidate") & (table.level == "flat"))], options)


def test_the_command_trains_evaluates_and_writes_every_file(tmp_path: Path):
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(tmp_path / "terrain", tmp_path / "previews", tmp_path / "t.rrd"))
    train_teacher(params, tmp_path / "terrain", TeacherOutputs(tmp_path / "teacher", tmp_path / "checkpoints",
                                                               tmp_path / "training.csv"), show_progress=False)
    params_file = tmp_path / "params.yaml"
    params_file.write_text(json.dumps(TINY_PARAMS))
    out = tmp_path / "transfer"
    result = CliRunner().invoke(app, [
        "transfer-check", "--variant", "no_shin_collisions", "--eval-seeds", "5,6", "--episodes", "2",
        "--params", str(params_file), "--teacher", str(tmp_path / "teacher"), "--terrain", str(tmp_path / "terrain"),
        "--out", str(out), "--checkpoints", str(tmp_path / "candidate"),
        "--reference-timing", str(tmp_path / "missing.json")])
    assert result.exit_code == 0, result.output
    record = json.loads((out / "run.json").read_text())
    assert record["variant"] == "no_shin_collisions" and record["settings"]["eval_seeds"] == [5, 6]
    assert record["ceiling_speedup"] > 0 and record["reference_training_wall_time_s"] is None
    assert set(record["kept"]) == set(LEVEL_NAMES) and record["passes"] == all(record["kept"].values())
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 2 * 2 * len(LEVEL_NAMES) * 2 and set(episodes.policy) == {"reference", "candidate"}
    assert (tmp_path / "candidate" / "model" / "model.zip").is_file()
    assert "Transfer check of `no_shin_collisions`" in result.output and "Verdict:" in result.output


def test_the_command_names_a_bad_option(tmp_path: Path):
    result = CliRunner().invoke(app, ["transfer-check", "--variant", "no_shins", "--params", "params.yaml"])
    assert result.exit_code != 0 and "unknown physics variant 'no_shins'" in result.output
    result = CliRunner().invoke(app, ["transfer-check", "--variant", "no_shin_collisions", "--eval-seeds", "a,b"])
    assert result.exit_code != 0 and "--eval-seeds" in result.output
