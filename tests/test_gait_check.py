"""`quadrl gait-check` and the mirror loss: the loss is zero for an equivariant policy and not otherwise, the
teacher's PPO carries it only when `teacher.ppo.mirror_weight` weights it, and keeps it when resumed, the bars
judge as documented, bad options are named, and a tiny run writes every file."""

import json
from pathlib import Path
from types import SimpleNamespace

import gymnasium
import numpy as np
import pandas as pd
import pytest
import torch
from pydantic import ValidationError
from typer.testing import CliRunner

from pipeline.env.mirror import ACTION_MIRROR, observation_mirror
from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.gait import IN_STEP_KEYS
from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.params.env import ObservationParams
from pipeline.runs.gait_check import CONTACT_COLUMNS, GaitCheckOptions, level_table, verdicts, with_mirror_weight
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.algorithm import make_ppo, ppo_class
from pipeline.teacher.ppo import AdaptivePPO
from pipeline.teacher.symmetry import MirrorPPO, mirror_error
from pipeline.teacher.train import OBSERVATION_CLIP, TeacherOutputs, train_teacher
from pipeline.terrain.store import load_terrains
from stages.cli import app
from tests.conftest import TINY_PARAMS


def signed_matrix(mirror) -> np.ndarray:
    matrix = np.zeros((mirror.size, mirror.size))
    matrix[np.arange(mirror.size), mirror.source] = mirror.sign
    return matrix


def linear_model(weights: np.ndarray) -> SimpleNamespace:
    """Just enough of an SB3 model for `mirror_error`: a linear actor mean and the action space."""
    matrix = torch.as_tensor(weights, dtype=torch.float32)
    distribution = lambda obs: SimpleNamespace(distribution=SimpleNamespace(mean=obs @ matrix.T))  # noqa: E731
    return SimpleNamespace(policy=SimpleNamespace(get_distribution=distribution),
                           action_space=gymnasium.spaces.Box(-1.0, 1.0, (12,), np.float32))


def test_the_mirror_error_is_zero_exactly_for_an_equivariant_policy():
    layout = ObservationLayout(ObservationParams())
    generator = np.random.default_rng(0)
    weights = generator.normal(size=(12, layout.size))
    obs_mirror, action_mirror = signed_matrix(observation_mirror(layout)), signed_matrix(ACTION_MIRROR)
    symmetric = (weights + action_mirror @ weights @ obs_mirror) / 2  # M_a W M_o = W
    observations = generator.normal(size=(50, layout.size))
    assert mirror_error(linear_model(symmetric), lambda raw: raw, layout, observations) < 1e-5
    assert mirror_error(linear_model(weights), lambda raw: raw, layout, observations) > 0.3


@pytest.fixture(scope="module")
def tiny_env(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gait")
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(folder / "terrain", folder / "previews", folder / "t.rrd"))
    return params, folder


def _trained(params, folder, weight: float):
    from stable_baselines3.common.vec_env import VecNormalize

    env = Go2VecEnv(params.env, load_terrains(folder / "terrain", "train"), seed=1)
    normalizer = VecNormalize(env, clip_obs=OBSERVATION_CLIP, gamma=params.teacher.ppo.gamma)
    model = make_ppo(normalizer, with_mirror_weight(params, weight).teacher, seed=1)
    torch.manual_seed(0)
    model.learn(total_timesteps=64)
    return model


def test_a_weighted_mirror_loss_makes_the_teacher_ppo_a_mirror_ppo_that_resumes_with_its_weight(tiny_env, tmp_path):
    params, folder = tiny_env
    weighted = _trained(params, folder, 5.0)
    assert isinstance(weighted, MirrorPPO) and weighted.mirror_weight == 5.0
    assert np.isfinite(weighted.logger.name_to_value["train/mirror_loss"])
    assert type(_trained(params, folder, 0.0)) is AdaptivePPO
    weighted.save(tmp_path / "model.zip")
    resumed = ppo_class(with_mirror_weight(params, 5.0).teacher.ppo).load(tmp_path / "model.zip",
                                                                          env=weighted.get_env())
    assert isinstance(resumed, MirrorPPO) and resumed.mirror_weight == 5.0
    resumed.learn(total_timesteps=64, reset_num_timesteps=False)
    assert np.isfinite(resumed.logger.name_to_value["train/mirror_loss"])


def test_the_mirror_loss_changes_the_update_only_when_weighted(tiny_env):
    params, folder = tiny_env
    plain = _trained(params, folder, 0.0).policy.state_dict()
    with pytest.raises(ValueError, match="mirror_weight must be >= 0"):
        MirrorPPO("MlpPolicy", "Pendulum-v1", mirror_weight=-1.0, _init_setup_model=False)
    for weight, same in ((1e-12, True), (50.0, False)):
        mirrored = _trained(params, folder, weight).policy.state_dict()
        equal = all(torch.allclose(plain[key], mirrored[key], atol=1e-7) for key in plain)
        assert equal == same, f"mirror weight {weight}"


