"""Rerun recordings: what the file holds, read back from it; names, blueprints, following the robot, the
side-by-side recording, the terrain recording, and the same bytes from two writes."""

import copy
import pickle
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rrc
from env_fixtures import env_params, terrains  # noqa: F401

from pipeline import robot
from pipeline.evaluation.trace import collect_traces
from pipeline.scene import build_scene
from pipeline.viz.contents import recording_contents
from pipeline.viz.episode import FOOT_NAMES, GAIT_STANCE_HEIGHT, gait_lanes, record_comparison, record_episode
from pipeline.viz.rrd_bytes import CRC_SEED, lz4_block_decompress, xxh32
from pipeline.viz.terrains import record_terrains

LEVEL = "steep_slopes"


def _trace(terrains, action: float):  # noqa: F811
    params = env_params(termination={"episode_length_s": 0.4})
    return collect_traces(lambda obs: np.full((len(obs), 12), action), params, terrains, LEVEL, 1, seed=3)[0]


@pytest.fixture(scope="module")
def recorded(terrains, tmp_path_factory):  # noqa: F811
    trace = _trace(terrains, 0.0)
    path = tmp_path_factory.mktemp("rec") / "teacher_steep_slopes.rrd"
    record_episode(path, trace, terrains.levels[LEVEL], build_scene(terrains.levels[LEVEL]),
                   "teacher on steep_slopes", mesh_vertices=500)
    return path, trace


@pytest.fixture(scope="module")
def compared(terrains, tmp_path_factory):  # noqa: F811
    traces = {"teacher": _trace(terrains, 0.0), "student": _trace(terrains, 0.2)}
    path = tmp_path_factory.mktemp("cmp") / "teacher_vs_student_steep_slopes.rrd"
    record_comparison(path, traces, terrains.levels[LEVEL], build_scene(terrains.levels[LEVEL]),
                      "teacher vs student on steep_slopes", mesh_vertices=300)
    return path, traces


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
        | {f"/plots/gait/{foot}" for foot in FOOT_NAMES}
    )
    missing = expected_timed - set(entities)
    assert not missing, f"missing entities: {sorted(missing)}"
    for entity in expected_timed:
        assert entities[entity]["rows"] == trace.steps, entity
        assert entities[entity]["start_s"] == pytest.approx(trace.control_dt)
        assert entities[entity]["end_s"] == pytest.approx(trace.steps * trace.control_dt)
    for static in ("/world/terrain", "/world/feet/FL/trajectory", "/world/robot/base/boxes", "/description"):
        assert static in entities and entities[static]["start_s"] is None, static


def _scalars(path: Path, entity: str) -> np.ndarray:
    chunks = [chunk for chunk in rrc.RrdReader(path).stream() if chunk.entity_path == entity]
    return np.concatenate([np.concatenate(chunk.to_record_batch().column("Scalars:scalars").to_pylist())
                           for chunk in chunks])


def test_gait_diagram_holds_each_foot_s_contacts_in_its_own_lane(terrains, tmp_path):  # noqa: F811
    """The lanes read back from the file give the trace's contacts, and the description their shares."""
    trace = _trace(terrains, 0.0)
    contact = trace.foot_contact.copy()
    contact[::3, 0] = ~contact[::3, 0]  # a gait that is not the same on every foot and step
    contact[1::2, 3] = False
    trace.foot_contact = contact
    trace.summary = {**trace.summary, "contact_fraction": contact.mean(axis=0).tolist()}
    path = record_episode(tmp_path / "gait.rrd", trace, terrains.levels[LEVEL], build_scene(terrains.levels[LEVEL]),
                          "gait", mesh_vertices=100)
    for k, foot in enumerate(FOOT_NAMES):
        lane = _scalars(path, f"/plots/gait/{foot}")
        assert np.array_equal(lane > 3 - k + GAIT_STANCE_HEIGHT / 2, contact[:, k]), foot
        assert lane.min() >= 3 - k and lane.max() <= 3 - k + GAIT_STANCE_HEIGHT, foot
    [description] = [chunk for chunk in rrc.RrdReader(path).stream() if chunk.entity_path == "/description"]
    text = description.to_record_batch().column("TextDocument:text").to_pylist()[0][0]
    shares = ", ".join(f"{foot} {share:.2f}" for foot, share in zip(FOOT_NAMES, contact.mean(axis=0), strict=True))
    assert f"On the ground: {shares} of the time" in text


def test_the_recorded_contacts_are_the_ones_the_evaluation_counts(recorded):
    """The gait diagram and the evaluation's contact fractions come from the same contacts."""
    _, trace = recorded
    assert np.allclose(trace.foot_contact.mean(axis=0), trace.summary["contact_fraction"])


def test_gait_lanes_refuse_contacts_of_the_wrong_shape():
    assert gait_lanes(np.ones((2, 4), bool)).tolist() == [[3.8, 2.8, 1.8, 0.8]] * 2
    with pytest.raises(ValueError, match=r"\(T, 4\) in \('FL', 'FR', 'RL', 'RR'\) order, got \(5, 3\)"):
        gait_lanes(np.ones((5, 3), bool))


