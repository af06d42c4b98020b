"""Why a robot fell: the trigger, the motion before it, and a category, from a `FallTrace`.

Every threshold is a field of `FallSettings`; the rules below name them. Step `T` is the last step of a fallen
episode (the state that ended it); the *window* is the `window_s` before it, steps `T - W + 1 .. T` with
`W = round(window_s / control_dt)` (clipped to the episode).

Angles (from the base rotation R, base -> world; x forward, y left, z up):
- pitch = asin(-R[2, 0]), positive nose down; roll = atan2(R[2, 1], R[2, 2]), positive right side down;
  pitch rate = the base-frame angular velocity about y, positive nose down (deg/s).
- slope under the base = atan of the terrain height gradient along the base's heading (the horizontal part of
  its x axis, which is +x, the walking direction, within a few degrees), by a central difference of the
  heightfield over +-`slope_span_m` around the base; positive: the ground rises ahead (uphill).
  direction: `uphill` if slope >= `level_slope_deg`, `downhill` if <= -`level_slope_deg`, else `level`.
- relative pitch = pitch + slope: the pitch with respect to the ground under the robot (0 when the body
  lies parallel to the slope, e.g. nose 10 deg up on a 10 deg uphill).

Trigger: which of the environment's fall conditions (`pipeline.env.core.LocomotionCore._fell`) hold at T,
joined by `+`: `height` (base height above the terrain < `termination.min_base_height`), `tilt` (the base z
axis more than `termination.max_tilt_deg` from vertical), `contact:<body>` for each fall-detecting body
touching the terrain (base, hips, thighs; only with `termination.body_contact`), `sim_failed`.

Onset (when the robot started to go over): the first step of the window from which on max(|relative pitch|,
|roll|) stays >= `onset_deg` up to T; T itself if it is below at T. The foot events below count only from the
start of the window to the onset, so that feet sliding or striking while the robot is already going over
are not taken for the cause.

Foot events (feet FL FR RL RR, horizontal = world x, y; speeds from foot positions of consecutive steps):
- slip: a foot in contact on a step and on the step before, moving horizontally at >= `slip_speed` between
  them, on at least `slip_min_steps` consecutive steps, the last of them between window start and onset.
- catch (stumble): a foot that touches down (in contact, not on the step before) after moving horizontally
  at >= `catch_speed` over the step before, with a ground reaction force whose horizontal part against that
  motion is >= `catch_force_ratio` x its vertical part and >= `catch_min_force_n`: the ground stopped the
  swinging foot sideways, not from below.
- ramp edge: ramps are constant across y, so the cross-track mean of the heightfield (mean over y) is the
  ramp profile with the bumps averaged out. Its kink at x = slope over [x, x + `edge_span_m`] minus slope
  over [x - `edge_span_m`, x] (tan units): > 0 in a valley (foot of an upslope), < 0 on a crest. A kink
  >= `edge_kink` in size under the base or a foot at the onset step marks the fall `valley` or `crest`.
  Rolling hills curve the profile too, but less than the threshold on the default levels (checked by
  `max_kink`, see the experiment's README).

Category, the first rule that holds:
1. `stumble`: a catch between window start and onset;
2. `slip`: a slip between window start and onset;
3. `roll_over`: |roll| at T >= `roll_over_deg` and >= |relative pitch| at T;
4. `pitch_forward`: relative pitch at T >= `pitch_over_deg` (nose down, over the front legs);
5. `pitch_back`: relative pitch at T <= -`pitch_over_deg`;
6. `body_contact`: the trigger includes a body contact (the robot went down without tipping that far);
7. `other`.
Causes (1, 2) come before the motion they lead to (3-5): every feature stays in the table, so a slip that
ended in a pitch-over is still visible as both.
"""

import numpy as np
from pydantic import Field

from pipeline import robot
from pipeline.evaluation.fall_trace import FallTrace
from pipeline.params.base import StrictModel
from pipeline.terrain.heightfield import Heightfield

CATEGORIES = ("stumble", "slip", "roll_over", "pitch_forward", "pitch_back", "body_contact", "other")
"""In the order the rules are tried."""
FALL_COLUMNS = (
    "level", "episode", "step", "time_s", "trigger", "category", "pitch_deg", "roll_deg", "relative_pitch_deg",
    "pitch_rate_deg_s", "max_pitch_rate_deg_s", "min_pitch_rate_deg_s", "slope_deg_under_base", "direction",
    "slipping_feet", "caught_feet", "ramp_edge", "onset_before_fall_s", "base_height_m", "x_m", "forward_speed_m_s",
)
"""The columns of falls.csv: angles in degrees at the fall step T (rates in deg/s; max/min over the window),
`onset_before_fall_s` = T's time minus the onset's, `forward_speed_m_s` = the base's mean speed along +x over
the window, `base_height_m` above the terrain at T, `x_m` the base's x at T."""


