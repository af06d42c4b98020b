"""Student fine-tuning: the PPO policy starts as the student and the teacher's critic, and trains only the head."""

from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.teacher.policy import TeacherPolicy
from pipeline.params import validate_params
from pipeline.params.student import FinetuneParams
from pipeline.student.finetune import (
    StudentViewEnv, copy_policy_into_head, finetune, finetune_env_params, make_finetune_ppo,
)
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec
from pipeline.student.train import StudentDriver
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.terrain.store import load_terrains
from tests.conftest import TINY_PARAMS

@pytest.fixture(scope="module")
def tiny_teacher(tmp_path_factory):
    root = tmp_path_factory.mktemp("finetune")
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(root / "terrain", root / "previews", root / "t.rrd"))
    train_teacher(params, root / "terrain", TeacherOutputs(root / "teacher", root / "ckpt", root / "t.csv"), False)
    return root, params, TeacherPolicy(root / "teacher")


def _student(params, seed: int = 0) -> StudentNetwork:
    layout = ObservationLayout(params.env.observation)
    spec = StudentSpec.build(params.student, layout)  # with the IMU, 6 steps of history
    torch.manual_seed(seed)
    mean, std = torch.randn(spec.input_dim) * 0.1, torch.rand(spec.input_dim) + 0.5
    privileged = layout.group_slice("privileged")
    return StudentNetwork(spec, "tcn", 8, (16, 8), privileged.stop - privileged.start, mean, std)


def _view(root: Path, params, teacher, network) -> StudentViewEnv:
    env = Go2VecEnv(finetune_env_params(params.env), load_terrains(root / "terrain", "train"), seed=3)
    env.seed(3)
    return StudentViewEnv(env, network, teacher)


def test_finetune_policy_acts_as_the_student_and_values_as_the_teacher(tiny_teacher):
    root, params, teacher = tiny_teacher
    network = _student(params)
    view = _view(root, params, teacher, network)
    model = make_finetune_ppo(view, network, teacher, FinetuneParams(timesteps=64), params.teacher.ppo, seed=0)
    # The same robots, driven by the plain student from raw observations, must see the same histories.
    plain = Go2VecEnv(finetune_env_params(params.env), load_terrains(root / "terrain", "train"), seed=3)
    plain.seed(3)
    student = StudentDriver(network).policy()
    view.seed(3)  # PPO seeded the environment with its own seed
    view_obs, raw_obs = view.reset(), plain.reset()
    saw_reset = False
    for _ in range(30):  # tiny episodes are 20 steps: crosses a reset
        with torch.no_grad():
            mean = model.policy.get_distribution(torch.as_tensor(view_obs)).distribution.mean.numpy()
            value = model.policy.predict_values(torch.as_tensor(view_obs)).numpy()[:, 0]
        action = student(raw_obs)
        np.testing.assert_allclose(mean, action, atol=1e-5)
        np.testing.assert_allclose(value, teacher.value(raw_obs), atol=1e-4)
        view_obs, reward, done, infos = view.step(action)
        raw_obs, raw_reward, raw_done, _ = plain.step(action)
        student.reset(np.flatnonzero(raw_done))
        np.testing.assert_array_equal(done, raw_done)
        np.testing.assert_allclose(reward, teacher.scale_reward(raw_reward), rtol=1e-6)
        for i in np.flatnonzero(done):
            saw_reset = True
            assert infos[i]["terminal_observation"].shape == view.observation_space.shape
    assert saw_reset and np.all(np.isfinite(view_obs))


