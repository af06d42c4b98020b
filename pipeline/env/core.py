"""N Go2 robots on the curriculum terrains, stepped together on MuJoCo's batch thread pool.

The core steps, measures, rewards and detects episode ends for all robots with numpy; it does not reset
on its own (the SB3 `VecEnv` and the gymnasium `Env` decide when). Robot i's randomness comes only from
seed i, and MuJoCo's batch is bit-identical at any thread count, so a robot's trajectory depends only on
its seed and its actions.
"""

import copy
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco.batch import Batch

from pipeline import robot
from pipeline.env.command import yaw_rate_command
from pipeline.env.curriculum import Curriculum
from pipeline.env.noise import BlockNoise, robot_generators
from pipeline.env.observations import ObservationLayout, Sources, proprio_noise_scales
from pipeline.env.randomization import ModelWriter, PhysicalParameters, draw_physical_parameters, draw_pushes
from pipeline.env.rewards import RewardFunction, RewardInputs
from pipeline.env.sensing import Measurements, RobotIndices, body_grid, measure
from pipeline.env.stepping import advance, check_stable, instability_counts
from pipeline.env.terrain_sampling import TerrainStack
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams
from pipeline.scene import build_scene
from pipeline.terrain.store import TerrainSet

SPAWN_YAW = 0.15
"""Initial heading is uniform in +-this, rad."""
SPAWN_LATERAL = 1.0
"""Initial y is uniform in +-min(this, width / 4), m."""
SPAWN_CLEARANCE = 0.005
"""The lowest foot starts this far above the ground, m (the robot then settles onto its feet)."""


@dataclass
class StepResult:
    """One control step of all robots, before any reset."""

    obs: np.ndarray  # (N, D) float32
    reward: np.ndarray  # (N,)
    terminated: np.ndarray  # (N,) bool: fell (or the simulation failed)
    truncated: np.ndarray  # (N,) bool: reached the episode length without falling
    terms: dict[str, np.ndarray]  # weighted reward terms, (N,) each
    sim_failed: np.ndarray  # (N,) bool: MuJoCo raised for this robot (counted as a fall)


class EpisodeStats:
    """Per-robot running sums of the current episode."""

    def __init__(self, num_envs: int, term_names: list[str]) -> None:
        self.term_names = term_names
        self.ret = np.zeros(num_envs)
        self.terms = np.zeros((num_envs, len(term_names)))
        self.forward_velocity = np.zeros(num_envs)
        self.contact_steps = np.zeros((num_envs, len(robot.LEGS)))
        self.torque_squared = np.zeros(num_envs)

    def clear(self, ids: np.ndarray) -> None:
        for array in (self.ret, self.terms, self.forward_velocity, self.contact_steps, self.torque_squared):
            array[ids] = 0.0


