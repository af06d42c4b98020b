"""Slow learning checks (`pytest -m slow`): the teacher's return rises clearly within a short budget."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.params import validate_params
from pipeline.teacher.train import TeacherOutputs, read_log, train_teacher
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from tests.conftest import REPO_ROOT

pytestmark = pytest.mark.slow


def test_teacher_return_rises_within_a_short_budget(tmp_path: Path):
    raw = yaml.safe_load((REPO_ROOT / "params.yaml").read_text())
    raw["terrain"] = {**raw.get("terrain", {}), "length": 20.0, "width": 4.0}
    raw["teacher"] = {**raw.get("teacher", {}), "total_timesteps": 300_000, "log_every": 10, "eval_episodes": 4}
    params = validate_params(raw)
    build_terrains(params.terrain, TerrainOutputs(tmp_path / "terrain", tmp_path / "previews", tmp_path / "t.rrd"))
    outputs = TeacherOutputs(tmp_path / "model", tmp_path / "checkpoints", tmp_path / "training.csv")
    train_teacher(params, tmp_path / "terrain", outputs, show_progress=False)
    rows = [row for row in read_log(outputs.log_csv) if np.isfinite(row["mean_return"])]
    early = np.mean([row["mean_return"] for row in rows[:5]])
    late = np.mean([row["mean_return"] for row in rows[-5:]])
    assert late > early + 0.25 * abs(early) + 10, f"return did not rise: {early:.1f} -> {late:.1f}"
