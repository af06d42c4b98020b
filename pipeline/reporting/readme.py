"""`reports/README.md`: what was run, how it went, and whether the seed document's claims hold here.

Every number and figure comes from the stage outputs named in `ReportInputs`; nothing is typed by hand.
"""

import itertools
import platform
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import pandas as pd

from pipeline.files import atomic_write_text
from pipeline.params import LEVEL_NAMES, Params
from pipeline.reporting import ablation, claims, figures
from pipeline.reporting.inputs import read_json
from pipeline.reporting.stats import one_fall_in_points, rate_with_interval
from pipeline.reporting.tables import fmt, markdown_table, percent

PACKAGES = ("mujoco", "torch", "stable-baselines3", "gymnasium", "numpy", "dvc", "rerun-sdk", "pydantic", "pandas")


class ReportInputError(ValueError):
    """A stage output the report needs is missing or unreadable."""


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
    ablation: Path


@dataclass(frozen=True)
class ReportOutputs:
    readme: Path
    figures: Path
    ablation_tables: Path
    """runs.csv, summary.csv and curves/<schedule>-ent<c2>.csv (DVC plots)."""


EVALUATION_METRICS = ("episodes", "success_rate", "fall_rate", "forward_velocity", "distance", "cost_of_transport",
                      "contact_fraction", "reward_terms")
TEACHER_METRICS = ("value_l2_error", "value_explained_variance", "mean_observed_return")


def _json(path: Path, required: tuple[str, ...]) -> dict:
    return read_json(path, required, ReportInputError, "run the stage that writes it: `dvc repro`")


def _csv(path: Path, required: tuple[str, ...], empty_ok: bool = False) -> pd.DataFrame:
    """The table in `path`; with `empty_ok`, an empty file (a stage that logged nothing) is an empty table."""
    if not Path(path).is_file():
        raise ReportInputError(f"{path}: missing (run the stage that writes it: `dvc repro`)")
    if empty_ok and Path(path).stat().st_size == 0:
        return pd.DataFrame()
    try:
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise ReportInputError(f"{path}: not a readable CSV table ({error})") from None
    missing = [column for column in required if column not in table.columns]
    if missing:
        raise ReportInputError(f"{path}: missing columns {missing}")
    return table


def _minutes(seconds: float | None) -> str:
    return "–" if seconds is None else f"{seconds / 60:.1f} min"


def build_report(params: Params, inputs: ReportInputs, outputs: ReportOutputs) -> Path:
    """Write the figures, the ablation tables and the README; return the README's path."""
    teacher_log = _csv(inputs.teacher_log, ("timesteps", "mean_return", "forward_velocity", "fall_rate"))
    student_log = _csv(inputs.student_log, ("train_action_mse",))
    finetune_log = _csv(inputs.student_finetune_log, ("timesteps", "fall_rate", "distance", "episodes"), empty_ok=True)
    teacher_metrics = _json(inputs.teacher_metrics, ("timesteps", "training_wall_time_s", "levels"))
    student_metrics = _json(inputs.student_metrics, ("dagger_rounds", "imu", "samples", "finetune_timesteps", "finetune_kept_timesteps", "finetune_candidates"))
    rollouts = _json(inputs.rollouts_manifest, ("samples",))
    evaluation = _json(inputs.evaluation_metrics, ("teacher", "student"))
    evaluation_run = _json(inputs.evaluation_run, ("episodes", "seed"))
    for policy in ("teacher", "student"):
        for level in LEVEL_NAMES:
            if level not in evaluation[policy]:
                raise ReportInputError(f"{inputs.evaluation_metrics}: {policy} lacks level {level!r}")
            required = EVALUATION_METRICS + (TEACHER_METRICS if policy == "teacher" else ())
            missing = [key for key in required if key not in evaluation[policy][level]]
            if missing:
                raise ReportInputError(f"{inputs.evaluation_metrics}: {policy}.{level} lacks {missing}")
    expected = list(itertools.product(params.ablate.schedules, params.ablate.ent_coefs, params.ablate.seeds))
    runs = ablation.load_runs(inputs.ablation, expected)
    summary = ablation.summarize_runs(runs)
    curves = ablation.training_curves(runs)
    _write_ablation_tables(outputs.ablation_tables, runs, summary, curves)

    base = outputs.readme.parent
    figure_paths = {
        "teacher": figures.teacher_training(teacher_log, outputs.figures / "teacher_training.png"),
        "student": figures.student_training(student_log, finetune_log, outputs.figures / "student_training.png"),
        "comparison": figures.teacher_vs_student(evaluation, outputs.figures / "teacher_vs_student.png"),
        "ablation_curves": figures.ablation_curves(curves, outputs.figures / "ablation_curves.png"),
        "ablation_bars": figures.ablation_bars(summary, outputs.figures / "ablation_bars.png"),
    }
    link = {name: path.relative_to(base).as_posix() if path.is_relative_to(base) else path.as_posix()
            for name, path in figure_paths.items()}
    verdicts = [claims.adaptive_beats_fixed(runs), claims.entropy_gives_robust_gaits(runs),
                claims.student_near_teacher(evaluation)]
    sections = [
        _header(verdicts),
        _what_was_run(params, teacher_metrics, rollouts, student_metrics, evaluation_run, runs),
        _terrain_section(inputs.terrain_previews, base),
        _teacher_section(teacher_metrics, link["teacher"]),
        _comparison_section(evaluation, link["comparison"]),
        _student_section(student_metrics, link["student"]),
        _ablation_section(params, summary, link["ablation_curves"], link["ablation_bars"]),
        _claims_section(verdicts),
        _recordings_section(evaluation_run),
        _reproduce_section(),
    ]
    atomic_write_text(outputs.readme, "\n".join(sections))
    return outputs.readme


