"""Terrain generation: determinism, difficulty ordering, storage checks, and the robot stands on it."""

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pipeline import robot
from pipeline.params import LEVEL_NAMES, TerrainParams
from pipeline.scene import build_scene
from pipeline.runs.terrain import TerrainOutputs
from pipeline.runs.terrain import run as build_terrains
from pipeline.terrain.generate import generate_split, generate_terrains, spawn_x
from pipeline.terrain.heightfield import Heightfield, roughness, slope_angles_deg
from pipeline.terrain.store import TerrainFileError, load_terrains

DEFAULT = TerrainParams()


def test_same_seed_gives_identical_arrays_and_other_seed_differs():
    first, again, other = (generate_terrains(DEFAULT, seed) for seed in (0, 0, 1))
    for name in LEVEL_NAMES:
        assert first[name].heights.tobytes() == again[name].heights.tobytes()
        if name != "flat":
            assert not np.array_equal(first[name].heights, other[name].heights)


def test_levels_are_ordered_by_difficulty():
    levels = generate_terrains(DEFAULT, 0)
    slope = {n: float(slope_angles_deg(f.heights, f.resolution).max()) for n, f in levels.items()}
    rough = {n: roughness(f.heights, f.resolution) for n, f in levels.items()}
    assert slope["flat"] == 0.0 and rough["flat"] == 0.0
    assert slope["flat"] < slope["gentle_slopes"] < slope["steep_slopes"]
    assert slope["hills_rough"] > DEFAULT.levels.gentle_slopes.slope_deg_min
    assert rough["flat"] < rough["gentle_slopes"] < rough["steep_slopes"] < rough["hills_rough"]


