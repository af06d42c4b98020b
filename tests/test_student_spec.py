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
from pipeline.student.export import NORMALIZATION_FILE, SCRIPT_FILE, WEIGHTS_FILE, export_student, load_spec, load_student_policy
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import IMU_FLAG, StudentSpec, StudentSpecError

ENCODERS_AND_ACTION = ["proprio.joint_pos", "proprio.joint_vel", "proprio.last_action"]
IMU = ["proprio.imu_gravity", "proprio.imu_gyro"]
COMMAND = ["command.yaw_rate"]


def _indices(layout: ObservationLayout, keys: list[str]) -> list[int]:
    """The indices of `keys` in the proprio group followed by the command group (fields named by hand)."""
    proprio, command = layout.group_slice("proprio"), layout.group_slice("command")
    def source(i: int) -> int:
        return i - proprio.start if proprio.start <= i < proprio.stop else i - command.start + proprio.stop - proprio.start
    return [source(i) for key in keys for i in range(layout.slices[key].start, layout.slices[key].stop)]


@pytest.mark.parametrize(("env_imu", "student_imu", "names"), [
    (True, True, ENCODERS_AND_ACTION + IMU + COMMAND),
    (True, False, ENCODERS_AND_ACTION + COMMAND),
    (False, False, ENCODERS_AND_ACTION + COMMAND),  # the strict setting: encoders, previous action, command
])
def test_spec_reads_the_layouts_proprio_and_command_fields_with_or_without_the_imu(env_imu, student_imu, names):
    layout = ObservationLayout(ObservationParams(imu_in_proprio=env_imu))
    spec = StudentSpec.build(StudentParams(imu=student_imu, history_steps=7), layout)
    imu_width = sum(f.size for f in TABLE if f.only_if == IMU_FLAG)
    proprio = layout.group_slice("proprio")
    assert spec.names == tuple(names) and spec.indices == tuple(_indices(layout, names))
    assert spec.input_dim == sum(spec.sizes) == 36 + (imu_width if student_imu else 0) + 1
    assert imu_width == 6 and proprio.stop - proprio.start == 36 + (imu_width if env_imu else 0)
    assert spec.history_steps == 7 and spec.sources == (proprio, layout.group_slice("command"))
    observation = np.arange(2 * layout.size, dtype=np.float32).reshape(2, -1)
    by_hand = np.concatenate([observation[:, layout.slices[key]] for key in names], axis=1)
    np.testing.assert_array_equal(spec.select_observation(observation), by_hand)
    proprio_values, command_values = observation[:, proprio], observation[:, layout.group_slice("command")]
    np.testing.assert_array_equal(spec.select(proprio_values, command_values), by_hand)


def test_spec_refuses_an_imu_the_environment_does_not_measure():
    layout = ObservationLayout(ObservationParams(imu_in_proprio=False))
    with pytest.raises(StudentSpecError, match=r"lacks \['imu_gravity', 'imu_gyro'\].*imu_in_proprio"):
        StudentSpec.build(StudentParams(imu=True), layout)


def test_spec_from_exported_indices_needs_whole_fields_of_the_layout():
    layout = ObservationLayout(ObservationParams())
    spec = StudentSpec.build(StudentParams(imu=False), layout)
    assert StudentSpec.from_indices(list(spec.indices), spec.history_steps, layout, Path("x.pt")) == spec
    with pytest.raises(StudentSpecError, match=r"x\.pt: the student's features .* not whole fields"):
        StudentSpec.from_indices(list(spec.indices)[1:], spec.history_steps, layout, Path("x.pt"))
    with pytest.raises(StudentSpecError, match=r"x\.pt: .* not whole fields"):  # beyond the strict layout's group
        StudentSpec.from_indices(range(44), 5, ObservationLayout(ObservationParams(imu_in_proprio=False)), Path("x.pt"))
    with pytest.raises(StudentSpecError, match=r"x\.pt: the student reads no 'command' field"):  # an old export
        StudentSpec.from_indices(range(36), 5, layout, Path("x.pt"))
    with pytest.raises(StudentSpecError, match=r"no \['command'\] group.*env\.observation\.groups"):
        StudentSpec.build(StudentParams(), ObservationLayout(ObservationParams(groups=("proprio", "privileged"))))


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
    assert list(config) == [*StudentParams.model_fields, "features", "input_dim", "input_layout", "privileged_dim"]
    assert config["features"] == list(network.spec.indices) and config["input_dim"] == 43
    assert config["history_steps"] == 6 and config["privileged_dim"] == 86
    stats = json.loads((tmp_path / NORMALIZATION_FILE).read_text())
    assert list(stats) == ["mean", "std", "history_steps", "input_layout"] and stats["history_steps"] == 6
    assert stats["input_layout"] == config["input_layout"] == network.spec.input_layout()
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
    _rewrite_config(tmp_path, history_steps=6, features=[*range(36), 42])  # the features without the IMU, 43 wide
    with pytest.raises(StudentSpecError, match=r"student\.pt: disagrees .*input width 43, the student's 37"):
        load_spec(tmp_path, layout)


@pytest.mark.parametrize("imu", [True, False])
def test_the_stored_input_layout_is_what_the_torchscript_file_reads(tmp_path: Path, imu: bool):
    """A user of `student_script.pt` alone feeds (B, history_steps, sum of the stored sizes)."""
    network, _ = _exported(tmp_path, imu=imu)
    stored = json.loads((tmp_path / NORMALIZATION_FILE).read_text())["input_layout"]
    width = sum(field["size"] for field in stored["fields"])
    names = [field["name"] for field in stored["fields"]]
    assert names == ENCODERS_AND_ACTION + (IMU if imu else []) + COMMAND
    assert width == (43 if imu else 37) == network.spec.input_dim
    scripted = torch.jit.load(str(tmp_path / SCRIPT_FILE))
    with torch.no_grad():
        assert scripted(torch.zeros(3, stored["history_steps"], width)).shape == (3, 12)
        with pytest.raises(RuntimeError):
            scripted(torch.zeros(3, stored["history_steps"], width + 1))
