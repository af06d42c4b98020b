"""The work of the `evaluate` stage: teacher and student on every evaluation level, metrics and recordings."""

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.metrics import episode_metrics, level_metrics, value_errors
from pipeline.student.export import load_student_policy
from pipeline.teacher.policy import TeacherPolicy
from pipeline.evaluation.trace import EpisodeTrace, collect_traces
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.reporting.tables import fmt, markdown_table, percent
from pipeline.scene import build_scene
from pipeline.terrain.store import TerrainSet, load_terrains
from pipeline.timing import StageClock
from pipeline.viz.episode import record_comparison, record_episode

POLICIES = ("teacher", "student")
COMPARISON_LEVEL = LEVEL_NAMES[-1]
"""The level of the side-by-side recording `teacher_vs_student_<level>.rrd`: the hardest, where the two differ
most. Both episodes are the first of the level, so they share the seed (the robot, the pushes)."""
FOOT_NAMES = ("FL", "FR", "RL", "RR")
EPISODE_COLUMNS = ("policy", "level", "episode", "distance", "fell", "forward_velocity", "steps") + tuple(
    f"contact_{foot}" for foot in FOOT_NAMES)
"""The columns of `episodes.csv`: distance in m, forward velocity in m/s (mean over the episode), steps in
control steps, contact as the fraction of the episode each foot was on the ground."""


@dataclass(frozen=True)
class EvaluateOutputs:
    metrics_json: Path
    """`{policy: {level: {metric: value}}}` for `dvc metrics`."""
    table_csv: Path
    """One row per policy x level, every metric (reward terms and feet as columns)."""
    table_markdown: Path
    """The main columns as a Markdown table."""
    run_json: Path
    """Episodes, seed and the recordings written."""
    episodes_csv: Path
    """One row per policy x level x episode (`EPISODE_COLUMNS`): what interval estimates over episodes need."""
    timing: Path
    """Wall time and recording sizes (see pipeline/timing.py)."""
    recordings: Path | None
    """Folder for `<policy>_<level>.rrd` and `teacher_vs_student_<COMPARISON_LEVEL>.rrd`; None: no recordings."""


def robot_mass(terrains: TerrainSet) -> float:
    """Total mass of the simulated robot, kg (nominal, before randomization)."""
    return float(build_scene(next(iter(terrains.levels.values()))).body_mass.sum())


def make_policy(name: str, teacher: TeacherPolicy | None, student_dir: Path, layout: ObservationLayout):
    """A fresh policy object (the student starts with an empty history)."""
    if name == "teacher":
        if teacher is None:
            raise ValueError("the teacher policy is needed to evaluate the teacher")
        return teacher
    if name == "student":
        return load_student_policy(student_dir, layout)
    raise ValueError(f"unknown policy {name!r}; policies: {list(POLICIES)}")


def evaluate_policy_on_level(
    name: str, teacher: TeacherPolicy | None, student_dir: Path, params: Params, terrains: TerrainSet, level: str,
    episodes: int,
) -> tuple[dict, list[EpisodeTrace]]:
    """Metrics of `name` on `level` (seeded by level, so both policies meet the same robots and pushes)."""
    if level not in LEVEL_NAMES:
        raise ValueError(f"unknown level {level!r}; levels: {list(LEVEL_NAMES)}")
    layout = ObservationLayout(params.env.observation)
    seed = params.evaluate.seed + LEVEL_NAMES.index(level)
    value_function = teacher.value if name == "teacher" else None
    traces = collect_traces(
        make_policy(name, teacher, student_dir, layout), params.env, terrains, level, episodes, seed, value_function
    )
    metrics = level_metrics(traces, robot_mass(terrains))
    if name == "teacher":
        metrics.update(value_errors(traces, params.teacher.ppo.gamma, teacher.scale_reward))
    return metrics, traces


def recording_path(folder: Path, policy: str, level: str) -> Path:
    return Path(folder) / f"{policy}_{level}.rrd"


def comparison_path(folder: Path, level: str) -> Path:
    return Path(folder) / f"teacher_vs_student_{level}.rrd"


