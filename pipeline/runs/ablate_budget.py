"""How many PPO steps the ablation's default cell needs to walk (`quadrl ablate-budget`, a tool, not a stage).

The ablation asks for a step budget at which the default cell (the teacher's own schedule and entropy
coefficient, trained like every variant: `pipeline.teacher.variants.variant_params`) walks a set distance on
flat with its deterministic policy. This probe trains that cell for each seed in segments of `every` steps up
to `max_timesteps` and after every segment evaluates it on the ablation's own flat episodes (stream
`ablate.evaluation`, `ablate.eval_episodes` robots unless `episodes` is given). Seeds run as Ray tasks (one
core each), like the ablation's variants.

The table has one row per seed and budget: mean distance with its 95 % bootstrap interval over the
episodes, fall rate, and the wall time of the training so far. `first_budget_reaching` gives, per seed, the
smallest budget whose mean reaches the distance. Segments continue one SB3 `learn` call into the next
(`reset_num_timesteps=False`): the run is the same PPO as one long call, but not bit-identical to the
ablation's own variant (which trains in one call with a checkpoint callback).
"""

import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from pipeline.cluster import connect, node_description, pack_folder, put, run_tasks, unpack_folder
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params, validate_params
from pipeline.params.base import StrictModel
from pipeline.reporting.ablation import WALK_TARGET_M
from pipeline.reporting.stats import pooled, stratified_bootstrap
from pipeline.seeds import seed_for
from pipeline.terrain.store import load_terrains

LEVEL = LEVEL_NAMES[0]
"""The level the distance is judged on: flat."""
COLUMNS = ("seed", "timesteps", "distance_m", "distance_low_m", "distance_high_m", "fall_rate", "episodes",
           "wall_time_s", "host", "ray_node_id")


class BudgetSettings(StrictModel):
    """What the probe trains and how it judges the budget."""

    seeds: list[int] = Field([0, 1], min_length=1)
    """Seeds of the default cell (distinct, >= 0)."""
    max_timesteps: int = Field(3_000_000, gt=0)
    """The largest budget probed."""
    every: int = Field(500_000, gt=0)
    """Steps between evaluations (the budgets probed are every, 2 every, ..., up to max_timesteps)."""
    episodes: int | None = Field(None, ge=1)
    """Evaluation episodes per budget (default: `ablate.eval_episodes`)."""
    target_distance_m: float = Field(WALK_TARGET_M, gt=0.0)
    """The distance per 20-s episode on flat the default cell should reach."""
    bootstrap_resamples: int = Field(2000, ge=100)
    penalty_start_scale: float = Field(1.0, ge=0.0, le=1.0)
    """Penalty curriculum (`pipeline.teacher.penalty_curriculum`): the penalties' weight scale at step 0, rising
    linearly to 1 over `penalty_ramp_steps`. 1 (default): no curriculum, the ablation's own training."""
    penalty_ramp_steps: int = Field(500_000, gt=0)
    """Steps over which the penalty scale rises to 1 (only with `penalty_start_scale` < 1)."""

    @model_validator(mode="after")
    def _consistent(self):
        if len(set(self.seeds)) != len(self.seeds) or min(self.seeds) < 0:
            raise ValueError(f"seeds must be distinct non-negative integers, got {self.seeds}")
        if self.every > self.max_timesteps:
            raise ValueError(f"every ({self.every}) must not exceed max_timesteps ({self.max_timesteps})")
        return self

    @property
    def budgets(self) -> list[int]:
        return list(range(self.every, self.max_timesteps + 1, self.every))


def default_cell(params: Params) -> tuple[str, float]:
    """The ablation cell the default teacher belongs to: its schedule and entropy coefficient."""
    return params.teacher.ppo.schedule, params.teacher.ppo.ent_coef


def distance_interval(distances: np.ndarray, seed: int, resamples: int) -> tuple[float, float, float]:
    """Mean distance and its 95 % bootstrap interval over the episodes."""
    arm = {LEVEL: np.asarray(distances, float)}
    return stratified_bootstrap(lambda x, _: pooled(x).mean(axis=-1), arm, arm, seed, resamples)


