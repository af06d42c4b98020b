"""The student's spec: built from the params and the observation layout, carried by the network, written to and
rebuilt from the exported files (which it refuses when they disagree with it)."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.env.observation_table import TABLE
from pipeline.env.observations import ObservationLayout
from pipeline.params.env import ObservationParams
from pipeline.params.student import StudentParams
from pipeline.student.export import NORMALIZATION_FILE, WEIGHTS_FILE, export_student, load_spec, load_student_policy
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import IMU_FLAG, StudentSpec, StudentSpecError

ENCODERS_AND_ACTION = ["joint_pos", "joint_vel", "last_action"]
IMU = ["imu_gravity", "imu_gyro", "imu_heading"]


def _indices(layout: ObservationLayout, names: list[str]) -> list[int]:
    """The group indices of `names` as the student read them before its spec existed (fields named by hand)."""
    start = layout.group_slice("proprio").start
    slices = [layout.slices[f"proprio.{name}"] for name in names]
    return [i - start for part in slices for i in range(part.start, part.stop)]


@pytest.mark.parametrize(("env_imu", "student_imu", "names"), [
    (True, True, ENCODERS_AND_ACTION + IMU),
    (True, False, ENCODERS_AND_ACTION),
    (False, False, ENCODERS_AND_ACTION),  # the strict setting
])
def test_spec_reads_the_layouts_proprio_fields_with_or_without_the_imu(env_imu, student_imu, names):
    layout = ObservationLayout(ObservationParams(imu_in_proprio=env_imu))
    spec = StudentSpec.build(StudentParams(imu=student_imu, history_steps=7), layout)
    imu_width = sum(f.size for f in TABLE if f.only_if == IMU_FLAG)
    proprio = layout.group_slice("proprio")
    assert spec.names == tuple(names) and spec.indices == tuple(_indices(layout, names))
    assert spec.input_dim == sum(spec.sizes) == 36 + (imu_width if student_imu else 0)
    assert imu_width == 8 and proprio.stop - proprio.start == 36 + (imu_width if env_imu else 0)
    assert spec.history_steps == 7 and spec.proprio == proprio
    observation = np.arange(2 * layout.size, dtype=np.float32).reshape(2, -1)
    np.testing.assert_array_equal(spec.select_observation(observation), observation[:, proprio][:, list(spec.indices)])


def test_spec_refuses_an_imu_the_environment_does_not_measure():
    layout = ObservationLayout(ObservationParams(imu_in_proprio=False))
    with pytest.raises(StudentSpecError, match=r"lacks \['imu_gravity', 'imu_gyro', 'imu_heading'\].*imu_in_proprio"):
        StudentSpec.build(StudentParams(imu=True), layout)


def test_spec_from_exported_indices_needs_whole_fields_of_the_layout():
    layout = ObservationLayout(ObservationParams())
    spec = StudentSpec.build(StudentParams(imu=False), layout)
    assert StudentSpec.from_indices(list(spec.indices), spec.history_steps, layout, Path("x.pt")) == spec
    with pytest.raises(StudentSpecError, match=r"x\.pt: the student's features .* not whole fields"):
        StudentSpec.from_indices(list(spec.indices)[1:], spec.history_steps, layout, Path("x.pt"))
    with pytest.raises(StudentSpecError, match=r"x\.pt: .* not whole fields"):  # beyond the strict layout's group
        StudentSpec.from_indices(range(44), 5, ObservationLayout(ObservationParams(imu_in_proprio=False)), Path("x.pt"))


def _exported(folder: Path, imu: bool = True) -> tuple[StudentNetwork, ObservationLayout]:
    layout = ObservationLayout(ObservationParams())
    settings = StudentParams(imu=imu, history_steps=6)
    spec = StudentSpec.build(settings, layout)
    torch.manual_seed(0)
    network = StudentNetwork(spec, "tcn", 4, (8,), 86, torch.randn(spec.input_dim), torch.rand(spec.input_dim) + 0.5)
    export_student(network, folder, settings.model_dump(mode="json"))
    return network, layout


def test_network_carries_the_spec_outside_its_state_dict_and_the_files_keep_their_keys(tmp_path: Path):
    network, layout = _exported(tmp_path)
    assert all("spec" not in key for key in network.state_dict())
    config = torch.load(tmp_path / WEIGHTS_FILE, weights_only=True)["config"]
    assert list(config) == [*StudentParams.model_fields, "features", "input_dim", "privileged_dim"]
    assert config["features"] == list(network.spec.indices) and config["input_dim"] == 44
    assert config["history_steps"] == 6 and config["privileged_dim"] == 86
    stats = json.loads((tmp_path / NORMALIZATION_FILE).read_text())
    assert list(stats) == ["mean", "std", "history_steps"] and stats["history_steps"] == 6
    assert load_spec(tmp_path, layout) == network.spec
    policy = load_student_policy(tmp_path, layout)
    assert policy.driver.spec == network.spec
    observation = np.random.default_rng(0).normal(size=(3, layout.size)).astype(np.float32)
    window = np.zeros((3, 6, network.spec.input_dim), np.float32)  # a first step: only the newest entry is set
    window[:, -1] = network.spec.select_observation(observation)
    with torch.no_grad():
        expected = network(torch.as_tensor(window)).numpy()
    np.testing.assert_allclose(policy(observation), expected, rtol=1e-5, atol=1e-6)


def test_export_refuses_settings_of_another_history(tmp_path: Path):
    network, _ = _exported(tmp_path / "a")
    with pytest.raises(ValueError, match="history_steps 9 are not the network's 6"):
        export_student(network, tmp_path / "b", {"history_steps": 9})


def _rewrite_config(folder: Path, **changes) -> None:
    saved = torch.load(folder / WEIGHTS_FILE, weights_only=True)
    saved["config"].update(changes)
    torch.save(saved, folder / WEIGHTS_FILE)


def test_files_that_disagree_with_the_spec_are_refused_by_name(tmp_path: Path):
    _, layout = _exported(tmp_path)
    stats = json.loads((tmp_path / NORMALIZATION_FILE).read_text())
    (tmp_path / NORMALIZATION_FILE).write_text(json.dumps({**stats, "history_steps": 50}))
    with pytest.raises(StudentSpecError, match=r"normalization\.json: disagrees .*history_steps 50, the student's 6"):
        load_student_policy(tmp_path, layout)
    (tmp_path / NORMALIZATION_FILE).write_text(json.dumps(stats))
    _rewrite_config(tmp_path, history_steps=50)  # student.pt says 50 steps, normalization.json 6
    with pytest.raises(StudentSpecError, match=r"normalization\.json: disagrees .*history_steps 6, the student's 50"):
        load_spec(tmp_path, layout)
    _rewrite_config(tmp_path, history_steps=6, features=list(range(36)))  # the features without the IMU, 44 wide
    with pytest.raises(StudentSpecError, match=r"student\.pt: disagrees .*input width 44, the student's 36"):
        load_spec(tmp_path, layout)
