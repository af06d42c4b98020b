"""Parameters of the simulated task, shared by every stage that trains or evaluates (`env` section)."""

from typing import Literal, Self

from pydantic import Field, model_validator

from pipeline.params.base import StrictModel
from pipeline.params.terrain import LEVEL_NAMES

LevelName = Literal["flat", "gentle_slopes", "steep_slopes", "hills_rough"]
assert set(LevelName.__args__) == set(LEVEL_NAMES)  # type: ignore[attr-defined]


class ActionParams(StrictModel):
    """How the policy's 12 actions in [-1, 1] become joint commands."""

    mode: Literal["pd", "torque"] = "pd"
    """`pd`: joint position targets = home pose + scale x action, tracked by PD gains (default).
    `torque`: action x each joint's torque limit, applied directly (the seed documents' setting)."""
    scale: float = Field(0.5, gt=0.0, le=2.0)
    """PD mode: joint target offset per unit action, rad. Actions are clipped to [-1, 1], so this is the
    largest offset from the home pose (0.25 rad was measured too small to lift the feet for stepping)."""
    kp: float = Field(30.0, gt=0.0)
    """PD mode: proportional gain, N*m/rad, within the field's walking gains for this robot class
    (unitree_rl_gym / legged_gym Go2: 20, MuJoCo Playground Go1: 35). Under action 0 the robot stands at
    0.219 m (0.069 m above the fall threshold), pitched 8.1 deg nose-up, rear knees 20 deg below home
    (`python -m pipeline.env.stance`). kp 50 (Unitree's stand controller, unitree_mujoco `stand_go2.py`)
    holds the pose far better (0.258 m, 1.7 deg, every joint within 9 deg of home), but with the seed's
    reward, whose torque penalty grows with kp^2, a teacher trained at kp 50 / kd 1.0 learned to fall: after
    1.5 M steps every episode still ended in a fall, 6.9 control steps in (the standing torque cost more per
    step than the alive bonus paid)."""
    kd: float = Field(0.8, gt=0.0)
    """PD mode: derivative gain, N*m*s/rad (kd / kp about 0.027 s; the field's walking gains use 0.5 at kp
    20-35); the joints' own damping (2 N*m*s/rad, assets/go2.xml) adds to it."""


class NoiseParams(StrictModel):
    """Gaussian noise on the proprioceptive observation (what a real Go2's sensors add); std devs."""

    joint_pos: float = Field(0.01, ge=0.0)
    """Joint encoder position noise, rad."""
    joint_vel: float = Field(0.3, ge=0.0)
    """Joint velocity noise, rad/s."""
    gyro: float = Field(0.1, ge=0.0)
    """IMU angular velocity noise, rad/s."""
    gravity: float = Field(0.03, ge=0.0)
    """IMU projected gravity noise, unit vector components."""


class ObservationParams(StrictModel):
    """Which groups the policy sees and how noisy the proprioceptive sensors are."""

    groups: tuple[Literal["proprio", "command", "privileged"], ...] = ("proprio", "command", "privileged")
    """Observation groups concatenated into the policy input, in this order (teacher: all three; the student
    reads `proprio` and `command`, so both must be present)."""
    imu_in_proprio: bool = True
    """Include the IMU (projected gravity and gyro; no absolute yaw, which a real IMU cannot hold without
    drift) in `proprio`; False is the seed's strict encoder-only setting."""
    terrain_reach: float = Field(0.8, gt=-0.2, le=3.0)
    """Forward reach of the privileged terrain grid under the base (6 rows from x = -0.2 m to this, heading
    frame), m. The foot rings already see 0.1 m around each foot; a long reach lets the teacher prepare for
    terrain that a blind student cannot sense yet."""
    noise: NoiseParams = NoiseParams()
    """Sensor noise on `proprio` (the privileged group is always exact)."""

    @model_validator(mode="after")
    def _groups_are_distinct(self) -> Self:
        if not self.groups or len(set(self.groups)) != len(self.groups):
            raise ValueError(f"groups must be a non-empty list without repeats, got {list(self.groups)}")
        return self


