"""Corridor slopes of the hard-level fields this experiment's students walked or were judged on (written after the
run, descriptive only: no rule reads it).

It needs the branch's code (`code.patch`, for `finetune_terrains`) and main's checkout for the data; output in
`slopes.txt`:

    cd <branch worktree> && PYTHONPATH=$PWD python <main>/reports/experiments/student_finetune_hills/slopes.py
"""
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MAIN = HERE.parents[2]
sys.path.insert(0, str(HERE.parent / "student_terrain_transfer"))
from probe import corridor_slopes_deg  # noqa: E402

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
print("corridor slopes (degrees): mean / 95th percentile, along x | across")
for name, levels in fields.items():
    cells = []
    for level in ("steep_slopes", "hills_rough"):
        field = levels[level]
        along, across = corridor_slopes_deg(field.heights, field.resolution, params.terrain.spawn_pad)
        cells.append(f"{level} {along.mean():.1f} / {np.percentile(along, 95):.1f} | "
                     f"{across.mean():.1f} / {np.percentile(across, 95):.1f}")
    print(f"  {name:28s}: " + "; ".join(cells))
