"""The sweep's reading (PREREGISTERED.md): seeds that pass the bar, pooled fall rates on the hard levels with
95 % Wilson intervals, and the fine-tuning's worst margins per candidate, for the anchor and the baseline.

    PYTHONPATH=. python reports/experiments/student_anchor/summarize.py \
        --bar reports/experiments/student_anchor/bar_seeds01 reports/experiments/student_anchor/bar_seeds23 \
        --metrics 'reports/experiments/student_anchor/seed{k}/student_stage_metrics.json' \
        --baseline-bar reports/experiments/student_bar_lr1e-4 \
        --baseline-metrics 'reports/experiments/student_finetune_lr/seed{k}/student_stage_metrics.json' \
        --metrics-for lr1e-4_seed0=reports/experiments/student_finetune_lr/student_stage_metrics.json
"""

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.reporting.stats import wilson_interval

HARD = ("steep_slopes", "hills_rough")


def wilson(k: int, n: int) -> str:
    low, high = wilson_interval(k, n)
    return f"{100 * k / n:.1f} % [{100 * low:.1f}, {100 * high:.1f}] ({k} of {n})"


def read_levels(bar_dirs: list[Path]) -> pd.DataFrame:
    """The `levels.csv` of one or more `quadrl student-bar` runs; runs must agree on the teacher's episodes."""
    levels = pd.concat([pd.read_csv(folder / "levels.csv") for folder in bar_dirs], ignore_index=True)
    repeated = levels.duplicated(["student", "eval_seed", "level"])
    if repeated.any():
        twice = sorted(set(levels.student[repeated]))
        raise SystemExit(f"{[str(f) for f in bar_dirs]}: students judged twice: {twice}")
    teacher = levels.groupby(["eval_seed", "level"])[["teacher_falls", "teacher_distance"]].nunique()
    if (teacher > 1).any().any():
        differing = teacher[(teacher > 1).any(axis=1)]
        raise SystemExit(f"{[str(f) for f in bar_dirs]}: the runs' teacher episodes differ:\n{differing}")
    return levels


def reading(bar_dirs: list[Path], metrics_pattern: str, name: str, prefix: str, overrides: dict[str, str]) -> list[str]:
    levels = read_levels(bar_dirs)
    levels = levels[levels.student.str.startswith(prefix)]
    lines = [f"## {name} ({', '.join(str(f) for f in bar_dirs)})", ""]
    per_student = levels.groupby("student")["meets_bar"].all()
    lines.append(f"- seeds passing on every level and both evaluation seeds: **{int(per_student.sum())} of "
                 f"{len(per_student)}** ({', '.join(per_student.index[per_student]) or 'none'})")
    for level in HARD:
        rows = levels[levels.level == level]
        teacher = rows.drop_duplicates("eval_seed")
        lines.append(f"- {level}: students {wilson(int(rows.student_falls.sum()), int(rows.episodes.sum()))}, "
                     f"teacher {wilson(int(teacher.teacher_falls.sum()), int(teacher.episodes.sum()))}")
    lines += ["", "| student | kept at | worst margins over the fine-tuning | largest drop between candidates |",
              "|---|---:|---|---:|"]
    for student in per_student.index:
        seed = int(student.rsplit("seed", 1)[1])
        path = Path(overrides.get(student, metrics_pattern.format(k=seed)))
        if not path.is_file():
            lines.append(f"| {student} | | ({path} missing) | |")
            continue
        metrics = json.loads(path.read_text())
        scores = [c["score"] for c in metrics["finetune_candidates"]]
        swing = float(max(0.0, -np.min(np.diff(scores)))) if len(scores) > 1 else float("nan")
        lines.append(f"| {student} | {metrics['finetune_kept_timesteps'] / 1e6:.1f} M | "
                     f"{', '.join(f'{s:+.3f}' for s in scores)} | {swing:.3f} |")
    return lines + [""]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--bar", type=Path, nargs="+", required=True)
    parser.add_argument("--metrics", required=True)
    parser.add_argument("--baseline-bar", type=Path, nargs="+")
    parser.add_argument("--baseline-metrics")
    parser.add_argument("--prefix", default="anchor_seed", help="students pooled: names starting with this")
    parser.add_argument("--baseline-prefix", default="lr1e-4_seed")
    parser.add_argument("--metrics-for", action="append", default=[], help="STUDENT=PATH, where the pattern misses")
    args = parser.parse_args()
    overrides = dict(item.split("=", 1) for item in args.metrics_for)
    lines = reading(args.bar, args.metrics, "imitation anchor, weight 3", args.prefix, overrides)
    if args.baseline_bar:
        lines += reading(args.baseline_bar, args.baseline_metrics, "baseline: PPO alone, rate 1e-4",
                         args.baseline_prefix, overrides)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
