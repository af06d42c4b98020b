"""End to end: `dvc repro` in a throw-away copy of the repository with tiny parameters."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import REPO_ROOT, TINY_PARAMS

BIN = Path(sys.executable).parent


def _run(args: list[str], cwd: Path) -> str:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{' '.join(args)} failed:\n{result.stdout}\n{result.stderr}"
    return result.stdout + result.stderr


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The project's files (tracked and untracked-but-not-ignored) in a fresh git repo, tiny params."""
    listing = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO_ROOT, capture_output=True, text=True, check=True,
    ).stdout
    target = tmp_path_factory.mktemp("repo")
    for relative in filter(None, listing.split("\0")):
        source = REPO_ROOT / relative
        if source.is_file() and not relative.startswith(("data/", "dvc.lock")):
            (target / relative).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / relative)
    for generated in ("reports",):
        shutil.rmtree(target / generated, ignore_errors=True)
    (target / "params.yaml").write_text(yaml.safe_dump(TINY_PARAMS))
    _run(["git", "init", "-q"], target)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "add", "-A"], target)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "copy"], target)
    return target


def test_dvc_repro_runs_then_is_up_to_date(repo_copy: Path):
    _run(["dvc", "repro"], repo_copy)
    assert (repo_copy / "data" / "terrain" / "terrain.json").is_file()
    assert (repo_copy / "data" / "recordings" / "terrain.rrd").is_file()
    assert len(list((repo_copy / "reports" / "terrain").glob("*.png"))) == 4
    assert (repo_copy / "data" / "teacher" / "model.zip").is_file()
    assert (repo_copy / "reports" / "teacher" / "training.csv").is_file()
    metrics = json.loads((repo_copy / "reports" / "teacher" / "metrics.json").read_text())
    assert set(metrics["levels"]) == {"flat", "gentle_slopes", "steep_slopes", "hills_rough"}
    assert (repo_copy / "data" / "rollouts" / "manifest.json").is_file()
    assert (repo_copy / "data" / "student" / "student_script.pt").is_file()
    student = json.loads((repo_copy / "reports" / "student" / "metrics.json").read_text())
    assert set(student["student_vs_teacher"]) == set(metrics["levels"])
    second = _run(["dvc", "repro"], repo_copy)
    assert "didn't change, skipping" in second
    assert "Running stage" not in second
