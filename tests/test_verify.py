"""`quadrl verify`: outputs compared with a reference dvc.lock, timing files aside; on another machine, the
evaluation's episodes compared within intervals."""

import json
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pandas as pd
import pytest
import yaml

from pipeline.machine import describe
from pipeline.runs import verify as verify_module
from pipeline.runs.verify import LockMismatchError, compare_evaluations, compare_locks, read_episodes, run


def _lock(path: Path, outs: dict[str, dict[str, str]]) -> Path:
    stages = {stage: {"cmd": "x", "outs": [{"path": p, "md5": h} for p, h in files.items()]}
              for stage, files in outs.items()}
    path.write_text(yaml.safe_dump({"schema": "2.0", "stages": stages}))
    return path


def test_identical_locks_agree_and_timing_files_are_set_aside(tmp_path: Path):
    reference = _lock(tmp_path / "a.lock", {"teacher": {"data/teacher": "1", "reports/timing/teacher.json": "t1"}})
    current = _lock(tmp_path / "b.lock", {"teacher": {"data/teacher": "1", "reports/timing/teacher.json": "t2"}})
    result = run(reference, current)
    assert result.exact and result.comparison.compared == ["data/teacher"] and result.evaluation is None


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


def _episodes(path: Path, cells: dict[tuple[str, str], tuple[list[float], list[bool]]]) -> Path:
    rows = ["policy,level,episode,distance,fell"]
    for (policy, level), (distances, falls) in cells.items():
        rows += [f"{policy},{level},{i},{d},{f}" for i, (d, f) in enumerate(zip(distances, falls))]
    path.write_text("\n".join(rows) + "\n")
    return path


def _spread(centre: float, n: int = 64, seed: int = 0) -> list[float]:
    return list(np.random.default_rng(seed).normal(centre, 2.0, n))


def _falls(count: int, n: int = 64) -> list[bool]:
    return [i < count for i in range(n)]


def _platform(path: Path, **parts) -> Path:
    path.write_text(json.dumps({"cpu": "x", "cpu_vendor": "GenuineIntel", "isa": ["avx2"], **parts}))
    return path


@pytest.fixture
def differing_locks(tmp_path: Path) -> tuple[Path, Path]:
    return (_lock(tmp_path / "a.lock", {"rollouts": {"data/rollouts": "aa"}}),
            _lock(tmp_path / "b.lock", {"rollouts": {"data/rollouts": "bb"}}))


def test_another_platform_with_an_agreeing_evaluation_is_reproduced_not_byte_for_byte(tmp_path, differing_locks):
    reference = _episodes(tmp_path / "ref.csv", {("teacher", "flat"): (_spread(20.0, seed=1), _falls(3)),
                                                 ("student", "flat"): (_spread(19.0, seed=2), _falls(5))})
    current = _episodes(tmp_path / "cur.csv", {("teacher", "flat"): (_spread(20.2, seed=3), _falls(4)),
                                               ("student", "flat"): (_spread(18.9, seed=4), _falls(5))})
    platform = _platform(tmp_path / "platform.json", cpu_vendor="SomeOtherVendor")
    result = run(*differing_locks, reference_episodes=reference, current_episodes=current, reference_platform=platform)
    assert not result.exact and [cell.agrees for cell in result.evaluation] == [True, True]
    assert any(line.startswith("cpu_vendor: SomeOtherVendor -> ") for line in result.platform_differences)
    assert [(cell.policy, cell.level, cell.episodes) for cell in result.evaluation] == [
        ("student", "flat", (64, 64)), ("teacher", "flat", (64, 64))]


def test_an_evaluation_that_moved_beyond_chance_is_named(tmp_path, differing_locks):
    reference = _episodes(tmp_path / "ref.csv", {("teacher", "steep_slopes"): (_spread(20.0, seed=1), _falls(2))})
    current = _episodes(tmp_path / "cur.csv", {("teacher", "steep_slopes"): (_spread(20.0, seed=3), _falls(30))})
    expected = r"(?s)beyond chance.*teacher\s+steep_slopes.*falls\s+3\.1 ->\s+46\.9.*DIFFERS"
    with pytest.raises(LockMismatchError, match=expected):
        run(*differing_locks, reference_episodes=reference, current_episodes=current)


