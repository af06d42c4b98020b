"""Counterfactual terrain perception (`quadrl blind-teacher`): what the filter rewrites, what it leaves, its
errors, and a tiny run of the command."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pydantic import ValidationError
from typer.testing import CliRunner

from env_fixtures import env_params, random_actions, terrains  # noqa: F401
from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import pinned_env_params
from pipeline.evaluation.perception import FOOT_FIELD, GRID_FIELD, PerceptionError, PerceptionFilter
from pipeline.params.env import ObservationParams
from pipeline.runs.blind_teacher import BlindTeacherOptions
from stages.cli import app
from tests.conftest import tiny_params_with_episodes


def _observations(terrains, level: str, steps: int = 5) -> tuple[Go2VecEnv, np.ndarray]:  # noqa: F811
    env = Go2VecEnv(pinned_env_params(env_params(num_envs=3), level, 3), terrains, seed=0)
    env.seed(0)
    obs = env.reset()
    for action in random_actions(0, steps, 3, scale=0.3):
        obs, *_ = env.step(action)
    return env, obs


def _filtered(env: Go2VecEnv, obs: np.ndarray, perception: str) -> np.ndarray:
    layout = ObservationLayout(env.core.params.observation)
    recorder = PerceptionFilter(layout, perception)
    recorder.attach(env)
    changed = obs.copy()
    recorder.before_step(changed)
    return changed


def test_the_filter_refuses_an_unknown_perception_and_a_blind_layout():
    with pytest.raises(PerceptionError, match="perception 'blind': expected one of"):
        PerceptionFilter(ObservationLayout(ObservationParams()), "blind")
    with pytest.raises(PerceptionError, match="has no .*privileged.foot_terrain.*only a policy that sees"):
        PerceptionFilter(ObservationLayout(ObservationParams(groups=("proprio", "command"))), "flat")
    with pytest.raises(ValidationError, match="perceptions must be distinct names"):
        BlindTeacherOptions(perceptions=("flat", "flat"))
    with pytest.raises(ValidationError, match="levels must be distinct names"):
        BlindTeacherOptions(levels=("stairs",))


def test_flat_perception_rewrites_only_the_terrain_fields_and_matches_level_ground(terrains):  # noqa: F811
    env, obs = _observations(terrains, "hills_rough")
    layout = ObservationLayout(env.core.params.observation)
    foot, grid = layout.slices[FOOT_FIELD], layout.slices[GRID_FIELD]
    flat = _filtered(env, obs, "flat")
    others = np.ones(obs.shape[1], bool)
    others[foot], others[grid] = False, False
    np.testing.assert_array_equal(flat[:, others], obs[:, others])
    assert not np.allclose(flat[:, grid], obs[:, grid]), "hills_rough is not level under a 0.8 m grid"
    m = env.core.measurements
    np.testing.assert_allclose(flat[:, grid], np.repeat(m.base_height[:, None], grid.stop - grid.start, axis=1))
    ground = m.base_pos[:, 2] - m.base_height
    np.testing.assert_allclose(flat[:, foot].reshape(3, 4, 9), (ground[:, None] - m.foot_pos[:, :, 2])[:, :, None]
                               .repeat(9, axis=2))
    feet_only = _filtered(env, obs, "feet_only")
    np.testing.assert_array_equal(feet_only[:, foot], obs[:, foot])
    np.testing.assert_array_equal(feet_only[:, grid], flat[:, grid])
    np.testing.assert_array_equal(_filtered(env, obs, "true"), obs)


def test_on_the_flat_level_flat_perception_changes_nothing(terrains):  # noqa: F811
    env, obs = _observations(terrains, "flat")
    np.testing.assert_allclose(_filtered(env, obs, "flat"), obs, atol=1e-9)


def test_the_filter_refuses_observations_of_another_instant(terrains):  # noqa: F811
    env, obs = _observations(terrains, "hills_rough")
    stale = obs.copy()
    env.step(np.zeros((3, 12)))
    with pytest.raises(PerceptionError, match="not the measurements' of this instant"):
        _filtered(env, stale, "flat")


def test_the_command_counts_falls_per_perception_seed_and_level(tiny_trained_teacher, tmp_path: Path):
    teacher, terrain = tiny_trained_teacher
    params = tiny_params_with_episodes(tmp_path, 1.0)
    out = tmp_path / "blind"
    command = ["blind-teacher", "--params", str(params), "--teacher", str(teacher), "--terrain", str(terrain),
               "--levels", "flat,hills_rough", "--episodes", "2", "--eval-seeds", "5,7", "--out", str(out)]
    result = CliRunner().invoke(app, command)
    assert result.exit_code == 0, result.output
    levels = pd.read_csv(out / "levels.csv")
    assert len(levels) == 3 * 2 * 2 and set(levels.perception) == {"true", "flat", "feet_only"}
    assert (levels.episodes == 2).all() and levels.falls.between(0, 2).all()
    assert ((levels.fall_low <= levels.fall_rate) & (levels.fall_rate <= levels.fall_high)).all()
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 3 * 2 * 2 * 2 and np.isfinite(episodes.distance).all()
    on_flat = episodes[episodes.level == "flat"].pivot_table(index=["eval_seed", "episode"], columns="perception",
                                                            values="distance")
    np.testing.assert_allclose(on_flat["flat"], on_flat["true"], atol=1e-6)  # level ground: nothing to hide
    assert "flat | 5 | hills_rough" in (out / "summary.md").read_text()
    bad = CliRunner().invoke(app, [*command[:-2], "--perceptions", "flat,sideways", "--out", str(tmp_path / "x")])
    assert bad.exit_code != 0 and "perceptions must be distinct names" in bad.output
    assert not (tmp_path / "x").exists()
