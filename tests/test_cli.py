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
