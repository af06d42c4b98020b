"""The floating-point platform record: what it holds, how two are compared, bad records named."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.machine import ISA_FLAGS, NUMERIC_KEYS, PlatformError, describe, numeric_differences, read_description
from pipeline.runs import platform as platform_run
from stages.cli import app


def test_the_description_holds_every_numeric_part_and_is_stable():
    first, second = describe(), describe()
    assert first == second and set(NUMERIC_KEYS) | {"cpu"} <= set(first)
    assert set(first["isa"]) <= set(ISA_FLAGS) and first["torch"] and first["mujoco"]


def test_a_record_round_trips_through_its_file(tmp_path: Path):
    out = tmp_path / "reports" / "platform.json"
    out.parent.mkdir()
    record = platform_run.run(out)
    assert read_description(out) == record and numeric_differences(record, describe()) == []


def test_differences_name_each_part_and_skip_the_unknown():
    here = describe()
    other = {**here, "cpu_vendor": "OtherVendor", "isa": None, "cpu": "another model"}
    assert numeric_differences(other, here) == [f"cpu_vendor: OtherVendor -> {here['cpu_vendor']}"]
    assert numeric_differences({"cpu": "Intel(R) Xeon(R) Processor"}, here) is None


@pytest.mark.parametrize("content, expected", [
    (None, "no such platform record"),
    ("{not json", "not a JSON platform record"),
    ("[1, 2]", "must be a JSON mapping, not list"),
])
def test_a_bad_record_is_named(tmp_path: Path, content, expected):
    path = tmp_path / "platform.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(PlatformError, match=expected):
        read_description(path)


def test_the_platform_command_prints_and_writes_the_record(tmp_path: Path):
    out = tmp_path / "platform.json"
    result = CliRunner().invoke(app, ["platform", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert json.loads(out.read_text()) == json.loads(result.output) == describe()


def test_a_sweep_task_checks_its_platform_before_training():
    from pipeline.runs.student_sweep import PlatformMismatch, task_platform

    here = task_platform(None, 3)
    assert here == {key: describe()[key] for key in NUMERIC_KEYS}
    assert task_platform({**here, "cpu": "another model name"}, 3) == here  # the model name is only reported
    with pytest.raises(PlatformMismatch, match=r"student seed 3: this machine is not the required platform "
                                               r"\(isa: \['sse4_2'\] -> .*\); nothing was trained"):
        task_platform({**here, "isa": ["sse4_2"]}, 3)
    with pytest.raises(PlatformMismatch, match="student seed 3: the required platform record names none of machine"):
        task_platform({"cpu": "AMD EPYC"}, 3)


def test_the_sweep_command_names_a_missing_platform_record(tmp_path: Path):
    import yaml

    from tests.conftest import TINY_PARAMS

    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump(TINY_PARAMS))
    missing = tmp_path / "platform.json"
    result = CliRunner().invoke(app, ["student-sweep", "--seeds", "0", "--params", str(params),
                                      "--out", str(tmp_path / "sweep"), "--platform", str(missing)])
    assert result.exit_code == 1
    assert f"error: {missing}: no such platform record" in result.output
    assert not (tmp_path / "sweep").exists()
