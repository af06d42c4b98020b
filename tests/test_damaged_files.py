"""Damaged or mismatched stage outputs are refused with an error that names the file, what is wrong and what to
do; never a traceback, never a bare "Aborted." (click's word for an uncaught EOFError)."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from typer.testing import CliRunner

import tests.test_report as report_tests
import tests.test_student as student_tests
from pipeline.env.observations import ObservationLayout
from pipeline.files import sha256_of
from pipeline.params import validate_params
from pipeline.params.env import ObservationParams
from pipeline.params.student import StudentParams
from pipeline.reporting.ablation import AblationError, load_runs, summarize_runs
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.student.dataset import DatasetError, load_rollouts, save_rollouts
from pipeline.student.export import StudentFileError, export_student, load_student_policy
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec
from pipeline.teacher.checkpoints import CheckpointError, CheckpointStore
from pipeline.teacher.policy import TeacherFileError, TeacherPolicy
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import TerrainFileError, load_terrains
from stages.cli import app
from tests.conftest import TINY_PARAMS

PARAMS = {**TINY_PARAMS, "teacher": {**TINY_PARAMS["teacher"], "total_timesteps": 128}}
"""Two PPO iterations of 64 steps, a checkpoint after each."""
GARBAGE = b"this is not the file you are looking for\x00\xff" * 8


def _garbage(path: Path) -> None:
    path.write_bytes(GARBAGE)


def _empty(path: Path) -> None:
    path.write_bytes(b"")


def _truncated(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    """A folder with `terrain/`, a finished `teacher/` and the checkpoints of a training killed after its first
    checkpoint (`killed/`)."""
    root = tmp_path_factory.mktemp("damaged")
    params = validate_params(PARAMS)
    build_terrains(params.terrain, TerrainOutputs(root / "terrain", root / "previews", root / "t.rrd"))
    train_teacher(params, root / "terrain", TeacherOutputs(root / "teacher", root / "ckpt", root / "t.csv"), False)
    real_save = CheckpointStore.save

    def save_then_die(self, *args, **kwargs):
        real_save(self, *args, **kwargs)
        raise KeyboardInterrupt

    CheckpointStore.save = save_then_die
    try:
        with pytest.raises(KeyboardInterrupt):
            train_teacher(params, root / "terrain", TeacherOutputs(root / "unused", root / "killed", root / "k.csv"),
                          False)
    finally:
        CheckpointStore.save = real_save
    return root


def _copy(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    return target


# --- the teacher's files ------------------------------------------------------------------------------------

@pytest.mark.parametrize(("name", "damage"), [
    ("model.zip", _garbage), ("model.zip", _truncated), ("vecnormalize.pkl", _garbage), ("vecnormalize.pkl", _empty),
], ids=["model garbage", "model truncated", "normalizer garbage", "normalizer empty"])
def test_a_damaged_teacher_file_is_named(trained: Path, tmp_path: Path, name: str, damage):
    teacher = _copy(trained / "teacher", tmp_path / "teacher")
    damage(teacher / name)
    with pytest.raises(TeacherFileError, match=rf"{re.escape(str(teacher / name))}: unreadable, truncated .*"
                                               r"rerun `quadrl teacher`"):
        TeacherPolicy(teacher)


def _drop_first_proprio_field(entries: list[dict]) -> list[dict]:
    return entries[1:]


def _widen_joint_pos(entries: list[dict]) -> list[dict]:
    return [{**e, "size": e["size"] + 1} if e["key"] == "proprio.joint_pos" else e for e in entries]


@pytest.mark.parametrize(("change", "message"), [
    (_drop_first_proprio_field, r"fields only this configuration has \['proprio\.\w+'\]"),
    (_widen_joint_pos, r"other sizes: proprio\.joint_pos \(13 in the teacher, 12 here\)"),
    (lambda entries: entries + [{"key": "privileged.extra", "start": 0, "size": 2}],
     r"fields only the teacher reads \['privileged\.extra'\]"),
], ids=["a field fewer", "a wider field", "an extra field"])
def test_a_teacher_of_another_observation_layout_says_what_differs(trained: Path, tmp_path: Path, change, message):
    teacher = _copy(trained / "teacher", tmp_path / "teacher")
    layout = ObservationLayout(validate_params(PARAMS).env.observation)
    TeacherPolicy(teacher, layout=layout)  # the layout it was trained with
    manifest = json.loads((teacher / "manifest.json").read_text())
    manifest["observation_layout"] = change(manifest["observation_layout"])
    (teacher / "manifest.json").write_text(json.dumps(manifest))
    TeacherPolicy(teacher)  # without a layout, nothing is compared
    with pytest.raises(TeacherFileError, match=rf"manifest\.json: the teacher was trained with another observation "
                                               rf"layout \(.*{message}.*\); retrain it"):
        TeacherPolicy(teacher, layout=layout)


def test_a_teacher_network_of_another_width_is_refused(trained: Path, tmp_path: Path):
    """The manifest agrees with the layout, the network does not (a model.zip copied from another teacher)."""
    teacher = _copy(trained / "teacher", tmp_path / "teacher")
    strict = ObservationLayout(ObservationParams(imu_in_proprio=False))
    manifest = json.loads((teacher / "manifest.json").read_text())
    (teacher / "manifest.json").write_text(json.dumps({**manifest, "observation_layout": strict.as_dict()}))
    wide = ObservationLayout(validate_params(PARAMS).env.observation).size
    with pytest.raises(TeacherFileError, match=rf"model\.zip: the network reads observations of shape \({wide},\), "
                                               rf"this configuration's layout has {strict.size} values"):
        TeacherPolicy(teacher, layout=strict)


def test_a_teacher_manifest_without_its_layout_is_named(trained: Path, tmp_path: Path):
    teacher = _copy(trained / "teacher", tmp_path / "teacher")
    manifest = json.loads((teacher / "manifest.json").read_text())
    del manifest["observation_layout"]
    (teacher / "manifest.json").write_text(json.dumps(manifest))
    layout = ObservationLayout(validate_params(PARAMS).env.observation)
    with pytest.raises(TeacherFileError, match=r"manifest\.json: missing keys \['observation_layout'\]; rerun"):
        TeacherPolicy(teacher, layout=layout)


def test_an_empty_normalizer_is_an_error_line_not_aborted(trained: Path, tmp_path: Path):
    """Through the command line: click would print a bare "Aborted." for the EOFError of an empty pickle."""
    teacher = _copy(trained / "teacher", tmp_path / "teacher")
    _empty(teacher / "vecnormalize.pkl")
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(PARAMS))
    result = CliRunner().invoke(app, ["rollouts", "--params", str(tmp_path / "params.yaml"), "--teacher", str(teacher),
                                      "--terrain", str(trained / "terrain"), "--out", str(tmp_path / "rollouts")])
    assert result.exit_code == 1
    assert "error: " in result.output and "vecnormalize.pkl: unreadable" in result.output
    assert "EOFError" in result.output and "Aborted" not in result.output and "Traceback" not in result.output


# --- training resumed from a damaged checkpoint ---------------------------------------------------------------

def _garbage_log(path: Path) -> None:
    path.write_text("iteration;wall_time\nlots of;noise\n")


@pytest.mark.parametrize(("name", "damage", "problem"), [
    ("log.csv", Path.unlink, "missing from the checkpoint"),
    ("log.csv", _garbage_log, "damaged checkpoint file"),
    ("log.csv", _garbage, "damaged checkpoint file"),
    ("model.zip", _truncated, "damaged checkpoint file"),
    ("vecnormalize.pkl", _empty, "damaged checkpoint file"),
], ids=["log missing", "log garbage", "log not UTF-8", "model truncated", "normalizer empty"])
def test_resuming_from_a_damaged_checkpoint_names_the_folder_to_delete(trained: Path, tmp_path: Path, name, damage,
                                                                        problem):
    checkpoints = _copy(trained / "killed", tmp_path / "checkpoints")
    (step,) = [p for p in checkpoints.iterdir() if p.is_dir()]
    damage(step / name)
    before = sorted(p.name for p in step.iterdir())
    outputs = TeacherOutputs(tmp_path / "teacher", checkpoints, tmp_path / "training.csv")
    with pytest.raises(CheckpointError, match=rf"{re.escape(str(step / name))}: {problem}.*; "
                                              rf"delete {re.escape(str(checkpoints))} to train from scratch"):
        train_teacher(validate_params(PARAMS), trained / "terrain", outputs, show_progress=False)
    assert sorted(p.name for p in step.iterdir()) == before, "the damaged checkpoint is left as it was"
    assert not (tmp_path / "teacher").exists()


# --- the exported student ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> tuple[Path, ObservationLayout]:
    folder = tmp_path_factory.mktemp("student")
    layout = ObservationLayout(ObservationParams())
    settings = StudentParams(history_steps=4)
    spec = StudentSpec.build(settings, layout)
    network = StudentNetwork(spec, "tcn", 4, (8,), 86, torch.zeros(spec.input_dim), torch.ones(spec.input_dim))
    export_student(network, folder, settings.model_dump(mode="json"))
    load_student_policy(folder, layout)
    return folder, layout


@pytest.mark.parametrize("name", ["student.pt", "student_script.pt"])
@pytest.mark.parametrize("damage", [_garbage, _empty], ids=["garbage", "empty"])
def test_a_damaged_student_file_is_named(exported, tmp_path: Path, name: str, damage):
    source, layout = exported
    student = _copy(source, tmp_path / "student")
    damage(student / name)
    with pytest.raises(StudentFileError, match=rf"{re.escape(str(student / name))}: unreadable, truncated .*"
                                               r"rerun `quadrl student`"):
        load_student_policy(student, layout)


# --- terrains ----------------------------------------------------------------------------------------------

def _rewrite_level(folder: Path, array: np.ndarray, allow_pickle: bool = False) -> None:
    """train/flat.npy replaced by `array`, its hash updated (a writer's bug, not damage in transit)."""
    path = folder / "train" / "flat.npy"
    np.save(path, array, allow_pickle=allow_pickle)
    metadata = json.loads((folder / "terrain.json").read_text())
    metadata["files"]["train"]["flat"]["sha256"] = sha256_of(path)
    (folder / "terrain.json").write_text(json.dumps(metadata))


def _edit_metadata(folder: Path, edit) -> None:
    path = folder / "terrain.json"
    path.write_text(json.dumps(edit(json.loads(path.read_text()))))


def _nan_heights(folder: Path) -> None:
    heights = np.load(folder / "train" / "flat.npy")
    heights[1, 2] = np.nan
    _rewrite_level(folder, heights)


TERRAIN_CASES = {
    "metadata is a list": (lambda f: _edit_metadata(f, lambda m: [m]),
                           r"terrain\.json: holds a JSON array, expected an object"),
    "no files": (lambda f: _edit_metadata(f, lambda m: {k: v for k, v in m.items() if k != "files"}),
                 r"terrain\.json: missing keys \['files'\]"),
    "not UTF-8": (lambda f: (f / "terrain.json").write_bytes(b"\xff\xfe{}"),
                  r"terrain\.json: not valid JSON \(UnicodeDecodeError: 'utf-8' codec"),
    "resolution 0": (lambda f: _edit_metadata(f, lambda m: {**m, "resolution": 0}),
                     r"terrain\.json: resolution 0, expected a positive grid spacing in metres"),
    "NaN heights": (_nan_heights, r"flat\.npy: not a heightfield of finite numbers \(ValueError: heights contain NaN"),
    "pickled array": (lambda f: _rewrite_level(f, np.array([{"heights": 0}], dtype=object), allow_pickle=True),
                      r"flat\.npy: not a heightfield of finite numbers \(ValueError: Object arrays cannot be loaded "
                      r"when allow_pickle=False"),
}


@pytest.mark.parametrize("case", list(TERRAIN_CASES))
def test_a_damaged_terrain_folder_is_named(trained: Path, tmp_path: Path, case: str):
    damage, message = TERRAIN_CASES[case]
    terrain = _copy(trained / "terrain", tmp_path / "terrain")
    damage(terrain)
    with pytest.raises(TerrainFileError, match=rf"{message}.*; rerun `quadrl terrain`"):
        load_terrains(terrain, "train")


# --- rollouts ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("edit", "message"), [
    (lambda manifest: [], r"holds a JSON array, expected an object"),
    (lambda manifest: {k: v for k, v in manifest.items() if k != "arrays"}, r"missing keys \['arrays'\]"),
    (lambda manifest: {k: v for k, v in manifest.items() if k != "teacher_model_hash"},
     r"missing keys \['teacher_model_hash'\]"),
], ids=["a list", "no arrays", "no teacher hash"])
def test_a_damaged_rollouts_manifest_is_named(tmp_path: Path, edit, message):
    manifest = save_rollouts(tmp_path, student_tests._fake_rollouts(), student_tests.METADATA)
    (tmp_path / "manifest.json").write_text(json.dumps(edit(manifest)))
    with pytest.raises(DatasetError, match=rf"manifest\.json: {message}; rerun `quadrl rollouts`"):
        load_rollouts(tmp_path)