def test_warmup_trains_the_critic_alone_and_finetuning_only_the_head(tiny_teacher):
    root, params, teacher = tiny_teacher
    network = _student(params)
    encoder_before = {k: v.clone() for k, v in network.encoder.state_dict().items()}
    head_before = {k: v.clone() for k, v in network.head.state_dict().items()}
    view = _view(root, params, teacher, network)
    settings = FinetuneParams(timesteps=64, critic_warmup_timesteps=64, learning_rate=1e-2)
    model = make_finetune_ppo(view, network, teacher, settings, params.teacher.ppo, seed=0)
    critic_before = [p.clone() for p in model.policy.mlp_extractor.value_net.parameters()]
    finetune(model, settings)
    copy_policy_into_head(model.policy, network)
    for key, value in network.head.state_dict().items():  # warm-up only: the actor is untouched
        torch.testing.assert_close(value, head_before[key], rtol=0, atol=0)
    assert any(not torch.equal(a, b) for a, b in zip(critic_before, model.policy.mlp_extractor.value_net.parameters()))

    settings = FinetuneParams(timesteps=128, critic_warmup_timesteps=0, learning_rate=1e-2)
    finetune(model, settings)
    copy_policy_into_head(model.policy, network)
    assert any(not torch.equal(value, head_before[key]) for key, value in network.head.state_dict().items())
    for key, value in network.encoder.state_dict().items():  # the history encoder stays frozen
        torch.testing.assert_close(value, encoder_before[key], rtol=0, atol=0)


def test_bad_finetune_settings_name_the_key():
    from pipeline.params import ParamsError

    with pytest.raises(ParamsError, match=r"student\.finetune\.timesteps"):
        validate_params({"student": {"finetune": {"timesteps": -5}}}, "params.yaml")


def test_bar_margins_take_the_smaller_term_and_the_score_the_worst_level():
    from pipeline.evaluation.comparison import bar_margins, compare_with_teacher
    from pipeline.student.selection import candidate_score

    teacher = {"a": {"distance": 20.0, "fall_rate": 0.25}, "b": {"distance": 10.0, "fall_rate": 0.0}}
    student = {"a": {"distance": 19.0, "fall_rate": 0.5}, "b": {"distance": 9.5, "fall_rate": 0.0}}
    margins = bar_margins(compare_with_teacher(student, teacher), min_distance_ratio=0.9, max_fall_rate_gap=0.05)
    assert margins == pytest.approx({"a": 0.05 - 0.25, "b": 0.95 - 0.9})  # a: falls decide, b: distance
    assert candidate_score(margins) == pytest.approx((-0.2, (-0.2 + 0.05) / 2))
    assert candidate_score(bar_margins(compare_with_teacher(teacher, teacher), 0.9, 0.05)) == pytest.approx((0.05, 0.05))
    assert bar_margins(compare_with_teacher({"a": {"distance": 5.0, "fall_rate": 0.0}},
                                            {"a": {"distance": 0.0, "fall_rate": 0.0}}), 0.9, 0.05) == {"a": -0.9}  # a teacher that never moved: no ratio to claim


def test_selection_prefers_the_candidate_whose_weakest_level_is_strongest():
    from pipeline.evaluation.comparison import bar_margins, compare_with_teacher
    from pipeline.student.selection import candidate_score

    teacher = {level: {"distance": 20.0, "fall_rate": 0.25} for level in ("a", "b")}
    lopsided = {"a": {"distance": 26.0, "fall_rate": 0.0}, "b": {"distance": 20.0, "fall_rate": 0.375}}
    even = {"a": {"distance": 20.0, "fall_rate": 0.25}, "b": {"distance": 20.0, "fall_rate": 0.25}}
    def score(student):
        return candidate_score(bar_margins(compare_with_teacher(student, teacher), 0.9, 0.05))

    assert score(even) > score(lopsided)


