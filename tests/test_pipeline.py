"""End to end: `dvc repro` in a throw-away copy of the repository with tiny parameters."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from tests.conftest import REPO_ROOT, TINY_PARAMS

BIN = Path(sys.executable).parent


def _run(args: list[str], cwd: Path, stdout_only: bool = False) -> str:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{' '.join(args)} failed:\n{result.stdout}\n{result.stderr}"
    return result.stdout if stdout_only else result.stdout + result.stderr


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The project's files (tracked and untracked-but-not-ignored) in a fresh git repo, tiny params."""
    return _fresh_copy(tmp_path_factory.mktemp("repo"))


def _fresh_copy(target: Path) -> Path:
    listing = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO_ROOT, capture_output=True, text=True, check=True,
    ).stdout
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


@pytest.mark.xdist_group("pipeline_a")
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
    evaluation = json.loads((repo_copy / "reports" / "metrics.json").read_text())
    assert set(evaluation) == {"teacher", "student"}
    for policy in evaluation.values():
        assert set(policy) == set(metrics["levels"])
        for level in policy.values():
            assert {"success_rate", "fall_rate", "forward_velocity", "distance"} <= set(level)
            assert len(level["contact_fraction"]) == 4
    episodes = pd.read_csv(repo_copy / "reports" / "evaluation" / "episodes.csv")
    for (policy, level), group in episodes.groupby(["policy", "level"]):  # per-episode rows agree with the means
        assert len(group) == evaluation[policy][level]["episodes"] and list(group.episode) == list(range(len(group)))
        assert group.distance.mean() == pytest.approx(evaluation[policy][level]["distance"])
        assert group.fell.mean() == pytest.approx(evaluation[policy][level]["fall_rate"])
    assert len(episodes) == 2 * 4 * evaluation["teacher"]["flat"]["episodes"]
    for level in evaluation["teacher"].values():
        assert level["value_l2_error"] >= 0.0 and level["value_rmse"] ** 2 == pytest.approx(level["value_l2_error"])
    recordings = sorted((repo_copy / "data" / "recordings" / "evaluation").glob("*.rrd"))
    assert [r.name for r in recordings if r.name.startswith("teacher_vs_student_")] == ["teacher_vs_student_hills_rough.rrd"]
    assert len(recordings) == 9
    _run([str(BIN / "rerun"), "rrd", "verify", *map(str, recordings)], repo_copy)
    variants = sorted(path.name for path in (repo_copy / "data" / "ablate").iterdir() if path.is_dir())
    assert variants == ["adaptive-ent0.0-seed0", "adaptive-ent0.01-seed0", "fixed-ent0.0-seed0", "fixed-ent0.01-seed0"]
    readme = (repo_copy / "reports" / "README.md").read_text()
    for heading in ("## What was run", "## Teacher and student per level", "## Ablation", "## The seed document's claims"):
        assert heading in readme
    assert (repo_copy / "reports" / "figures" / "ablation_curves.png").stat().st_size > 1000
    headline = json.loads((repo_copy / "reports" / "headline.json").read_text())
    assert list(headline)[:2] == ["claims", "episodes"] and set(headline) - {"claims", "episodes"} == set(metrics["levels"])
    shown = json.loads(_run(["dvc", "metrics", "show", "--json"], repo_copy, stdout_only=True))
    workspace = next(iter(shown.values()))["data"]
    assert list(workspace)[0] == "reports/headline.json" and "reports/metrics.json" not in workspace, list(workspace)
    assert workspace["reports/headline.json"]["data"]["claims"] == headline["claims"]
    plots = json.loads(_run(["dvc", "plots", "show", "--json"], repo_copy, stdout_only=True))
    assert not plots.get("errors"), plots["errors"]
    second = _run(["dvc", "repro"], repo_copy)
    assert "didn't change, skipping" in second
    assert "Running stage" not in second


@pytest.mark.xdist_group("pipeline_a")
def test_dvc_exp_run_temp_with_a_set_param(repo_copy: Path):
    """An ad-hoc ablation: `dvc exp run --temp -S` reruns the pipeline with one value changed."""
    _run(["dvc", "repro"], repo_copy)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "add", "-A"], repo_copy)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "results"], repo_copy)
    before = (repo_copy / "params.yaml").read_text()
    _run(["dvc", "exp", "run", "--temp", "-n", "no-entropy", "-S", "teacher.ppo.ent_coef=0.0"], repo_copy)
    shown = json.loads(_run(["dvc", "exp", "show", "--json"], repo_copy, stdout_only=True))
    experiments = [exp for commit in shown for exp in (commit.get("experiments") or [])]
    named = [exp for exp in experiments if exp.get("name") == "no-entropy"]
    assert named, f"experiment not listed: {shown}"
    revision = named[0]["revs"][0]["data"]
    assert revision["params"]["params.yaml"]["data"]["teacher"]["ppo"]["ent_coef"] == 0.0
    assert "reports/headline.json" in revision["metrics"]
    assert (repo_copy / "params.yaml").read_text() == before  # --temp leaves the workspace alone


