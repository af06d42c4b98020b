"""Step-by-step traces of evaluation episodes: what each robot did at every control step.

`collect_traces` runs exactly one episode per robot on a pinned level (like `run_episodes`) and keeps, per
robot and step, the quantities the metrics and the Rerun recordings need. Robots that finish early keep
walking (auto-reset) but their later steps are not kept.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline import robot
from pipeline.env.core import LocomotionCore, StepResult
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import pinned_env_params
from pipeline.evaluation.episodes import Policy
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


class _StepRecorder:
    """Step observer of a `LocomotionCore`: copies what each robot measured after the step."""

    def __init__(self) -> None:
        self.rows: list[dict[str, np.ndarray]] = []

    def __call__(self, core: LocomotionCore, result: StepResult) -> None:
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


def collect_traces(
    policy: Policy,
    env_params: EnvParams,
    terrains: TerrainSet,
    level: str,
    episodes: int,
    seed: int,
    value_function: ValueFunction | None = None,
) -> list[EpisodeTrace]:
    """One full episode for each of `episodes` robots on `level`, traced step by step."""
    env = Go2VecEnv(pinned_env_params(env_params, level, episodes), terrains, seed=seed)
    recorder = _StepRecorder()
    env.core.step_observers.append(recorder)
    env.seed(seed)
    obs = env.reset()
    ended_at = np.full(episodes, -1)
    summaries: list[dict | None] = [None] * episodes
    bootstrap = np.zeros(episodes)
    values: list[np.ndarray] = []
    reset = getattr(policy, "reset", None)
    step = 0
    while np.any(ended_at < 0):
        if value_function is not None:
            values.append(np.asarray(value_function(obs), dtype=np.float64))
        obs, _, done, infos = env.step(policy(obs))
        if reset is not None:
            reset(np.flatnonzero(done))
        for i in np.flatnonzero(done & (ended_at < 0)):
            ended_at[i], summaries[i] = step + 1, infos[i]["episode"]
            if value_function is not None and infos[i].get("TimeLimit.truncated", False):
                bootstrap[i] = float(value_function(infos[i]["terminal_observation"][None])[0])
        step += 1
    stacked = {name: np.stack([row[name] for row in recorder.rows]) for name in PER_STEP_FIELDS}
    stacked_values = np.stack(values) if values else None
    return [
        EpisodeTrace(
            level=level,
            control_dt=env_params.control_dt,
            term_names=list(env.core.reward_function.term_names),
            summary=summaries[i],
            value=None if stacked_values is None else stacked_values[: ended_at[i], i],
            bootstrap_value=float(bootstrap[i]),
            **{name: stacked[name][: ended_at[i], i] for name in PER_STEP_FIELDS},
        )
        for i in range(episodes)
    ]