def run(params: Params, teacher_dir: Path, student_dir: Path, terrain_dir: Path, outputs: EvaluateOutputs) -> dict:
    """Evaluate both policies on every level; write metrics, tables and (optionally) recordings."""
    torch.set_num_threads(1)  # beside the simulation threads on small machines (see pipeline/teacher/train.py)
    clock = StageClock()
    settings = params.evaluate
    terrains = load_terrains(terrain_dir, "eval")
    teacher = TeacherPolicy(teacher_dir, deterministic=True, layout=ObservationLayout(params.env.observation))
    ensure_writable(files=(outputs.metrics_json, outputs.table_csv, outputs.table_markdown, outputs.run_json,
                           outputs.episodes_csv, outputs.timing),
                    folders=(outputs.recordings,) if outputs.recordings is not None else ())
    results: dict[str, dict[str, dict]] = {name: {} for name in POLICIES}
    sizes: dict[str, int] = {}
    if outputs.recordings is not None:
        outputs.recordings.mkdir(parents=True, exist_ok=True)  # a declared output, even with record: false
    recording = outputs.recordings is not None and settings.record
    compared: dict[str, EpisodeTrace] = {}
    episode_rows: list[dict] = []
    for name in POLICIES:
        for level in LEVEL_NAMES:
            metrics, traces = evaluate_policy_on_level(
                name, teacher, student_dir, params, terrains, level, settings.episodes
            )
            results[name][level] = metrics
            episode_rows += episode_table_rows(name, level, traces)
            if recording:
                path = record_episode(
                    recording_path(outputs.recordings, name, level), traces[0], terrains.levels[level],
                    build_scene(terrains.levels[level]), f"{name} on {level}", settings.recording_mesh_vertices,
                )
                sizes[path.name] = path.stat().st_size
                if level == COMPARISON_LEVEL:
                    compared[name] = traces[0]
    if recording:
        field = terrains.levels[COMPARISON_LEVEL]
        path = record_comparison(
            comparison_path(outputs.recordings, COMPARISON_LEVEL), compared, field, build_scene(field),
            f"{' vs '.join(compared)} on {COMPARISON_LEVEL}", settings.recording_mesh_vertices,
        )
        sizes[path.name] = path.stat().st_size
    atomic_write_text(outputs.metrics_json, json.dumps(results, indent=2) + "\n")
    table = metrics_frame(results)
    atomic_write_text(outputs.table_csv, table.to_csv(index=False))
    atomic_write_text(outputs.table_markdown, metrics_markdown(results))
    atomic_write_text(outputs.episodes_csv, pd.DataFrame(episode_rows, columns=list(EPISODE_COLUMNS)).to_csv(index=False))
    run = {"episodes": settings.episodes, "seed": settings.seed, "recordings": sorted(sizes)}
    atomic_write_text(outputs.run_json, json.dumps(run, indent=2) + "\n")
    return {"metrics": results, "run": run, "timing": clock.write(outputs.timing, recording_bytes=sizes)}


def episode_table_rows(policy: str, level: str, traces: list[EpisodeTrace]) -> list[dict]:
    """The `episodes.csv` rows of one policy on one level, in episode order."""
    rows = []
    for index, trace in enumerate(traces):
        metrics = episode_metrics(trace)
        rows.append({"policy": policy, "level": level, "episode": index, "distance": metrics["distance"],
                     "fell": bool(metrics["fell"]), "forward_velocity": metrics["forward_velocity"],
                     "steps": int(metrics["l"]),
                     **{f"contact_{foot}": value
                        for foot, value in zip(FOOT_NAMES, metrics["contact_fraction"], strict=True)}})
    return rows


def metrics_frame(results: dict[str, dict[str, dict]]) -> pd.DataFrame:
    """One row per policy x level; nested metrics flattened (`term_<name>`, `contact_<foot>`)."""
    rows = []
    for policy, levels in results.items():
        for level, metrics in levels.items():
            row = {"policy": policy, "level": level}
            for key, value in metrics.items():
                if key == "reward_terms":
                    row.update({f"term_{term}": v for term, v in value.items()})
                elif key == "contact_fraction":
                    row.update({f"contact_{foot}": v for foot, v in zip(FOOT_NAMES, value, strict=True)})
                else:
                    row[key] = value
            rows.append(row)
    return pd.DataFrame(rows)


def metrics_markdown(results: dict[str, dict[str, dict]]) -> str:
    """The headline metrics per policy and level."""
    headers = ["policy", "level", "success", "falls", "velocity (m/s)", "distance (m)", "CoT",
               "mean sq. torque (N²m²)", "contact FL/FR/RL/RR", "value L2 error"]
    rows = []
    for policy, levels in results.items():
        for level, m in levels.items():
            rows.append([policy, level, percent(m["success_rate"]), percent(m["fall_rate"]), m["forward_velocity"],
                         m["distance"], m["cost_of_transport"], fmt(m["mean_squared_torque"], 0),
                         m["contact_fraction"], fmt(m.get("value_l2_error"), 3)])
    return markdown_table(headers, rows, "ll" + "r" * 8)