def _episodes(contacts: dict[str, tuple[float, ...]], falls: int = 0, velocity: float = 1.4,
              in_step: tuple[float, ...] = (0.9, 0.8, 0.1)) -> pd.DataFrame:
    rows = []
    for policy, fractions in contacts.items():
        for seed in (1, 2):
            for level in LEVEL_NAMES:
                for episode in range(10):
                    rows.append({"policy": policy, "eval_seed": seed, "level": level, "episode": episode,
                                 "distance": 20.0, "fell": episode < falls, "forward_velocity": velocity,
                                 **dict(zip(CONTACT_COLUMNS, fractions, strict=True)),
                                 **dict(zip(IN_STEP_KEYS, in_step, strict=True))})
    return pd.DataFrame(rows)


def test_the_bars_judge_spread_falls_and_velocity():
    options = GaitCheckOptions()
    even, lopsided = (0.45, 0.47, 0.43, 0.44), (0.45, 0.50, 0.41, 0.41)
    levels = level_table(_episodes({"reference": lopsided, "candidate": even}), options)
    assert len(levels) == 2 * 2 * len(LEVEL_NAMES)
    assert np.allclose(levels[levels.policy == "reference"].contact_spread, 0.09)
    assert np.allclose(levels[list(IN_STEP_KEYS)].to_numpy(), (0.9, 0.8, 0.1))
    judged = verdicts(levels)
    assert judged["candidate"] == {"gait_even": True, "falls_ok": True, "velocity_ok": True, "passes": True}
    assert not judged["reference"]["gait_even"] and not judged["reference"]["passes"]
    assert not verdicts(level_table(_episodes({"candidate": even}, falls=2), options))["candidate"]["falls_ok"]
    assert verdicts(level_table(_episodes({"candidate": even}, falls=1), options))["candidate"]["falls_ok"]
    slow = verdicts(level_table(_episodes({"candidate": even}, velocity=1.2), options))["candidate"]
    assert not slow["velocity_ok"] and slow["gait_even"]


def test_bad_options_are_named():
    with pytest.raises(ValidationError, match="mirror_weight"):
        GaitCheckOptions(mirror_weight=-0.5)
    with pytest.raises(ValidationError, match="eval_seeds must be distinct"):
        GaitCheckOptions(eval_seeds=(3, 3))
    result = CliRunner().invoke(app, ["gait-check", "--mirror-weight", "-1"])
    assert result.exit_code != 0 and "mirror_weight" in result.output
    result = CliRunner().invoke(app, ["gait-check", "--eval-seeds", "x"])
    assert result.exit_code != 0 and "--eval-seeds" in result.output


def _run_command(tiny_env, tmp_path: Path, *options: str):
    """Trains the tiny reference teacher, then runs `quadrl gait-check` with `options` against it."""
    params, folder = tiny_env
    train_teacher(params, folder / "terrain", TeacherOutputs(tmp_path / "teacher", tmp_path / "checkpoints",
                                                             tmp_path / "training.csv"), show_progress=False)
    params_file = tmp_path / "params.yaml"
    params_file.write_text(json.dumps(TINY_PARAMS))
    return CliRunner().invoke(app, [
        "gait-check", *options,
        "--params", str(params_file), "--teacher", str(tmp_path / "teacher"), "--terrain", str(folder / "terrain"),
        "--out", str(tmp_path / "gait"), "--checkpoints", str(tmp_path / "candidate"),
        "--reference-timing", str(tmp_path / "missing.json")])


def test_the_command_trains_evaluates_and_writes_every_file(tiny_env, tmp_path: Path):
    result = _run_command(tiny_env, tmp_path, "--mirror-weight", "2", "--eval-seeds", "5,6", "--episodes", "2")
    out = tmp_path / "gait"
    assert result.exit_code == 0, result.output
    record = json.loads((out / "run.json").read_text())
    assert record["settings"]["mirror_weight"] == 2.0 and record["settings"]["eval_seeds"] == [5, 6]
    assert set(record["verdicts"]) == {"reference", "candidate"}
    assert all(np.isfinite(value) and value >= 0 for value in record["mirror_error"].values())
    assert set(record["mean_course_offset_m"]) == {"reference", "candidate"}
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 2 * 2 * len(LEVEL_NAMES) * 2 and set(CONTACT_COLUMNS) <= set(episodes.columns)
    assert ((episodes[list(IN_STEP_KEYS)] >= 0) & (episodes[list(IN_STEP_KEYS)] <= 1)).all().all()
    assert "FL-RR in step" in (out / "summary.md").read_text()
    assert len(pd.read_csv(out / "levels.csv")) == 2 * 2 * len(LEVEL_NAMES)
    assert (tmp_path / "candidate" / "model" / "model.zip").is_file() and (out / "training.csv").is_file()
    assert (out / "teacher" / "model.zip").read_bytes() == (tmp_path / "candidate" / "model" / "model.zip").read_bytes()
    assert "Gait check" in result.output and "Mirror error" in result.output and "sideways offset" in result.output


def test_weight_zero_trains_todays_ppo_bit_for_bit(tiny_env, tmp_path: Path):
    """`--mirror-weight 0` is a reference for other params (another teacher seed): the stage's own PPO."""
    result = _run_command(tiny_env, tmp_path, "--mirror-weight", "0", "--eval-seeds", "5", "--episodes", "1")
    assert result.exit_code == 0, result.output
    assert "today's PPO (no mirror loss)" in result.output
    reference = TeacherPolicy(tmp_path / "teacher").model.policy.state_dict()
    candidate = TeacherPolicy(tmp_path / "candidate" / "model").model.policy.state_dict()
    assert all(torch.equal(reference[name], candidate[name]) for name in reference)
