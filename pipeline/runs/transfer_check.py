"""The work of `quadrl transfer-check` (a tool, not a stage): may the teacher train under cheaper physics?

A cheaper setting (`pipeline.runs.physics_variants`) is worth adopting only if a teacher trained with it still
walks under today's accurate physics. The check:

1. measures the physics ceiling (bench's `ceiling_rate`) under today's settings and under the variant, in one
   run, so their ratio is the speed-up the variant buys;
2. trains a teacher with `params` (same seed and budget as the stage's) under the variant;
3. evaluates it and the reference teacher (the stage's, trained under today's settings) under today's
   settings on the evaluation levels, `episodes` robots per level and evaluation seed (level k: seed + k);
4. judges each level, pooled over the evaluation seeds: the variant **keeps** the level when its mean
   distance is at least `distance_kept` of the reference's and it falls no more often. The variant passes
   when it keeps every level. The interval of each distance ratio is a stratified bootstrap over episodes
   (strata: evaluation seeds); it is reported, the rule judges the point estimates.

Writes `<out>/episodes.csv` (one row per policy, evaluation seed, level and episode), `<out>/summary.md` and
`<out>/run.json`.
"""

import json
from pathlib import Path

import pandas as pd
import torch
from pydantic import Field, field_validator

from pipeline.evaluation.episodes import run_episodes
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.base import StrictModel
from pipeline.reporting.stats import ratio_of_means, stratified_bootstrap, wilson_interval
from pipeline.reporting.tables import markdown_table
from pipeline.runs.tool_options import EvalSeeds, reference_training_wall_time
from pipeline.runs.bench import ceiling_rate
from pipeline.runs.physics_variants import VARIANTS, trained_under
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import load_terrains

POLICIES = ("reference", "candidate")


class TransferOptions(StrictModel):
    """What `quadrl transfer-check` trains and how it judges."""

    variant: str
    """The cheaper physics (a name of `pipeline.runs.physics_variants.VARIANTS`)."""
    eval_seeds: EvalSeeds = None
    """Evaluation seeds of level index 0 (default: `evaluate.seed` and `evaluate.seed` + 1000, the evaluation's
    episodes and a second set)."""
    episodes: int | None = Field(None, ge=1)
    """Episodes per level and evaluation seed (default `evaluate.episodes`)."""
    distance_kept: float = Field(0.95, gt=0.0, le=1.0)
    """Share of the reference's mean distance the candidate must keep on every level."""
    ceiling_seconds: float = Field(5.0, gt=0.0)
    """Seconds per ceiling measurement."""
    bootstrap_seed: int = Field(0, ge=0)
    bootstrap_resamples: int = Field(2000, ge=100)

    @field_validator("variant")
    @classmethod
    def _known_variant(cls, name: str) -> str:
        if name not in VARIANTS:
            raise ValueError(f"unknown physics variant {name!r}; variants: {list(VARIANTS)}")
        return name


def evaluation_rows(policy_name: str, teacher_dir: Path, params: Params, terrains, seeds: tuple[int, ...],
                    episodes: int) -> list[dict]:
    """One row per evaluation seed, level and episode of the teacher in `teacher_dir` (deterministic actions,
    today's physics)."""
    policy = TeacherPolicy(teacher_dir)
    rows = []
    for seed in seeds:
        for index, level in enumerate(LEVEL_NAMES):
            for episode, summary in enumerate(run_episodes(policy, params.env, terrains, level, episodes, seed + index)):
                rows.append({"policy": policy_name, "eval_seed": seed, "level": level, "episode": episode,
                             "distance": float(summary["distance"]), "fell": bool(summary["fell"])})
    return rows


def judge(episodes: pd.DataFrame, options: TransferOptions) -> pd.DataFrame:
    """Per level: both policies' mean distance and falls (with 95 % Wilson intervals), the distance ratio with
    its bootstrap interval, and whether the candidate keeps the level."""
    rows = []
    for level in LEVEL_NAMES:
        arms, falls, row = {}, {}, {"level": level}
        for policy in POLICIES:
            part = episodes[(episodes.policy == policy) & (episodes.level == level)]
            if part.empty:
                raise ValueError(f"transfer check: no {policy} episodes on level {level!r}")
            arms[policy] = {seed: group.distance.to_numpy() for seed, group in part.groupby("eval_seed")}
            falls[policy] = int(part.fell.sum())
            row.update({"episodes": len(part), f"{policy}_distance": float(part.distance.mean()),
                        f"{policy}_falls": falls[policy],
                        f"{policy}_fall_interval": wilson_interval(falls[policy], len(part))})
        ratio, low, high = stratified_bootstrap(ratio_of_means, arms["candidate"], arms["reference"],
                                                options.bootstrap_seed, options.bootstrap_resamples)
        row.update(distance_ratio=ratio, ratio_low=low, ratio_high=high,
                   kept=bool(ratio >= options.distance_kept and falls["candidate"] <= falls["reference"]))
        rows.append(row)
    return pd.DataFrame(rows)