def test_selector_keeps_the_best_head_and_puts_it_back(tiny_teacher):
    from pipeline.student.selection import CandidateSelector

    _, params, _ = tiny_teacher
    network = _student(params)
    reference = {"flat": {"distance": 10.0, "fall_rate": 0.0}}
    distances = iter([5.0, 9.0, 7.0])  # the second candidate is the best
    selector = CandidateSelector(network, lambda _: {"flat": {"distance": next(distances), "fall_rate": 0.0}},
                                 reference, every=0, min_distance_ratio=0.9, max_fall_rate_gap=0.05)
    heads = []
    for step in range(3):
        with torch.no_grad():
            for parameter in network.head.parameters():
                parameter.add_(1.0)
        heads.append({k: v.clone() for k, v in network.head.state_dict().items()})
        selector.consider(100 * step)
    assert selector.restore_best() == 100
    for key, value in network.head.state_dict().items():
        torch.testing.assert_close(value, heads[1][key], rtol=0, atol=0)
    assert [row["flat_distance_ratio"] for row in selector.rows] == [0.5, 0.9, 0.7]


def test_finetune_env_takes_its_own_robots_and_reward_weights_over_the_env():
    params = validate_params(TINY_PARAMS)
    base = params.env.model_copy(update={"reward": params.env.reward.model_copy(update={"weights": {"alive": 0.25}})})
    same = finetune_env_params(base)
    assert same.num_envs == base.num_envs and same.reward == base.reward
    assert same.curriculum.mode == "adaptive"
    changed = finetune_env_params(base, 12, {"foot_clearance": 5.0})
    assert changed.num_envs == 12
    weights = changed.reward.resolved_weights()
    assert weights["foot_clearance"] == 5.0 and weights["alive"] == 0.25  # laid over, not instead of
    assert weights["forward_velocity"] == base.reward.resolved_weights()["forward_velocity"]
    assert base.num_envs == params.env.num_envs and "foot_clearance" not in base.reward.weights  # input untouched


def test_linear_schedule_decays_from_the_rate_to_zero_and_never_below():
    from pipeline.student.finetune import linear_decay_after_warmup

    schedule = linear_decay_after_warmup(3e-4)
    assert schedule(1.0) == pytest.approx(3e-4) and schedule(0.25) == pytest.approx(7.5e-5)
    assert schedule(0.0) == 0.0 and schedule(-0.1) == 0.0  # the last rollout may overshoot the total


def test_linear_schedule_lowers_the_rate_of_the_actor_updates(tiny_teacher):
    root, params, teacher = tiny_teacher
    rates = {}
    for schedule in ("fixed", "linear"):
        network = _student(params)
        view = _view(root, params, teacher, network)
        settings = FinetuneParams(timesteps=128, critic_warmup_timesteps=32, learning_rate=1e-3, schedule=schedule)
        model = make_finetune_ppo(view, network, teacher, settings, params.teacher.ppo, seed=0)
        finetune(model, settings)
        rates[schedule] = model.policy.optimizer.param_groups[0]["lr"]
    assert rates["fixed"] == pytest.approx(1e-3)
    assert 0.0 <= rates["linear"] < 1e-3 / 2  # the last update ran in the second half of the fine-tuning


@pytest.mark.parametrize(("finetune_settings", "message"), [
    ({"reward_weights": {"foot_clearence": 5.0}}, r"student\.finetune\.reward_weights.*foot_clearence"),
    ({"reward_weights": {"foot_clearance": -1.0}}, r"student\.finetune\.reward_weights.*>= 0"),
    ({"num_envs": 0}, r"student\.finetune\.num_envs"),
    ({"schedule": "cosine"}, r"student\.finetune\.schedule"),
])
def test_bad_finetune_recipe_names_the_key_and_the_problem(finetune_settings, message):
    from pipeline.params import ParamsError

    with pytest.raises(ParamsError, match=message):
        validate_params({"student": {"finetune": finetune_settings}}, "params.yaml")


def test_finetune_robots_must_split_into_the_teachers_minibatches():
    from pipeline.params import ParamsError

    with pytest.raises(ParamsError, match=r"\(64\) must divide student\.finetune\.num_envs x teacher\.ppo\.n_steps \(3 x 32"):
        validate_params({"teacher": {"ppo": {"n_steps": 32, "num_minibatches": 64}},
                         "student": {"finetune": {"num_envs": 3}}}, "params.yaml")
