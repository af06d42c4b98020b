"""Step-by-step traces of evaluation episodes: what each robot did at every control step.

`collect_traces` is `run_episodes` (exactly one episode per robot on a pinned level) with a `TraceRecorder`,
which keeps, per robot and step, the quantities the metrics and the Rerun recordings need. Robots that
finish early keep walking (auto-reset) but their later steps are not kept.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline import robot
from pipeline.env.core import LocomotionCore, StepResult
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import EpisodeRecorder, Policy, run_episodes
from pipeline.params.env import EnvParams
from pipeline.terrain.store import TerrainSet

ValueFunction = Callable[[np.ndarray], np.ndarray]
"""(N, D) raw observations -> (N,) value estimates."""

PER_STEP_FIELDS = (
    "reward", "terms", "forward_velocity", "joint_torque", "joint_velocity", "joint_position", "foot_position",
    "foot_force", "foot_contact", "qpos", "added_mass",
)


@dataclass
class EpisodeTrace:
    """One robot's episode; every array has the episode's T control steps as its first axis."""

    level: str
    control_dt: float
    term_names: list[str]
    summary: dict
    """The environment's own episode summary (distance, fell, ...)."""
    reward: np.ndarray  # (T,) total reward
    terms: np.ndarray  # (T, K) weighted reward terms, in `term_names` order
    forward_velocity: np.ndarray  # (T,) base velocity along its own x axis, m/s
    joint_torque: np.ndarray  # (T, 12) N*m
    joint_velocity: np.ndarray  # (T, 12) rad/s
    joint_position: np.ndarray  # (T, 12) absolute joint angles, rad
    foot_position: np.ndarray  # (T, 4, 3) world, m
    foot_force: np.ndarray  # (T, 4, 3) ground reaction force on each foot, world frame, N
    foot_contact: np.ndarray  # (T, 4) bool
    qpos: np.ndarray  # (T, nq) generalized positions after each step (replayed for recordings)
    added_mass: np.ndarray  # (T,) mass added to the base by domain randomization this episode, kg
    value: np.ndarray | None = None  # (T,) the critic's estimate of the state each action was taken in
    bootstrap_value: float = 0.0
    """Critic estimate of the state the episode was cut off in (0 after a fall)."""

    @property
    def steps(self) -> int:
        return len(self.reward)

    @property
    def fell(self) -> bool:
        return bool(self.summary["fell"])

    @property
    def sim_time(self) -> np.ndarray:
        """(T,) time at the end of each control step, s."""
        return (np.arange(self.steps) + 1) * self.control_dt


class TraceRecorder(EpisodeRecorder):
    """`run_episodes` recorder that keeps every step: a step observer of the environment's core copies what
    each robot measured after the step, and with a `value_function` the critic's estimate of every state
    acted in and of the state a time limit cut an episode off in. Its results are `EpisodeTrace`s."""

    def __init__(self, value_function: ValueFunction | None = None) -> None:
        self.value_function = value_function
        self.rows: list[dict[str, np.ndarray]] = []
        self.values: list[np.ndarray] = []
        self.bootstrap: dict[int, float] = {}
        self.core: LocomotionCore | None = None

    def attach(self, env: Go2VecEnv) -> None:
        self.core = env.core
        env.core.step_observers.append(self._copy_step)

    def _copy_step(self, core: LocomotionCore, result: StepResult) -> None:
        m = core.measurements
        self.rows.append(
            {
                "reward": result.reward.copy(),
                "terms": np.stack([result.terms[name] for name in core.reward_function.term_names], axis=1),
                "forward_velocity": m.base_lin_vel[:, 0].copy(),
                "joint_torque": m.joint_torque.copy(),
                "joint_velocity": m.joint_vel.copy(),
                "joint_position": m.joint_pos + robot.HOME_JOINT_POSITIONS,
                "foot_position": m.foot_pos.copy(),
                "foot_force": m.foot_force.copy(),
                "foot_contact": m.foot_contact.copy(),
                "qpos": np.array(core.qpos, copy=True),
                "added_mass": core.physics.added_base_mass.copy(),
            }
        )

    def before_step(self, obs: np.ndarray) -> None:
        if self.value_function is not None:
            self.values.append(np.asarray(self.value_function(obs), dtype=np.float64))

    def episode_ended(self, index: int, info: dict) -> None:
        if self.value_function is not None and info.get("TimeLimit.truncated", False):
            self.bootstrap[index] = float(self.value_function(info["terminal_observation"][None])[0])

    def results(self, summaries: list[dict], steps: np.ndarray) -> list[EpisodeTrace]:
        """One `EpisodeTrace` per robot, cut at the end of its episode."""
        if self.core is None:
            raise RuntimeError("TraceRecorder.results before the recorder was attached to an environment")
        stacked = {name: np.stack([row[name] for row in self.rows]) for name in PER_STEP_FIELDS}
        values = np.stack(self.values) if self.values else None
        return [
            EpisodeTrace(
                level=self.core.params.curriculum.level,
                control_dt=self.core.params.control_dt,
                term_names=list(self.core.reward_function.term_names),
                summary=summary,
                value=None if values is None else values[: steps[i], i],
                bootstrap_value=self.bootstrap.get(i, 0.0),
                **{name: stacked[name][: steps[i], i] for name in PER_STEP_FIELDS},
            )
            for i, summary in enumerate(summaries)
        ]


def collect_traces(
    policy: Policy,
    env_params: EnvParams,
    terrains: TerrainSet,
    level: str,
    episodes: int,
    seed: int,
    value_function: ValueFunction | None = None,
) -> list[EpisodeTrace]:
    """One full episode for each of `episodes` robots on `level`, traced step by step: `run_episodes` with a
    `TraceRecorder`."""
    return run_episodes(policy, env_params, terrains, level, episodes, seed, TraceRecorder(value_function))