@pytest.mark.xdist_group("pipeline_a")
def test_an_experiment_with_more_seeds_trains_only_the_new_variants(repo_copy: Path):
    """`dvc exp run -S ablate.seeds=[0,1]`: the `ablate` stage reruns (its params changed), keeps the four
    finished seed-0 variants (its output folder persists) and trains the four seed-1 ones."""
    _commit_results(repo_copy)
    output = _run(["dvc", "exp", "run", "--temp", "-n", "two-seeds", "-S", "ablate.seeds=[0,1]"], repo_copy)
    ran = _stages_run(output)
    assert ran == ["ablate", "report"], output
    assert "ablate: 4 variant(s) trained, 4 kept" in output, output


@pytest.mark.xdist_group("pipeline_b")
def test_an_evaluate_only_experiment_reruns_only_evaluate_and_report(repo_copy: Path):
    """Checkpoints are scratch, not outputs: a temporary workspace restores every declared output from the
    cache, so only the stages whose params changed run."""
    _commit_results(repo_copy)
    output = _run(["dvc", "exp", "run", "--temp", "-n", "eval-seed", "-S", "evaluate.seed=5"], repo_copy)
    ran = _stages_run(output)
    assert ran == ["evaluate", "report"], output


def _commit_results(repo: Path) -> None:
    """`dvc repro` in `repo`, then commit everything it wrote (the small final models are tracked by git)."""
    _run(["dvc", "repro"], repo)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "add", "-A"], repo)
    _run(["git", "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "results", "--allow-empty"], repo)


def _stages_run(output: str) -> list[str]:
    """The stages `dvc repro` / `dvc exp run` ran, by name, sorted."""
    return sorted({line.split("'")[1] for line in output.splitlines() if line.startswith("Running stage")})


def _lock_outputs(repo: Path) -> dict[str, str]:
    """Every output's hash in `dvc.lock`, by path."""
    lock = yaml.safe_load((repo / "dvc.lock").read_text())["stages"]
    return {out["path"]: out["md5"] for stage in lock.values() for out in stage.get("outs", [])}


@pytest.mark.xdist_group("pipeline_b")
def test_two_fresh_rebuilds_give_the_same_bytes(repo_copy: Path, tmp_path: Path):
    """Same params and code, two clones in two folders: every output is the same bytes, the Rerun recordings
    included (pipeline/viz/rrd_bytes.py), except the declared timing files (wall times)."""
    _run(["dvc", "repro"], repo_copy)
    other = _fresh_copy(tmp_path / "other")
    _run(["dvc", "repro"], other)
    first, second = _lock_outputs(repo_copy), _lock_outputs(other)
    assert set(first) == set(second)
    set_aside = {path for path in first if path.startswith("reports/timing/")}
    assert any(path.startswith("data/recordings/") for path in first)
    differing = sorted(path for path in first if first[path] != second[path] and path not in set_aside)
    assert differing == [], f"outputs that differ between two fresh rebuilds: {differing}"
    recordings = sorted((repo_copy / "data" / "recordings").rglob("*.rrd"))
    _run([str(BIN / "rerun"), "rrd", "verify", *map(str, recordings)], repo_copy)


@pytest.mark.xdist_group("pipeline_b")
def test_a_fresh_clone_regenerates_only_what_git_lacks_and_verifies_against_the_lock(repo_copy: Path, tmp_path: Path):
    """The small final models and the reports are committed: a clone without a DVC cache reruns only the cheap
    stages (terrains, rollouts, recordings) and `quadrl verify` finds every output equal to the committed lock."""
    _commit_results(repo_copy)
    clone = tmp_path / "clone"
    _run(["git", "clone", "-q", str(repo_copy), str(clone)], tmp_path)
    assert (clone / "data" / "teacher" / "model.zip").is_file() and (clone / "data" / "student" / "student.pt").is_file()
    assert not (clone / "data" / "rollouts").exists() and not (clone / ".dvc" / "cache").exists()
    committed = tmp_path / "dvc.lock.committed"
    shutil.copy(clone / "dvc.lock", committed)
    output = _run(["dvc", "repro"], clone)
    ran = set(_stages_run(output))
    assert ran <= {"terrain", "rollouts", "evaluate", "report"}, output
    _run([str(BIN / "quadrl"), "verify", "--reference", str(committed), "--current", "dvc.lock"], clone)
