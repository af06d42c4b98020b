"""Parameters of the `evaluate` and `ablate` stages."""

from typing import Literal, Self

from pydantic import Field, field_validator, model_validator

from pipeline.params.base import StrictModel
from pipeline.params.env import RANDOMIZATION_BOUNDS, REWARD_TERM_NAMES
from pipeline.params.terrain import LEVEL_NAMES

_FRICTION_LOWEST, _FRICTION_HIGHEST, _ = RANDOMIZATION_BOUNDS["friction"]


class EvaluateParams(StrictModel):
    """Teacher and student on every level of the evaluation terrains (stage `evaluate`)."""

    seed: int = Field(30_000, ge=0)
    """Seed of the evaluation robots' random streams (level k uses seed + k)."""
    episodes: int = Field(64, ge=1)
    """Episodes per policy and level (one robot each, run side by side). With 64 one fall is 1.6 points and
    the 95 % interval of a 19 % fall rate (12 of 64) spans 11-30 %; with 16 episodes (3 falls), 7-43 %."""
    record: bool = True
    """Write one Rerun recording per policy and level (the first episode)."""
    recording_mesh_vertices: int = Field(6_000, ge=4)
    """Vertex budget of the terrain mesh in each recording (keeps files small enough to share)."""


class PerturbationParams(StrictModel):
    """Each ablation variant evaluated once more under perturbations it was not trained for
    (`pipeline/evaluation/perturbation.py`): harder pushes, and lower ground friction, on the hard levels.
    Mass and motor strength stay randomized as in training (`env.randomization`)."""

    levels: tuple[str, ...] = ("steep_slopes", "hills_rough")
    """Levels evaluated under each perturbation (names of `LEVEL_NAMES`): the two hard ones by default, where a
    gait has the least margin to lose. Level k of `LEVEL_NAMES` is seeded like the unperturbed evaluation's
    level k, from its own stream (`ablate.perturbed`), so every variant meets the same perturbed robots."""
    push_velocity: float = Field(1.0, ge=0.0, le=3.0)
    """Largest horizontal velocity change of a push in the `pushes` evaluation, m/s: 1.0, two and a half times
    the largest push of training (`env.randomization.push_velocity`, 0.4 m/s), so the gait must recover from
    kicks it has not met."""
    push_interval_s: float = Field(4.0, gt=0.0)
    """Seconds between pushes in the `pushes` evaluation: 4 s, twice as often as in training (8 s), so a 20 s
    episode gets four pushes (at 4, 8, 12 and 16 s) instead of two."""
    friction: float = Field(0.3, gt=_FRICTION_LOWEST, le=_FRICTION_HIGHEST)
    """Ground sliding friction of every robot in the `low_friction` evaluation, in (0, 3]: 0.3, half the lowest
    friction of training (0.6, `env.randomization.friction`), like wet or icy ground."""
    episodes: int | None = Field(None, ge=1)
    """Episodes per perturbation and level (null: `ablate.eval_episodes`, the unperturbed evaluation's count)."""

    @field_validator("levels")
    @classmethod
    def _known_distinct_levels(cls, levels: tuple[str, ...]) -> tuple[str, ...]:
        unknown = [level for level in levels if level not in LEVEL_NAMES]
        if unknown:
            raise ValueError(f"unknown level(s) {unknown}; levels: {list(LEVEL_NAMES)}")
        if not levels or len(set(levels)) != len(levels):
            raise ValueError("must list at least one level, none twice")
        return levels



