"""The work of `quadrl gait-check` (a tool, not a stage): does a mirror-symmetry loss give an even gait?

The teacher's four feet are not on the ground equally long (issue 16). The model is left-right symmetric
(`tests/test_robot.py`), so the difference is learned. The check:

1. trains a teacher with `params` (the stage's seed and budget) whose PPO adds the mirror loss of weight
   `mirror_weight` (`teacher.ppo.mirror_weight` set to it; weight 0 trains plain PPO, which gives a reference
   for `params` that differ from the stage's, such as another teacher seed);
2. evaluates it and the reference teacher (the stage's) on the evaluation levels, `episodes` robots per
   level and evaluation seed (level k: seed + k), deterministic actions;
3. reports per policy, evaluation seed and level: forward velocity, falls (95 % Wilson interval), each foot's
   contact fraction and their spread (max - min), how often the diagonal pairs and the front pair of feet are
   in step (`pipeline.evaluation.gait`: a trot has both diagonals near 1), and the policy's mirror error
   (`mirror_error`, on every tenth step's observations);
4. judges both policies by the issue's bars, fixed here before any run: on every level and evaluation seed,
   a contact spread of at most `max_contact_spread` and a fall rate of at most `max_fall_rate`; on flat a
   velocity of at least `min_flat_velocity`, on hills_rough at least `min_hills_velocity`.

Writes `<out>/episodes.csv` (one row per policy, evaluation seed, level and episode), `<out>/levels.csv`,
`<out>/summary.md`, `<out>/run.json`, and the candidate's `<out>/training.csv` and model files
(`<out>/teacher/`, small enough to commit; `quadrl record --teacher <out>/teacher` shows its gait in Rerun).
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from pydantic import Field

from pipeline.cluster import pack_folder, publish_folder
from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes
from pipeline.evaluation.gait import IN_STEP_KEYS, InStepRecorder
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.base import StrictModel
from pipeline.reporting.stats import wilson_interval
from pipeline.reporting.tables import markdown_table
from pipeline.runs.tool_options import EvalSeeds, reference_training_wall_time
from pipeline.robot import LEGS
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.symmetry import mirror_error
from pipeline.teacher.train import TeacherOutputs, train_teacher
from pipeline.terrain.store import load_terrains

POLICIES = ("reference", "candidate")
CONTACT_COLUMNS = tuple(f"contact_{leg}" for leg in LEGS)
OBSERVATION_EVERY = 10
"""The mirror error reads every this many control steps' observations."""


class GaitCheckOptions(StrictModel):
    """What `quadrl gait-check` trains and the bars it judges by."""

    mirror_weight: float = Field(1.0, ge=0.0)
    """Weight of the mirror loss (mean squared action difference); 0: today's PPO, no mirror loss."""
    eval_seeds: EvalSeeds = None
    """Evaluation seeds of level index 0 (default: `evaluate.seed` and `evaluate.seed` + 1000)."""
    episodes: int | None = Field(None, ge=1)
    """Episodes per level and evaluation seed (default `evaluate.episodes`)."""
    max_contact_spread: float = Field(0.05, gt=0.0, le=1.0)
    max_fall_rate: float = Field(0.10, ge=0.0, le=1.0)
    min_flat_velocity: float = Field(1.3, ge=0.0)
    """m/s, on flat."""
    min_hills_velocity: float = Field(1.1, ge=0.0)
    """m/s, on hills_rough."""


def with_mirror_weight(params: Params, weight: float) -> Params:
    """`params` with the teacher's mirror-loss weight set to `weight` (already checked by `GaitCheckOptions`)."""
    ppo = params.teacher.ppo.model_copy(update={"mirror_weight": float(weight)})
    return params.model_copy(update={"teacher": params.teacher.model_copy(update={"ppo": ppo})})


class _SummaryAndObservations(InStepRecorder):
    """Keeps the episode summaries with their in-step shares, and every `OBSERVATION_EVERY`-th step's
    observations."""

    def __init__(self) -> None:
        super().__init__()
        self.observations: list[np.ndarray] = []
        self._observed_steps = 0

    def before_step(self, obs: np.ndarray) -> None:
        if self._observed_steps % OBSERVATION_EVERY == 0:
            self.observations.append(np.array(obs, dtype=np.float32))
        self._observed_steps += 1


