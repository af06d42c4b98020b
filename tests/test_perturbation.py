"""Perturbed evaluation: each perturbation changes only its part of the randomization, and it reaches the
simulation (friction in every robot's model, harder pushes in its base velocity)."""

import numpy as np
import pytest
from env_fixtures import env_params, terrains  # noqa: F401  (terrains is a fixture)

from pipeline.env.core import LocomotionCore
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.evaluation.perturbation import PERTURBATIONS, evaluate_perturbed, mean_success, perturbed_env_params
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import RandomizationParams
from pipeline.params.evaluate import PerturbationParams
from pipeline.scene import TERRAIN_GEOM

SHORT = {"termination": {"episode_length_s": 0.4}}
"""20 control steps per episode."""


def _standing(obs: np.ndarray) -> np.ndarray:
    return np.zeros((len(obs), 12))


def test_the_default_perturbations_are_harder_than_training():
    """The defaults' docstrings compare them with training's randomization; they must stay beyond it."""
    perturbation, training = PerturbationParams(), RandomizationParams()
    assert perturbation.push_velocity > training.push_velocity
    assert perturbation.push_interval_s < training.push_interval_s
    assert perturbation.friction < training.friction[0]


def test_each_perturbation_changes_only_its_own_settings():
    env, settings = env_params(4), PerturbationParams()
    pushes = perturbed_env_params(env, "pushes", settings).randomization
    low = perturbed_env_params(env, "low_friction", settings).randomization
    training = env.randomization
    assert (pushes.push_velocity, pushes.push_interval_s) == (1.0, 4.0) and pushes.friction == training.friction
    assert low.friction == (0.3, 0.3) and (low.push_velocity, low.push_interval_s) == (0.4, 8.0)
    for randomization in (pushes, low):
        assert randomization.added_base_mass == training.added_base_mass
        assert randomization.motor_strength == training.motor_strength
    assert perturbed_env_params(env, "pushes", settings).model_copy(update={"randomization": training}) == env


def test_a_perturbation_switches_randomization_on():
    env = env_params(2, randomization=RandomizationParams(enabled=False))
    assert perturbed_env_params(env, "low_friction", PerturbationParams()).randomization.enabled


def test_an_unknown_perturbation_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown perturbation 'wind'; perturbations: \['pushes', 'low_friction'\]"):
        perturbed_env_params(env_params(2), "wind", PerturbationParams())


def test_low_friction_reaches_every_robots_model_and_keeps_the_other_draws(terrains):  # noqa: F811
    env = env_params(4, **SHORT)
    plain = LocomotionCore(env, terrains, seed=11)
    low = LocomotionCore(perturbed_env_params(env, "low_friction", PerturbationParams()), terrains, seed=11)
    plain.reset(), low.reset()
    np.testing.assert_array_equal(low.physics.friction, np.full(4, 0.3))
    assert np.all(plain.physics.friction >= 0.6)
    for i in range(4):
        model = low.batch.get_model(i)
        assert model.geom_friction[model.geom(TERRAIN_GEOM).id, 0] == 0.3
    # the same seeds give the same robots otherwise: mass, motor strength, start pose
    np.testing.assert_array_equal(low.physics.added_base_mass, plain.physics.added_base_mass)
    np.testing.assert_array_equal(low.physics.motor_strength, plain.physics.motor_strength)
    np.testing.assert_array_equal(low.qpos, plain.qpos)


def test_harder_pushes_are_drawn_and_kick_the_base(terrains):  # noqa: F811
    env = env_params(4, **SHORT)
    settings = PerturbationParams(push_velocity=2.0, push_interval_s=0.04)  # a push every 2 control steps
    plain = LocomotionCore(env, terrains, seed=5)
    pushed = LocomotionCore(perturbed_env_params(env, "pushes", settings), terrains, seed=5)
    plain.reset(), pushed.reset()
    assert pushed.push_every == 2 and plain.push_every == 400
    speeds = np.linalg.norm(pushed.pushes, axis=-1)
    assert speeds.max() > 0.4 and speeds.max() <= 2.0  # beyond anything training draws (0.4 m/s)
    assert np.linalg.norm(plain.pushes, axis=-1).max() <= 0.4
    zeros = np.zeros((4, 12))
    for _ in range(2):  # no push is due yet: both batches move alike
        plain.step(zeros), pushed.step(zeros)
    np.testing.assert_array_equal(pushed.qvel, plain.qvel)
    plain.step(zeros), pushed.step(zeros)  # the first push lands at the start of this step
    # the base's horizontal velocity differs by the kick, less what the ground took in one control period
    np.testing.assert_allclose(pushed.qvel[:, :2] - plain.qvel[:, :2], pushed.pushes[:, 0], atol=0.1)


def test_evaluate_perturbed_runs_each_perturbation_on_each_level_with_the_levels_seed(terrains):  # noqa: F811
    env, settings = env_params(2, **SHORT), PerturbationParams(levels=("gentle_slopes", "hills_rough"))
    results = evaluate_perturbed(_standing, env, terrains, settings, episodes=2, seed=100, min_distance_m=1.0)
    assert list(results) == list(PERTURBATIONS) == ["pushes", "low_friction"]
    for kind in PERTURBATIONS:
        assert list(results[kind]) == ["gentle_slopes", "hills_rough"]
        for level, summary in results[kind].items():
            seed = 100 + LEVEL_NAMES.index(level)  # as in evaluate_levels: the same robots on a level
            episodes = run_episodes(_standing, perturbed_env_params(env, kind, settings), terrains, level, 2, seed)
            assert summary == summarize(episodes, 1.0) and summary["episodes"] == 2
    assert mean_success(results, "pushes") == pytest.approx(
        np.mean([results["pushes"][level]["success_rate"] for level in settings.levels]))
