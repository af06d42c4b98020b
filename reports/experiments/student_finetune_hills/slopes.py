"""Corridor slopes of the hard-level fields this experiment's students walked or were judged on (written after the
run, descriptive only: no rule reads it).

It needs the branch's code (`code.patch`, for `finetune_terrains`) and main's checkout for the data; output in
`slopes.txt`:

    cd <branch worktree> && PYTHONPATH=$PWD python <main>/reports/experiments/student_finetune_hills/slopes.py
"""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
MAIN = HERE.parents[2]
sys.path.insert(0, str(HERE.parent / "student_terrain_transfer"))
from probe import print_corridor_slopes  # noqa: E402

from pipeline.params import load_params  # noqa: E402
from pipeline.student.finetune import finetune_terrains  # noqa: E402
from pipeline.terrain.store import load_terrains  # noqa: E402

params = load_params(HERE / "params.yaml")
train = load_terrains(MAIN / "data" / "terrain", "train")
fields = {"training (amplitude 0.3)": train.levels,
          "fine-tuning (amplitude 0.5)": finetune_terrains(params.terrain, params.student.finetune.train_levels,
                                                           train).levels}
for name in ("terrain", "terrain_eval5", "terrain_eval6"):
    fields[f"{name} eval"] = load_terrains(MAIN / "data" / name, "eval").levels
print_corridor_slopes(fields, params.terrain.spawn_pad, 28)