def _write_ablation_tables(folder: Path, runs, summary, curves) -> None:
    atomic_write_text(folder / "runs.csv", runs.to_csv(index=False))
    atomic_write_text(folder / "summary.csv", summary.to_csv(index=False))
    for (schedule, ent_coef), curve in curves.items():
        table = ablation.curve_table(curve)
        atomic_write_text(folder / "curves" / ablation.curve_file_name(schedule, ent_coef), table.to_csv(index=False))


def _header(verdicts: list[claims.Verdict]) -> str:
    lines = ["# Results", "",
             "Generated by `quadrl report` (stage `report`) from the outputs of the other stages; do not edit by hand:",
             "`dvc repro` rewrites it.", "", "**The seed document's claims, as measured here:**", ""]
    lines += [f"- {v.claim}: **{v.verdict}**." for v in verdicts]
    return "\n".join(lines) + "\n"


def _versions() -> list[list[str]]:
    rows = [["python", platform.python_version()]]
    for package in PACKAGES:
        try:
            rows.append([package, metadata.version(package)])
        except metadata.PackageNotFoundError:
            rows.append([package, "not installed"])
    return rows


def _what_was_run(params: Params, teacher_metrics, rollouts, student_metrics, evaluation_run, runs) -> str:
    env, teacher, student = params.env, params.teacher, params.student
    extra = {k: v for k, v in env.reward.weights.items()} if env.reward.weights else {}
    lines = ["## What was run", "",
             f"- Environment: {env.num_envs} robots, {env.termination.episode_length_s:g} s episodes, control at "
             f"{1 / env.control_dt:.0f} Hz, action mode `{env.action.mode}`, reward set `{env.reward.set}`"
             + (f" with weights {extra}" if extra else "") + ".",
             f"- Teacher: PPO, {teacher_metrics['timesteps']:,} steps, schedule `{teacher.ppo.schedule}`, learning "
             f"rate {teacher.ppo.learning_rate:g}, c2 = {teacher.ppo.ent_coef:g}, seed {teacher.seed}.",
             f"- Rollouts: {rollouts['samples']:,} teacher samples.",
             f"- Student: {student.encoder.upper()} encoder over {student.history_steps} steps of "
             f"{'joint encoders, previous actions and IMU' if student.imu else 'joint encoders and previous actions'}, "
             f"{student.bc_epochs} behaviour-cloning epochs, {student.dagger_rounds} DAgger rounds "
             f"({student_metrics['samples']:,} samples in the end), "
             f"{student_metrics['finetune_timesteps']:,} steps of PPO fine-tuning.",
             f"- Evaluation: {evaluation_run['episodes']} episodes per policy and level on the evaluation terrains "
             f"(seed {evaluation_run['seed']}).",
             f"- Ablation: {len(runs)} teacher runs of {params.ablate.total_timesteps:,} steps each.", "",
             "Wall time of each stage on the machine that ran it:", ""]
    wall = [["teacher (training)", _minutes(teacher_metrics.get("training_wall_time_s"))],
            ["rollouts", _minutes(rollouts.get("wall_time_s"))],
            ["student (training and its evaluation)", _minutes(student_metrics.get("wall_time_s"))],
            ["evaluate", _minutes(evaluation_run.get("wall_time_s"))],
            [f"ablate ({len(runs)} runs, training only)", _minutes(float(runs.wall_time_s.sum()))]]
    lines.append(markdown_table(["stage", "wall time"], wall))
    lines += ["Versions:", "", markdown_table(["package", "version"], _versions())]
    return "\n".join(lines)