def test_a_distance_that_moved_beyond_chance_is_named(tmp_path, differing_locks):
    reference = _episodes(tmp_path / "ref.csv", {("student", "flat"): (_spread(20.0, seed=1), _falls(0))})
    current = _episodes(tmp_path / "cur.csv", {("student", "flat"): (_spread(17.0, seed=3), _falls(0))})
    cell, = compare_evaluations(reference, current)
    assert not cell.agrees and cell.distance_interval[1] < 0 and cell.fall_rate == (0.0, 0.0)


def test_the_same_platform_never_accepts_different_bytes(tmp_path, differing_locks):
    episodes = _episodes(tmp_path / "ref.csv", {("teacher", "flat"): (_spread(20.0), _falls(1))})
    platform = tmp_path / "platform.json"
    platform.write_text(json.dumps(describe()))
    with pytest.raises(LockMismatchError, match="not deterministic here"):
        run(*differing_locks, reference_episodes=episodes, current_episodes=episodes, reference_platform=platform)


def test_without_episodes_different_bytes_fail_as_before(differing_locks):
    with pytest.raises(LockMismatchError, match=r"data/rollouts \(rollouts\): aa -> bb"):
        run(*differing_locks)


def test_the_intervals_are_joint_over_cells():
    """Twice the cells, wider intervals: 95 % for the whole family, not for each cell."""
    x, y = pd.Series(_spread(20.0, seed=1)), pd.Series(_spread(20.0, seed=2))
    narrow = verify_module._mean_difference_interval(x, y, NormalDist().inv_cdf(1 - 0.05 / 4))
    wide = verify_module._mean_difference_interval(x, y, NormalDist().inv_cdf(1 - 0.05 / 8))
    assert wide[0] < narrow[0] < narrow[1] < wide[1]


def test_the_fall_rate_interval_is_not_empty_at_zero_falls():
    low, high = verify_module._rate_difference_interval(pd.Series([False] * 64), pd.Series([False] * 64), 2.5)
    assert low < 0 < high


@pytest.mark.parametrize("content, expected", [
    (None, "no such episode table"),
    ("policy,level,distance\nteacher,flat,1.0\n", "lacks column\\(s\\) fell"),
    ("policy,level,distance,fell\n", "has no episodes"),
    ("policy,level,distance,fell\nteacher,flat,far,False\n", "every distance must be a number"),
    ("policy,level,distance,fell\nteacher,flat,1.0,maybe\n", "fell True or False"),
])
def test_a_bad_episode_table_is_named(tmp_path: Path, content, expected):
    bad = tmp_path / "episodes.csv"
    if content is not None:
        bad.write_text(content)
    with pytest.raises(LockMismatchError, match=f"{bad}: .*{expected}"):
        read_episodes(bad)


def test_cells_present_on_one_side_only_are_named(tmp_path: Path):
    reference = _episodes(tmp_path / "ref.csv", {("teacher", "flat"): (_spread(20.0), _falls(1)),
                                                 ("teacher", "hills_rough"): (_spread(20.0), _falls(1))})
    current = _episodes(tmp_path / "cur.csv", {("teacher", "flat"): (_spread(20.0), _falls(1))})
    with pytest.raises(LockMismatchError, match=r"only in the reference \[\('teacher', 'hills_rough'\)\]"):
        compare_evaluations(reference, current)


def test_the_command_passes_a_statistical_reproduction_and_refuses_it_under_exact(tmp_path, differing_locks):
    from typer.testing import CliRunner

    from stages.cli import app

    episodes = {("teacher", "flat"): (_spread(20.0, seed=1), _falls(3))}
    reference, current = _episodes(tmp_path / "ref.csv", episodes), _episodes(tmp_path / "cur.csv", episodes)
    platform = _platform(tmp_path / "platform.json", cpu_vendor="SomeOtherVendor")
    arguments = ["verify", "--reference", str(differing_locks[0]), "--current", str(differing_locks[1]),
                 "--reference-episodes", str(reference), "--current-episodes", str(current),
                 "--reference-platform", str(platform)]
    result = CliRunner().invoke(app, arguments)
    assert result.exit_code == 0, result.output
    assert "1 of 1 outputs differ in their bytes" in result.output and "cpu_vendor: SomeOtherVendor" in result.output
    assert "teacher  flat" in result.output and "reproduced, not byte for byte" in result.output
    refused = CliRunner().invoke(app, [*arguments, "--exact"])
    assert refused.exit_code == 1 and "data/rollouts (rollouts): aa -> bb" in refused.output