def evaluate_policy(name: str, teacher_dir: Path, params: Params, terrains, seeds: tuple[int, ...],
                    episodes: int) -> tuple[list[dict], dict[str, float]]:
    """One row per evaluation seed, level and episode of the teacher in `teacher_dir`, and over the
    observations it met: its mirror error and its mean sideways offset from the course's centre line (m;
    robots spawn symmetrically about it, so a symmetric policy averages about 0)."""
    policy = TeacherPolicy(teacher_dir)
    rows, observations = [], []
    for seed in seeds:
        for index, level in enumerate(LEVEL_NAMES):
            recorder = _SummaryAndObservations()
            for episode, summary in enumerate(run_episodes(policy, params.env, terrains, level, episodes,
                                                           seed + index, recorder)):
                rows.append({"policy": name, "eval_seed": seed, "level": level, "episode": episode,
                             "distance": float(summary["distance"]), "fell": bool(summary["fell"]),
                             "forward_velocity": float(summary["forward_velocity"]),
                             **dict(zip(CONTACT_COLUMNS, map(float, summary["contact_fraction"]), strict=True)),
                             **{key: summary[key] for key in IN_STEP_KEYS}})
            observations.extend(recorder.observations)
    layout = ObservationLayout(params.env.observation)
    met = np.concatenate(observations)
    return rows, {"mirror_error": mirror_error(policy.model, policy.normalize, layout, met),
                  "mean_course_offset_m": float(met[:, layout.slices["privileged.course_offset"]].mean())}


def level_table(episodes: pd.DataFrame, options: GaitCheckOptions) -> pd.DataFrame:
    """Per policy, evaluation seed and level: velocity, falls with their interval, contact fractions, spread
    and whether each bar holds."""
    rows = []
    for (policy, seed, level), part in episodes.groupby(["policy", "eval_seed", "level"], sort=False):
        contacts = part[list(CONTACT_COLUMNS)].mean()
        falls, count = int(part.fell.sum()), len(part)
        velocity = float(part.forward_velocity.mean())
        spread = float(contacts.max() - contacts.min())
        minimum = {"flat": options.min_flat_velocity, "hills_rough": options.min_hills_velocity}.get(level)
        rows.append({
            "policy": policy, "eval_seed": seed, "level": level, "episodes": count, "forward_velocity": velocity,
            "falls": falls, "fall_interval": wilson_interval(falls, count), **contacts.to_dict(),
            "contact_spread": spread, **part[list(IN_STEP_KEYS)].mean().to_dict(),
            "gait_even": spread <= options.max_contact_spread,
            "falls_ok": falls / count <= options.max_fall_rate,
            "velocity_ok": minimum is None or velocity >= minimum,
        })
    return pd.DataFrame(rows)


def verdicts(levels: pd.DataFrame) -> dict[str, dict[str, bool]]:
    """Per policy: whether every level and seed keeps each bar, and all of them."""
    result = {}
    for policy, part in levels.groupby("policy", sort=False):
        bars = {bar: bool(part[bar].all()) for bar in ("gait_even", "falls_ok", "velocity_ok")}
        result[policy] = {**bars, "passes": all(bars.values())}
    return result