@pytest.mark.parametrize("name", ["gentle_slopes", "steep_slopes"])
def test_ramp_angles_match_parameters(name):
    field = generate_terrains(DEFAULT, 0)[name]
    spec = getattr(DEFAULT.levels, name)
    # Ramps along x: the centre-line profile after smoothing out the bumps.
    profile = np.convolve(field.heights[field.heights.shape[0] // 2], np.ones(9) / 9, mode="valid")
    angles = np.degrees(np.arctan(np.abs(np.diff(profile)) / field.resolution))
    assert np.percentile(angles, 90) <= spec.slope_deg_max + 1.5
    assert np.percentile(angles, 50) >= spec.slope_deg_min - 1.5


def test_train_levels_replace_only_the_named_level_of_the_training_split():
    assert DEFAULT.training_levels() == DEFAULT.levels
    steeper = TerrainParams(train_levels={"steep_slopes": {"slope_deg_min": 9.0, "slope_deg_max": 18.0}})
    assert steeper.training_levels().steep_slopes.slope_deg_max == 18.0
    assert steeper.training_levels().steep_slopes.roughness == 0.0  # a given level replaces the whole level
    assert steeper.training_levels().hills_rough == DEFAULT.levels.hills_rough
    plain = {split: generate_split(DEFAULT, split) for split in ("train", "eval")}
    changed = {split: generate_split(steeper, split) for split in ("train", "eval")}
    for name in LEVEL_NAMES:
        assert np.array_equal(changed["eval"][name].heights, plain["eval"][name].heights)
        same = np.array_equal(changed["train"][name].heights, plain["train"][name].heights)
        assert same == (name != "steep_slopes"), name
    steepest = {split: float(slope_angles_deg(changed[split]["steep_slopes"].heights, DEFAULT.resolution).max())
                for split in changed}
    assert steepest["train"] > 16.0 > DEFAULT.levels.steep_slopes.slope_deg_max + 1.5 > steepest["eval"] - 1.0
    with pytest.raises(ValueError, match="split must be 'train' or 'eval', got 'test'"):
        generate_split(DEFAULT, "test")


def test_spawn_pad_is_flat_and_terrain_outlasts_an_episode_at_2_m_per_s():
    for field in generate_terrains(DEFAULT, 0).values():
        pad_cols = int(DEFAULT.spawn_pad / DEFAULT.resolution)
        assert np.all(field.heights[:, :pad_cols] == 0.0)
        assert field.length / 2 - spawn_x(DEFAULT) >= 2.0 * 20.0


def test_height_at_interpolates_grid_points_and_midpoints():
    heights = np.array([[0.0, 1.0, 2.0], [1.0, 2.0, 3.0]], dtype=np.float32)
    field = Heightfield(heights, resolution=1.0)  # x in [-1, 1], y in [-0.5, 0.5]
    assert field.height_at(np.array([-1.0]), np.array([-0.5]))[0] == pytest.approx(0.0)
    assert field.height_at(np.array([1.0]), np.array([0.5]))[0] == pytest.approx(3.0)
    assert field.height_at(np.array([-0.5]), np.array([0.0]))[0] == pytest.approx(1.0)


def test_heightfield_rejects_bad_arrays():
    with pytest.raises(ValueError, match="2-D grid"):
        Heightfield(np.zeros(5), 0.1)
    with pytest.raises(ValueError, match="NaN"):
        Heightfield(np.full((3, 3), np.nan), 0.1)


@pytest.fixture(scope="module")
def stored(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("terrain")
    small = TerrainParams(length=8.0, width=3.0, spawn_pad=1.5)
    build_terrains(small, TerrainOutputs(folder / "data", folder / "previews", folder / "terrain.rrd"))
    return folder


def test_round_trip_and_outputs(stored: Path):
    train, evaluation = load_terrains(stored / "data", "train"), load_terrains(stored / "data", "eval")
    assert list(train.levels) == list(LEVEL_NAMES)
    assert not np.array_equal(train.levels["hills_rough"].heights, evaluation.levels["hills_rough"].heights)
    assert sorted(p.name for p in (stored / "previews").glob("*.png")) == sorted(f"{n}.png" for n in LEVEL_NAMES)
    assert (stored / "terrain.rrd").stat().st_size > 1000
    metadata = json.loads((stored / "data" / "terrain.json").read_text())
    assert metadata["schema_version"] == 1 and metadata["seeds"] == {"train": 0, "eval": 1}


def test_corrupted_file_is_detected(stored: Path, tmp_path: Path):
    import shutil

    copy = tmp_path / "data"
    shutil.copytree(stored / "data", copy)
    path = copy / "train" / "steep_slopes.npy"
    raw = bytearray(path.read_bytes())
    raw[-1] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(TerrainFileError, match="steep_slopes.npy: contents do not match the hash"):
        load_terrains(copy)


def test_mismatched_metadata_is_detected(stored: Path, tmp_path: Path):
    import shutil

    copy = tmp_path / "data"
    shutil.copytree(stored / "data", copy)
    meta_path = copy / "terrain.json"
    metadata = json.loads(meta_path.read_text())
    metadata["schema_version"] = 99
    meta_path.write_text(json.dumps(metadata))
    with pytest.raises(TerrainFileError, match="schema_version 99"):
        load_terrains(copy)
    with pytest.raises(TerrainFileError, match="terrain metadata not found"):
        load_terrains(tmp_path / "empty")


@pytest.mark.parametrize("where", ["spawn pad", "mid-level"])
def test_robot_stands_on_every_level(where):
    params = TerrainParams()
    for name, field in generate_terrains(params, 0).items():
        model = build_scene(field)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key(robot.HOME_KEYFRAME).id)
        x = spawn_x(params) if where == "spawn pad" else 0.0
        data.qpos[0] = x
        data.qpos[2] = field.height_at(np.array([x]), np.array([0.0]))[0] + robot.HOME_BASE_HEIGHT + 0.03
        robot.set_pd_actuators(model, kp=35.0, kd=1.0)
        data.ctrl[:] = robot.HOME_JOINT_POSITIONS
        for _ in range(int(3.0 / model.opt.timestep)):
            mujoco.mj_step(model, data)
        ground = field.height_at(np.array([data.qpos[0]]), np.array([data.qpos[1]]))[0]
        assert data.qpos[2] - ground > 0.2, f"robot fell on {name}"
        up = np.zeros(9)
        mujoco.mju_quat2Mat(up, data.qpos[3:7])
        assert up[8] > 0.9, f"robot tipped over on {name}"


def test_preview_title_states_the_bumps_as_params_set_them():
    from pipeline.terrain.preview import preview_title

    levels = generate_terrains(DEFAULT, 0)
    title = preview_title("hills_rough", levels["hills_rough"], DEFAULT.levels.hills_rough)
    assert f"bumps ±{DEFAULT.levels.hills_rough.roughness * 100:.1f} cm every 0.3 m" in title  # 3.0 cm
    measured = roughness(levels["hills_rough"].heights, levels["hills_rough"].resolution) * 100
    assert f"(measured roughness {measured:.1f} cm std)" in title
    assert "bumps" not in preview_title("flat", levels["flat"], DEFAULT.levels.flat)
