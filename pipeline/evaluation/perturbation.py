"""A policy on the hard levels under perturbations it was not trained for: harder pushes, lower friction.

Each perturbation changes only `env.randomization` (`perturbed_env_params`), and only the part it names:
`pushes` kicks the base harder and more often (`ablate.perturbation.push_velocity`, `push_interval_s`),
`low_friction` puts every robot on ground of friction `ablate.perturbation.friction`. Randomization is
switched on for both; mass and motor strength stay randomized over their training ranges, the other
perturbation stays at its training setting. The robots draw their physics, spawn pose and joint noise before
their pushes, so under either perturbation a robot of a given seed gets the same mass, motor strength and
start as in an unperturbed run of that seed (`pipeline/env/core.py` `reset`).
"""

from pipeline.evaluation.episodes import Policy, run_episodes, summarize
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams, RandomizationParams
from pipeline.params.evaluate import PerturbationParams
from pipeline.terrain.store import TerrainSet

PERTURBATIONS = ("pushes", "low_friction")
"""The perturbations every variant is evaluated under, in report order."""


def perturbed_env_params(env: EnvParams, kind: str, settings: PerturbationParams) -> EnvParams:
    """`env` with its randomization changed for perturbation `kind` (one of `PERTURBATIONS`): `pushes` sets
    `push_velocity` and `push_interval_s` from `settings`, `low_friction` the friction range to
    (`settings.friction`, `settings.friction`); both switch randomization on and keep everything else."""
    if kind == "pushes":
        change = {"push_velocity": settings.push_velocity, "push_interval_s": settings.push_interval_s}
    elif kind == "low_friction":
        change = {"friction": (settings.friction, settings.friction)}
    else:
        raise ValueError(f"unknown perturbation {kind!r}; perturbations: {list(PERTURBATIONS)}")
    randomization = RandomizationParams.model_validate(
        {**env.randomization.model_dump(), "enabled": True, **change})
    return env.model_copy(update={"randomization": randomization})


def evaluate_perturbed(
    policy: Policy, env: EnvParams, terrains: TerrainSet, settings: PerturbationParams, episodes: int, seed: int,
    min_distance_m: float | None = None,
) -> dict[str, dict[str, dict]]:
    """Perturbation -> level -> `summarize(run_episodes(...), min_distance_m)` for every perturbation of
    `PERTURBATIONS` on each of `settings.levels`, `episodes` robots each. Level k of `LEVEL_NAMES` is seeded
    `seed + k`, as in `evaluate_levels`, so both perturbations meet the same robots on a level."""
    return {
        kind: {
            level: summarize(run_episodes(policy, perturbed_env_params(env, kind, settings), terrains, level,
                                          episodes, seed + LEVEL_NAMES.index(level)), min_distance_m)
            for level in settings.levels
        }
        for kind in PERTURBATIONS
    }


def mean_success(perturbed: dict[str, dict[str, dict]], kind: str) -> float:
    """Mean success rate over the levels of one perturbation of an `evaluate_perturbed` result."""
    levels = perturbed[kind]
    return sum(summary["success_rate"] for summary in levels.values()) / len(levels)
