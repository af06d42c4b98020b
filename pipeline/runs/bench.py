"""Throughput benchmark of the simulation and of PPO training, in control steps per second.

All figures come from one run on the same task and settings (robots, threads, terrains), so their ratios
are meaningful on a noisy machine; absolute numbers are not comparable across machines or runs.
"""

import json
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

from pipeline.env.core import LocomotionCore
from pipeline.env.gym_env import Go2TerrainEnv
from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.files import atomic_write_text
from pipeline.params import LEVEL_NAMES, Params
from pipeline.seeds import seed_for
from pipeline.runs.update_bound import format_bound, teacher_ppo, update_bound
from pipeline.terrain.store import TerrainSet, generate_terrain_set

DESCRIPTIONS = {
    "ceiling": "physics ceiling: bare mj_step substeps on the same data copies and threads",
    "batched": "batched environment (Go2VecEnv), random actions",
    "dummy": "gymnasium env x N in SB3 DummyVecEnv, random actions",
    "subproc": "gymnasium env x N in SB3 SubprocVecEnv (one process each), random actions",
    "ppo_batched": "SB3 PPO training on the batched environment",
    "ppo_subproc": "SB3 PPO training on SubprocVecEnv",
    "ppo_batched_update_threads": "SB3 PPO on the batched env, its update on `update_threads` torch threads "
                                  "(the simulation waits meanwhile; not what training does today)",
}
RATIOS = {
    "batched/subproc": ("batched", "subproc", 3.0),
    "batched/ceiling": ("batched", "ceiling", 0.6),
    "ppo_batched/ppo_subproc": ("ppo_batched", "ppo_subproc", 2.0),
    "ppo_batched/ceiling": ("ppo_batched", "ceiling", 0.8),
    "ppo_batched_update_threads/ceiling": ("ppo_batched_update_threads", "ceiling", 0.8),
}
"""name: (numerator, denominator, bar the ratio should reach)."""


@dataclass(frozen=True)
class BenchSettings:
    num_envs: int
    num_threads: int
    seconds: float
    update_threads: int = 2
    """Torch threads of the PPO update in `ppo_batched_update_threads` and `update_threads_check`."""


def timed_rate(step: Callable[[], None], steps_per_call: int, seconds: float) -> float:
    """Calls per second x steps_per_call, after one warm-up call, over about `seconds`."""
    step()
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds or calls < 3:
        step()
        calls += 1
    return calls * steps_per_call / elapsed


def random_actions(num_envs: int, seed: int = 0) -> Callable[[], np.ndarray]:
    generator = np.random.default_rng(seed)
    return lambda: generator.uniform(-1, 1, (num_envs, 12)).astype(np.float32)


def vec_env_rate(env: VecEnv, seconds: float) -> float:
    env.reset()
    actions = random_actions(env.num_envs)
    return timed_rate(lambda: env.step(actions()), env.num_envs, seconds)


def ceiling_rate(params: Params, terrains: TerrainSet, seconds: float) -> float:
    """Only the physics of the batched env: the same random joint commands and `substeps` mj_steps, no
    observation or reward. Robots whose base drops below the fall height are put back to the home keyframe
    by MuJoCo's own reset, so the ceiling simulates standing robots as the env does (fallen robots lying
    still are cheaper to simulate and would inflate it)."""
    core = LocomotionCore(params.env, terrains)
    core.reset()
    actions, substeps = random_actions(params.env.num_envs), params.env.substeps
    fall_height = params.env.termination.min_base_height

    def physics_only() -> None:
        core.ctrl[:] = core.control(actions())
        core.batch.step(nstep=substeps)
        fallen = np.flatnonzero(core.qpos[:, 2] < fall_height)
        if fallen.size:
            core.batch.reset(fallen, keyframe=core.home_key)

    return timed_rate(physics_only, params.env.num_envs, seconds)


class _IterationClock(BaseCallback):
    """Records (time, timesteps) at every rollout start; stops training after `seconds` past the first."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds, self.marks = seconds, []

    def _on_rollout_start(self) -> None:
        self.marks.append((time.perf_counter(), self.num_timesteps))

    def _on_step(self) -> bool:
        return len(self.marks) < 3 or self.marks[-1][0] - self.marks[1][0] < self.seconds


def with_update_threads(model, threads: int):
    """`model` whose PPO update (`train`) runs on `threads` torch threads, and the rollout on the caller's."""
    train = model.train

    def threaded_train() -> None:
        previous = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            train()
        finally:
            torch.set_num_threads(previous)

    model.train = threaded_train
    return model