def test_rollouts_are_written_with_the_teacher_hash_the_reader_needs(tmp_path: Path):
    with pytest.raises(ValueError, match="teacher_model_hash"):
        save_rollouts(tmp_path, student_tests._fake_rollouts(), {"observation_layout": student_tests.LAYOUT})


# --- the ablation report -----------------------------------------------------------------------------------

EXPECTED = [(s, c, seed) for s in ("fixed", "adaptive") for c in (0.0, 0.01) for seed in (0, 1)]


@pytest.fixture
def ablation(tmp_path: Path) -> Path:
    for schedule, ent_coef, seed in EXPECTED:
        report_tests.write_variant(tmp_path, schedule, ent_coef, seed, 1.0 + seed, 0.5)
    return tmp_path


def _backup_copy(folder: Path) -> None:
    shutil.copytree(folder / "fixed-ent0.0-seed0", folder / "fixed-ent0.0-seed0.bak")


def _unfinished_leftover(folder: Path) -> None:
    (folder / "linear-ent0.0-seed7" / "model").mkdir(parents=True)  # a variant of a larger matrix, killed


@pytest.mark.parametrize("leftover", [_backup_copy, _unfinished_leftover], ids=["backup copy", "unfinished leftover"])
def test_folders_that_are_not_expected_variants_are_ignored(ablation: Path, leftover):
    leftover(ablation)
    runs = load_runs(ablation, EXPECTED)
    assert sorted(zip(runs.schedule, runs.ent_coef, runs.seed)) == sorted(EXPECTED)
    assert not [folder for folder in runs.folder if Path(folder).name not in
                {f"{s}-ent{c}-seed{seed}" for s, c, seed in EXPECTED}]
    assert set(summarize_runs(runs).seeds) == {2}


