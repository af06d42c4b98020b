"""The zero-action stance: where the PD servos hold the robot when the policy commands the home pose.

A policy's action 0 means "hold the home pose"; with weak gains the legs sag under the robot's weight and
action 0 means a crouch instead. `zero_action_stance` runs the task itself (one robot on the flat level,
nominal physics, no pushes, no initial joint noise, action 0 throughout) and reports where it settles.

    python -m pipeline.env.stance [--kp 30 --kd 0.8] [--seconds 2]

prints it for the default gains, or for others.
"""

import argparse
from dataclasses import dataclass

import numpy as np

from pipeline import robot
from pipeline.env.core import LocomotionCore
from pipeline.params import Params
from pipeline.params.env import ActionParams, CurriculumParams, EnvParams, RandomizationParams
from pipeline.terrain.store import TerrainSet, generate_terrain_set

SETTLE_S = 2.0
"""Default time the robot stands before the stance is read, s."""


@dataclass(frozen=True)
class Stance:
    """Where the robot settles under action 0."""

    base_height: float
    """Base height above the terrain under it, m."""
    pitch_deg: float
    """Nose-up tilt of the base's x axis above the horizontal, degrees."""
    roll_deg: float
    """Left-side-up tilt of the base's y axis above the horizontal, degrees."""
    joint_offset: dict[str, float]
    """Each joint's angle minus its home angle, rad, by actuator name (ACTUATOR_NAMES order)."""

    def largest_joint_offset(self) -> tuple[str, float]:
        """The actuator whose joint is furthest from home, and that offset (rad)."""
        name = max(self.joint_offset, key=lambda n: abs(self.joint_offset[n]))
        return name, self.joint_offset[name]


def _standing_params(params: EnvParams, seconds: float) -> EnvParams:
    """`params` for one robot on flat ground with nominal physics, for at least `seconds`."""
    return params.model_copy(
        update={
            "num_envs": 1,
            "num_threads": 1,
            "curriculum": CurriculumParams(mode="fixed", level="flat"),
            "randomization": RandomizationParams(enabled=False, initial_joint_noise=0.0),
            "termination": params.termination.model_copy(
                update={"episode_length_s": max(params.termination.episode_length_s, 2 * seconds)}
            ),
        }
    )


def zero_action_stance(params: EnvParams, terrains: TerrainSet, seconds: float = SETTLE_S) -> Stance:
    """The stance after `seconds` of action 0 under `params`' action mode and gains (see the module doc)."""
    standing = _standing_params(params, seconds)
    core = LocomotionCore(standing, terrains, seed=0)
    core.reset()
    for _ in range(round(seconds / standing.control_dt)):
        core.step(np.zeros((1, 12)))
    m = core.measurements
    axes = m.rotation[0]  # columns: the base's x, y, z axes in the world frame
    return Stance(
        base_height=float(m.base_height[0]),
        pitch_deg=float(np.degrees(np.arcsin(axes[2, 0]))),
        roll_deg=float(np.degrees(np.arcsin(axes[2, 1]))),
        joint_offset=dict(zip(robot.ACTUATOR_NAMES, m.joint_pos[0].tolist(), strict=True)),
    )


def main(argv: list[str] | None = None) -> None:
    """Print the zero-action stance for the default environment, optionally with other PD gains."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kp", type=float, help="proportional gain, N*m/rad (default: env.action.kp)")
    parser.add_argument("--kd", type=float, help="derivative gain, N*m*s/rad (default: env.action.kd)")
    parser.add_argument("--seconds", type=float, default=SETTLE_S, help="standing time before reading, s")
    args = parser.parse_args(argv)
    defaults = Params()
    gains = {k: v for k, v in (("kp", args.kp), ("kd", args.kd)) if v is not None}
    env = defaults.env.model_copy(update={"action": ActionParams(**{**defaults.env.action.model_dump(), **gains})})
    stance = zero_action_stance(env, generate_terrain_set(defaults.terrain, "train"), args.seconds)
    print(f"kp {env.action.kp:g}, kd {env.action.kd:g}, after {args.seconds:g} s of action 0:")
    print(f"  base height {stance.base_height:.3f} m, pitch {stance.pitch_deg:+.1f} deg (nose up +), "
          f"roll {stance.roll_deg:+.1f} deg")
    for name, offset in stance.joint_offset.items():
        home = robot.HOME_JOINT_POSITIONS[robot.ACTUATOR_NAMES.index(name)]
        print(f"  {name:9s} {home + offset:+.3f} rad (home {home:+.2f}, {np.degrees(offset):+.1f} deg)")


if __name__ == "__main__":
    main()