def ppo_rate(env: VecEnv, params: Params, seconds: float, update_threads: int | None = None) -> float:
    """Environment steps per second of PPO (collection + update), over whole iterations after the first
    (with `update_threads`, the update on that many torch threads)."""
    clock = _IterationClock(seconds)
    model = teacher_ppo(env, params)
    if update_threads is not None:
        with_update_threads(model, update_threads)
    model.learn(total_timesteps=10**12, callback=clock)
    (t0, n0), (t1, n1) = clock.marks[1], clock.marks[-1]
    return (n1 - n0) / (t1 - t0)


PHASES = {
    "simulation": "env.step: physics substeps, observations, rewards, resets",
    "policy_and_buffer": "policy forward pass, sampling, numpy/torch copies and the rollout buffer",
    "gae": "returns and advantages (GAE) over the rollout",
    "update": "PPO update: every epoch and minibatch, gradient steps",
}


def _timed(timers: dict[str, float], name: str, function: Callable) -> Callable:
    def wrapped(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            timers[name] += time.perf_counter() - start

    return wrapped


def iteration_profile(params: Params, terrains: TerrainSet, iterations: int = 3) -> dict[str, float]:
    """Mean seconds per teacher PPO iteration in each phase of PHASES, over `iterations` iterations after a
    warm-up one (the same model and env settings as `ppo_batched`)."""
    env = Go2VecEnv(params.env, terrains)
    model = teacher_ppo(env, params)
    per_iteration = model.n_steps * env.num_envs
    model.learn(total_timesteps=per_iteration)  # warm-up: buffers allocated, first forward passes compiled
    timers: dict[str, float] = defaultdict(float)
    env.step_wait = _timed(timers, "simulation", env.step_wait)
    model.rollout_buffer.compute_returns_and_advantage = _timed(
        timers, "gae", model.rollout_buffer.compute_returns_and_advantage)
    model.collect_rollouts = _timed(timers, "rollout", model.collect_rollouts)
    model.train = _timed(timers, "update", model.train)
    model.learn(total_timesteps=iterations * per_iteration, reset_num_timesteps=False)
    split = {
        "simulation": timers["simulation"],
        "policy_and_buffer": timers["rollout"] - timers["simulation"] - timers["gae"],
        "gae": timers["gae"],
        "update": timers["update"],
    }
    return {name: seconds / iterations for name, seconds in split.items()}


def update_threads_check(params: Params, terrains: TerrainSet, threads: int, iterations: int = 2) -> dict:
    """Whether PPO with its update on `threads` torch threads is bit-repeatable (two runs from the same seed
    end with identical policy parameters after `iterations` iterations) and whether it equals the one-thread
    update (its largest parameter difference)."""

    def final_parameters(update_threads: int) -> np.ndarray:
        env = Go2VecEnv(params.env, terrains, seed=seed_for(params, "teacher.training"))
        model = with_update_threads(teacher_ppo(env, params), update_threads)
        model.learn(total_timesteps=iterations * model.n_steps * env.num_envs)
        return torch.cat([p.detach().flatten() for p in model.policy.parameters()]).numpy()

    one, first, second = final_parameters(1), final_parameters(threads), final_parameters(threads)
    return {"threads": threads, "iterations": iterations, "repeatable": bool(np.array_equal(first, second)),
            "equal_to_one_thread": bool(np.array_equal(one, first)),
            "max_abs_difference_to_one_thread": float(np.max(np.abs(one - first)))}


def format_check(check: dict) -> str:
    return (f"PPO update on {check['threads']} torch threads, {check['iterations']} iterations from one seed: "
            f"{'bit-repeatable' if check['repeatable'] else 'NOT repeatable'} over two runs; "
            f"{'equal to' if check['equal_to_one_thread'] else 'differs from'} the one-thread update "
            f"(largest parameter difference {check['max_abs_difference_to_one_thread']:.2e}).")


PHYSICS_TIMERS = {
    "collision": "mjTIMER_POS_COLLISION",
    "constraint_solver": "mjTIMER_CONSTRAINT",
    "kinematics_and_inertia": ("mjTIMER_POS_KINEMATICS", "mjTIMER_POS_INERTIA"),
    "making_constraints": "mjTIMER_POS_MAKE",
}
"""Share of mj_step spent in each phase: MuJoCo's own timers (the rest is velocity, actuation, integration)."""


def physics_profile(params: Params, terrains: TerrainSet, steps: int = 2000) -> dict[str, dict[str, float]]:
    """Per level, how the ceiling's physics cost splits: one simulation of that level's model stepped
    `steps` times under the ceiling's random joint commands (put back to the home keyframe when its base
    drops below the fall height above the terrain under it),
    with the share of mj_step's time in each of `PHYSICS_TIMERS` (MuJoCo's timers), the mean constraint
    solver iterations and line-search cost evaluations per step (island 0), the mean contacts and the
    solver's cap."""
    import mujoco

    core = LocomotionCore(params.env.model_copy(update={"num_envs": 1, "num_threads": 1}), terrains)
    actions = random_actions(1, seed=1)
    fall_height = params.env.termination.min_base_height
    profile = {}
    for level, model in zip(LEVEL_NAMES, core.level_models, strict=True):
        field = terrains.levels[level]
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, core.home_key)
        iterations, line_search, contacts = [], [], []
        timed = np.zeros(len(data.timer))  # a reset clears MuJoCo's timers: add them up before each one

        def collect_timers() -> None:
            timed[:] += [data.timer[k].duration for k in range(len(data.timer))]

        for step in range(steps):
            if step % params.env.substeps == 0:
                data.ctrl[:] = core.control(actions())[0]
            mujoco.mj_step(model, data)
            iterations.append(int(data.solver_niter[0]))
            line_search.append(int(sum(data.solver[k].neval for k in range(min(iterations[-1], len(data.solver))))))
            contacts.append(data.ncon)
            if data.qpos[2] - field.height_at(data.qpos[:1], data.qpos[1:2])[0] < fall_height:
                collect_timers()
                mujoco.mj_resetDataKeyframe(model, data, core.home_key)
        collect_timers()
        total = timed[mujoco.mjtTimer.mjTIMER_STEP]
        shares = {}
        for name, timers in PHYSICS_TIMERS.items():
            timers = (timers,) if isinstance(timers, str) else timers
            shares[name] = sum(timed[getattr(mujoco.mjtTimer, timer)] for timer in timers) / total
        profile[level] = {**{f"{name}_share": share for name, share in shares.items()},
                          "solver_iterations": float(np.mean(iterations)),
                          "line_search_evaluations": float(np.mean(line_search)),
                          "contacts": float(np.mean(contacts)), "max_iterations": int(model.opt.iterations)}
    return profile


