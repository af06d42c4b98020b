"""Score saved fine-tuning candidates again on the training terrains, as the stage's selection does, with more
episodes per level (experiment student_selection_depth, issue 16).

The stage scores each candidate on `student.finetune.select_episodes` (32) episodes per level of the training
terrains, seeds from the `student.selection` stream, against the teacher on the same episodes
(`pipeline/student/selection.py`). This script does the same for every `candidate_<steps>` folder (an exported
student, written by this experiment's `code.patch`) with `--episodes` episodes per level, and writes one CSV row
per candidate: the score (worst level's margin to the bar), the mean margin, and per level the distance ratio,
the fall-rate gap and the falls of student and teacher.

Run with the experiment's code first on the path, from the repository root that holds data/:
    PYTHONPATH=<worktree> python select_depth.py --params P --candidates DIR --episodes 128 --out scores.csv
"""

import argparse
import csv
import os
from pathlib import Path

import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.comparison import bar_margins, compare_with_teacher
from pipeline.evaluation.episodes import evaluate_levels, run_episodes, summarize
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.seeds import seed_for
from pipeline.student.export import load_student_policy
from pipeline.student.selection import candidate_score
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--candidates", type=Path, required=True, help="folder of candidate_<steps> folders")
    parser.add_argument("--episodes", type=int, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--teacher", type=Path, default=Path("data/teacher"))
    parser.add_argument("--terrain", type=Path, default=Path("data/terrain"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = load_params(args.params)
    folders = sorted(args.candidates.glob("candidate_*"))
    if not folders:
        raise SystemExit(f"{args.candidates}: no candidate_<steps> folders")
    if args.out.exists():
        raise SystemExit(f"{args.out}: exists; not overwritten")
    settings = params.student.finetune
    layout = ObservationLayout(params.env.observation)
    terrains = load_terrains(args.terrain, "train")
    seed = seed_for(params, "student.selection")
    teacher = TeacherPolicy(args.teacher, deterministic=True, layout=layout)
    reference = evaluate_levels(teacher, params.env, terrains, args.episodes, seed)
    rows = []
    for folder in folders:
        summaries = {}
        for index, level in enumerate(LEVEL_NAMES):  # a fresh history on every level, as the stage does
            policy = load_student_policy(folder, layout)
            summaries[level] = summarize(run_episodes(policy, params.env, terrains, level, args.episodes, seed + index))
        comparison = compare_with_teacher(summaries, reference)
        score = candidate_score(bar_margins(comparison, settings.select_min_distance_ratio,
                                            settings.select_max_fall_rate_gap))
        row = {"candidate": folder.name, "timesteps": int(folder.name.split("_")[1]), "episodes": args.episodes,
               "selection_seed": seed, "score": round(score[0], 4), "mean_margin": round(score[1], 4)}
        for level in LEVEL_NAMES:
            row[f"{level}_distance_ratio"] = round(comparison[level]["distance_ratio"], 4)
            row[f"{level}_fall_rate_gap"] = round(comparison[level]["fall_rate_gap"], 4)
            row[f"{level}_student_falls"] = round(summaries[level]["fall_rate"] * args.episodes)
            row[f"{level}_teacher_falls"] = round(reference[level]["fall_rate"] * args.episodes)
        rows.append(row)
        print(f"{folder.name}: score {score[0]:+.4f}, mean margin {score[1]:+.4f}", flush=True)
    temporary = args.out.with_suffix(".tmp")
    with temporary.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(temporary, args.out)


if __name__ == "__main__":
    main()