def _copied_summary(folder: Path) -> None:
    shutil.copy(folder / "fixed-ent0.0-seed0" / "metrics.json", folder / "fixed-ent0.0-seed1" / "metrics.json")


@pytest.mark.parametrize(("damage", "message"), [
    (lambda folder: (folder / "fixed-ent0.0-seed0" / "metrics.json").unlink(),
     r"fixed-ent0\.0-seed0/metrics\.json: missing \(the variant did not finish; "
     r"rerun `dvc repro ablate`\)"),
    (lambda folder: (folder / "adaptive-ent0.01-seed1" / "metrics.json").write_bytes(b"\xff"),
     r"adaptive-ent0\.01-seed1/metrics\.json: not valid JSON .*rerun `dvc repro ablate`"),
    (lambda folder: shutil.rmtree(folder / "adaptive-ent0.0-seed1"),
     r"no finished variant for \(schedule, ent_coef, seed\) \[\('adaptive', 0\.0, 1\)\]; rerun "
     r"`dvc repro ablate`"),
    (_copied_summary, r"fixed-ent0\.0-seed1/metrics\.json: holds the summary of variant 'fixed-ent0\.0-seed0'"),
], ids=["unfinished", "summary not UTF-8", "folder missing", "summary of another variant"])
def test_an_expected_variant_that_did_not_finish_names_its_stage(ablation: Path, damage, message):
    damage(ablation)
    with pytest.raises(AblationError, match=message):
        load_runs(ablation, EXPECTED)