class FallSettings(StrictModel):
    """Thresholds of the fall rules (`pipeline.evaluation.falls`), with their units."""

    window_s: float = Field(0.5, gt=0.0)
    """Length of the motion window before the fall, s."""
    onset_deg: float = Field(10.0, gt=0.0, lt=90.0)
    """Relative pitch or roll, deg, beyond which the robot is going over (the onset)."""
    slope_span_m: float = Field(0.3, gt=0.0)
    """Half-span of the terrain slope's central difference under the base, m."""
    level_slope_deg: float = Field(3.0, ge=0.0, lt=90.0)
    """Terrain slopes smaller than this (deg) count as level ground."""
    slip_speed: float = Field(0.3, gt=0.0)
    """Horizontal speed of a foot in contact at which it slips, m/s."""
    slip_min_steps: int = Field(2, ge=1)
    """Consecutive control steps of slipping that count as a slip."""
    catch_speed: float = Field(0.5, gt=0.0)
    """Horizontal speed of a swinging foot just before touchdown for a catch, m/s."""
    catch_force_ratio: float = Field(1.0, gt=0.0)
    """Horizontal ground force against the foot's motion / vertical ground force, at touchdown, for a catch."""
    catch_min_force_n: float = Field(20.0, ge=0.0)
    """Smallest horizontal ground force against the foot's motion for a catch, N."""
    edge_span_m: float = Field(0.3, gt=0.0)
    """Span on each side of the point over which the ramp profile's kink is measured, m."""
    edge_kink: float = Field(0.25, gt=0.0)
    """Change of the ramp profile's slope (tan units) that marks a ramp edge (two 9 deg ramps meet at 0.32)."""
    pitch_over_deg: float = Field(20.0, gt=0.0, lt=90.0)
    """Relative pitch at the fall beyond which the fall is a pitch-over (forward or back), deg."""
    roll_over_deg: float = Field(20.0, gt=0.0, lt=90.0)
    """Roll at the fall beyond which the fall is a roll-over, deg."""

    def window_steps(self, control_dt: float) -> int:
        """W: the window in control steps (at least 1)."""
        return max(1, round(self.window_s / control_dt))


# --- angles and terrain -----------------------------------------------------------------------------------