def _terrain_section(previews: Path, base: Path) -> str:
    images = sorted(Path(previews).glob("*.png")) if Path(previews).is_dir() else []
    lines = ["## Terrains", ""]
    if not images:
        return "\n".join(lines + ["No terrain previews were found.", ""])
    for image in images:
        target = image.relative_to(base).as_posix() if image.is_relative_to(base) else image.as_posix()
        lines.append(f"![{image.stem}]({target})")
    return "\n".join(lines) + "\n"


def _teacher_section(teacher_metrics: dict, figure: str) -> str:
    rows = [[level, m["forward_velocity"], percent(m["fall_rate"]), m["distance"], m["contact_fraction"]]
            for level, m in teacher_metrics["levels"].items()]
    return "\n".join([
        "## Teacher training", "", f"![teacher training]({figure})", "",
        f"At the end of training ({teacher_metrics['timesteps']:,} steps, deterministic policy, "
        f"{next(iter(teacher_metrics['levels'].values()))['episodes']} episodes per level):", "",
        markdown_table(["level", "velocity (m/s)", "falls", "distance (m)", "contact FL/FR/RL/RR"], rows),
    ])


def _comparison_section(evaluation: dict, figure: str) -> str:
    rows = []
    for level in LEVEL_NAMES:
        t, s = evaluation["teacher"][level], evaluation["student"][level]
        ratio = s["distance"] / t["distance"] if t["distance"] > 0 else None
        for policy, m in (("teacher", t), ("student", s)):
            rows.append([level if policy == "teacher" else "", policy, percent(m["success_rate"]),
                         rate_with_interval(m["fall_rate"], m["episodes"]), m["forward_velocity"],
                         m["distance"], m["cost_of_transport"], m["contact_fraction"],
                         fmt(ratio) if policy == "student" else "",
                         f"{(s['fall_rate'] - t['fall_rate']) * 100:+.0f} pts" if policy == "student" else ""])
    headers = ["level", "policy", "success", "falls (95 % interval)", "velocity (m/s)", "distance (m)", "CoT",
               "contact FL/FR/RL/RR", "distance ratio", "fall gap"]
    value_rows = [[level, fmt(evaluation["teacher"][level]["value_l2_error"], 4),
                   fmt(evaluation["teacher"][level]["value_explained_variance"]),
                   fmt(evaluation["teacher"][level]["mean_observed_return"])] for level in LEVEL_NAMES]
    terms = list(evaluation["teacher"][LEVEL_NAMES[0]]["reward_terms"])
    term_rows = [[term] + [fmt(evaluation[p][level]["reward_terms"][term], 3) for level in LEVEL_NAMES
                           for p in ("teacher", "student")] for term in terms]
    term_headers = ["term"] + [f"{level} {p[0].upper()}" for level in LEVEL_NAMES for p in ("teacher", "student")]
    return "\n".join([
        "## Teacher and student per level", "",
        "Same seeds for both policies on the evaluation terrains (a separately seeded set). Success: no fall "
        "during the episode. Falls carry their 95 % Wilson interval. "
        f"{one_fall_in_points(evaluation['teacher'][LEVEL_NAMES[0]]['episodes'])} CoT: mechanical cost of "
        "transport, Σ|τ·q̇| dt / (m g distance).", "",
        markdown_table(headers, rows, "ll" + "r" * 8), f"![teacher vs student]({figure})", "",
        "The teacher's value function against the discounted returns it then observed (in its training units, "
        "bootstrapped at the time limit):", "",
        markdown_table(["level", "value L2 error", "explained variance", "mean return"], value_rows),
        "Mean weighted reward term per step (T: teacher, S: student):", "",
        markdown_table(term_headers, term_rows),
    ])