class CommandParams(StrictModel):
    """The yaw-rate command that keeps the robot on course: legged_gym's heading command,
    yaw_rate_cmd = clip(heading_gain x wrap_to_pi(target - yaw), -max_yaw_rate, max_yaw_rate), with the target
    heading 0 (walk along +x), turned back towards the course's centre line by `course_gain` x the sideways
    offset. The policies read it in the `command` group; on a real Go2 the operator's joystick gives it."""

    heading_gain: float = Field(0.5, ge=0.0)
    """k: yaw-rate command per heading error, (rad/s) per rad = 1/s (legged_gym: 0.5)."""
    max_yaw_rate: float = Field(1.0, gt=0.0)
    """Clip of the yaw-rate command, rad/s (legged_gym's ang_vel_yaw range: 1)."""
    course_gain: float = Field(0.0, ge=0.0)
    """Target heading per metre of sideways offset y from the centre line, rad/m: target = -clip(course_gain x
    y, +-max_course_angle). 0 (default): the plain legged_gym heading command, target 0, so the command and the
    `heading` reward term (which pulls the yaw to 0) agree; a small gain (e.g. 0.2) steers drifting robots
    back to the centre line at the cost of that agreement."""
    max_course_angle: float = Field(0.3, ge=0.0, le=1.5)
    """Largest target heading away from +x that `course_gain` may ask for, rad."""


REWARD_TERM_NAMES = (
    "forward_velocity", "body_motion", "joint_velocity", "joint_torque", "velocity_tracking", "posture", "height",
    "joint_deviation", "control", "smoothness", "lateral", "alive", "leg_spread", "step_length", "foot_clearance",
    "feet_air_time", "long_swing", "action_rate", "yaw_rate", "heading", "lateral_velocity", "orientation",
)
"""Every reward term `env.reward.weights` may name, in registry order. The functions are in
`pipeline/env/rewards.py`, which checks at import that it defines exactly these."""

REWARD_SETS: dict[str, dict[str, float]] = {
    # J = 0.4 r_v - 0.3 r_b - 3e-5 r_jv - 4e-5 r_T (the signs are the terms' kinds, see pipeline/env/rewards.py)
    "seed000": {"forward_velocity": 0.4, "body_motion": 0.3, "joint_velocity": 3e-5, "joint_torque": 4e-5},
    # QuadMove report, section 7.3
    "quadmove": {
        "velocity_tracking": 0.32,
        "posture": 0.32,
        "height": 0.10,
        "joint_deviation": 0.02,
        "control": 0.017,
        "smoothness": 0.01,
        "lateral": 0.02,
        "alive": 0.05,
        "leg_spread": 0.12,
        "step_length": 0.02,
    },
}
"""Default weights of each reward set; every other registered term has weight 0 unless set."""


def check_reward_weights(weights: dict[str, float]) -> dict[str, float]:
    """`weights` if every name is a registered term and every weight is >= 0; else a ValueError naming the
    offending terms (shared by `env.reward.weights` and `student.finetune.reward_weights`)."""
    unknown = sorted(set(weights) - set(REWARD_TERM_NAMES))
    if unknown:
        raise ValueError(f"unknown reward term(s) {unknown} in weights; known terms: {sorted(REWARD_TERM_NAMES)}")
    negative = {name: value for name, value in weights.items() if value < 0}
    if negative:
        raise ValueError(f"weights must be >= 0 (a term's sign is part of its definition), got {negative}")
    return weights