def pitch_roll_deg(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pitch (nose down positive) and roll (right side down positive) of (..., 3, 3) base rotations, deg."""
    pitch = np.degrees(np.arcsin(np.clip(-rotation[..., 2, 0], -1.0, 1.0)))
    roll = np.degrees(np.arctan2(rotation[..., 2, 1], rotation[..., 2, 2]))
    return pitch, roll


def slope_along_heading_deg(field: Heightfield, position: np.ndarray, rotation: np.ndarray, span: float) -> np.ndarray:
    """Terrain slope under (..., 3) positions along the heading of (..., 3, 3) rotations, deg, uphill
    positive: central difference over +-`span` m."""
    heading = rotation[..., :2, 0]
    heading = heading / np.linalg.norm(heading, axis=-1, keepdims=True).clip(1e-9)
    ahead = position[..., :2] + span * heading
    behind = position[..., :2] - span * heading
    rise = field.height_at(ahead[..., 0], ahead[..., 1]) - field.height_at(behind[..., 0], behind[..., 1])
    return np.degrees(np.arctan(rise / (2 * span)))


def ramp_profile_kink(field: Heightfield, x: np.ndarray, span: float) -> np.ndarray:
    """Kink of the cross-track mean profile of `field` at x (tan units): slope over [x, x + span] minus slope
    over [x - span, x]; > 0 in a valley, < 0 on a crest."""
    columns = -field.length / 2 + np.arange(field.heights.shape[1]) * field.resolution
    profile = field.heights.astype(np.float64).mean(axis=0)
    at = np.interp(x, columns, profile)
    return (np.interp(x + span, columns, profile) - 2 * at + np.interp(x - span, columns, profile)) / span


def max_kink(field: Heightfield, span: float) -> float:
    """Largest |kink| of `field`'s cross-track profile anywhere on it (tan units): how much a level's ramps
    (or hills) bend the ground, to set `FallSettings.edge_kink` against."""
    columns = -field.length / 2 + np.arange(field.heights.shape[1]) * field.resolution
    return float(np.max(np.abs(ramp_profile_kink(field, columns, span))))


# --- rules on arrays ---------------------------------------------------------------------------------------

def triggers(trace: FallTrace, step: int) -> list[str]:
    """The fall conditions that hold at `step` (see the module docstring)."""
    limits = trace.termination
    fired = []
    if trace.base_height[step] < limits.min_base_height:
        fired.append("height")
    if trace.rotation[step, 2, 2] < np.cos(np.radians(limits.max_tilt_deg)):
        fired.append("tilt")
    if limits.body_contact:
        fired += [f"contact:{name}" for name, touching in zip(trace.body_names, trace.body_contact[step], strict=True)
                  if touching]
    if trace.sim_failed[step]:
        fired.append("sim_failed")
    return fired


def onset_index(relative_pitch_deg: np.ndarray, roll_deg: np.ndarray, threshold_deg: float) -> int:
    """Index into the window's (W,) arrays of the onset: the first from which max(|relative pitch|, |roll|)
    stays >= `threshold_deg` to the end; the last index if it is below there."""
    over = np.maximum(np.abs(relative_pitch_deg), np.abs(roll_deg)) >= threshold_deg
    if not over[-1]:
        return len(over) - 1
    below = np.flatnonzero(~over)
    return int(below[-1] + 1) if below.size else 0


def slipping_steps(foot_position: np.ndarray, foot_contact: np.ndarray, control_dt: float,
                   speed: float) -> np.ndarray:
    """(T, 4) bool: the foot is in contact on this step and the one before and moved horizontally at >= `speed`
    between them (the first step is never slipping)."""
    moved = np.linalg.norm(np.diff(foot_position[:, :, :2], axis=0), axis=2) / control_dt
    slipping = (moved >= speed) & foot_contact[1:] & foot_contact[:-1]
    return np.concatenate([np.zeros((1, foot_contact.shape[1]), dtype=bool), slipping])


def sustained(steps: np.ndarray, minimum: int) -> np.ndarray:
    """(T, F) bool: the step ends a run of at least `minimum` consecutive True steps of `steps` (T, F)."""
    run = np.zeros(steps.shape[1], dtype=np.int64)
    out = np.zeros_like(steps, dtype=bool)
    for t in range(len(steps)):
        run = np.where(steps[t], run + 1, 0)
        out[t] = run >= minimum
    return out


def catch_steps(foot_position: np.ndarray, foot_contact: np.ndarray, foot_force: np.ndarray, control_dt: float,
                settings: FallSettings) -> np.ndarray:
    """(T, 4) bool: the foot touches down on this step and the ground caught it (see the module docstring);
    the first two steps are never catches (the speed before touchdown needs two positions)."""
    caught = np.zeros(foot_contact.shape, dtype=bool)
    if len(foot_contact) < 3:
        return caught
    velocity = (foot_position[1:-1, :, :2] - foot_position[:-2, :, :2]) / control_dt  # over the step before
    speed = np.linalg.norm(velocity, axis=2)
    direction = velocity / speed[..., None].clip(1e-9)
    force = foot_force[2:]
    against = -np.sum(force[..., :2] * direction, axis=2)
    touchdown = foot_contact[2:] & ~foot_contact[1:-1]
    caught[2:] = (touchdown & (speed >= settings.catch_speed) & (against >= settings.catch_min_force_n)
                  & (against >= settings.catch_force_ratio * np.maximum(force[..., 2], 0.0)))
    return caught


def edge_kind(kinks: np.ndarray, threshold: float) -> str:
    """`valley`, `crest` or `` for the kinks under the base and feet: the largest in size, if >= threshold."""
    strongest = kinks.flat[np.argmax(np.abs(kinks))]
    if abs(strongest) < threshold:
        return ""
    return "valley" if strongest > 0 else "crest"


def categorize(caught: bool, slipped: bool, pitch_rel_deg: float, roll_deg: float, fired: list[str],
               settings: FallSettings) -> str:
    """The fall's category: the first rule of the module docstring that holds."""
    if caught:
        return "stumble"
    if slipped:
        return "slip"
    if abs(roll_deg) >= settings.roll_over_deg and abs(roll_deg) >= abs(pitch_rel_deg):
        return "roll_over"
    if pitch_rel_deg >= settings.pitch_over_deg:
        return "pitch_forward"
    if pitch_rel_deg <= -settings.pitch_over_deg:
        return "pitch_back"
    if any(name.startswith("contact:") for name in fired):
        return "body_contact"
    return "other"


def _feet(mask: np.ndarray) -> str:
    """`FL+RR` for a (4,) mask over the feet."""
    return "+".join(leg for leg, on in zip(robot.LEGS, mask, strict=True) if on)


def classify_fall(trace: FallTrace, field: Heightfield, episode: int, settings: FallSettings) -> dict:
    """The falls.csv row (`FALL_COLUMNS`) of a fallen episode on `field`, its level's heightfield."""
    if not trace.fell:
        raise ValueError(f"episode {episode} on {trace.level} did not fall: there is nothing to classify")
    last = trace.steps - 1
    start = max(0, last - settings.window_steps(trace.control_dt) + 1)
    window = slice(start, last + 1)
    pitch, roll = pitch_roll_deg(trace.rotation[window])
    slope = slope_along_heading_deg(field, trace.base_position[window], trace.rotation[window], settings.slope_span_m)
    relative = pitch + slope
    onset = start + onset_index(relative, roll, settings.onset_deg)
    cause = slice(start, onset + 1)
    slips = sustained(slipping_steps(trace.foot_position, trace.foot_contact, trace.control_dt, settings.slip_speed),
                      settings.slip_min_steps)[cause].any(axis=0)
    catches = catch_steps(trace.foot_position, trace.foot_contact, trace.foot_force, trace.control_dt,
                          settings)[cause].any(axis=0)
    points_x = np.concatenate([trace.base_position[onset, :1], trace.foot_position[onset, :, 0]])
    fired = triggers(trace, last)
    pitch_rate = np.degrees(trace.angular_velocity[window, 1])
    elapsed = (last - start) * trace.control_dt
    travelled = trace.base_position[last, 0] - trace.base_position[start, 0]
    slope_now = float(slope[-1])
    return {
        "level": trace.level, "episode": episode, "step": last + 1, "time_s": round((last + 1) * trace.control_dt, 4),
        "trigger": "+".join(fired) or "unknown",
        "category": categorize(bool(catches.any()), bool(slips.any()), float(relative[-1]), float(roll[-1]), fired,
                               settings),
        "pitch_deg": float(pitch[-1]), "roll_deg": float(roll[-1]), "relative_pitch_deg": float(relative[-1]),
        "pitch_rate_deg_s": float(pitch_rate[-1]), "max_pitch_rate_deg_s": float(pitch_rate.max()),
        "min_pitch_rate_deg_s": float(pitch_rate.min()), "slope_deg_under_base": slope_now,
        "direction": ("uphill" if slope_now >= settings.level_slope_deg
                      else "downhill" if slope_now <= -settings.level_slope_deg else "level"),
        "slipping_feet": _feet(slips), "caught_feet": _feet(catches),
        "ramp_edge": edge_kind(ramp_profile_kink(field, points_x, settings.edge_span_m), settings.edge_kink),
        "onset_before_fall_s": round((last - onset) * trace.control_dt, 4),
        "base_height_m": float(trace.base_height[last]), "x_m": float(trace.base_position[last, 0]),
        "forward_speed_m_s": float(travelled / elapsed) if elapsed > 0 else 0.0,
    }


def event_rates(traces: list[FallTrace], settings: FallSettings) -> dict[str, float | int]:
    """How often the foot-event rules fire where no fall follows: each episode cut into windows of
    `window_s` from its start, those that end before a fall's own window begins (a partial last one left
    out); the fraction of those windows with a slip and with a catch. A cause is only telling if it is much rarer here than before falls."""
    windows = slipped = caught = 0
    for trace in traces:
        width = settings.window_steps(trace.control_dt)
        slips = sustained(slipping_steps(trace.foot_position, trace.foot_contact, trace.control_dt, settings.slip_speed),
                          settings.slip_min_steps)
        catches = catch_steps(trace.foot_position, trace.foot_contact, trace.foot_force, trace.control_dt, settings)
        for k in range((trace.steps - (width if trace.fell else 0)) // width):
            part = slice(k * width, (k + 1) * width)
            windows += 1
            slipped += bool(slips[part].any())
            caught += bool(catches[part].any())
    return {"windows": windows, "slip": slipped / windows if windows else 0.0,
            "catch": caught / windows if windows else 0.0}