def _kept_candidate(student_metrics: dict) -> str:
    candidates = student_metrics["finetune_candidates"]
    if not candidates:
        return ""
    scores = ", ".join(f"{row['timesteps']:,}: {row['score']:+.3f}" for row in candidates)
    return (f"; kept the candidate after {student_metrics['finetune_kept_timesteps']:,} steps, the best of "
            f"{len(candidates)} scored on the training terrains (the worst level's margin to the bar, distance "
            f"ratio minus its minimum or allowed fall-rate gap minus the gap, whichever is smaller; ties by the "
            f"mean margin; steps: score {scores})")


def _student_section(student_metrics: dict, figure: str) -> str:
    return "\n".join([
        "## Student training", "", f"![student training]({figure})", "",
        f"DAgger rounds: {student_metrics['dagger_rounds']}; IMU in the input: "
        f"{'yes' if student_metrics['imu'] else 'no (strict setting)'}; {student_metrics['samples']:,} samples; "
        f"PPO fine-tuning with the teacher's critic: {student_metrics['finetune_timesteps']:,} steps "
        "(`reports/student/finetune.csv`)" + _kept_candidate(student_metrics) + ".", "",
    ])


def _ablation_section(params: Params, summary: pd.DataFrame, curves: str, bars: str) -> str:
    def mean_std(row, column: str, digits: int = 1) -> str:
        std = row[f"{column}_std"]
        return f"{row[f'{column}_mean']:.{digits}f}" + ("" if pd.isna(std) else f" ± {std:.{digits}f}")

    rows = [[row["schedule"], f"{row['ent_coef']:g}", int(row["seeds"]), mean_std(row, "peak_return"),
             mean_std(row, "final_return"), mean_std(row, "final_value_loss", 4),
             mean_std(row, "mean_success", 2), mean_std(row, "hardest_level_success", 2),
             mean_std(row, "mean_distance", 1), mean_std(row, "hardest_level_distance", 1)]
            for _, row in summary.iterrows()]
    headers = ["schedule", "c2", "seeds", "peak return", "final return", "final value loss", "success (levels)",
               "success (hardest)", "distance (levels, m)", "distance (hardest, m)"]
    return "\n".join([
        "## Ablation: learning rate schedule x entropy coefficient", "",
        f"Each run is the default teacher at {params.ablate.total_timesteps:,} steps; mean ± standard deviation "
        f"over seeds. Returns are 10-iteration averages of the training episodes' return; success (no fall) and "
        f"distance per episode are measured afterwards with {params.ablate.eval_episodes} deterministic episodes "
        f"per level (a robot that stands still succeeds, so read success beside distance).", "",
        markdown_table(headers, rows, "lrr" + "r" * 7),
        f"![ablation curves]({curves})", "", f"![ablation bars]({bars})", "",
    ])


def _claims_section(verdicts: list[claims.Verdict]) -> str:
    lines = ["## The seed document's claims", "",
             "A comparison holds when the difference of means is in the claimed direction and larger than twice "
             "its standard error over runs; \"not resolved\" means these runs cannot tell the two apart.", ""]
    for verdict in verdicts:
        lines += [f"**{verdict.claim}: {verdict.verdict}.** {verdict.evidence}", ""]
    return "\n".join(lines)


def _recordings_section(evaluation_run: dict) -> str:
    sizes = evaluation_run.get("recording_bytes", {})
    lines = ["## Recordings", ""]
    if not sizes:
        return "\n".join(lines + ["No recordings were made (`evaluate.record` is false).", ""])
    lines += ["One episode per policy and level, in the DVC cache under `data/recordings/evaluation/` "
              "(open with `rerun <file>`; `quadrl record --policy student --level hills_rough` makes one on demand):",
              "", markdown_table(["file", "size (MB)"], [[name, f"{size / 1e6:.1f}"] for name, size in sorted(sizes.items())])]
    return "\n".join(lines)


def _reproduce_section() -> str:
    return "\n".join([
        "## Reproduce and vary", "",
        "```bash",
        "make reproduce                                   # = dvc repro: every stage above",
        "dvc exp run -S teacher.ppo.ent_coef=0.0          # one ad-hoc variant of the whole pipeline",
        "dvc exp run --queue -S teacher.ppo.schedule=adaptive && dvc queue start",
        "dvc metrics show && dvc plots show               # tables and curves",
        "```", "",
    ])