def format_physics(profile: dict[str, dict[str, float]]) -> str:
    lines = ["Physics cost split (one simulation per level, the ceiling's random commands, MuJoCo's timers):", "",
             "| level | collision | constraint solver | kinematics + inertia | making constraints | solver iterations "
             "(cap) | line-search evaluations | contacts |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for level, row in profile.items():
        lines.append(f"| {level} | {row['collision_share']:.0%} | {row['constraint_solver_share']:.0%} | "
                     f"{row['kinematics_and_inertia_share']:.0%} | {row['making_constraints_share']:.0%} | "
                     f"{row['solver_iterations']:.1f} ({row['max_iterations']}) | {row['line_search_evaluations']:.1f} | "
                     f"{row['contacts']:.1f} |")
    return "\n".join(lines)


def format_profile(profile: dict[str, float]) -> str:
    total = sum(profile.values())
    lines = ["One teacher PPO iteration, mean seconds per phase:", "", "| phase | s | share | what |", "|---|---:|---:|---|"]
    lines += [f"| {name} | {seconds:.2f} | {seconds / total:.0%} | {PHASES[name]} |" for name, seconds in profile.items()]
    return "\n".join(lines)


def gym_env_factory(params: Params, terrains: TerrainSet, index: int) -> Callable[[], Go2TerrainEnv]:
    def make() -> Go2TerrainEnv:
        torch.set_num_threads(1)
        env = Go2TerrainEnv(params.env, terrains)
        env.reset(seed=index)
        return env

    return make


def measure(params: Params, terrains: TerrainSet, settings: BenchSettings, log=print) -> dict[str, float]:
    """Every figure of DESCRIPTIONS, in control steps per second."""
    torch.set_num_threads(1)
    env_params = params.env.model_copy(update={"num_envs": settings.num_envs, "num_threads": settings.num_threads})
    params = params.model_copy(update={"env": env_params})
    factories = [gym_env_factory(params, terrains, i) for i in range(settings.num_envs)]
    results: dict[str, float] = {}

    def record(name: str, value: float) -> None:
        results[name] = value
        log(f"  {name:<12} {value:>10.0f} steps/s   {DESCRIPTIONS[name]}")

    record("ceiling", ceiling_rate(params, terrains, settings.seconds))
    record("batched", vec_env_rate(Go2VecEnv(params.env, terrains), settings.seconds))
    record("dummy", vec_env_rate(DummyVecEnv(factories), settings.seconds))
    subproc = SubprocVecEnv(factories, start_method="fork")
    subproc.layout = ObservationLayout(params.env.observation)  # the mirror loss reads it from the env
    try:
        record("subproc", vec_env_rate(subproc, settings.seconds))
        record("ppo_subproc", ppo_rate(subproc, params, settings.seconds))
    finally:
        subproc.close()
    record("ppo_batched", ppo_rate(Go2VecEnv(params.env, terrains), params, settings.seconds))
    record("ppo_batched_update_threads", ppo_rate(Go2VecEnv(params.env, terrains), params, settings.seconds,
                                                  settings.update_threads))
    return results


def ratios(results: dict[str, float]) -> dict[str, float]:
    return {name: results[a] / results[b] for name, (a, b, _) in RATIOS.items()}


def format_table(results: dict[str, float], settings: BenchSettings) -> str:
    """Markdown table of figures and ratios."""
    lines = [
        f"Control steps per second, {settings.num_envs} robots, {settings.num_threads} simulation threads, "
        f"~{settings.seconds:g} s per figure, 1 torch thread ({settings.update_threads} in the update of "
        "ppo_batched_update_threads):",
        "",
        "| measurement | steps/s | what |",
        "|---|---:|---|",
    ]
    lines += [f"| {name} | {results[name]:,.0f} | {DESCRIPTIONS[name]} |" for name in DESCRIPTIONS]
    lines += ["", "| ratio | value | bar |", "|---|---:|---:|"]
    for name, value in ratios(results).items():
        bar = RATIOS[name][2]
        lines.append(f"| {name} | {value:.2f} | >= {bar:g} {'(met)' if value >= bar else '(NOT met)'} |")
    return "\n".join(lines)


def run(params: Params, settings: BenchSettings, json_path: Path | None = None, log=print) -> str:
    """Measure every figure on the training terrains of `params` (generated in memory), write them with their
    ratios and settings to `json_path` (if given) and return the table."""
    terrains = generate_terrain_set(params.terrain, "train")
    results = measure(params, terrains, settings, log=log)
    env_params = params.env.model_copy(update={"num_envs": settings.num_envs, "num_threads": settings.num_threads})
    sized = params.model_copy(update={"env": env_params})
    profile = iteration_profile(sized, terrains)
    bound = update_bound(sized, terrains, results["ceiling"], profile["update"], (1, settings.update_threads))
    check = update_threads_check(sized, terrains, settings.update_threads)
    physics = physics_profile(sized, terrains)
    if json_path is not None:
        payload = {**results, "ppo_batched_vs_ceiling": results["ppo_batched"] / results["ceiling"],
                   "ratios": ratios(results), "iteration_profile_s": profile, "update_bound": bound,
                   "update_threads_check": check, "physics_profile": physics, "settings": settings.__dict__}
        atomic_write_text(json_path, json.dumps(payload, indent=2) + "\n")
    return "\n\n".join([format_table(results, settings), format_profile(profile),
                        format_bound(bound, results["ceiling"]), format_check(check), format_physics(physics)])