class RewardParams(StrictModel):
    """Reward = sum over named terms of weight x term; rewards add, penalties subtract."""

    set: Literal["seed000", "quadmove"] = "seed000"
    """`seed000`: the seed document's J = 0.4 r_v - 0.3 r_b - 3e-5 r_jv - 4e-5 r_T.
    `quadmove`: the ten-term reward of the QuadMove report."""
    weights: dict[str, float] = {}
    """Overrides of the set's weights, by term name (see `pipeline/env/rewards.py`). Weights are >= 0; each
    term's sign (reward or penalty) is part of its definition. Extra terms (e.g. `foot_clearance`) are 0."""
    max_forward_velocity: float = Field(2.0, gt=0.0)
    """seed000: r_v = min(v_x, this), m/s."""
    target_velocity: float = Field(1.0, gt=0.0)
    """quadmove: forward velocity the velocity term peaks at, m/s."""
    target_height: float = Field(0.30, gt=0.0)
    """quadmove: base height above the terrain the height term peaks at, m."""
    foot_clearance_height: float = Field(0.08, gt=0.0)
    """foot_clearance term: swing height below which a moving foot is penalized, m."""
    air_time_target: float = Field(0.25, gt=0.0)
    """feet_air_time term: swing duration that earns nothing; longer swings earn, shorter ones cost, s."""
    air_time_max: float = Field(0.5, gt=0.0)
    """feet_air_time credits swings up to this long; long_swing penalizes feet in the air longer, s."""

    @model_validator(mode="after")
    def _weights_are_known_and_nonnegative(self) -> Self:
        check_reward_weights(self.weights)
        if not any(weight > 0 for weight in self.resolved_weights().values()):
            raise ValueError(f"every reward term has weight 0 (set {self.set!r} with weights {dict(self.weights)}): "
                             "the robot would learn nothing")
        return self

    def resolved_weights(self) -> dict[str, float]:
        """Weight of every registered term: the set's defaults, then the overrides, then 0."""
        weights = {name: 0.0 for name in REWARD_TERM_NAMES}
        weights.update(REWARD_SETS[self.set])
        weights.update(self.weights)
        return weights


class TerminationParams(StrictModel):
    """When an episode ends in a fall, and how long it may last."""

    episode_length_s: float = Field(20.0, gt=0.0)
    """Truncation time, s."""
    min_base_height: float = Field(0.15, gt=0.0)
    """Fall if the base is lower than this above the terrain under it, m."""
    max_tilt_deg: float = Field(60.0, gt=0.0, le=180.0)
    """Fall if the base's up axis tilts more than this from vertical, degrees."""
    body_contact: bool = True
    """Fall if the base, a hip or a thigh touches the ground."""


class CurriculumParams(StrictModel):
    """Which terrain level each robot walks on."""

    mode: Literal["adaptive", "fixed", "staged"] = "adaptive"
    """`adaptive`: promote/demote per robot by distance walked; `fixed`: every robot on `level`;
    `staged`: the seed's schedule, level k after `stage_steps[k-1]` environment steps."""
    level: LevelName = "flat"
    """Level of `fixed` mode (evaluation pins levels this way)."""
    initial_level: LevelName = "flat"
    """Highest level robots start on in `adaptive` mode (each starts uniformly at or below it)."""
    promote_distance: float = Field(12.0, gt=0.0)
    """Adaptive: move up a level after an episode that walked at least this far forward without falling, m."""
    demote_distance: float = Field(3.0, ge=0.0)
    """Adaptive: move down a level after an episode that walked less than this, m."""
    stage_steps: tuple[int, int, int] = (500_000, 1_000_000, 1_500_000)
    """Staged: total environment steps (all robots) at which levels 2, 3 and 4 begin."""

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.demote_distance >= self.promote_distance:
            raise ValueError(
                f"demote_distance ({self.demote_distance}) must be < promote_distance ({self.promote_distance})"
            )
        if list(self.stage_steps) != sorted(self.stage_steps):
            raise ValueError(f"stage_steps must be increasing, got {list(self.stage_steps)}")
        return self


RANDOMIZATION_BOUNDS = {"friction": (0.0, 3.0, False), "added_base_mass": (-3.0, 10.0, True),
                        "motor_strength": (0.0, 2.0, False)}
