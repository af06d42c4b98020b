"""The work of `quadrl falls` (a tool, not a stage): run a policy on evaluation levels and say why each fall
happened (`pipeline.evaluation.falls` holds the rules).

Level k of `LEVEL_NAMES` runs on seed + k, as `quadrl evaluate` does, so with the same seed and episode count
the episodes are the evaluation's own. Writes `<out>/falls.csv` (one row per fall, `FALL_COLUMNS`) and
`<out>/summary.md` (counts per level and category, the foot-event base rates, the settings).
"""

from collections import Counter
from pathlib import Path
from typing import Literal

import pandas as pd
import torch
from pydantic import Field, field_validator

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.fall_trace import FallTrace, collect_fall_traces
from pipeline.evaluation.falls import CATEGORIES, FALL_COLUMNS, FallSettings, classify_fall, event_rates
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.base import StrictModel
from pipeline.reporting.tables import markdown_table
from pipeline.runs.evaluate import make_policy
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains


class FallsOptions(StrictModel):
    """What `quadrl falls` runs."""

    policy: Literal["teacher", "student"] = "teacher"
    """The policy whose falls are analysed (deterministic actions, as in `quadrl evaluate`)."""
    levels: tuple[str, ...] = Field(("steep_slopes", "hills_rough"), min_length=1)
    """Evaluation levels, each once (names of `LEVEL_NAMES`)."""
    episodes: int | None = Field(None, ge=1)
    """Episodes (robots) per level; default `evaluate.episodes`."""
    seed: int | None = Field(None, ge=0)
    """Seed of level index 0; level k uses seed + k. Default `evaluate.seed` (the evaluation's episodes)."""
    thresholds: FallSettings = Field(default_factory=FallSettings)
    """The classification thresholds."""

    @field_validator("levels")
    @classmethod
    def _known_levels(cls, levels: tuple[str, ...]) -> tuple[str, ...]:
        unknown = [name for name in levels if name not in LEVEL_NAMES]
        if unknown:
            raise ValueError(f"unknown level(s) {unknown}; levels: {list(LEVEL_NAMES)}")
        if len(set(levels)) != len(levels):
            raise ValueError(f"levels must be distinct, got {list(levels)}")
        return levels


def run(params: Params, options: FallsOptions, teacher_dir: Path, student_dir: Path, terrain_dir: Path,
        out: Path) -> tuple[pd.DataFrame, str]:
    """Run `options.policy` on every level of `options`, classify every fall, write falls.csv and summary.md
    into `out`; return the table and the summary."""
    torch.set_num_threads(1)
    episodes = options.episodes or params.evaluate.episodes
    seed = params.evaluate.seed if options.seed is None else options.seed
    terrains = load_terrains(terrain_dir, "eval")
    layout = ObservationLayout(params.env.observation)
    teacher = (TeacherPolicy(teacher_dir, deterministic=True, layout=layout) if options.policy == "teacher"
               else None)
    ensure_writable(files=(out / "falls.csv", out / "summary.md"))
    rows, rates, seeds = [], {}, {}
    for level in options.levels:
        seeds[level] = seed + LEVEL_NAMES.index(level)
        policy = make_policy(options.policy, teacher, student_dir, layout)
        traces = collect_fall_traces(policy, params.env, terrains, level, episodes, seeds[level])
        rows += fall_rows(traces, terrains.levels[level], options.thresholds)
        rates[level] = {"falls": sum(trace.fell for trace in traces), **event_rates(traces, options.thresholds)}
    table = pd.DataFrame(rows, columns=list(FALL_COLUMNS))
    summary = summary_markdown(table, rates, seeds, episodes, options)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "falls.csv", table.to_csv(index=False, float_format="%.4g"))
    atomic_write_text(out / "summary.md", summary)
    return table, summary


def fall_rows(traces: list[FallTrace], field, settings: FallSettings) -> list[dict]:
    """The falls.csv rows of one level's episodes, in episode order (episodes without a fall give none)."""
    return [classify_fall(trace, field, index, settings) for index, trace in enumerate(traces) if trace.fell]


def summary_markdown(table: pd.DataFrame, rates: dict[str, dict], seeds: dict[str, int], episodes: int,
                     options: FallsOptions) -> str:
    """Counts per level and category, triggers, directions and the foot-event base rates, as Markdown."""
    levels = list(seeds)
    lines = [f"# Falls of the {options.policy}", "",
             f"{episodes} episodes per level; seeds: " + ", ".join(f"{level} {seeds[level]}" for level in levels)
             + ". Rules and thresholds: `pipeline/evaluation/falls.py`.", "", "## Falls per category", ""]
    counts = Counter(zip(table["level"], table["category"], strict=True))
    rows = [[level, str(rates[level]["falls"])] + [str(counts[(level, c)]) for c in CATEGORIES] for level in levels]
    lines += [markdown_table(["level", "falls"] + list(CATEGORIES), rows, "l" + "r" * (len(CATEGORIES) + 1)), ""]
    for column, title in (("trigger", "Triggers"), ("direction", "Terrain under the base at the fall"),
                          ("ramp_edge", "Ramp edge under the robot at the onset")):
        values = sorted({str(v) or "none" for v in table[column]}) if len(table) else []
        found = Counter(zip(table["level"], [str(v) or "none" for v in table[column]], strict=True))
        lines += [f"## {title}", "", markdown_table(["level"] + values, [[level] + [str(found[(level, v)]) for v in values]
                                                                           for level in levels], "l" + "r" * len(values)), ""]
    lines += ["## Foot events away from falls", "",
              f"Fraction of {options.thresholds.window_s:g}-s windows that end before any fall's window in which "
              "the rule fires (a cause is telling only if it is rarer here than before the falls).", ""]
    rows = []
    for level in levels:
        mine = table[table["level"] == level]
        before = (f"{(mine['slipping_feet'] != '').mean():.0%}", f"{(mine['caught_feet'] != '').mean():.0%}") if len(mine) \
            else ("–", "–")
        rows.append([level, str(rates[level]["windows"]), f"{rates[level]['slip']:.1%}", before[0],
                     f"{rates[level]['catch']:.1%}", before[1]])
    lines += [markdown_table(["level", "windows", "slip (away)", "slip (before falls)", "catch (away)",
                              "catch (before falls)"], rows, "lrrrrr"), ""]
    lines += ["## Thresholds", "", "```", options.thresholds.model_dump_json(indent=2), "```", ""]
    return "\n".join(lines)