class LocomotionCore:
    """The batched task. `reset(ids)` and `step(actions)`; observations follow `self.layout`."""

    def __init__(self, params: EnvParams, terrains: TerrainSet, seed: int = 0) -> None:
        self.params = params
        self.num_envs = n = params.num_envs
        self.level_models = [self._configured(build_scene(terrains.levels[name])) for name in LEVEL_NAMES]
        template = self.level_models[0]
        self.home_key = template.key(robot.HOME_KEYFRAME).id
        self.indices = RobotIndices(template)
        self.foot_radius = float(template.geom_size[robot.foot_geom_ids(template)[0], 0])
        self.writer = ModelWriter(template)
        self.terrain = TerrainStack([terrains.levels[name] for name in LEVEL_NAMES])
        self.body_grid = body_grid(params.observation.terrain_reach)
        self.spawn_x = terrains.spawn_x
        self.reward_function = RewardFunction(params.reward)
        self.layout = ObservationLayout(params.observation)
        self.curriculum = Curriculum(params.curriculum, n)
        self.models = [copy.copy(template) for _ in range(n)]
        self.model_levels = np.zeros(n, dtype=np.intp)
        self.batch = Batch(template, nsim=n, nthread=min(params.num_threads, n), persistent=True)
        self.batch.set_models(self.models)
        self.qpos, self.qvel, self.ctrl = (self.batch.bind(name) for name in ("qpos", "qvel", "ctrl"))
        self.sensordata, self.qfrc_actuator = self.batch.bind("sensordata"), self.batch.bind("qfrc_actuator")
        self.physics = PhysicalParameters.nominal(n)
        self.push_every = max(1, round(params.randomization.push_interval_s / params.control_dt))
        self.pushes = np.zeros((n, params.episode_steps // self.push_every + 1, 2))
        self.episode_step = np.zeros(n, dtype=np.int64)
        self.start_x = np.zeros(n)
        self.action = np.zeros((n, 12))
        self.previous_action = np.zeros((n, 12))
        self.last_contact = np.ones((n, 4), dtype=bool)
        self.liftoff_x = np.zeros((n, 4))
        self.liftoff_step = np.zeros((n, 4), dtype=np.int64)
        self.previous_foot_pos = np.zeros((n, 4, 3))
        self.stats = EpisodeStats(n, self.reward_function.term_names)
        self.noise_scales = proprio_noise_scales(params.observation)
        self.obs = np.zeros((n, self.layout.size), dtype=np.float32)
        self.measurements: Measurements | None = None
        self.command = np.zeros(n)
        """(N,) the yaw-rate command at the current state, rad/s (`pipeline.env.command`)."""
        self.step_observers: list[Callable[["LocomotionCore", StepResult], None]] = []
        """Called after every step with the core and the step's result, before any reset (evaluation traces)."""
        self.seed([seed + i for i in range(n)])

    # --- set-up ----------------------------------------------------------------------------------

    def _configured(self, model: mujoco.MjModel) -> mujoco.MjModel:
        model.opt.timestep = self.params.physics_dt
        action = self.params.action
        if action.mode == "pd":
            robot.set_pd_actuators(model, kp=action.kp, kd=action.kd)
        else:
            robot.set_torque_actuators(model)
        return model

    def seed(self, seeds: list[int]) -> None:
        """Give robot i the random streams of seeds[i]; takes effect from the next reset."""
        if len(seeds) != self.num_envs:
            raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
        self.reset_generators, noise_generators = robot_generators(seeds)
        self.noise = BlockNoise(noise_generators, len(self.noise_scales))
        self.curriculum.initial_levels(self.reset_generators)

    # --- reset -----------------------------------------------------------------------------------

    def reset(self, ids: np.ndarray | None = None) -> np.ndarray:
        """Start new episodes for robots `ids` (all if None); return the whole (N, D) observation."""
        ids = np.arange(self.num_envs) if ids is None else np.asarray(ids, dtype=np.intp)
        randomization = self.params.randomization
        spawn_y, spawn_yaw, joint_offsets = np.zeros(len(ids)), np.zeros(len(ids)), np.zeros((len(ids), 12))
        for k, i in enumerate(ids):
            generator = self.reset_generators[i]
            level = self.curriculum.levels[i]
            if self.model_levels[i] != level:
                self.models[i] = copy.copy(self.level_models[level])
                self.model_levels[i] = level
            friction, mass, strength = draw_physical_parameters(randomization, generator)
            self.writer.write(self.models[i], friction, mass, strength)
            self.physics.friction[i], self.physics.added_base_mass[i], self.physics.motor_strength[i] = (
                friction, mass, strength,
            )
            lateral = min(SPAWN_LATERAL, self.terrain.width / 4)
            spawn_y[k] = generator.uniform(-lateral, lateral)
            spawn_yaw[k] = generator.uniform(-SPAWN_YAW, SPAWN_YAW)
            noise = randomization.initial_joint_noise
            if noise > 0:
                joint_offsets[k] = generator.uniform(-noise, noise, 12)
            self.pushes[i] = draw_pushes(randomization, generator, self.pushes.shape[1])
        self.batch.set_models(self.models)
        self.batch.reset(ids, keyframe=self.home_key, stage=mujoco.mjtStage.mjSTAGE_NONE)
        qpos = self.qpos[ids]
        qpos[:, 0], qpos[:, 1] = self.spawn_x, spawn_y
        qpos[:, 3:7] = 0.0
        qpos[:, 3], qpos[:, 6] = np.cos(spawn_yaw / 2), np.sin(spawn_yaw / 2)  # yaw about z
        qpos[:, self.indices.joint_qpos] = robot.HOME_JOINT_POSITIONS + joint_offsets
        self.qpos[ids] = qpos
        self.qvel[ids] = 0.0
        self.ctrl[ids] = self.control(np.zeros((len(ids), 12)))
        self.batch.forward(ids, stage=mujoco.mjtStage.mjSTAGE_POS)
        self._lift_feet_clear_of_ground(ids)
        self.batch.forward(ids)
        m = self._measure()
        self.episode_step[ids] = 0
        self.start_x[ids] = m.base_pos[ids, 0]
        self.action[ids] = 0.0
        self.previous_action[ids] = 0.0
        self.last_contact[ids] = m.foot_contact[ids]
        self.liftoff_x[ids] = m.foot_pos[ids, :, 0]
        self.liftoff_step[ids] = 0
        self.previous_foot_pos[ids] = m.foot_pos[ids]
        self.stats.clear(ids)
        self.obs[ids] = self._observe(m, ids)
        return self.obs

    def _lift_feet_clear_of_ground(self, ids: np.ndarray) -> None:
        """Raise each robot so that its lowest foot sphere clears the terrain by SPAWN_CLEARANCE."""
        feet = self.sensordata[ids][:, self.indices.foot_pos]
        ground = self.terrain.height_at(self.curriculum.levels[ids], feet[:, :, 0], feet[:, :, 1])
        gap = np.min(feet[:, :, 2] - self.foot_radius - ground, axis=1)
        qpos = self.qpos[ids]
        qpos[:, 2] += SPAWN_CLEARANCE - gap
        self.qpos[ids] = qpos

    # --- step ------------------------------------------------------------------------------------

    def control(self, action: np.ndarray) -> np.ndarray:
        """Joint commands (ctrl) for clipped actions: PD targets or torques."""
        if self.params.action.mode == "pd":
            return robot.HOME_JOINT_POSITIONS + self.params.action.scale * action
        return robot.TORQUE_LIMITS * action

    def _apply_pushes(self) -> None:
        due = (self.episode_step > 0) & (self.episode_step % self.push_every == 0)
        if due.any():
            ids = np.flatnonzero(due)
            kicks = self.pushes[ids, self.episode_step[ids] // self.push_every - 1]
            qvel = self.qvel[ids]
            qvel[:, :2] += kicks
            self.qvel[ids] = qvel

    def step(self, actions: np.ndarray) -> StepResult:
        """Apply one action per robot for one control period; no resets happen here. Raises
        `SimulationUnstableError` if MuJoCo found NaN, inf or huge values in a robot's state."""
        actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 12)
        if not np.all(np.isfinite(actions)):
            bad = np.flatnonzero(~np.all(np.isfinite(actions), axis=1))
            raise ValueError(f"actions contain NaN or inf for robots {bad.tolist()}")
        self.previous_action, self.action = self.action, np.clip(actions, -1.0, 1.0)
        self.ctrl[:] = self.control(self.action)
        self._apply_pushes()
        warnings_before = instability_counts(self.batch)
        torque, failed = advance(self.batch, self.params.substeps, self.qfrc_actuator)
        self.episode_step += 1
        check_stable(self.batch, warnings_before, self.episode_step, self.physics)
        self.curriculum.total_steps += self.num_envs
        m = self._measure(torque)
        reward, terms = self.reward_function(self._reward_inputs(m))
        terminated = self._fell(m) | failed
        reward = np.where(failed, 0.0, reward)
        truncated = (self.episode_step >= self.params.episode_steps) & ~terminated
        self._accumulate(m, reward, terms)
        self.obs[:] = self._observe(m, np.arange(self.num_envs))
        result = StepResult(self.obs, reward, terminated, truncated, terms, failed)
        for observer in self.step_observers:
            observer(self, result)
        return result

    def _measure(self, qfrc_actuator: np.ndarray | None = None) -> Measurements:
        """Measurements of the current state, and the yaw-rate command for it (`self.command`); joint torques
        from `qfrc_actuator` (N, nv), by default the actuator forces MuJoCo computed at this state (after a
        step: the substeps' mean, see `advance`)."""
        self.measurements = measure(
            self.qpos, self.qvel, self.sensordata, self.qfrc_actuator if qfrc_actuator is None else qfrc_actuator,
            self.indices, self.terrain, self.model_levels, self.body_grid,
        )
        self.command = yaw_rate_command(self.measurements.heading, self.measurements.base_pos[:, 1],
                                        self.params.command)
        return self.measurements

    def _reward_inputs(self, m: Measurements) -> RewardInputs:
        touchdown = m.foot_contact & ~self.last_contact
        liftoff = ~m.foot_contact & self.last_contact
        step_length = np.where(touchdown, m.foot_pos[:, :, 0] - self.liftoff_x, 0.0)
        airborne_steps = self.episode_step[:, None] - self.liftoff_step  # steps observed in the air
        swing_time = np.where(touchdown, airborne_steps * self.params.control_dt, 0.0)
        self.liftoff_x = np.where(liftoff, m.foot_pos[:, :, 0], self.liftoff_x)
        self.liftoff_step = np.where(liftoff, self.episode_step[:, None], self.liftoff_step)
        air_time = np.where(m.foot_contact, 0.0, (self.episode_step[:, None] - self.liftoff_step) * self.params.control_dt)
        self.last_contact = m.foot_contact
        foot_speed = np.linalg.norm(m.foot_pos[:, :, :2] - self.previous_foot_pos[:, :, :2], axis=2)
        self.previous_foot_pos = m.foot_pos
        return RewardInputs(
            base_lin_vel=m.base_lin_vel,
            base_ang_vel=m.base_ang_vel,
            projected_gravity=m.projected_gravity,
            heading_error=np.arctan2(m.heading[:, 1], m.heading[:, 0]),
            yaw_rate_command=self.command,
            base_height=m.base_height,
            joint_pos=m.joint_pos,
            joint_vel=m.joint_vel,
            joint_torque=m.joint_torque,
            torque_limits=robot.TORQUE_LIMITS,
            action=self.action,
            previous_action=self.previous_action,
            rear_hip_pos=m.joint_pos[:, self.indices.rear_hips] + robot.HOME_JOINT_POSITIONS[self.indices.rear_hips],
            foot_height=m.foot_height,
            foot_speed_xy=foot_speed / self.params.control_dt,
            foot_contact=m.foot_contact,
            step_length=step_length,
            swing_time=swing_time,
            air_time=air_time,
        )

    def _fell(self, m: Measurements) -> np.ndarray:
        limits = self.params.termination
        fell = m.base_height < limits.min_base_height
        fell |= m.rotation[:, 2, 2] < np.cos(np.radians(limits.max_tilt_deg))
        if limits.body_contact:
            fell |= m.body_contact
        return fell

    def _accumulate(self, m: Measurements, reward: np.ndarray, terms: dict[str, np.ndarray]) -> None:
        self.stats.ret += reward
        self.stats.terms += np.stack([terms[name] for name in self.stats.term_names], axis=1)
        self.stats.forward_velocity += m.base_lin_vel[:, 0]
        self.stats.contact_steps += m.foot_contact
        self.stats.torque_squared += np.mean(m.joint_torque**2, axis=1)

    def _observe(self, m: Measurements, ids: np.ndarray) -> np.ndarray:
        sources = Sources(m, physics=self.physics, last_action=self.action, command=self.command)
        groups = []
        for group in self.layout.groups:
            clean = self.layout.values(group, sources)[ids]
            groups.append(clean + self.noise_scales * self.noise.next(ids) if group == "proprio" else clean)
        return np.concatenate(groups, axis=1).astype(np.float32)

    # --- episode ends ----------------------------------------------------------------------------

    def finish_episodes(self, ids: np.ndarray, fell: np.ndarray) -> list[dict]:
        """Summaries of the episodes of robots `ids` (which just ended) and the curriculum's move."""
        ids = np.asarray(ids, dtype=np.intp)
        distance = self.measurements.base_pos[ids, 0] - self.start_x[ids]
        length = np.maximum(self.episode_step[ids], 1)
        summaries = []
        for k, i in enumerate(ids):
            summaries.append(
                {
                    "r": float(self.stats.ret[i]),
                    "l": int(self.episode_step[i]),
                    "terms": dict(zip(self.stats.term_names, self.stats.terms[i].tolist(), strict=True)),
                    "distance": float(distance[k]),
                    "forward_velocity": float(self.stats.forward_velocity[i] / length[k]),
                    "contact_fraction": (self.stats.contact_steps[i] / length[k]).tolist(),
                    "mean_squared_torque": float(self.stats.torque_squared[i] / length[k]),
                    "fell": bool(fell[k]),
                    "level": LEVEL_NAMES[self.model_levels[i]],
                }
            )
        self.curriculum.update(ids, distance, np.asarray(fell, dtype=bool), self.reset_generators)
        return summaries
