"""Rerun episode recordings: what the file holds, read back from it."""

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from env_fixtures import env_params, terrains  # noqa: F401

from pipeline import robot
from pipeline.evaluation.trace import collect_traces
from pipeline.scene import build_scene
from pipeline.viz.contents import recording_contents
from pipeline.viz.episode import FOOT_NAMES, record_episode


@pytest.fixture(scope="module")
def recorded(terrains, tmp_path_factory):  # noqa: F811
    params = env_params(termination={"episode_length_s": 0.4})
    trace = collect_traces(lambda obs: np.zeros((len(obs), 12)), params, terrains, "steep_slopes", 1, seed=3)[0]
    path = tmp_path_factory.mktemp("rec") / "teacher_steep_slopes.rrd"
    record_episode(path, trace, terrains.levels["steep_slopes"], build_scene(terrains.levels["steep_slopes"]),
                   "teacher on steep_slopes", mesh_vertices=500)
    return path, trace


def test_recording_holds_terrain_bodies_forces_and_plots(recorded, terrains):  # noqa: F811
    path, trace = recorded
    entities = recording_contents(path)["entities"]
    model = build_scene(terrains.levels["steep_slopes"])
    bodies = {f"/world/robot/{model.body(i).name}" for i in set(model.geom_bodyid.tolist()) - {0}}
    expected_timed = (
        bodies
        | {f"/world/feet/{foot}/force" for foot in FOOT_NAMES}
        | {"/plots/forward_velocity"}
        | {f"/plots/reward_terms/{name}" for name in trace.term_names}
        | {f"/plots/joint_torque/{joint}" for joint in robot.ACTUATOR_NAMES}
        | {f"/plots/joint_position/{joint}" for joint in robot.ACTUATOR_NAMES}
    )
    missing = expected_timed - set(entities)
    assert not missing, f"missing entities: {sorted(missing)}"
    for entity in expected_timed:
        assert entities[entity]["rows"] == trace.steps, entity
        assert entities[entity]["start_s"] == pytest.approx(trace.control_dt)
        assert entities[entity]["end_s"] == pytest.approx(trace.steps * trace.control_dt)
    for static in ("/world/terrain", "/world/feet/FL/trajectory", "/world/robot/base/boxes"):
        assert static in entities and entities[static]["start_s"] is None, static


def test_recording_carries_a_blueprint_and_is_small(recorded):
    path, _ = recorded
    contents = recording_contents(path)
    assert contents["blueprints"] == 1
    assert contents["bytes"] < 2_000_000


RERUN = Path(sys.executable).parent / "rerun"


@pytest.mark.skipif(not RERUN.is_file(), reason="the rerun command is not installed beside this python")
def test_rerun_verifies_the_file(recorded):
    path, _ = recorded
    result = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_contents_of_a_missing_file_name_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.rrd"):
        recording_contents(tmp_path / "nope.rrd")


def test_a_failed_recording_leaves_no_file(recorded, terrains, tmp_path):  # noqa: F811
    _, trace = recorded
    broken = copy.copy(trace)
    broken.qpos = trace.qpos[:, :5]  # too few coordinates for the model
    target = tmp_path / "broken.rrd"
    with pytest.raises(ValueError):
        record_episode(target, broken, terrains.levels["steep_slopes"], build_scene(terrains.levels["steep_slopes"]),
                       "broken", mesh_vertices=100)
    assert list(tmp_path.iterdir()) == []