def format_summary(levels: pd.DataFrame, record: dict) -> str:
    table = markdown_table(
        ["policy", "seed", "level", "velocity (m/s)", "falls (95 %)", *(f"{leg}" for leg in LEGS), "spread",
         *(key.removeprefix("in_step_").replace("_", "-") + " in step" for key in IN_STEP_KEYS)],
        [[row.policy, row.eval_seed, row.level, f"{row.forward_velocity:.2f}",
          f"{row.falls}/{row.episodes} ({row.fall_interval[0]:.0%}-{row.fall_interval[1]:.0%})",
          *(f"{getattr(row, column):.3f}" for column in CONTACT_COLUMNS),
          f"{row.contact_spread:.3f}" + ("" if row.gait_even else " *"),
          *(f"{getattr(row, key):.2f}" for key in IN_STEP_KEYS)]
         for row in levels.itertuples()])
    settings = record["settings"]
    reference_s = record["reference_training_wall_time_s"]
    reference_time = f" (reference: {reference_s / 60:.1f} min)." if reference_s is not None else "."
    weight = settings["mirror_weight"]
    candidate = f"a mirror loss of weight {weight:g}" if weight > 0 else "today's PPO (no mirror loss)"
    lines = [
        f"Gait check: a teacher trained with {candidate} against the reference teacher, evaluation seeds "
        f"{settings['eval_seeds']}, {settings['episodes']} episodes per level and seed.",
        "",
        f"Candidate training: {record['candidate_timesteps']:,} steps, "
        f"{record['candidate_training_wall_time_s'] / 60:.1f} min" + reference_time,
        "Mirror error (RMS of a(o) - M_a a(M_o o), a the executed action in [-1, 1], on the evaluation's "
        "observations): "
        + ", ".join(f"{policy} {record['mirror_error'][policy]:.3f}" for policy in POLICIES) + ".",
        "Mean sideways offset from the course's centre line over those steps (spawns are symmetric about it): "
        + ", ".join(f"{policy} {record['mean_course_offset_m'][policy]:+.2f} m" for policy in POLICIES) + ".",
        "",
        table,
        "",
        f"Bars (fixed before the run): contact spread <= {settings['max_contact_spread']:g} (* misses), falls <= "
        f"{settings['max_fall_rate']:.0%}, flat >= {settings['min_flat_velocity']:g} m/s, hills_rough >= "
        f"{settings['min_hills_velocity']:g} m/s, on every level and seed. The in-step shares (steps on which "
        "both feet of a pair are in the same contact state; a trot has both diagonals near 1) describe the gait "
        "and are not a bar.",
    ]
    for policy in POLICIES:
        verdict = record["verdicts"][policy]
        lines.append(f"- {policy}: **{'passes' if verdict['passes'] else 'fails'}** (even gait "
                     f"{'yes' if verdict['gait_even'] else 'no'}, falls {'yes' if verdict['falls_ok'] else 'no'}, "
                     f"velocity {'yes' if verdict['velocity_ok'] else 'no'})")
    return "\n".join(lines) + "\n"


def run(params: Params, options: GaitCheckOptions, reference_dir: Path, terrain_dir: Path, out: Path,
        checkpoints: Path, reference_timing: Path | None = None, show_progress: bool = True) -> dict:
    """The whole check (see the module docstring); returns what run.json holds."""
    torch.set_num_threads(1)
    seeds = options.eval_seeds or (params.evaluate.seed, params.evaluate.seed + 1000)
    episodes = options.episodes or params.evaluate.episodes
    files = {name: out / name for name in ("episodes.csv", "levels.csv", "summary.md", "run.json")}
    ensure_writable(files=tuple(files.values()) + (out / "training.csv",), folders=(checkpoints,))
    TeacherPolicy(reference_dir)  # a missing or damaged reference must not wait for training
    eval_terrains = load_terrains(terrain_dir, "eval")
    outputs = TeacherOutputs(checkpoints / "model", checkpoints / "checkpoints", out / "training.csv")
    manifest = train_teacher(with_mirror_weight(params, options.mirror_weight), terrain_dir, outputs, show_progress)
    rows, symmetry = [], {}
    for policy, folder in (("reference", reference_dir), ("candidate", outputs.model_dir)):
        policy_rows, symmetry[policy] = evaluate_policy(policy, folder, params, eval_terrains, seeds, episodes)
        rows += policy_rows
    table = pd.DataFrame(rows)
    levels = level_table(table, options)
    reference_s = reference_training_wall_time(reference_timing)
    record = {
        "settings": {**options.model_dump(mode="json"), "eval_seeds": list(seeds), "episodes": episodes},
        "candidate_training_wall_time_s": manifest["wall_time_s"], "candidate_timesteps": manifest["timesteps"],
        "reference_training_wall_time_s": reference_s,
        "mirror_error": {policy: values["mirror_error"] for policy, values in symmetry.items()},
        "mean_course_offset_m": {policy: values["mean_course_offset_m"] for policy, values in symmetry.items()},
        "levels": json.loads(levels.to_json(orient="records")),
        "verdicts": verdicts(levels),
    }
    atomic_write_text(files["episodes.csv"], table.to_csv(index=False))
    atomic_write_text(files["levels.csv"], levels.to_csv(index=False))
    atomic_write_text(files["summary.md"], format_summary(levels, record))
    atomic_write_text(files["run.json"], json.dumps(record, indent=2) + "\n")
    publish_folder(out / "teacher", pack_folder(outputs.model_dir))
    return record
