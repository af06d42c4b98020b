"""Step-by-step traces for fall analysis: what `pipeline.evaluation.falls` needs to say why a robot fell.

`collect_fall_traces` is `run_episodes` (one episode per robot on a pinned level) with a `FallTraceRecorder`,
a step observer of the environment's core that copies, per robot and step, the base pose and angular
velocity, the base height above the terrain, which fall-detecting body touches the ground (each contact
sensor of `pipeline.scene.BODY_CONTACT_SENSORS` separately, where `Measurements.body_contact` only says
whether any does), the feet (position, contact, ground reaction force) and whether the simulation failed.
It keeps the termination limits the episode ran under, so that the trigger of a fall can be recomputed.
Like `pipeline.evaluation.trace`, later steps of a robot whose first episode ended are not kept.
"""

from dataclasses import dataclass

import numpy as np

from pipeline.env.core import LocomotionCore, StepResult
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import EpisodeRecorder, Policy, run_episodes
from pipeline.params.env import EnvParams, TerminationParams
from pipeline.scene import BODY_CONTACT_BODIES
from pipeline.terrain.store import TerrainSet

FALL_STEP_FIELDS = (
    "base_position", "rotation", "angular_velocity", "base_height", "body_contact", "foot_position", "foot_contact",
    "foot_force", "sim_failed",
)


@dataclass
class FallTrace:
    """One robot's episode; every array has the episode's T control steps as its first axis, each the state
    after that step."""

    level: str
    control_dt: float
    termination: TerminationParams
    """The fall conditions the episode ran under."""
    summary: dict
    """The environment's own episode summary (distance, fell, ...)."""
    base_position: np.ndarray  # (T, 3) world, m
    rotation: np.ndarray  # (T, 3, 3) base -> world
    angular_velocity: np.ndarray  # (T, 3) base angular velocity in the base frame, rad/s
    base_height: np.ndarray  # (T,) above the terrain under the base, m
    body_contact: np.ndarray  # (T, B) bool, one column per body of `body_names`
    foot_position: np.ndarray  # (T, 4, 3) world, m; feet FL FR RL RR
    foot_contact: np.ndarray  # (T, 4) bool
    foot_force: np.ndarray  # (T, 4, 3) ground reaction force on each foot, world frame, N
    sim_failed: np.ndarray  # (T,) bool: MuJoCo raised for this robot on this step
    body_names: tuple[str, ...] = BODY_CONTACT_BODIES

    @property
    def steps(self) -> int:
        return len(self.base_height)

    @property
    def fell(self) -> bool:
        return bool(self.summary["fell"])


class FallTraceRecorder(EpisodeRecorder):
    """`run_episodes` recorder whose results are `FallTrace`s: a step observer copies what each robot measured
    after every step, with the per-body ground contacts read from the contact sensors."""

    def __init__(self) -> None:
        self.rows: list[dict[str, np.ndarray]] = []
        self.core: LocomotionCore | None = None

    def attach(self, env: Go2VecEnv) -> None:
        """Observe every step of `env`'s core."""
        self.core = env.core
        env.core.step_observers.append(self._copy_step)

    def _copy_step(self, core: LocomotionCore, result: StepResult) -> None:
        m = core.measurements
        self.rows.append(
            {
                "base_position": m.base_pos.copy(),
                "rotation": m.rotation.copy(),
                "angular_velocity": m.base_ang_vel.copy(),
                "base_height": m.base_height.copy(),
                "body_contact": np.asarray(core.sensordata)[:, core.indices.body_contact] > 0,
                "foot_position": m.foot_pos.copy(),
                "foot_contact": m.foot_contact.copy(),
                "foot_force": m.foot_force.copy(),
                "sim_failed": np.asarray(result.sim_failed, dtype=bool).copy(),
            }
        )

    def results(self, summaries: list[dict], steps: np.ndarray) -> list[FallTrace]:
        """One `FallTrace` per robot, cut at the end of its first episode."""
        if self.core is None:
            raise RuntimeError("FallTraceRecorder.results before the recorder was attached to an environment")
        stacked = {name: np.stack([row[name] for row in self.rows]) for name in FALL_STEP_FIELDS}
        params = self.core.params
        return [
            FallTrace(level=params.curriculum.level, control_dt=params.control_dt, termination=params.termination,
                      summary=summary, **{name: stacked[name][: steps[i], i] for name in FALL_STEP_FIELDS})
            for i, summary in enumerate(summaries)
        ]


def collect_fall_traces(policy: Policy, env_params: EnvParams, terrains: TerrainSet, level: str, episodes: int,
                        seed: int) -> list[FallTrace]:
    """One full episode for each of `episodes` robots on `level`, traced for fall analysis: `run_episodes`
    with a `FallTraceRecorder`."""
    return run_episodes(policy, env_params, terrains, level, episodes, seed, FallTraceRecorder())