class AblateParams(StrictModel):
    """The teacher ablation matrix (stage `ablate`): schedule x entropy coefficient x seed.

    One DVC stage runs the whole grid `schedules` x `ent_coefs` x `seeds` as Ray tasks (`pipeline/runs/
    ablate_grid.py`); each variant is the default teacher with those three values and the reduced budget
    below. The two placement settings (`cpus_per_variant`, `local_cpus`) decide where and how many at once,
    never what a variant computes, so changing them retrains nothing.
    """

    schedules: tuple[Literal["fixed", "linear", "adaptive"], ...] = ("fixed", "adaptive")
    """Learning rate schedules to compare."""
    ent_coefs: tuple[float, ...] = (0.0, 0.01)
    """Entropy coefficients to compare."""
    seeds: tuple[int, ...] = (0, 1)
    """Training seeds of every variant."""
    total_timesteps: int = Field(1_000_000, ge=1)
    """Environment steps per variant (reduced from the teacher's budget)."""
    num_envs: int | None = Field(64, ge=1, le=4096)
    """Robots per variant (null: the teacher's, `teacher.num_envs` or `env.num_envs`). At a fixed step budget the
    robot count sets the number of PPO updates (1 M steps: 488 updates with 64 robots, 122 with 256), so the
    ablation keeps the 64 robots its budget was measured at (`reports/experiments/ablation_budget_lr3e-4/`)
    whatever the teacher trains with."""
    eval_episodes: int = Field(8, ge=1)
    """Episodes per level when each variant is evaluated."""
    eval_seed: int = Field(40_000, ge=0)
    """Seed of the variants' evaluation episodes (level k: this + k), the same episodes for every variant."""
    cpus_per_variant: int = Field(1, ge=1, le=64)
    """CPU cores each variant reserves on its Ray node (a count). The variant's simulation threads
    (`env.num_threads`) are set to it; torch stays at one thread (see `pipeline/runs/ablate_grid.py`)."""
    local_cpus: int | None = Field(None, ge=1, le=1024)
    """CPU cores of the Ray instance started on this machine when no cluster address is given (a count; null:
    all of this machine's cores). floor(local_cpus / cpus_per_variant) variants run at once."""
    learning_rate: float = Field(3e-4, gt=0.0, le=1.0)
    """Adam learning rate every variant starts from: the fixed schedule keeps it, the adaptive one starts from
    it, so that only the schedule differs. 3e-4 is the default teacher's rate (`teacher.ppo.learning_rate`),
    not the seed document's 5e-4: at 5e-4 the default cell stood still at every budget up to 3 M steps on both
    seeds probed (`reports/experiments/ablation_budget/`), at 3e-4 seed 0 walked 19.6 m by 1 M steps
    (`reports/experiments/ablation_budget_lr3e-4/`)."""
    reward_weights: dict[str, float] = {}
    """Reward weights of every variant, by term name, laid over the teacher's `env.reward.weights` (empty: the
    teacher's reward). The ablation compares PPO settings at a short budget, and a reward under which most
    seeds stand still at that budget compares standing robots: at the teacher's `forward_velocity` 0.4 the
    default cell walked on 2 of 10 seeds at 1 M steps, at 1.0 on 9 of 10 (`reports/experiments/forward_weight/`).
    Weights are >= 0, names as in `env.reward.weights`."""
    success_min_distance_m: float = Field(5.0, ge=0.0)
    """An evaluation episode succeeds when the robot does not fall *and* its base moves at least this far
    forward, m (5 m in a 20 s episode is 0.25 m/s; a robot that stands still does not succeed)."""
    perturbation: PerturbationParams = PerturbationParams()
    """Every variant also evaluated under harder pushes and low friction on the hard levels (claim 2's
    robustness under perturbation)."""
    bootstrap_seed: int = Field(0, ge=0)
    """Seed of the report's stratified bootstrap of the claims (stream `report.bootstrap`)."""
    bootstrap_resamples: int = Field(2000, ge=100)
    """Bootstrap resamples per interval of the claims."""

    @model_validator(mode="after")
    def _non_empty_and_distinct(self) -> Self:
        for name in ("schedules", "ent_coefs", "seeds"):
            values = getattr(self, name)
            if not values:
                raise ValueError(f"{name} must list at least one value")
            if len(set(values)) != len(values):
                raise ValueError(f"{name} lists a value twice: {list(values)}")
        if any(value < 0 for value in self.ent_coefs) or any(value < 0 for value in self.seeds):
            raise ValueError("ent_coefs and seeds must be >= 0")
        unknown = sorted(set(self.reward_weights) - set(REWARD_TERM_NAMES))
        if unknown:
            raise ValueError(f"ablate.reward_weights names unknown reward term(s) {unknown}; known terms: "
                             f"{sorted(REWARD_TERM_NAMES)}")
        negative = {name: value for name, value in self.reward_weights.items() if value < 0}
        if negative:
            raise ValueError(f"ablate.reward_weights must be >= 0 (a term's sign is part of its definition), "
                             f"got {negative}")
        if self.local_cpus is not None and self.local_cpus < self.cpus_per_variant:
            raise ValueError(f"ablate.local_cpus ({self.local_cpus}) is less than ablate.cpus_per_variant "
                             f"({self.cpus_per_variant}): no variant would fit on the local Ray instance")
        return self

    @property
    def perturbation_episodes(self) -> int:
        """Episodes per perturbation and level: `perturbation.episodes`, else `eval_episodes`."""
        episodes = self.perturbation.episodes
        return self.eval_episodes if episodes is None else episodes