def test_recording_carries_a_name_a_blueprint_and_is_small(recorded):
    path, _ = recorded
    contents = recording_contents(path)
    assert contents["name"] == "teacher on steep_slopes" and contents["application_id"] == "quadrl"
    assert contents["blueprints"] == 1
    assert contents["views"].count("3D") == 1 and "TimeSeries" in contents["views"]
    assert contents["bytes"] < 2_000_000


def test_the_3d_view_follows_the_robot(recorded):
    path, _ = recorded
    assert recording_contents(path)["tracked"] == ["/world/robot/base"]
    assert "/world/robot/base" in recording_contents(path)["entities"]


def test_side_by_side_recording_holds_both_policies_and_one_velocity_plot(compared):
    path, traces = compared
    contents = recording_contents(path)
    entities = contents["entities"]
    assert contents["name"] == "teacher vs student on steep_slopes"
    assert contents["tracked"] == ["/student/world/robot/base", "/teacher/world/robot/base"]
    assert contents["views"].count("3D") == 2
    for policy, trace in traces.items():
        assert entities[f"/{policy}/world/robot/base"]["rows"] == trace.steps
        assert entities[f"/plots/forward_velocity/{policy}"]["rows"] == trace.steps
        assert entities[f"/{policy}/plots/gait/FL"]["rows"] == trace.steps
        assert f"/{policy}/world/terrain" in entities
    assert not any(path.startswith("/world") for path in entities)


def test_side_by_side_recording_refuses_two_levels(compared, terrains, tmp_path):  # noqa: F811
    _, traces = compared
    other = copy.copy(traces["student"])
    other.level = "flat"
    with pytest.raises(ValueError, match="one level"):
        record_comparison(tmp_path / "x.rrd", {"teacher": traces["teacher"], "student": other},
                          terrains.levels[LEVEL], build_scene(terrains.levels[LEVEL]), "x", mesh_vertices=100)
    assert list(tmp_path.iterdir()) == []


def test_terrain_recording_labels_each_strip_and_separates_the_splits(terrains, tmp_path):  # noqa: F811
    levels = dict(terrains.levels)
    path = record_terrains(tmp_path / "terrain.rrd", {"train": levels, "eval": levels}, "terrain-test", "terrains")
    contents = recording_contents(path)
    assert contents["name"] == "terrains" and contents["views"] == ["3D", "3D", "TextDocument"]
    for split in ("train", "eval"):
        assert {f"/terrain/{split}/{name}" for name in levels} | {f"/terrain/{split}/labels"} <= set(contents["entities"])
    labels = [chunk for chunk in rrc.RrdReader(path).stream()
              if chunk.entity_path == "/terrain/eval/labels"]
    texts = labels[0].to_record_batch().column("Boxes3D:labels").to_pylist()[0]
    assert texts == [f"{k}. {name}, eval" for k, name in enumerate(levels, start=1)]


def test_two_writes_of_the_same_recording_are_the_same_bytes(recorded, terrains, tmp_path):  # noqa: F811
    """The same episode written again, in this process and in another one, gives the same bytes."""
    path, trace = recorded
    again = record_episode(tmp_path / "again.rrd", trace, terrains.levels[LEVEL], build_scene(terrains.levels[LEVEL]),
                           "teacher on steep_slopes", mesh_vertices=500)
    assert again.read_bytes() == path.read_bytes()
    script = (
        "import sys, pickle\n"
        "from pipeline.viz.episode import record_episode\n"
        "from pipeline.scene import build_scene\n"
        "trace, field, out = pickle.load(open(sys.argv[1], 'rb'))\n"
        "record_episode(out, trace, field, build_scene(field), 'teacher on steep_slopes', mesh_vertices=500)\n"
    )
    arguments = tmp_path / "arguments.pkl"
    arguments.write_bytes(pickle.dumps((trace, terrains.levels[LEVEL], tmp_path / "other.rrd")))
    subprocess.run([sys.executable, "-c", script, str(arguments)], check=True, cwd=Path(__file__).parents[1])
    assert (tmp_path / "other.rrd").read_bytes() == path.read_bytes()


def test_the_footer_checksum_is_rerun_s(recorded):
    """The footer is rewritten, so its checksum is recomputed: it must match what Rerun itself checks."""
    data = recorded[0].read_bytes()
    offset, size, crc = struct.unpack("<QQI", data[-32:-12])
    assert xxh32(data[offset:offset + size], CRC_SEED) == crc


def test_xxh32_and_lz4_match_known_values():
    assert xxh32(b"") == 0x02CC5D05 and xxh32(b"abc") == 0x32D153FF
    assert xxh32(b"Nobody inspects the spammish repetition") == 0xE2293B2F
    # literal "abc", then a match of 6 bytes at offset 3 (repeats "abc"), then literals "xyz12"
    block = bytes([0x32]) + b"abc" + bytes([3, 0]) + bytes([0x50]) + b"xyz12"
    assert lz4_block_decompress(block, 14) == b"abcabcabcxyz12"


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
