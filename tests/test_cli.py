"""The `quadrl` command line: help texts, the params tool, the terrain stage, error exits."""

from pathlib import Path

import yaml
from typer.testing import CliRunner

from stages.cli import app

runner = CliRunner()


def test_top_level_help_lists_stages():
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("terrain", "params"):
        assert command in result.output


def test_stage_help_describes_every_option():
    result = runner.invoke(app, ["terrain", "--help"])
    assert result.exit_code == 0
    for option in ("--params", "--out", "--previews", "--recording"):
        assert option in result.output


def test_params_prints_full_defaults(tiny_params_file: Path):
    result = runner.invoke(app, ["params", "--params", str(tiny_params_file)])
    assert result.exit_code == 0, result.output
    printed = yaml.safe_load(result.output)
    assert printed["terrain"]["seed"] == 3
    assert "hill_wavelength" in printed["terrain"]["levels"]["hills_rough"]


def test_bad_params_exit_nonzero_without_traceback(tmp_path: Path):
    bad = tmp_path / "params.yaml"
    bad.write_text("terrain:\n  resolution: -1\n")
    result = runner.invoke(app, ["terrain", "--params", str(bad), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert "terrain.resolution" in result.output and "params.yaml" in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


def test_terrain_stage_writes_outputs(tiny_params_file: Path, tmp_path: Path):
    out, previews, recording = tmp_path / "terrain", tmp_path / "previews", tmp_path / "rec" / "terrain.rrd"
    args = ["terrain", "--params", str(tiny_params_file), "--out", str(out), "--previews", str(previews)]
    result = runner.invoke(app, [*args, "--recording", str(recording)])
    assert result.exit_code == 0, result.output
    assert (out / "terrain.json").is_file() and len(list((out / "train").glob("*.npy"))) == 4
    assert len(list(previews.glob("*.png"))) == 4 and recording.is_file()
    assert not list(tmp_path.rglob("*.tmp*")), "temporary files left behind"


def test_top_level_help_lists_the_evaluation_stages_and_tools():
    result = runner.invoke(app, ["--help"])
    for command in ("evaluate", "ablate", "report", "record"):
        assert command in result.output


def test_record_refuses_an_unknown_policy_or_level(tiny_params_file: Path):
    result = runner.invoke(app, ["record", "--policy", "expert", "--level", "flat", "--params", str(tiny_params_file)])
    assert result.exit_code == 2 and "--policy must be one of ['teacher', 'student']" in result.output
    result = runner.invoke(app, ["record", "--policy", "teacher", "--level", "stairs", "--params", str(tiny_params_file)])
    assert result.exit_code == 2 and "--level must be one of" in result.output and "stairs" in result.output


def test_ablate_refuses_an_unknown_schedule_naming_the_key(tiny_params_file: Path, tmp_path: Path):
    raw = yaml.safe_load(tiny_params_file.read_text())
    raw["ablate"]["schedules"] = ["fixed", "cosine"]
    tiny_params_file.write_text(yaml.safe_dump(raw))
    result = runner.invoke(app, ["ablate", "--out", str(tmp_path / "v"), "--checkpoints", str(tmp_path / "c"),
                                 "--timing", str(tmp_path / "t"), "--params", str(tiny_params_file)])
    assert result.exit_code == 2
    assert "ablate.schedules.1" in result.output and "cosine" in result.output
    assert not (tmp_path / "v").exists()


def test_evaluate_names_the_missing_teacher(tiny_params_file: Path, tmp_path: Path):
    result = runner.invoke(app, ["evaluate", "--params", str(tiny_params_file), "--teacher", str(tmp_path / "none"),
                                 "--terrain", str(tmp_path / "none"), "--metrics", str(tmp_path / "m.json")])
    assert result.exit_code == 1 and "none" in result.output and "error:" in result.output
    assert not (tmp_path / "m.json").exists()


def test_report_names_the_missing_input(tiny_params_file: Path, tmp_path: Path):
    result = runner.invoke(app, ["report", "--params", str(tiny_params_file), "--reports", str(tmp_path)])
    assert result.exit_code == 1 and "missing" in result.output and str(tmp_path) in result.output
    assert not (tmp_path / "README.md").exists()


def _tiny_terrain(tmp_path: Path, params_file: Path) -> Path:
    out = tmp_path / "terrain"
    result = runner.invoke(app, ["terrain", "--params", str(params_file), "--out", str(out), "--previews",
                                 str(tmp_path / "previews"), "--recording", str(tmp_path / "terrain.rrd")])
    assert result.exit_code == 0, result.output
    return out


def _teacher_args(tmp_path: Path, params_file: Path, terrain: Path, **overrides: Path) -> list[str]:
    paths = {"out": tmp_path / "teacher", "checkpoints": tmp_path / "checkpoints", "log": tmp_path / "log.csv",
             "metrics": tmp_path / "metrics.json", **overrides}
    args = ["teacher", "--params", str(params_file), "--terrain", str(terrain), "--no-progress"]
    for name, path in paths.items():
        args += [f"--{name}", str(path)]
    return args


def test_an_output_that_cannot_be_written_stops_the_teacher_before_training(tmp_path: Path, tiny_params_file: Path):
    terrain = _tiny_terrain(tmp_path, tiny_params_file)
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    for option in ("metrics", "log", "out"):
        result = runner.invoke(app, _teacher_args(tmp_path, tiny_params_file, terrain, **{option: blocker / "x"}))
        assert result.exit_code == 1, result.output
        assert "cannot be written" in result.output and "a_file/x" in result.output
        assert "Traceback" not in result.output
        assert not (tmp_path / "teacher" / "model.zip").exists(), "nothing was trained"


def test_a_damaged_evaluation_terrain_stops_the_teacher_before_training(tmp_path: Path, tiny_params_file: Path):
    terrain = _tiny_terrain(tmp_path, tiny_params_file)
    level = terrain / "eval" / "hills_rough.npy"
    data = bytearray(level.read_bytes())
    data[-1] ^= 0xFF
    level.write_bytes(bytes(data))
    result = runner.invoke(app, _teacher_args(tmp_path, tiny_params_file, terrain))
    assert result.exit_code == 1 and "hills_rough" in result.output, result.output
    assert not (tmp_path / "teacher").exists() or not (tmp_path / "teacher" / "model.zip").exists()
    assert not (tmp_path / "log.csv").exists(), "the training never started"
