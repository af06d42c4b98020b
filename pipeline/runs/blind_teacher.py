"""The work of `quadrl blind-teacher` (a tool, not a stage): how often does the teacher fall once it no longer
sees the terrain?

The student falls on steep_slopes and hills_rough where the teacher does not (issue 16). This tool runs the
teacher on the evaluation levels with its terrain fields rewritten (`pipeline.evaluation.perception`) on the
episodes `quadrl evaluate` and `quadrl student-bar` use (level k: seed + k, deterministic actions), and counts
falls and distance per perception. Writes `<out>/episodes.csv`, `<out>/levels.csv`, `<out>/summary.md` and
`<out>/run.json`.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from pydantic import Field, ValidationInfo, field_validator

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes
from pipeline.evaluation.perception import PERCEPTIONS, PerceptionFilter
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.base import StrictModel
from pipeline.reporting.stats import wilson_interval
from pipeline.reporting.tables import markdown_table
from pipeline.runs.tool_options import EvalSeeds, distinct_names_problem
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains


class BlindTeacherOptions(StrictModel):
    """What `quadrl blind-teacher` runs."""

    perceptions: tuple[str, ...] = Field(PERCEPTIONS, min_length=1)
    """Perceptions to run (`pipeline.evaluation.perception.PERCEPTIONS`), each once."""
    levels: tuple[str, ...] = Field(("steep_slopes", "hills_rough"), min_length=1)
    """Evaluation levels, each once (names of `LEVEL_NAMES`)."""
    episodes: int | None = Field(None, ge=1)
    """Episodes (robots) per level and seed; default `evaluate.episodes`."""
    eval_seeds: EvalSeeds = None
    """Seeds of level index 0; default `evaluate.seed` and `evaluate.seed` + 1000 (the student bar's)."""

    @field_validator("perceptions", "levels")
    @classmethod
    def _distinct_known_names(cls, names: tuple[str, ...], info: ValidationInfo) -> tuple[str, ...]:
        allowed = PERCEPTIONS if info.field_name == "perceptions" else LEVEL_NAMES
        problem = distinct_names_problem(names, tuple(allowed), info.field_name)
        if problem:
            raise ValueError(problem)
        return names


def level_rows(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per perception, evaluation seed and level: episodes, falls with a 95 % Wilson interval, mean distance."""
    rows = []
    for (perception, seed, level), group in episodes.groupby(["perception", "eval_seed", "level"], sort=False):
        falls, count = int(group.fell.sum()), len(group)
        low, high = wilson_interval(falls, count)
        rows.append({"perception": perception, "eval_seed": seed, "level": level, "episodes": count,
                     "falls": falls, "fall_rate": falls / count, "fall_low": low, "fall_high": high,
                     "distance": float(group.distance.mean())})
    return pd.DataFrame(rows)


def format_summary(levels: pd.DataFrame, record: dict) -> str:
    table = markdown_table(
        ["perception", "seed", "level", "falls (95 % Wilson)", "mean distance (m)"],
        [[row.perception, row.eval_seed, row.level,
          f"{row.falls} / {row.episodes}, {100 * row.fall_rate:.0f} % ({100 * row.fall_low:.0f}-{100 * row.fall_high:.0f})",
          f"{row.distance:.2f}"] for row in levels.itertuples()])
    return "\n".join([
        f"The teacher ({record['teacher']}) under rewritten terrain perception, {record['episodes']} episodes per "
        f"level and seed, evaluation seeds {record['eval_seeds']} (level k: seed + k), deterministic actions. "
        "`flat`: both terrain fields as a level plane at the ground under the base gives them; `feet_only`: the "
        "ground at the feet seen, the grid under and ahead of the base flat.", "", table, ""]) + "\n"


def run(params: Params, options: BlindTeacherOptions, teacher_dir: Path, terrain_dir: Path, out: Path) -> dict:
    files = {name: out / name for name in ("episodes.csv", "levels.csv", "summary.md", "run.json")}
    ensure_writable(files=tuple(files.values()))
    seeds = options.eval_seeds or (params.evaluate.seed, params.evaluate.seed + 1000)
    episodes = options.episodes or params.evaluate.episodes
    torch.set_num_threads(1)
    layout = ObservationLayout(params.env.observation)
    teacher = TeacherPolicy(teacher_dir, deterministic=True, layout=layout)
    for perception in options.perceptions:  # refuse a teacher without terrain fields before any episode
        PerceptionFilter(layout, perception)
    terrains = load_terrains(terrain_dir, "eval")
    rows = []
    for perception in options.perceptions:
        for seed in seeds:
            for level in options.levels:
                summaries = run_episodes(teacher, params.env, terrains, level, episodes,
                                         seed + LEVEL_NAMES.index(level), PerceptionFilter(layout, perception))
                rows += [{"perception": perception, "eval_seed": seed, "level": level, "episode": index,
                          "distance": float(s["distance"]), "fell": bool(s["fell"])}
                         for index, s in enumerate(summaries)]
    table = pd.DataFrame(rows)
    levels = level_rows(table)
    record = {"teacher": str(teacher_dir), "terrain": str(terrain_dir), "eval_seeds": list(seeds),
              "episodes": episodes, "perceptions": list(options.perceptions), "levels": list(options.levels),
              "results": json.loads(levels.to_json(orient="records"))}
    atomic_write_text(files["episodes.csv"], table.to_csv(index=False))
    atomic_write_text(files["levels.csv"], levels.to_csv(index=False))
    atomic_write_text(files["summary.md"], format_summary(levels, record))
    atomic_write_text(files["run.json"], json.dumps(record, indent=2) + "\n")
    return record
