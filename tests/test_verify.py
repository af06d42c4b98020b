"""`quadrl verify`: outputs compared with a reference dvc.lock, timing files aside."""

from pathlib import Path

import pytest
import yaml

from pipeline.runs.verify import LockMismatchError, compare_locks, run


def _lock(path: Path, outs: dict[str, dict[str, str]]) -> Path:
    stages = {stage: {"cmd": "x", "outs": [{"path": p, "md5": h} for p, h in files.items()]}
              for stage, files in outs.items()}
    path.write_text(yaml.safe_dump({"schema": "2.0", "stages": stages}))
    return path


def test_identical_locks_agree_and_timing_files_are_set_aside(tmp_path: Path):
    reference = _lock(tmp_path / "a.lock", {"teacher": {"data/teacher": "1", "reports/timing/teacher.json": "t1"}})
    current = _lock(tmp_path / "b.lock", {"teacher": {"data/teacher": "1", "reports/timing/teacher.json": "t2"}})
    comparison = run(reference, current)
    assert comparison.identical and comparison.compared == ["data/teacher"]


def test_a_differing_output_is_named_with_its_stage_and_hashes(tmp_path: Path):
    reference = _lock(tmp_path / "a.lock", {"evaluate": {"data/recordings/evaluation": "aa"}})
    current = _lock(tmp_path / "b.lock", {"evaluate": {"data/recordings/evaluation": "bb"}})
    with pytest.raises(LockMismatchError, match=r"data/recordings/evaluation \(evaluate\): aa -> bb"):
        run(reference, current)


def test_an_output_present_in_one_lock_only_is_named(tmp_path: Path):
    reference = _lock(tmp_path / "a.lock", {"student": {"data/student": "1", "data/extra": "2"}})
    current = _lock(tmp_path / "b.lock", {"student": {"data/student": "1"}})
    comparison = compare_locks(reference, current)
    assert comparison.missing == [f"data/extra (only in {reference})"] and not comparison.differing


@pytest.mark.parametrize("content, expected", [
    (None, "no such lock file"),
    ("- a\n- b\n", "expected a mapping with a `stages` mapping"),
    ("stages: {x: {outs: [{md5: '1'}]}}\n", "output without a path"),
    (b"\xff\xfe", "not a readable dvc.lock"),
])
def test_a_bad_lock_file_is_named(tmp_path: Path, content, expected):
    good = _lock(tmp_path / "good.lock", {"a": {"p": "1"}})
    bad = tmp_path / "bad.lock"
    if isinstance(content, bytes):
        bad.write_bytes(content)
    elif content is not None:
        bad.write_text(content)
    with pytest.raises(LockMismatchError, match=expected):
        run(bad, good)