def format_summary(verdict: pd.DataFrame, record: dict) -> str:
    def interval(pair) -> str:
        return f"{pair[0]:.0%}-{pair[1]:.0%}"

    table = markdown_table(
        ["level", "episodes", "reference distance (m)", "candidate distance (m)", "ratio [95 %]",
         "reference falls", "candidate falls", "kept"],
        [[row.level, row.episodes, row.reference_distance, row.candidate_distance,
          f"{row.distance_ratio:.3f} [{row.ratio_low:.3f}, {row.ratio_high:.3f}]",
          f"{row.reference_falls} ({interval(row.reference_fall_interval)})",
          f"{row.candidate_falls} ({interval(row.candidate_fall_interval)})", "yes" if row.kept else "no"]
         for row in verdict.itertuples()])
    ceiling = record["ceiling_steps_per_s"]
    return "\n".join([
        f"Transfer check of `{record['variant']}`: {record['description']}.", "",
        f"Physics ceiling (one run, {record['settings']['ceiling_seconds']:g} s each): today {ceiling['today']:,.0f} "
        f"steps/s, variant {ceiling['variant']:,.0f} steps/s ({record['ceiling_speedup']:.2f}x).",
        f"Teacher training wall time: variant {record['candidate_training_wall_time_s'] / 60:.1f} min"
        + (f", reference {record['reference_training_wall_time_s'] / 60:.1f} min (its stage's timing file)."
           if record["reference_training_wall_time_s"] is not None else "."), "",
        f"Both teachers under today's physics, evaluation seeds {record['settings']['eval_seeds']}, "
        f"{record['settings']['episodes']} episodes per level and seed. A level is kept when the candidate's mean "
        f"distance is at least {record['settings']['distance_kept']:g} of the reference's and it falls no more "
        "often (point estimates; intervals: bootstrap over episodes, Wilson for falls):", "",
        table,
        f"Verdict: **{'passes' if record['passes'] else 'fails'}** "
        f"({sum(record['kept'].values())} of {len(record['kept'])} levels kept).",
    ]) + "\n"


def run(params: Params, options: TransferOptions, reference_dir: Path, terrain_dir: Path, out: Path,
        checkpoints: Path, reference_timing: Path | None = None, show_progress: bool = True) -> dict:
    """The whole check (see the module docstring); returns what run.json holds."""
    torch.set_num_threads(1)
    seeds = options.eval_seeds or (params.evaluate.seed, params.evaluate.seed + 1000)
    episodes = options.episodes or params.evaluate.episodes
    files = {name: out / name for name in ("episodes.csv", "summary.md", "run.json")}
    ensure_writable(files=tuple(files.values()), folders=(checkpoints,))
    TeacherPolicy(reference_dir)  # a missing or damaged reference must not wait for training
    train_terrains, eval_terrains = load_terrains(terrain_dir, "train"), load_terrains(terrain_dir, "eval")
    today = ceiling_rate(params, train_terrains, options.ceiling_seconds)
    with trained_under(options.variant) as chosen:
        cheaper = ceiling_rate(params, train_terrains, options.ceiling_seconds)
        outputs = TeacherOutputs(checkpoints / "model", checkpoints / "checkpoints", out / "training.csv")
        manifest = train_teacher(params, terrain_dir, outputs, show_progress)
    rows = (evaluation_rows("reference", reference_dir, params, eval_terrains, seeds, episodes)
            + evaluation_rows("candidate", outputs.model_dir, params, eval_terrains, seeds, episodes))
    table = pd.DataFrame(rows)
    verdict = judge(table, options)
    reference_s = reference_training_wall_time(reference_timing)
    record = {
        "variant": options.variant, "description": chosen.description,
        "settings": {**options.model_dump(mode="json"), "eval_seeds": list(seeds), "episodes": episodes},
        "ceiling_steps_per_s": {"today": today, "variant": cheaper}, "ceiling_speedup": cheaper / today,
        "candidate_training_wall_time_s": manifest["wall_time_s"], "candidate_timesteps": manifest["timesteps"],
        "reference_training_wall_time_s": reference_s,
        "levels": json.loads(verdict.to_json(orient="records")),
        "kept": {row.level: bool(row.kept) for row in verdict.itertuples()},
        "passes": bool(verdict.kept.all()),
    }
    atomic_write_text(files["episodes.csv"], table.to_csv(index=False))
    atomic_write_text(files["summary.md"], format_summary(verdict, record))
    atomic_write_text(files["run.json"], json.dumps(record, indent=2) + "\n")
    return record
