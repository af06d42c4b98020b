"""One episode per robot on a pinned level: the one loop that runs a policy there, and the per-level summary.

`run_episodes` runs the loop; what it keeps of each robot's episode is up to its recorder: the plain
`EpisodeRecorder` keeps the environment's episode summary, `pipeline.evaluation.trace.TraceRecorder` also
every step. `summarize` gives the per-level means every stage reports (`level_metrics` builds on it).
"""

from collections.abc import Callable

import numpy as np

from pipeline.env.vec_env import Go2VecEnv
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import CurriculumParams, EnvParams
from pipeline.terrain.store import TerrainSet

Policy = Callable[[np.ndarray], np.ndarray]
"""(N, D) raw observations -> (N, 12) actions. A stateful policy may also have `reset(ids)`, called with the
robots whose episodes just ended."""


def pinned_env_params(env: EnvParams, level: str, num_envs: int) -> EnvParams:
    """`env` with every robot fixed on `level` (validated: bad level names raise)."""
    curriculum = CurriculumParams.model_validate({**env.curriculum.model_dump(), "mode": "fixed", "level": level})
    return env.model_copy(update={"curriculum": curriculum, "num_envs": num_envs})


class EpisodeRecorder:
    """What `run_episodes` keeps of each robot's episode; this base keeps the environment's own summary.

    The loop calls `attach` once on the new environment, `before_step` with the observations the robots are
    about to act on, `episode_ended` when a robot's (first) episode ends, and `results` once at the end.
    Subclasses override the hooks they need; a recorder serves one `run_episodes` call.
    """

    def attach(self, env: Go2VecEnv) -> None:
        """Called once on the environment, before it is seeded and reset."""

    def before_step(self, obs: np.ndarray) -> None:
        """Called before every step with the (N, D) observations the policy acts on."""

    def episode_ended(self, index: int, info: dict) -> None:
        """Called once per robot, on the step its episode ended: its index and that step's info for it."""

    def results(self, summaries: list[dict], steps: np.ndarray) -> list:
        """Per robot, what `run_episodes` returns, from the environment's episode summaries and the (N,)
        control steps each episode lasted: here the summaries themselves."""
        return summaries


def run_episodes(
    policy: Policy, env_params: EnvParams, terrains: TerrainSet, level: str, episodes: int, seed: int,
    recorder: EpisodeRecorder | None = None,
) -> list:
    """Exactly one full episode (up to the time limit) for each of `episodes` robots on `level`; per robot,
    what `recorder` keeps (default: the environment's episode summary). Robots that finish early keep
    walking (auto-reset) until the last one finishes, but only their first episode is kept."""
    recorder = EpisodeRecorder() if recorder is None else recorder
    env = Go2VecEnv(pinned_env_params(env_params, level, episodes), terrains, seed=seed)
    recorder.attach(env)
    env.seed(seed)
    obs = env.reset()
    ended_at = np.full(episodes, -1)
    summaries: list[dict | None] = [None] * episodes
    reset = getattr(policy, "reset", None)  # stateful policies (the student's history) forget ended episodes
    step = 0
    while np.any(ended_at < 0):
        recorder.before_step(obs)
        obs, _, done, infos = env.step(policy(obs))
        step += 1
        if reset is not None:
            reset(np.flatnonzero(done))
        for i in np.flatnonzero(done & (ended_at < 0)):
            ended_at[i], summaries[i] = step, infos[i]["episode"]
            recorder.episode_ended(int(i), infos[i])
    return recorder.results(summaries, ended_at)  # type: ignore[arg-type]


def succeeded(episode: dict, min_distance_m: float | None = None) -> bool:
    """No fall, and (with `min_distance_m`) at least that far forward: a robot that stands still fails."""
    return not episode["fell"] and (min_distance_m is None or episode["distance"] >= min_distance_m)


def summarize(episodes: list[dict], min_distance_m: float | None = None) -> dict[str, float | list[float]]:
    """Means over one level's episodes of what the bars and reports use. Each episode is a dict with the
    keys of the environment's episode summary: `distance`, `fell`, `l` (control steps), `forward_velocity`,
    `contact_fraction` and `mean_squared_torque` (the summary itself, or `episode_metrics` of a trace).
    Success is `succeeded(episode, min_distance_m)`; with a distance, the summary also carries it and every
    episode's distance (`episode_distances`, m) and fall (`episode_falls`), for statistics over episodes."""
    summary = {
        "episodes": len(episodes),
        "forward_velocity": float(np.mean([e["forward_velocity"] for e in episodes])),
        "distance": float(np.mean([e["distance"] for e in episodes])),
        "fall_rate": float(np.mean([e["fell"] for e in episodes])),
        "success_rate": float(np.mean([succeeded(e, min_distance_m) for e in episodes])),
        "episode_length": float(np.mean([e["l"] for e in episodes])),
        "contact_fraction": np.mean([e["contact_fraction"] for e in episodes], axis=0).round(4).tolist(),
        "mean_squared_torque": float(np.mean([e["mean_squared_torque"] for e in episodes])),
    }
    if min_distance_m is not None:
        summary["success_min_distance_m"] = float(min_distance_m)
        summary["episode_distances"] = [float(e["distance"]) for e in episodes]
        summary["episode_falls"] = [bool(e["fell"]) for e in episodes]
    return summary


def evaluate_levels(
    policy: Policy, env_params: EnvParams, terrains: TerrainSet, episodes: int, seed: int,
    min_distance_m: float | None = None,
) -> dict[str, dict]:
    """`summarize(run_episodes(...), min_distance_m)` on every level, in curriculum order (level k: seed + k)."""
    return {
        level: summarize(run_episodes(policy, env_params, terrains, level, episodes, seed + index), min_distance_m)
        for index, level in enumerate(LEVEL_NAMES)
    }
