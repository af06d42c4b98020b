"""Teacher: the KL-adaptive schedule, PPO wiring, divergence guard, checkpoints, a tiny training run."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from pipeline.params import validate_params
from pipeline.teacher.checkpoints import CheckpointStore
from pipeline.teacher.monitor import TrainingDivergedError, _check_finite
from pipeline.teacher.schedules import KLAdaptiveLR, gaussian_kl, linear
from pipeline.teacher.train import TeacherOutputs, read_log, train_teacher
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from tests.conftest import TINY_PARAMS


def test_kl_rule_on_a_hand_built_sequence():
    schedule = KLAdaptiveLR(lr=1e-3, target_kl=0.01)
    expected = []
    lr = 1e-3
    for kl in [0.05, 0.021, 0.02, 0.01, 0.0049, 0.001, 0.0, 0.3]:
        if kl > 0.02:
            lr = max(1e-5, lr / 1.5)
        elif 0 < kl < 0.005:
            lr = min(1e-2, lr * 1.5)
        expected.append(lr)
    assert [schedule.update(kl) for kl in [0.05, 0.021, 0.02, 0.01, 0.0049, 0.001, 0.0, 0.3]] == pytest.approx(expected)
    assert schedule(0.3) == schedule.lr  # as an SB3 schedule it returns the current rate


def test_kl_rule_respects_floor_and_cap():
    low = KLAdaptiveLR(lr=2e-5, target_kl=0.01)
    assert [low.update(1.0) for _ in range(5)][-1] == 1e-5
    high = KLAdaptiveLR(lr=8e-3, target_kl=0.01)
    assert [high.update(1e-4) for _ in range(5)][-1] == 1e-2


def test_gaussian_kl_matches_torch():
    generator = torch.Generator().manual_seed(0)
    old_mean, mean = torch.randn(64, 12, generator=generator), torch.randn(64, 12, generator=generator)
    old_std, std = torch.rand(64, 12, generator=generator) + 0.2, torch.rand(64, 12, generator=generator) + 0.2
    reference = torch.distributions.kl_divergence(
        torch.distributions.Normal(old_mean, old_std), torch.distributions.Normal(mean, std)
    ).sum(-1).mean()
    # rsl_rl's log(sigma / sigma_old + 1e-5): off the exact KL by at most 1e-5 / min ratio per dimension
    assert float(gaussian_kl(old_mean, old_std, mean, std)) == pytest.approx(float(reference), abs=12 * 1e-5 / 0.1)


def test_gaussian_kl_of_equal_policies_is_rsl_rls_positive_epsilon():
    """On the first minibatch the two policies are equal: rsl_rl measures ~1e-5 per dimension (> 0), so its rule
    raises the rate there (the exact KL, 0, would leave it)."""
    mean, std = torch.zeros(8, 12), torch.full((8, 12), 0.37)
    kl = float(gaussian_kl(mean, std, mean, std))
    assert kl == pytest.approx(12 * 1e-5, rel=1e-2)  # float32
    schedule = KLAdaptiveLR(lr=5e-4, target_kl=0.01)
    assert schedule.update(kl) == pytest.approx(7.5e-4)


def test_linear_schedule():
    assert linear(1e-3)(1.0) == 1e-3 and linear(1e-3)(0.25) == pytest.approx(2.5e-4)


def test_finite_guard_names_the_observation_element():
    values = np.zeros((3, 5))
    values[2, 4] = np.nan
    with pytest.raises(TrainingDivergedError, match=r"an observation is nan at index \(2, 4\) \(robot 2, obs\[4\]\)"):
        _check_finite("an observation", values, lambda column: f"obs[{column}]")
    _check_finite("fine", np.ones(3))


def test_checkpoint_store_publishes_whole_checkpoints_only(tmp_path: Path):
    store = CheckpointStore(tmp_path, "abc")
    assert store.latest() is None

    def write(folder: Path) -> None:
        (folder / "model.zip").write_text("m")

    store.save(100, write)
    store.save(200, write)
    latest = store.latest()
    assert latest.timesteps == 200 and latest.model.read_text() == "m"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.json", "step_000000000200"]

    def crash(folder: Path) -> None:
        (folder / "model.zip").write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        store.save(300, crash)
    assert store.latest().timesteps == 200
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "temporary folder left behind"
    assert CheckpointStore(tmp_path, "other-config").latest() is None


TINY_TEACHER = TINY_PARAMS


@pytest.fixture(scope="module")
def tiny_terrain(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("terrain")
    params = validate_params(TINY_TEACHER)
    build_terrains(params.terrain, TerrainOutputs(folder / "data", folder / "previews", folder / "t.rrd"))
    return folder / "data"


def _outputs(root: Path) -> TeacherOutputs:
    return TeacherOutputs(root / "model", root / "checkpoints", root / "training.csv")


def test_tiny_training_writes_outputs_and_resumes(tiny_terrain: Path, tmp_path: Path, capsys):
    params = validate_params(TINY_TEACHER)
    manifest = train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert manifest["timesteps"] >= 256 and manifest["resumed_from"] is None
    for name in ("model.zip", "vecnormalize.pkl", "manifest.json"):
        assert (tmp_path / "model" / name).is_file()
    rows = read_log(tmp_path / "training.csv")
    assert len(rows) == 4  # 256 steps / (4 robots x 16 steps)
    assert "wall_time" not in rows[-1], "wall times live in the timing file, not the declared log"
    for column in ("timesteps", "mean_return", "fall_rate", "forward_velocity", "value_loss",
                   "explained_variance", "entropy_loss", "learning_rate", "approx_kl", "level_flat",
                   "term_forward_velocity", "episode_length"):
        assert column in rows[-1]
    assert math.isfinite(rows[-1]["mean_return"]) and rows[-1]["timesteps"] == manifest["timesteps"]
    state = json.loads((tmp_path / "checkpoints" / "state.json").read_text())
    assert state["finished"] and not [p for p in (tmp_path / "checkpoints").iterdir() if p.is_dir()]
    first_weights = (tmp_path / "model" / "model.zip").read_bytes()

    # A finished training is never resumed: the same configuration again (`dvc repro -f`) starts from
    # scratch, and gives the same bytes.
    again = train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert again["resumed_from"] is None and "resuming" not in capsys.readouterr().out
    assert (tmp_path / "model" / "model.zip").read_bytes() == first_weights


def test_a_killed_training_resumes_and_says_so(tiny_terrain: Path, tmp_path: Path, capsys, monkeypatch):
    params = validate_params(TINY_TEACHER)
    real_save = CheckpointStore.save

    def save_then_die(self, *args, **kwargs):
        real_save(self, *args, **kwargs)
        raise KeyboardInterrupt  # killed right after its first checkpoint

    monkeypatch.setattr(CheckpointStore, "save", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    monkeypatch.setattr(CheckpointStore, "save", real_save)
    resumed = train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert resumed["resumed_from"] is not None and "resuming from" in capsys.readouterr().out
    assert resumed["timesteps"] >= 256
    rows = read_log(tmp_path / "training.csv")
    assert [row["iteration"] for row in rows] == list(range(1, len(rows) + 1)), "no gap or repeat in the log"


def test_a_second_training_into_the_same_folders_is_refused(tiny_terrain: Path, tmp_path: Path):
    from pipeline.files import OutputLockedError, exclusive_lock
    from pipeline.teacher.train import LOCK_FILE

    with exclusive_lock(tmp_path / "checkpoints" / LOCK_FILE, "the first run"):
        with pytest.raises(OutputLockedError, match=r"teacher checkpoint folder .*checkpoints is in use by process \d+"):
            train_teacher(validate_params(TINY_TEACHER), tiny_terrain, _outputs(tmp_path), show_progress=False)


def test_adaptive_schedule_moves_the_optimizer_rate(tiny_terrain: Path, tmp_path: Path):
    params = validate_params(TINY_TEACHER)
    train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    rows = read_log(tmp_path / "training.csv")
    rates = {row["learning_rate"] for row in rows}
    assert len(rates) > 1 or rates != {5e-4}
    # the KL the rule saw, per update: the mean over its minibatches and the last one
    assert all(math.isfinite(row["adaptive_kl"]) and row["adaptive_kl_last"] > 0 for row in rows)


def test_a_checkpoint_state_that_is_a_folder_is_refused(tmp_path: Path):
    from pipeline.teacher.checkpoints import CheckpointError

    (tmp_path / "state.json").mkdir()
    with pytest.raises(CheckpointError, match=r"state.json: not a file"):
        CheckpointStore(tmp_path, "abc").latest()


@pytest.mark.parametrize("state", ["{not json", '{"timesteps": 5}', '{"folder": "x", "config_hash": "abc", "timesteps": "many"}'])
def test_a_damaged_checkpoint_state_is_refused_not_overwritten(tmp_path: Path, state: str):
    from pipeline.teacher.checkpoints import CheckpointError

    (tmp_path / "state.json").write_text(state)
    (tmp_path / "step_000000000100").mkdir()
    with pytest.raises(CheckpointError, match=rf"state.json: unreadable checkpoint state .*delete {tmp_path}"):
        CheckpointStore(tmp_path, "abc").latest()
    assert (tmp_path / "step_000000000100").is_dir() and (tmp_path / "state.json").read_text() == state


def test_bad_minibatch_count_is_a_clear_params_error():
    from pipeline.params import ParamsError

    teacher = {**TINY_TEACHER["teacher"], "ppo": {"n_steps": 15, "num_minibatches": 7}}
    robots = TINY_TEACHER["env"]["num_envs"]
    with pytest.raises(ParamsError, match=rf"(?s)params.yaml: .*teacher.ppo.num_minibatches \(7\) must divide "
                                          rf"env.num_envs x teacher.ppo.n_steps \({robots} x 15 = {robots * 15}\)"):
        validate_params({**TINY_TEACHER, "teacher": teacher}, "params.yaml")
    with pytest.raises(ParamsError, match=r"must divide teacher.num_envs x teacher.ppo.n_steps \(5 x 15 = 75\)"):
        validate_params({**TINY_TEACHER, "teacher": {**teacher, "num_envs": 5}}, "params.yaml")


def test_a_killed_run_resumes_from_its_last_checkpoint(tiny_terrain: Path, tmp_path: Path, monkeypatch):
    from pipeline.teacher import monitor as monitor_module

    params = validate_params(TINY_TEACHER)
    original = monitor_module.TrainingMonitor._finish_iteration

    def killed_at_iteration_3(self):
        original(self)
        if self.iteration == 3:
            raise KeyboardInterrupt  # the process dies after the checkpoint of iteration 2 or 3

    monkeypatch.setattr(monitor_module.TrainingMonitor, "_finish_iteration", killed_at_iteration_3)
    with pytest.raises(KeyboardInterrupt):
        train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert not (tmp_path / "model" / "model.zip").exists()
    saved = json.loads((tmp_path / "checkpoints" / "state.json").read_text())["timesteps"]
    monkeypatch.setattr(monitor_module.TrainingMonitor, "_finish_iteration", original)
    manifest = train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert manifest["resumed_from"] == saved and manifest["timesteps"] >= 256
    iterations = [row["iteration"] for row in read_log(tmp_path / "training.csv")]
    assert iterations == list(range(1, len(iterations) + 1))


def test_nan_in_observations_stops_with_the_element_named(tiny_terrain: Path, tmp_path: Path, monkeypatch):
    from pipeline.env.core import LocomotionCore

    params = validate_params(TINY_TEACHER)
    original = LocomotionCore._observe
    calls = {"n": 0}

    def poisoned(self, m, ids):
        obs = original(self, m, ids)
        calls["n"] += 1
        if calls["n"] > 40:  # after the first checkpoints
            obs[:, self.layout.slices["privileged.base_height"].start] = np.nan
        return obs

    monkeypatch.setattr(LocomotionCore, "_observe", poisoned)
    with pytest.raises(TrainingDivergedError, match=r"an observation is nan .*privileged\.base_height\[0\]"):
        train_teacher(params, tiny_terrain, _outputs(tmp_path), show_progress=False)
    assert (tmp_path / "checkpoints" / "state.json").is_file(), "the last good checkpoint is kept"
    assert not (tmp_path / "model" / "model.zip").exists()


def test_a_loaded_adaptive_ppo_keeps_adapting(tiny_terrain: Path, tmp_path: Path):
    from pipeline.env.vec_env import Go2VecEnv
    from pipeline.teacher.algorithm import make_ppo
    from pipeline.teacher.ppo import AdaptivePPO
    from pipeline.terrain.store import load_terrains

    params = validate_params({**TINY_TEACHER, "teacher": {**TINY_TEACHER["teacher"], "ppo": {
        **TINY_TEACHER["teacher"]["ppo"], "schedule": "adaptive"}}})
    env = Go2VecEnv(params.env, load_terrains(tiny_terrain))
    model = make_ppo(env, params.teacher, params.teacher.seed)
    model.kl_schedule.lr = 1.234e-3
    model.save(tmp_path / "m.zip")
    loaded = AdaptivePPO.load(tmp_path / "m.zip", env=env, device="cpu")
    assert loaded.policy.optimizer._optimizer_step_pre_hooks, "the KL hook was not re-registered"
    assert loaded.lr_schedule(0.5) == loaded.kl_schedule.lr == pytest.approx(1.234e-3)
    loaded.learn(64)
    assert loaded.lr_schedule(0.5) == loaded.kl_schedule.lr != pytest.approx(1.234e-3)
