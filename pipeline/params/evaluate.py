"""Parameters of the `evaluate` and `ablate` stages."""

from typing import Literal, Self

from pydantic import Field, model_validator

from pipeline.params.base import StrictModel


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
    learning_rate: float = Field(5e-4, gt=0.0, le=1.0)
    """Adam learning rate every variant starts from (the seed document's 5e-4): the fixed schedule keeps it, the
    adaptive one starts from it, so that only the schedule differs."""
    success_min_distance_m: float = Field(5.0, ge=0.0)
    """An evaluation episode succeeds when the robot does not fall *and* its base moves at least this far
    forward, m (5 m in a 20 s episode is 0.25 m/s; a robot that stands still does not succeed)."""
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
        if self.local_cpus is not None and self.local_cpus < self.cpus_per_variant:
            raise ValueError(f"ablate.local_cpus ({self.local_cpus}) is less than ablate.cpus_per_variant "
                             f"({self.cpus_per_variant}): no variant would fit on the local Ray instance")
        return self
