"""The work of `quadrl student-bar` (a tool, not a stage): does the student bar hold across student seeds?

Issue 16 judges the student by seeds, not by one run: the bar (`pipeline.evaluation.comparison`: distance
at least 0.9 of the teacher's, falls at most 5 points above the teacher's) must hold on every level for at
least 4 of 5 student seeds, 64 episodes per level. `quadrl student-sweep` trains the seeds; this tool judges
them on the evaluation terrains, on one or more evaluation seeds (level k: seed + k), exactly as the
`evaluate` stage runs them (deterministic teacher, a fresh student history per level). The teacher is run
once per evaluation seed and shared by every student.

A student may be an ensemble: several model folders whose mean action is the policy
(`pipeline.student.ensemble`).

Writes `<out>/episodes.csv` (one row per policy, evaluation seed, level and episode), `<out>/levels.csv`
(per student, evaluation seed and level: distances, falls with 95 % Wilson intervals, ratio, gap, bar),
`<out>/summary.md` and `<out>/run.json`.
"""

import json
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.comparison import bar_margins, compare_with_teacher, meets_bar
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params, ParamsError
from pipeline.params.student import STUDENT_BAR_DISTANCE_RATIO, STUDENT_BAR_FALL_RATE_GAP
from pipeline.reporting.stats import wilson_interval
from pipeline.reporting.tables import markdown_table
from pipeline.runs.tool_options import distinct_seeds_problem
from pipeline.student.ensemble import load_student_ensemble_policy
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

TEACHER = "teacher"


def _episodes(policy_factory, params: Params, terrains, seed: int, episodes: int) -> dict[str, list[dict]]:
    """Per level, the episode summaries of a fresh policy from `policy_factory()` (level k: seed + k)."""
    return {level: run_episodes(policy_factory(), params.env, terrains, level, episodes, seed + index)
            for index, level in enumerate(LEVEL_NAMES)}


def _rows(name: str, seed: int, per_level: dict[str, list[dict]]) -> list[dict]:
    return [{"policy": name, "eval_seed": seed, "level": level, "episode": episode,
             "distance": float(summary["distance"]), "fell": bool(summary["fell"])}
            for level, summaries in per_level.items() for episode, summary in enumerate(summaries)]


def judge(teacher: dict[str, list[dict]], student: dict[str, list[dict]]) -> list[dict]:
    """Per level: both distances and fall counts, the ratio, the gap, the margin and whether the bar holds."""
    teacher_summary = {level: summarize(episodes) for level, episodes in teacher.items()}
    student_summary = {level: summarize(episodes) for level, episodes in student.items()}
    comparison = compare_with_teacher(student_summary, teacher_summary)
    margins = bar_margins(comparison)
    rows = []
    for level, row in comparison.items():
        count = len(student[level])
        falls = {name: int(sum(episode["fell"] for episode in episodes[level]))
                 for name, episodes in ((TEACHER, teacher), ("student", student))}
        rows.append({
            "level": level, "episodes": count,
            "teacher_distance": teacher_summary[level]["distance"],
            "student_distance": student_summary[level]["distance"],
            "teacher_falls": falls[TEACHER], "student_falls": falls["student"],
            "student_fall_interval": wilson_interval(falls["student"], count),
            "distance_ratio": row["distance_ratio"], "fall_rate_gap": row["fall_rate_gap"],
            "margin": margins[level], "meets_bar": meets_bar(row),
        })
    return rows


