"""The `quadrl` command line: help texts, the params tool, the terrain stage, error exits."""

import json
import os
import subprocess
import sys
from pathlib import Path

import yaml
from typer.testing import CliRunner

from stages.cli import app

runner = CliRunner()
REPO_ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("torch", "stable_baselines3", "mujoco", "gymnasium", "rerun", "matplotlib", "pandas")
"""What a command loads only when it runs, never at `quadrl --help` or shell completion."""


def _heavy_modules_loaded_by(args: list[str], env: dict[str, str] | None = None) -> tuple[list[str], str]:
    """Run `quadrl ARGS` in a fresh interpreter: the heavy modules loaded when it exits, and its stdout."""
    code = ("import atexit, json, sys\n"
            f"atexit.register(lambda: print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]), file=sys.stderr))\n"
            "from stages.cli import app\n"
            f"app({args!r}, prog_name='quadrl')")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, capture_output=True, text=True,
                            env={**os.environ, **(env or {})})
    assert result.returncode == 0, result.stderr
    return json.loads(result.stderr.strip().splitlines()[-1]), result.stdout


def test_help_and_command_completion_load_no_torch():
    """`quadrl --help` lists every command without importing it (stages/cli.py imports a command when it runs)."""
    loaded, output = _heavy_modules_loaded_by(["--help"])
    assert loaded == [] and "teacher" in output and "record" in output
    loaded, output = _heavy_modules_loaded_by([], {"_QUADRL_COMPLETE": "complete_bash", "COMP_WORDS": "quadrl te",
                                                   "COMP_CWORD": "1"})
    assert loaded == [] and set(output.split()) == {"terrain", "teacher"}


def test_every_command_loads_and_every_stage_has_one():
    from stages.cli import COMMANDS, load_command

    for name in COMMANDS:
        command = load_command(name)
        takes_params = any(p.name == "params" for p in command.params)
        # verify, screenshot and platform read only a lock, a recording or the machine
        assert command.name == name and takes_params == (name not in ("verify", "screenshot", "platform")), name
    stage_commands = {stage["cmd"].split()[1] for stage in yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"].values()}
    assert stage_commands <= set(COMMANDS)


def test_shell_completion_is_on():
    result = runner.invoke(app, ["--help"])
    assert "--install-completion" in result.output and "--show-completion" in result.output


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
    def words(output: str) -> str:  # the error sits in a box of wrapped lines
        return " ".join(output.translate({ord(c): " " for c in "│╭╮╰╯─"}).split())

    result = runner.invoke(app, ["record", "--policy", "expert", "--level", "flat", "--params", str(tiny_params_file)])
    assert result.exit_code == 2 and "'expert' is not one of 'teacher', 'student'" in words(result.output)
    result = runner.invoke(app, ["record", "--policy", "teacher", "--level", "stairs", "--params", str(tiny_params_file)])
    assert result.exit_code == 2 and "'stairs' is not one of 'flat'" in words(result.output)


def test_record_offers_the_policies_and_levels_as_choices():
    from pipeline.params import LEVEL_NAMES
    from pipeline.runs.evaluate import POLICIES
    from stages.record import Level, Policy

    assert tuple(p.value for p in Policy) == POLICIES
    assert tuple(level.value for level in Level) == LEVEL_NAMES
    result = runner.invoke(app, ["record", "--help"])
    assert "teacher|student" in result.output


def test_record_loads_torch_only_when_it_runs():
    import subprocess
    import sys

    code = "import sys, stages.record; print('torch' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"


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


def test_student_help_names_every_phase():
    result = runner.invoke(app, ["student", "--help"])
    assert "behaviour cloning, DAgger, PPO fine-tuning" in " ".join(result.output.split())
