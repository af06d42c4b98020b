"""`quadrl falls`: the settings refuse bad values, each fall rule on constructed arrays, and a tiny run."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from pydantic import ValidationError
from typer.testing import CliRunner

from env_fixtures import env_params, terrains  # noqa: F401
from pipeline.evaluation.fall_trace import FallTrace, collect_fall_traces
from pipeline.evaluation.falls import (
    CATEGORIES, FALL_COLUMNS, FallSettings, catch_steps, categorize, classify_fall, edge_kind, event_rates, onset_index,
    pitch_roll_deg, ramp_profile_kink, slipping_steps, slope_along_heading_deg, sustained, triggers,
)
from pipeline.params.env import TerminationParams
from pipeline.runs.falls import FallsOptions
from pipeline.terrain.heightfield import Heightfield
from stages.cli import app
from tests.conftest import TINY_PARAMS, tiny_params_with_episodes

DT = 0.02
SETTINGS = FallSettings()


def _rot_y(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def _rot_x(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _ramp_field(angle_deg: float) -> Heightfield:
    """10 m x 2 m, heights rising along x at `angle_deg`."""
    x = -5.0 + np.arange(101) * 0.1
    return Heightfield(np.tile(np.tan(np.radians(angle_deg)) * x, (21, 1)), 0.1)


# --- settings -------------------------------------------------------------------------------------------------

def test_settings_refuse_bad_values_naming_the_field():
    with pytest.raises(ValidationError, match="window_s"):
        FallSettings(window_s=0.0)
    with pytest.raises(ValidationError, match="pitch_over_deg"):
        FallSettings(pitch_over_deg=95.0)
    with pytest.raises(ValidationError, match="slip_speeed"):
        FallSettings.model_validate({"slip_speeed": 0.2})
    with pytest.raises(ValidationError, match="expected a number"):
        FallSettings.model_validate({"slip_speed": True})
    assert FallSettings(window_s=0.5).window_steps(DT) == 25


def test_options_refuse_unknown_or_repeated_levels():
    with pytest.raises(ValidationError, match="stairs"):
        FallsOptions(levels=("flat", "stairs"))
    with pytest.raises(ValidationError, match="distinct"):
        FallsOptions(levels=("flat", "flat"))
    with pytest.raises(ValidationError, match="policy"):
        FallsOptions(policy="expert")
    assert FallsOptions().levels == ("steep_slopes", "hills_rough")


def test_cli_names_a_bad_level(tmp_path: Path):
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump(TINY_PARAMS))
    result = CliRunner().invoke(app, ["falls", "--params", str(params), "--levels", "steep_slopes,stairs",
                                      "--out", str(tmp_path / "out")])
    assert result.exit_code == 2 and "stairs" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


# --- angles and terrain -------------------------------------------------------------------------------------

def test_pitch_is_nose_down_positive_and_roll_right_side_down_positive():
    pitch, roll = pitch_roll_deg(np.stack([_rot_y(20.0), _rot_x(15.0)]))
    np.testing.assert_allclose(pitch, [20.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(roll, [0.0, 15.0], atol=1e-9)
    assert (_rot_y(20.0) @ [1, 0, 0])[2] < 0, "positive pitch puts the nose down"
    assert (_rot_x(15.0) @ [0, 1, 0])[2] > 0, "positive roll lifts the left side"


def test_slope_is_positive_facing_uphill_and_negative_facing_downhill():
    field = _ramp_field(10.0)
    facing_back = np.diag([-1.0, -1.0, 1.0])  # yawed by 180 deg
    slope = slope_along_heading_deg(field, np.array([[0.0, 0.0, 0.3]] * 2), np.stack([np.eye(3), facing_back]), 0.3)
    np.testing.assert_allclose(slope, [10.0, -10.0], atol=1e-6)


def test_ramp_kink_is_positive_in_a_valley_and_negative_on_a_crest():
    x = -5.0 + np.arange(101) * 0.1
    valley = Heightfield(np.tile(np.abs(x) * 0.2, (21, 1)), 0.1)  # down to x = 0, then up
    kink = ramp_profile_kink(valley, np.array([0.0, 2.0]), 0.3)
    np.testing.assert_allclose(kink, [0.4, 0.0], atol=1e-9)
    crest = Heightfield(-valley.heights, 0.1)
    assert ramp_profile_kink(crest, np.array([0.0]), 0.3)[0] == pytest.approx(-0.4)
    assert edge_kind(np.array([0.1, 0.4]), 0.25) == "valley" and edge_kind(np.array([-0.3, 0.1]), 0.25) == "crest"
    assert edge_kind(np.array([0.2, -0.2]), 0.25) == ""


# --- rules ----------------------------------------------------------------------------------------------------

def test_onset_is_where_the_tilt_stays_beyond_the_threshold():
    relative = np.array([0.0, 12.0, 3.0, 11.0, 15.0, 30.0])
    assert onset_index(relative, np.zeros(6), 10.0) == 3
    assert onset_index(np.zeros(6), np.full(6, 20.0), 10.0) == 0
    assert onset_index(np.array([0.0, 20.0, 5.0]), np.zeros(3), 10.0) == 2, "below at the fall: the fall step"


def test_a_foot_sliding_in_contact_for_two_steps_slips():
    steps = 6
    feet = np.zeros((steps, 4, 3))
    feet[:, 0, 0] = np.cumsum([0, 0, 0.01, 0.01, 0.01, 0])  # FL slides 0.5 m/s on steps 2..4
    feet[:, 1, 0] = np.cumsum([0, 0.02, 0, 0, 0, 0])  # FR moves once, fast, while in the air
    contact = np.ones((steps, 4), dtype=bool)
    contact[:2, 1] = False
    slipping = slipping_steps(feet, contact, DT, speed=0.3)
    assert slipping[:, 0].tolist() == [False, False, True, True, True, False]
    assert not slipping[:, 1:].any()
    assert sustained(slipping, 2)[:, 0].tolist() == [False, False, False, True, True, False]
    assert not sustained(slipping, 4).any()


def test_a_swinging_foot_stopped_from_the_side_is_caught_but_a_normal_touchdown_is_not():
    feet = np.zeros((4, 4, 3))
    feet[:, 0, 0] = [0.0, 0.02, 0.04, 0.04]  # FL swings forward at 1 m/s and lands on step 3
    feet[:, 1, 0] = [0.0, 0.02, 0.04, 0.04]  # FR the same, landing from above
    contact = np.zeros((4, 4), dtype=bool)
    contact[3, :2] = True
    force = np.zeros((4, 4, 3))
    force[3, 0] = [-60.0, 0.0, 30.0]  # pushed back harder than up: caught
    force[3, 1] = [-10.0, 0.0, 120.0]  # braking a little while landing
    caught = catch_steps(feet, contact, force, DT, SETTINGS)
    assert caught[:, 0].tolist() == [False, False, False, True] and not caught[:, 1:].any()
    slow = catch_steps(feet * 0.2, contact, force, DT, SETTINGS)  # 0.2 m/s < catch_speed
    assert not slow.any()


def test_categories_follow_the_documented_order():
    contact = ["contact:base"]
    assert categorize(True, True, 40.0, 40.0, contact, SETTINGS) == "stumble"
    assert categorize(False, True, 40.0, 40.0, contact, SETTINGS) == "slip"
    assert categorize(False, False, 25.0, -30.0, contact, SETTINGS) == "roll_over"
    assert categorize(False, False, 35.0, -30.0, contact, SETTINGS) == "pitch_forward"
    assert categorize(False, False, -25.0, 5.0, [], SETTINGS) == "pitch_back"
    assert categorize(False, False, 5.0, 5.0, contact, SETTINGS) == "body_contact"
    assert categorize(False, False, 5.0, 5.0, ["height"], SETTINGS) == "other"
    assert set(CATEGORIES) == {"stumble", "slip", "roll_over", "pitch_forward", "pitch_back", "body_contact", "other"}


def _fallen_trace(steps: int = 40) -> FallTrace:
    """Walking +x at 1 m/s on a 10 deg downhill (body parallel to it: pitch 10 deg nose down), then pitching nose down over the last 10 steps until the base
    touches; feet planted (no slip, no catch)."""
    x = np.arange(steps) * DT
    pitch = np.concatenate([np.full(steps - 10, 10.0), np.linspace(10.0, 46.0, 10)])  # 10: parallel to the slope
    base = np.stack([x, np.zeros(steps), 0.3 - np.tan(np.radians(10.0)) * x], axis=1)
    body = np.zeros((steps, 9), dtype=bool)
    body[-1, 0] = True
    angular = np.zeros((steps, 3))
    angular[1:, 1] = np.radians(np.diff(pitch)) / DT
    return FallTrace(
        level="steep_slopes", control_dt=DT, termination=TerminationParams(), summary={"fell": True},
        base_position=base, rotation=np.stack([_rot_y(p) for p in pitch]), angular_velocity=angular,
        base_height=np.full(steps, 0.25), body_contact=body, foot_position=np.zeros((steps, 4, 3)),
        foot_contact=np.ones((steps, 4), dtype=bool), foot_force=np.tile([0.0, 0.0, 40.0], (steps, 4, 1)),
        sim_failed=np.zeros(steps, dtype=bool),
    )


def test_a_constructed_pitch_over_downhill_is_classified_so():
    trace = _fallen_trace()
    row = classify_fall(trace, _ramp_field(-10.0), 7, SETTINGS)
    assert list(row) == list(FALL_COLUMNS)
    assert row["category"] == "pitch_forward" and row["trigger"] == "contact:base"
    assert row["direction"] == "downhill" and row["slope_deg_under_base"] == pytest.approx(-10.0, abs=1e-6)
    assert row["pitch_deg"] == pytest.approx(46.0) and row["relative_pitch_deg"] == pytest.approx(36.0, abs=1e-6)
    assert row["slipping_feet"] == "" and row["caught_feet"] == "" and row["ramp_edge"] == ""
    assert row["episode"] == 7 and row["step"] == 40 and row["time_s"] == pytest.approx(0.8)
    assert row["max_pitch_rate_deg_s"] == pytest.approx(200.0)
    # relative pitch 0, 4, 8, 12, ... over the last 10 steps: >= 10 from the 4th on, 6 steps before the fall
    assert row["onset_before_fall_s"] == pytest.approx(6 * DT)


def test_triggers_name_every_condition_and_the_touching_body():
    trace = _fallen_trace()
    trace.base_height[-1] = 0.1
    trace.rotation[-1] = _rot_x(70.0)
    trace.body_contact[-1, 3] = True
    assert triggers(trace, trace.steps - 1) == ["height", "tilt", f"contact:{trace.body_names[0]}",
                                                f"contact:{trace.body_names[3]}"]
    assert triggers(trace, 0) == []
    with pytest.raises(ValueError, match="did not fall"):
        classify_fall(FallTrace(**{**trace.__dict__, "summary": {"fell": False}}), _ramp_field(0.0), 3, SETTINGS)


def test_event_rates_skip_the_window_of_the_fall():
    trace = _fallen_trace(steps=60)  # 25-step windows: 0..24 ends before the fall window (35..59); 25..49 does not
    trace.foot_position[10:14, 2, 0] = np.arange(4) * 0.02  # RL slides at 1 m/s in the first window
    rates = event_rates([trace], SETTINGS)
    assert rates == {"windows": 1, "slip": 1.0, "catch": 0.0}


# --- a tiny run -------------------------------------------------------------------------------------------

def test_a_collapsing_robot_falls_and_its_fall_is_classified(terrains):  # noqa: F811
    params = env_params(termination={"episode_length_s": 2.0})
    traces = collect_fall_traces(lambda obs: np.full((len(obs), 12), -1.0), params, terrains, "steep_slopes", 2, 5)
    fallen = [trace for trace in traces if trace.fell]
    assert fallen, "full negative torques should collapse the robot"
    row = classify_fall(fallen[0], terrains.levels["steep_slopes"], 0, SETTINGS)
    assert row["trigger"] != "unknown" and row["category"] in CATEGORIES
    assert all(np.isfinite(row[name]) for name in ("pitch_deg", "roll_deg", "slope_deg_under_base", "x_m"))


def test_the_command_writes_one_row_per_fall_with_the_documented_columns(tiny_trained_teacher, tmp_path: Path):
    teacher, terrain = tiny_trained_teacher
    params = tiny_params_with_episodes(tmp_path, 2.0)
    out = tmp_path / "falls"
    result = CliRunner().invoke(app, ["falls", "--params", str(params), "--teacher", str(teacher), "--terrain",
                                      str(terrain), "--levels", "steep_slopes,hills_rough", "--episodes", "3",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "falls.csv", keep_default_na=False)
    assert tuple(table.columns) == FALL_COLUMNS
    assert set(table["category"]) <= set(CATEGORIES) and set(table["level"]) <= {"steep_slopes", "hills_rough"}
    summary = (out / "summary.md").read_text()
    assert "3 episodes per level" in summary and "steep_slopes 30002" in summary and "hills_rough 30003" in summary
    assert "Falls per category" in result.output