def format_summary(levels: pd.DataFrame, record: dict) -> str:
    table = markdown_table(
        ["student", "seed", "level", "distance ratio", "falls: teacher / student", "gap (points)", "bar"],
        [[row.student, row.eval_seed, row.level,
          "-" if row.distance_ratio is None or pd.isna(row.distance_ratio) else f"{row.distance_ratio:.3f}",
          f"{row.teacher_falls} / {row.student_falls} of {row.episodes}", f"{100 * row.fall_rate_gap:+.1f}",
          "yes" if row.meets_bar else "**no**"]
         for row in levels.itertuples()])
    passing = [name for name, ok in record["passes"].items() if ok]
    return "\n".join([
        f"Student bar (distance >= {STUDENT_BAR_DISTANCE_RATIO:g} x the teacher's, falls <= teacher + "
        f"{100 * STUDENT_BAR_FALL_RATE_GAP:g} points) on the evaluation levels, evaluation seeds "
        f"{record['eval_seeds']}, {record['episodes']} episodes per level and seed:", "",
        table, "",
        f"**{len(passing)} of {len(record['passes'])} students** clear the bar on every level and evaluation seed"
        + (f": {', '.join(passing)}." if passing else "."),
    ]) + "\n"


def _members(folders: Path | str | Sequence[Path | str]) -> tuple[Path, ...]:
    """One model folder, or the folders of an ensemble (any sequence of them)."""
    if isinstance(folders, (str, Path)):
        return (Path(folders),)
    return tuple(Path(folder) for folder in folders)


def run(params: Params, teacher_dir: Path, students: dict[str, Path | Sequence[Path]], terrain_dir: Path, out: Path,
        eval_seeds: tuple[int, ...] | None = None, episodes: int | None = None) -> dict:
    """Judge every student in `students` (name -> model folder, or a tuple of folders for an ensemble of
    students) against the teacher; returns run.json."""
    if not students:
        raise ParamsError("--student: name at least one student folder")
    members = {name: _members(folders) for name, folders in students.items()}
    empty = sorted(name for name, folders in members.items() if not folders)
    if empty:
        raise ParamsError(f"--student: {', '.join(empty)} names no model folder")
    seeds = eval_seeds or (params.evaluate.seed, params.evaluate.seed + 1000)
    problem = distinct_seeds_problem(tuple(seeds))
    if problem:
        raise ParamsError(f"--eval-seeds: {problem}")
    episodes = episodes or params.evaluate.episodes
    torch.set_num_threads(1)
    files = {name: out / name for name in ("episodes.csv", "levels.csv", "summary.md", "run.json")}
    ensure_writable(files=tuple(files.values()))
    layout = ObservationLayout(params.env.observation)
    teacher = TeacherPolicy(teacher_dir, deterministic=True, layout=layout)
    for folders in members.values():  # a missing or damaged student must not wait for the teacher's episodes
        load_student_ensemble_policy(folders, layout)
    terrains = load_terrains(terrain_dir, "eval")
    episode_rows, level_rows = [], []
    for seed in seeds:
        teacher_episodes = _episodes(lambda: teacher, params, terrains, seed, episodes)
        episode_rows += _rows(TEACHER, seed, teacher_episodes)
        for name, folders in members.items():
            student_episodes = _episodes(lambda folders=folders: load_student_ensemble_policy(folders, layout),
                                         params, terrains, seed, episodes)
            episode_rows += _rows(name, seed, student_episodes)
            level_rows += [{"student": name, "eval_seed": seed, **row}
                           for row in judge(teacher_episodes, student_episodes)]
    levels = pd.DataFrame(level_rows)
    record = {
        "eval_seeds": list(seeds), "episodes": episodes,
        "students": {name: str(folders[0]) if len(folders) == 1 else [str(folder) for folder in folders]
                     for name, folders in members.items()},
        "levels": json.loads(levels.to_json(orient="records")),
        "passes": {name: bool(levels[levels.student == name].meets_bar.all()) for name in students},
    }
    record["students_passing"] = sum(record["passes"].values())
    atomic_write_text(files["episodes.csv"], pd.DataFrame(episode_rows).to_csv(index=False))
    atomic_write_text(files["levels.csv"], levels.to_csv(index=False))
    atomic_write_text(files["summary.md"], format_summary(levels, record))
    atomic_write_text(files["run.json"], json.dumps(record, indent=2) + "\n")
    return record
