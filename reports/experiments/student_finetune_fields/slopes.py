"""Corridor slopes of every hard-level field this experiment's students trained or were judged on (after the run).

It needs the branch's code (`code.patch`, for `training_variant`) and main's checkout for the data; output in
`slopes.txt`:

    cd <branch worktree> && PYTHONPATH=$PWD python <main>/reports/experiments/student_finetune_fields/slopes.py
"""
import sys
from pathlib import Path
HERE = Path(__file__).resolve().parent
MAIN = HERE.parents[2]
sys.path.insert(0, str(HERE.parent / "student_terrain_transfer"))
from probe import print_corridor_slopes
from pipeline.params import load_params
from pipeline.terrain.generate import training_variant
from pipeline.terrain.store import load_terrains

params = load_params(HERE / "params.yaml")
fields = {"train (variant 0)": training_variant(params.terrain, 0)}
for k in (1, 2, 3):
    fields[f"variant {k}"] = training_variant(params.terrain, k)
for name in ("terrain", "terrain_eval3", "terrain_eval4"):
    fields[f"{name} eval"] = load_terrains(MAIN / "data" / name, "eval").levels
print_corridor_slopes(fields, params.terrain.spawn_pad, 18)