def probe_seed(raw_params: dict, seed: int, raw_settings: dict, terrain: dict[str, bytes]) -> dict:
    """One Ray task: train the default cell for `seed` segment by segment, evaluating on flat after each."""
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from pipeline.env.vec_env import Go2VecEnv
    from pipeline.teacher.penalty_curriculum import PenaltyCurriculum
    from pipeline.teacher.policy import TeacherPolicy
    from pipeline.teacher.algorithm import make_ppo
    from pipeline.teacher.train import OBSERVATION_CLIP, teacher_env_params
    from pipeline.teacher.variants import variant_params

    torch.set_num_threads(1)
    params = validate_params(raw_params, "the budget probe's params")
    settings = BudgetSettings.model_validate(raw_settings)
    variant = variant_params(params, *default_cell(params), seed)
    episodes = settings.episodes or params.ablate.eval_episodes
    rows = []
    with tempfile.TemporaryDirectory(prefix="quadrl-budget-") as scratch:
        terrain_dir = unpack_folder(terrain, Path(scratch) / "terrain")
        train, evaluation = load_terrains(terrain_dir, "train"), load_terrains(terrain_dir, "eval")
        training_seed = seed_for(variant, "teacher.training")
        env = Go2VecEnv(teacher_env_params(variant), train, seed=training_seed)
        normalizer = VecNormalize(env, norm_obs=True, norm_reward=True, clip_obs=OBSERVATION_CLIP,
                                  gamma=variant.teacher.ppo.gamma)
        model = make_ppo(normalizer, variant.teacher, training_seed)
        curriculum = None
        if settings.penalty_start_scale < 1.0:
            curriculum = PenaltyCurriculum(env.core.reward_function, settings.penalty_start_scale,
                                           settings.penalty_ramp_steps)
        trained_for, model_dir = 0.0, Path(scratch) / "model"
        model_dir.mkdir()
        for budget in settings.budgets:
            start = time.perf_counter()
            model.learn(total_timesteps=budget - model.num_timesteps, reset_num_timesteps=False, callback=curriculum)
            trained_for += time.perf_counter() - start
            model.save(model_dir / "model.zip")
            normalizer.save(model_dir / "vecnormalize.pkl")
            summaries = run_episodes(TeacherPolicy(model_dir), variant.env, evaluation, LEVEL, episodes,
                                     seed_for(params, "ablate.evaluation"))
            level = summarize(summaries, params.ablate.success_min_distance_m)
            mean, low, high = distance_interval(np.array(level["episode_distances"]), seed_for(
                params, "report.bootstrap"), settings.bootstrap_resamples)
            rows.append({"seed": seed, "timesteps": int(model.num_timesteps), "distance_m": mean,
                         "distance_low_m": low, "distance_high_m": high, "fall_rate": level["fall_rate"],
                         "episodes": episodes, "wall_time_s": round(trained_for, 1)})
    return {"rows": rows, "node": node_description()}


def first_budget_reaching(table: pd.DataFrame, target: float) -> dict[int, int | None]:
    """Per seed, the smallest probed budget whose mean distance reaches `target` (None: none does)."""
    reached = {}
    for seed, rows in table.groupby("seed", sort=True):
        hits = rows[rows.distance_m >= target].timesteps
        reached[int(seed)] = int(hits.min()) if len(hits) else None
    return reached


def format_table(table: pd.DataFrame, settings: BudgetSettings, cell: tuple[str, float]) -> str:
    lines = [f"Default cell ({cell[0]}, c2 = {cell[1]:g}) on {LEVEL}, deterministic policy, "
             f"{int(table.episodes.iloc[0])} episodes per budget; target {settings.target_distance_m:g} m:", "",
             *([f"Penalty curriculum: penalties x {settings.penalty_start_scale:g} at step 0, rising to x 1 at "
                f"{settings.penalty_ramp_steps:,} steps.", ""] if settings.penalty_start_scale < 1.0 else []),
             "| seed | steps | distance (m) [95 %] | falls | training wall time (min) |", "|---:|---:|---:|---:|---:|"]
    for row in table.itertuples():
        lines.append(f"| {row.seed} | {row.timesteps:,} | {row.distance_m:.1f} [{row.distance_low_m:.1f}, "
                     f"{row.distance_high_m:.1f}] | {row.fall_rate:.0%} | {row.wall_time_s / 60:.1f} |")
    reached = first_budget_reaching(table, settings.target_distance_m)
    lines += ["", "First budget reaching the target: " + ", ".join(
        f"seed {seed}: {'none probed' if steps is None else f'{steps:,} steps'}" for seed, steps in reached.items())]
    return "\n".join(lines)


def run(params: Params, settings: BudgetSettings, terrain_dir: Path, out: Path, address: str | None = None,
        log: Callable[[str], None] = print) -> pd.DataFrame:
    """Probe every seed (Ray tasks, one core each); write `<out>/budget.csv`, `budget.md` and `run.json`."""
    out = Path(out)
    terrain = pack_folder(Path(terrain_dir))
    ensure_writable(files=(out / "budget.csv", out / "budget.md", out / "run.json"))
    with connect(address, params.ablate.local_cpus, 1) as cluster:
        log(f"ablate-budget: seeds {settings.seeds} up to {settings.max_timesteps:,} steps on {cluster.describe()}")
        shipped, raw = put(terrain), params.model_dump(mode="json")
        arguments = [(raw, seed, settings.model_dump(mode="json"), shipped) for seed in settings.seeds]
        rows = []
        for _, result in run_tasks(probe_seed, arguments, 1):
            rows += [{**row, "host": result["node"]["host"], "ray_node_id": result["node"]["ray_node_id"]}
                     for row in result["rows"]]
            log(f"ablate-budget seed {result['rows'][0]['seed']}: done on {result['node']['host']}")
    table = pd.DataFrame(rows, columns=list(COLUMNS)).sort_values(["seed", "timesteps"], ignore_index=True)
    cell = default_cell(params)
    atomic_write_text(out / "budget.csv", table.to_csv(index=False))
    atomic_write_text(out / "budget.md", format_table(table, settings, cell) + "\n")
    atomic_write_text(out / "run.json", json.dumps({
        "cell": {"schedule": cell[0], "ent_coef": cell[1]}, "settings": settings.model_dump(mode="json"),
        "learning_rate": params.ablate.learning_rate, "first_budget_reaching": {
            str(seed): steps for seed, steps in first_budget_reaching(table, settings.target_distance_m).items()},
    }, indent=2) + "\n")
    return table