"""Physically sensible limits of each randomized range: (lowest, highest, whether lowest itself is allowed)."""


class RandomizationParams(StrictModel):
    """Domain randomization, drawn per robot at every reset. Set `enabled: false` for the exact model."""

    enabled: bool = True
    """Master switch; false = nominal physics and no pushes (initial joint noise still applies)."""
    friction: tuple[float, float] = (0.6, 1.2)
    """Ground sliding friction range (each end in (0, 3])."""
    added_base_mass: tuple[float, float] = (-0.5, 1.5)
    """Mass added to the base, kg (each end in [-3, 10]: the base weighs about 6.9 kg and carries up to about
    10 kg)."""
    motor_strength: tuple[float, float] = (0.9, 1.1)
    """Factor on every actuator's gains (hence its torque), each end in (0, 2]. Below 1 it scales the torque
    limit too; above 1 the limit stays at the Go2's hardware values (23.7 / 45.43 N*m)."""
    push_interval_s: float = Field(8.0, gt=0.0)
    """Seconds between pushes."""
    push_velocity: float = Field(0.4, ge=0.0, le=3.0)
    """Largest horizontal velocity change of a push, m/s (0 disables pushes)."""
    initial_joint_noise: float = Field(0.1, ge=0.0)
    """Uniform noise on the initial joint angles around the home pose, rad."""

    @model_validator(mode="after")
    def _ranges(self) -> Self:
        for name, (lowest, highest, closed_low) in RANDOMIZATION_BOUNDS.items():
            low, high = getattr(self, name)
            if low > high:
                raise ValueError(f"{name} range must be (low, high) with low <= high, got ({low}, {high})")
            if low < lowest or (low == lowest and not closed_low) or high > highest:
                bracket = "[" if closed_low else "("
                raise ValueError(f"{name} must lie in {bracket}{lowest:g}, {highest:g}], got ({low:g}, {high:g})")
        return self


MIN_EPISODE_STEPS = 2
"""The shortest episode, in control steps: below it an episode ends before the first action has an effect."""


class EnvParams(StrictModel):
    """The batched Go2 terrain task."""

    num_envs: int = Field(64, ge=1, le=4096)
    """Robots simulated together."""
    num_threads: int = Field(2, ge=1, le=64)
    """Threads that step the MuJoCo simulations (results do not depend on it)."""
    control_dt: float = Field(0.02, gt=0.0, le=0.1)
    """Policy period, s (50 Hz; at most 0.1 s)."""
    physics_dt: float = Field(0.005, ge=0.001, le=0.01)
    """MuJoCo time step, s; must divide control_dt."""
    action: ActionParams = ActionParams()
    """Action mode and gains."""
    observation: ObservationParams = ObservationParams()
    """Observation groups and sensor noise."""
    command: CommandParams = CommandParams()
    """The yaw-rate (heading) command both policies follow."""
    reward: RewardParams = RewardParams()
    """Reward set, weights and targets."""
    termination: TerminationParams = TerminationParams()
    """Falls and episode length."""
    curriculum: CurriculumParams = CurriculumParams()
    """Terrain level assignment."""
    randomization: RandomizationParams = RandomizationParams()
    """Domain randomization."""

    @model_validator(mode="after")
    def _steps_divide(self) -> Self:
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"physics_dt ({self.physics_dt}) must divide control_dt ({self.control_dt})")
        if self.episode_steps < MIN_EPISODE_STEPS:
            raise ValueError(
                f"termination.episode_length_s ({self.termination.episode_length_s} s) must last at least "
                f"{MIN_EPISODE_STEPS} control steps of control_dt ({self.control_dt} s)"
            )
        return self

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return round(self.control_dt / self.physics_dt)

    @property
    def episode_steps(self) -> int:
        """Control steps in a full-length episode."""
        return round(self.termination.episode_length_s / self.control_dt)
