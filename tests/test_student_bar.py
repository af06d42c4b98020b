"""`quadrl student-bar`: the bar judged per student, evaluation seed and level, as the evaluate stage runs the
policies; bad arguments are named."""

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.runs.rollouts import run as run_rollouts
from pipeline.runs.student import StudentOutputs
from pipeline.runs.student import run as run_student
from pipeline.runs.student_bar import _members, judge
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.teacher.train import TeacherOutputs, train_teacher
from stages.cli import app
from tests.conftest import TINY_PARAMS


def _summary(distance: float, fell: bool) -> dict:
    return {"distance": distance, "fell": fell, "l": 10, "forward_velocity": distance / 20,
            "contact_fraction": [0.4] * 4, "mean_squared_torque": 1.0}


def test_the_bar_is_the_distance_ratio_and_the_fall_gap():
    teacher = {level: [_summary(20.0, episode == 0) for episode in range(20)] for level in LEVEL_NAMES}
    student = {level: [_summary(18.5, episode < 2) for episode in range(20)] for level in LEVEL_NAMES}
    student["hills_rough"] = [_summary(18.5, episode < 3) for episode in range(20)]  # +10 points
    student["flat"] = [_summary(17.0, False) for _ in range(20)]  # ratio 0.85
    rows = {row["level"]: row for row in judge(teacher, student)}
    assert rows["gentle_slopes"]["meets_bar"] and rows["gentle_slopes"]["distance_ratio"] == pytest.approx(18.5 / 20)
    assert rows["gentle_slopes"]["fall_rate_gap"] == pytest.approx(0.05)
    assert not rows["hills_rough"]["meets_bar"] and not rows["flat"]["meets_bar"]
    assert rows["hills_rough"]["student_falls"] == 3 and rows["hills_rough"]["teacher_falls"] == 1


def test_a_student_is_one_folder_or_any_sequence_of_them():
    assert _members("a") == _members(Path("a")) == (Path("a"),)
    assert _members(["a", Path("b")]) == _members(("a", "b")) == (Path("a"), Path("b"))


@pytest.fixture(scope="module")
def tiny_pipeline(tmp_path_factory):
    root = tmp_path_factory.mktemp("bar")
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(root / "terrain", root / "previews", root / "t.rrd"))
    train_teacher(params, root / "terrain", TeacherOutputs(root / "teacher", root / "ckpt", root / "t.csv"), False)
    run_rollouts(params, root / "teacher", root / "terrain", root / "rollouts", root / "rollouts.json")
    for seed in (0, 1):
        raw = params.model_dump(mode="json")
        raw["student"]["seed"] = seed
        folder = root / f"student{seed}"
        run_student(validate_params(raw), root / "rollouts", root / "teacher", root / "terrain",
                    StudentOutputs(folder / "model", folder / "training.csv", folder / "metrics.json",
                                   folder / "finetune.csv", folder / "timing.json"))
    params_file = root / "params.yaml"
    params_file.write_text(json.dumps(TINY_PARAMS))
    return root, params_file


def test_the_command_judges_every_student_and_writes_every_file(tiny_pipeline, tmp_path: Path):
    root, params_file = tiny_pipeline
    out = tmp_path / "bar"
    result = CliRunner().invoke(app, [
        "student-bar", "--student", f"s0={root / 'student0' / 'model'}",
        "--student", f"s1={root / 'student1' / 'model'}",
        "--eval-seeds", "7,8", "--episodes", "2", "--params", str(params_file), "--teacher", str(root / "teacher"),
        "--terrain", str(root / "terrain"), "--out", str(out)])
    assert result.exit_code == 0, result.output
    record = json.loads((out / "run.json").read_text())
    assert set(record["passes"]) == {"s0", "s1"} and record["eval_seeds"] == [7, 8]
    assert record["students_passing"] == sum(record["passes"].values())
    levels = pd.read_csv(out / "levels.csv")
    assert len(levels) == 2 * 2 * len(LEVEL_NAMES)
    for name in ("s0", "s1"):
        assert record["passes"][name] == bool(levels[levels.student == name].meets_bar.all())
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 3 * 2 * len(LEVEL_NAMES) * 2  # teacher and two students
    assert "students** clear the bar" in result.output


def test_an_ensemble_is_judged_as_one_student(tiny_pipeline, tmp_path: Path):
    root, params_file = tiny_pipeline
    folders = [root / "student0" / "model", root / "student1" / "model"]
    common = ["--eval-seeds", "7", "--episodes", "2", "--params", str(params_file), "--teacher", str(root / "teacher"),
              "--terrain", str(root / "terrain")]
    result = CliRunner().invoke(app, ["student-bar", "--student", f"one={folders[0]}", "--student",
                                      f"lone={folders[0]}+", *common, "--out", str(tmp_path / "bad")])
    assert result.exit_code != 0 and "NAME=FOLDER+FOLDER" in result.output and not (tmp_path / "bad").exists()
    out = tmp_path / "bar"
    result = CliRunner().invoke(app, ["student-bar", "--student", f"one={folders[0]}", "--student",
                                      f"both={folders[0]}+{folders[1]}", "--student", f"self={folders[0]}+{folders[0]}",
                                      *common, "--out", str(out)])
    assert result.exit_code == 0, result.output
    record = json.loads((out / "run.json").read_text())
    assert record["students"] == {"one": str(folders[0]), "both": [str(folder) for folder in folders],
                                  "self": [str(folders[0])] * 2}
    episodes = pd.read_csv(out / "episodes.csv")
    distances = {name: episodes[episodes.policy == name].distance.to_numpy() for name in ("one", "self")}
    assert (distances["one"] == distances["self"]).all()  # the mean of one student twice is that student
    both = episodes[episodes.policy == "both"].distance.to_numpy()
    assert len(both) == 2 * len(LEVEL_NAMES) and not (both == distances["one"]).all()  # two students are another policy


def test_bad_arguments_are_named(tiny_pipeline, tmp_path: Path):
    root, params_file = tiny_pipeline
    result = CliRunner().invoke(app, ["student-bar", "--student", "no-equals-sign"])
    assert result.exit_code != 0 and "NAME=FOLDER" in result.output
    result = CliRunner().invoke(app, ["student-bar", "--student", f"a={tmp_path / 'missing'}", "--params",
                                      str(params_file), "--teacher", str(root / "teacher"), "--terrain",
                                      str(root / "terrain"), "--out", str(tmp_path / "o")])
    assert result.exit_code != 0 and "missing" in result.output
    result = CliRunner().invoke(app, ["student-bar", "--student", "a=x", "--eval-seeds", "1,1", "--params",
                                      str(params_file), "--teacher", str(root / "teacher"),
                                      "--out", str(tmp_path / "o")])
    assert result.exit_code != 0 and "--eval-seeds" in result.output
