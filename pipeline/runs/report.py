"""The work of the `report` stage: read every stage's outputs, write the figures, the ablation tables and
`reports/README.md`."""

import itertools
import json
from dataclasses import dataclass
from pathlib import Path

from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import Params
from pipeline.reporting import ablation, claims, figures
from pipeline.reporting.headline import headline_metrics
from pipeline.reporting.inputs import read_evaluation, read_evaluation_episodes, read_stage_csv, read_stage_json
from pipeline.reporting.readme import ReportData, render_readme
from pipeline.reporting.timing import timing_summary
from pipeline.teacher.schedules import KLAdaptiveLR


@dataclass(frozen=True)
class ReportInputs:
    terrain_previews: Path
    teacher_log: Path
    teacher_metrics: Path
    rollouts_manifest: Path
    student_log: Path
    student_metrics: Path
    student_finetune_log: Path
    """Per-iteration log of the PPO fine-tuning; an empty file when it was off."""
    evaluation_metrics: Path
    evaluation_run: Path
    evaluation_episodes: Path
    """The evaluate stage's `episodes.csv`: one row per policy, level and episode."""
    ablation: Path
    timing: Path
    """The folder of the stages' timing files (`<stage>.json`, `ablate/<variant>.json`)."""


@dataclass(frozen=True)
class ReportOutputs:
    readme: Path
    figures: Path
    ablation_tables: Path
    """runs.csv, summary.csv and curves/<schedule>-ent<c2>.csv (DVC plots)."""
    timing_summary: Path
    """The wall times of every stage, as Markdown."""
    headline: Path
    """Per level teacher and student distance and falls, ratio and gap, and the claim verdicts (DVC metrics,
    the first `dvc metrics show` lists; see pipeline/reporting/headline.py)."""


def run(params: Params, inputs: ReportInputs, outputs: ReportOutputs) -> Path:
    """Write the figures, the ablation tables and the README; return the README's path."""
    teacher_log = read_stage_csv(inputs.teacher_log, ("timesteps", "mean_return", "forward_velocity", "fall_rate"))
    student_log = read_stage_csv(inputs.student_log, ("train_action_mse",))
    finetune_log = read_stage_csv(inputs.student_finetune_log, ("timesteps", "fall_rate", "distance", "episodes"),
                                  empty_ok=True)
    teacher_metrics = read_stage_json(inputs.teacher_metrics, ("timesteps", "levels"))
    student_metrics = read_stage_json(inputs.student_metrics, (
        "dagger_rounds", "imu", "samples", "finetune_timesteps", "finetune_kept_timesteps", "finetune_candidates"))
    rollouts = read_stage_json(inputs.rollouts_manifest, ("samples",))
    evaluation = read_evaluation(inputs.evaluation_metrics)
    evaluation_run = read_stage_json(inputs.evaluation_run, ("episodes", "seed"))
    episodes = read_evaluation_episodes(inputs.evaluation_episodes, evaluation)
    expected = list(itertools.product(params.ablate.schedules, params.ablate.ent_coefs, params.ablate.seeds))
    runs = ablation.load_runs(inputs.ablation, expected)
    summary = ablation.summarize_runs(runs)
    curves = ablation.training_curves(runs)
    ensure_writable(files=(outputs.readme, outputs.timing_summary, outputs.headline), folders=(outputs.figures, outputs.ablation_tables))
    _write_ablation_tables(outputs.ablation_tables, runs, summary, curves)

    base = outputs.readme.parent
    figure_paths = {
        "teacher": figures.teacher_training(teacher_log, outputs.figures / "teacher_training.png"),
        "student": figures.student_training(student_log, finetune_log, outputs.figures / "student_training.png"),
        "comparison": figures.teacher_vs_student(evaluation, outputs.figures / "teacher_vs_student.png"),
        "ablation_curves": figures.ablation_curves(curves, outputs.figures / "ablation_curves.png"),
        "ablation_bars": figures.ablation_bars(summary, outputs.figures / "ablation_bars.png"),
        "adaptive_rate": figures.adaptive_rate_curves(
            ablation.optimizer_curves(runs), params.teacher.ppo.target_kl, KLAdaptiveLR.min_lr,
            outputs.figures / "adaptive_rate.png"),
    }
    links = {name: path.relative_to(base).as_posix() if path.is_relative_to(base) else path.as_posix()
             for name, path in figure_paths.items()}
    verdicts = dict(zip(claims.CLAIM_NAMES, claims.all_verdicts(params, runs, evaluation, episodes), strict=True))
    data = ReportData(params, teacher_metrics, student_metrics, rollouts, evaluation, evaluation_run, runs, summary,
                      list(verdicts.values()), inputs.terrain_previews, links, ablation.changed_settings(runs, params))
    headline = headline_metrics(evaluation, {name: verdict.verdict for name, verdict in verdicts.items()})
    atomic_write_text(outputs.headline, json.dumps(headline, indent=2) + "\n")
    atomic_write_text(outputs.readme, render_readme(data, base))
    atomic_write_text(outputs.timing_summary, timing_summary(inputs.timing) + "\n")
    return outputs.readme


def _write_ablation_tables(folder: Path, runs, summary, curves) -> None:
    atomic_write_text(folder / "runs.csv", runs.to_csv(index=False))
    atomic_write_text(folder / "summary.csv", summary.to_csv(index=False))
    for (schedule, ent_coef), curve in curves.items():
        table = ablation.curve_table(curve)
        atomic_write_text(folder / "curves" / ablation.curve_file_name(schedule, ent_coef), table.to_csv(index=False))
