"""Student: dataset format and validation, history windows across resets, network export, a tiny run."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.params import validate_params
from pipeline.params.student import StudentParams
from pipeline.student.dataset import DatasetError, Rollouts, load_rollouts, save_rollouts
from pipeline.student.history import HistoryBuffer, history_windows
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec
from pipeline.runs.rollouts import run as run_rollouts
from pipeline.runs.student import StudentOutputs
from pipeline.runs.student import run as run_student
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from tests.conftest import TINY_PARAMS


def _fake_rollouts(steps: int = 7, robots: int = 3, seed: int = 0) -> Rollouts:
    rng = np.random.default_rng(seed)
    done = rng.random((steps, robots)) < 0.2
    episode = np.zeros((steps, robots), np.int32)
    next_id = robots
    episode[0] = np.arange(robots)
    for t in range(1, steps):
        episode[t] = episode[t - 1]
        for r in np.flatnonzero(done[t - 1]):
            episode[t, r] = next_id
            next_id += 1
    return Rollouts(
        proprio=rng.normal(size=(steps, robots, 5)).astype(np.float32),
        command=rng.normal(size=(steps, robots, 1)).astype(np.float32),
        privileged=rng.normal(size=(steps, robots, 4)).astype(np.float32),
        action=rng.uniform(-1, 1, (steps, robots, 12)).astype(np.float32),
        reward=rng.normal(size=(steps, robots)).astype(np.float32),
        done=done, terminated=done & (rng.random((steps, robots)) < 0.5),
        level=np.arange(robots, dtype=np.int8) % 4, episode=episode,
    )


LAYOUT = [{"key": "proprio.x", "start": 0, "size": 5, "unit": "1", "description": "test"}]
METADATA = {"observation_layout": LAYOUT, "teacher_model_hash": "0" * 16}
"""What the rollouts stage writes beside the arrays, as far as the reader checks it."""


def _spec(width: int, history: int) -> StudentSpec:
    """A student reading all of a `width`-wide observation: one proprio field, then a one-wide command."""
    return StudentSpec(("proprio.x", "command.yaw_rate"), (width - 1, 1), tuple(range(width)), history,
                       (slice(0, width - 1), slice(width - 1, width)))


def test_dataset_round_trip(tmp_path: Path):
    data = _fake_rollouts()
    manifest = save_rollouts(tmp_path, data, METADATA)
    loaded, read = load_rollouts(tmp_path, expected_layout=LAYOUT)
    for name in ("proprio", "command", "privileged", "action", "reward", "done", "terminated", "level", "episode"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(data, name))
    assert read == manifest and manifest["arrays"]["proprio"]["shape"] == [7, 3, 5]


def test_truncated_file_is_refused(tmp_path: Path):
    save_rollouts(tmp_path, _fake_rollouts(), METADATA)
    path = tmp_path / "action.npy"
    path.write_bytes(path.read_bytes()[:-40])
    with pytest.raises(DatasetError, match=r"action\.npy: unreadable or truncated"):
        load_rollouts(tmp_path)


def test_wrong_schema_version_is_refused(tmp_path: Path):
    save_rollouts(tmp_path, _fake_rollouts(), METADATA)
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    manifest["schema_version"] = 1  # the format before the command group
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match=r"manifest\.json: schema_version 1, this code reads version 2"):
        load_rollouts(tmp_path)


def test_layout_mismatch_is_refused(tmp_path: Path):
    save_rollouts(tmp_path, _fake_rollouts(), METADATA)
    other = [{**LAYOUT[0], "size": 6}]
    with pytest.raises(DatasetError, match="observation layout differs"):
        load_rollouts(tmp_path, expected_layout=other)
    with pytest.raises(DatasetError, match="rollouts manifest not found"):
        load_rollouts(tmp_path / "nothing")


def test_history_windows_match_the_runtime_buffer_across_episode_resets():
    data = _fake_rollouts(steps=30, robots=4, seed=3)
    length = 5
    buffer = HistoryBuffer(4, length, 5)
    previous_done = np.ones(4, bool)
    for t in range(30):
        buffer.reset(np.flatnonzero(previous_done))
        runtime = buffer.push(data.proprio[t]).copy()
        stored = history_windows(data.proprio, data.episode, np.full(4, t), np.arange(4), length)
        np.testing.assert_array_equal(runtime, stored)
        previous_done = data.done[t]
    # Right after a reset only the newest entry is non-zero.
    t = int(np.argwhere(data.done[:-1])[0, 0]) + 1
    r = int(np.argwhere(data.done[t - 1])[0, 0])
    window = history_windows(data.proprio, data.episode, np.array([t]), np.array([r]), length)[0]
    assert np.all(window[:-1] == 0) and np.array_equal(window[-1], data.proprio[t, r])


@pytest.mark.parametrize("encoder", ["tcn", "gru"])
def test_exported_student_matches_the_network(encoder: str, tmp_path: Path):
    from pipeline.student.export import export_student

    torch.manual_seed(0)
    network = StudentNetwork(_spec(7, 20), encoder, 8, (16,), 3, torch.randn(7), torch.rand(7) + 0.5)
    export_student(network, tmp_path, {"encoder": encoder})
    scripted = torch.jit.load(str(tmp_path / "student_script.pt"))
    batch = torch.randn(9, 20, 7)
    with torch.no_grad():
        np.testing.assert_allclose(scripted(batch).numpy(), network(batch).numpy(), rtol=1e-5, atol=1e-6)
    assert network(batch).shape == (9, 12)


def test_bad_encoder_name():
    with pytest.raises(ValueError, match="student.encoder must be 'tcn' or 'gru'"):
        StudentNetwork(_spec(7, 20), "lstm", 8, (16,), 3, torch.zeros(7), torch.ones(7))
    with pytest.raises(Exception, match="student.encoder|encoder"):
        validate_params({"student": {"encoder": "lstm"}})
    assert StudentParams().history_steps == 50  # about 1 s at 50 Hz


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> tuple[Path, object]:
    root = tmp_path_factory.mktemp("student")
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(root / "terrain", root / "previews", root / "t.rrd"))
    train_teacher(params, root / "terrain", TeacherOutputs(root / "teacher", root / "ckpt", root / "t.csv"), False)
    run_rollouts(params, root / "teacher", root / "terrain", root / "rollouts", root / "rollouts_timing.json")
    return root, params


def test_tiny_rollouts_and_student_end_to_end(tiny_run, capsys):
    root, params = tiny_run
    data, manifest = load_rollouts(root / "rollouts")
    assert data.proprio.shape == (12, 8, 42) and data.command.shape == (12, 8, 1) and data.privileged.shape[-1] == 86
    assert sorted(set(data.level.tolist())) == [0, 1, 2, 3] and np.all(np.abs(data.action) <= 1)
    outputs = StudentOutputs(root / "student", root / "student.csv", root / "metrics.json", root / "finetune.csv",
                             root / "student_timing.json")
    metrics = run_student(params, root / "rollouts", root / "teacher", root / "terrain", outputs)
    printed = capsys.readouterr().out
    assert "student: behaviour cloning 2 epochs, then 1 DAgger rounds of 1 epochs, then PPO fine-tuning 128 steps" in printed
    assert "epoch 2/3 |" in printed and "epoch 3/3 |" in printed and "imitation ETA" in printed
    assert set(metrics["student_vs_teacher"]) == {"flat", "gentle_slopes", "steep_slopes", "hills_rough"}
    for name in ("student.pt", "student_script.pt", "normalization.json"):
        assert (root / "student" / name).is_file()
    lines = (root / "student.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 + 1 and lines[0].startswith("phase,epoch")  # 2 BC epochs + 1 DAgger epoch
    dagger_robots = 2 + 2 + 2 + 4  # rollouts.num_envs on each level, twice that on hills_rough
    assert metrics["samples"] == data.num_samples + dagger_robots * 6  # one round of 6 steps
    assert torch.get_num_threads() == 1  # train_threads held only during the gradient steps
    finetune_rows = (root / "finetune.csv").read_text().splitlines()
    assert len(finetune_rows) == 1 + 2 and finetune_rows[0].startswith("iteration,timesteps")  # 2 PPO iterations
    assert metrics["finetune_timesteps"] == 128
    candidates = metrics["finetune_candidates"]  # before, after the warm-up (actor frozen), after fine-tuning
    assert [row["timesteps"] for row in candidates] == [0, 64, 128]
    best = max(candidates, key=lambda row: (row["score"], row["mean_margin"]))
    assert metrics["finetune_kept_timesteps"] == best["timesteps"]


def test_student_refuses_rollouts_of_another_teacher(tiny_run, tmp_path: Path):
    import shutil

    root, params = tiny_run
    shutil.copytree(root / "rollouts", tmp_path / "rollouts")
    manifest = json.loads((tmp_path / "rollouts" / "manifest.json").read_text())
    manifest["teacher_model_hash"] = "0" * 16
    (tmp_path / "rollouts" / "manifest.json").write_text(json.dumps(manifest))
    outputs = StudentOutputs(tmp_path / "student", tmp_path / "s.csv", tmp_path / "m.json", tmp_path / "f.csv",
                             tmp_path / "t.json")
    with pytest.raises(DatasetError, match="recorded with another teacher"):
        run_student(params, tmp_path / "rollouts", root / "teacher", root / "terrain", outputs)


def test_student_policy_starts_every_robot_with_an_empty_history():
    from pipeline.student.train import StudentDriver

    torch.manual_seed(0)
    network = StudentNetwork(_spec(3, 4), "tcn", 4, (8,), 2, torch.zeros(3), torch.ones(3))
    policy = StudentDriver(network).policy()
    policy.reset(np.arange(2))  # before the first call: harmless
    obs = np.ones((2, 3), np.float32)
    policy(obs)
    policy(2 * obs)
    policy.reset(np.array([1]))
    policy(3 * obs)
    history = policy.driver.buffer.buffer
    np.testing.assert_array_equal(history[0, :, 0], [0, 1, 2, 3])
    np.testing.assert_array_equal(history[1, :, 0], [0, 0, 0, 3])  # robot 1's episode restarted


def test_dagger_robots_per_level_follow_the_weights():
    from pipeline.student.collect import robots_per_level

    assert robots_per_level(32, {}) == {"flat": 32, "gentle_slopes": 32, "steep_slopes": 32, "hills_rough": 32}
    assert robots_per_level(32, {"steep_slopes": 3.0, "flat": 0.01}) == {
        "flat": 1, "gentle_slopes": 32, "steep_slopes": 96, "hills_rough": 32,
    }


@pytest.mark.parametrize(
    ("student", "fragments"),
    [
        ({"dagger_level_weights": {"steep_slopes": 0.0}}, ["student.dagger_level_weights", "> 0", "steep_slopes"]),
        ({"dagger_level_weights": {"moon": 2.0}}, ["student.dagger_level_weights.moon"]),
        ({"train_threads": 0}, ["student.train_threads"]),
    ],
)
def test_bad_dagger_weights_and_threads_name_the_key(student, fragments):
    from pipeline.params import ParamsError

    with pytest.raises(ParamsError) as error:
        validate_params({"student": student}, "params.yaml")
    for fragment in fragments:
        assert fragment in str(error.value)


def test_torch_threads_are_restored_after_the_block_even_on_error():
    from pipeline.student.train import torch_threads

    before = torch.get_num_threads()
    with pytest.raises(RuntimeError):
        with torch_threads(before + 1):
            assert torch.get_num_threads() == before + 1
            raise RuntimeError("boom")
    assert torch.get_num_threads() == before


def test_a_student_imu_the_environment_does_not_measure_is_a_params_error():
    from pipeline.params import ParamsError

    with pytest.raises(ParamsError, match="student.imu is true but env.observation.imu_in_proprio is false"):
        validate_params({"env": {"observation": {"imu_in_proprio": False}}}, "params.yaml")
    strict = validate_params({"env": {"observation": {"imu_in_proprio": False}}, "student": {"imu": False}})
    assert not strict.student.imu
