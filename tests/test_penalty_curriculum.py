"""The penalty curriculum: its schedule, its checks, and what it does to the reward while PPO trains."""

from pathlib import Path

import pytest

from pipeline.env.rewards import TERMS
from pipeline.teacher.penalty_curriculum import PenaltyCurriculum, penalty_scale
from tests.test_teacher import TINY_TEACHER, tiny_terrain  # noqa: F401  (a fixture)


def test_the_scale_rises_linearly_from_the_start_to_one_and_stays():
    assert penalty_scale(0, 0.3, 1000) == pytest.approx(0.3)
    assert penalty_scale(500, 0.3, 1000) == pytest.approx(0.65)
    assert penalty_scale(1000, 0.3, 1000) == 1.0 and penalty_scale(5000, 0.3, 1000) == 1.0
    assert penalty_scale(0, 1.0, 10) == 1.0  # start 1: no curriculum


@pytest.mark.parametrize(("arguments", "message"), [
    ((0, 1.5, 10), "start_scale must lie in \\[0, 1\\], got 1.5"),
    ((0, -0.1, 10), "start_scale must lie in \\[0, 1\\], got -0.1"),
    ((0, 0.3, 0), "ramp_steps must be > 0, got 0"),
    ((-1, 0.3, 10), "timesteps must be >= 0, got -1"),
])
def test_bad_settings_are_refused_by_name(arguments, message):
    with pytest.raises(ValueError, match=message):
        penalty_scale(*arguments)


def test_training_scales_only_the_penalties_and_continues_across_learn_calls(tiny_terrain: Path):  # noqa: F811
    from pipeline.env.vec_env import Go2VecEnv
    from pipeline.params import validate_params
    from pipeline.teacher.algorithm import make_ppo
    from pipeline.terrain.store import load_terrains

    params = validate_params(TINY_TEACHER)
    env = Go2VecEnv(params.env, load_terrains(tiny_terrain))
    reward_function = env.core.reward_function
    full = dict(reward_function.weights)
    penalties = {name for name in full if TERMS[name].kind == "penalty"}
    assert penalties and set(full) - penalties  # the default reward has both kinds
    with pytest.raises(ValueError, match="ramp_steps must be > 0"):
        PenaltyCurriculum(reward_function, 0.3, 0)
    model = make_ppo(env, params.teacher, params.teacher.seed)
    per_iteration = params.teacher.ppo.n_steps * params.env.num_envs  # 64
    curriculum = PenaltyCurriculum(reward_function, 0.3, 2 * per_iteration)

    model.learn(2 * per_iteration, callback=curriculum)  # rollouts start at steps 0 and 64
    expected = penalty_scale(per_iteration, 0.3, 2 * per_iteration)
    assert curriculum.scale == pytest.approx(0.65) == pytest.approx(expected)
    for name, weight in full.items():
        assert reward_function.weights[name] == pytest.approx(weight * (expected if name in penalties else 1.0))

    model.learn(per_iteration, callback=curriculum, reset_num_timesteps=False)  # starts at 128: the full reward
    assert curriculum.scale == 1.0 and reward_function.weights == full
