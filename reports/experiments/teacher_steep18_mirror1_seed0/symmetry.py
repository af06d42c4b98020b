"""Gait and symmetry of teachers on the evaluation terrains (data/terrain, root params.yaml: its evaluation
seed 30000 and 64 episodes per level): each foot's contact fraction and their spread (max - min; the issue's
bar is 0.05), the diagonal pairs' in-step shares (1 in a trot), the policy's mirror error (RMS of
a(o) - M_a a(M_o o) over the observations met, executed actions in [-1, 1]) and the mean sideways offset from
the centre line (m).

Run from the repository root:
`python reports/experiments/teacher_steep18_mirror1_seed0/symmetry.py OUT.json NAME=TEACHER_DIR [NAME=TEACHER_DIR ...]`
It uses `pipeline.runs.gait_check.evaluate_policy` and `level_table`, the measurement and the gait bar
`quadrl gait-check` judges by.
"""

import json
import sys
from pathlib import Path

import pandas as pd

from pipeline.files import atomic_write_text
from pipeline.params import load_params
from pipeline.runs.gait_check import CONTACT_COLUMNS, GaitCheckOptions, evaluate_policy, level_table
from pipeline.terrain.store import load_terrains

OPTIONS = GaitCheckOptions()
BAR = OPTIONS.max_contact_spread


def main(out: Path, teachers: dict[str, Path]) -> None:
    params = load_params(Path("params.yaml"))
    seed, episodes = params.evaluate.seed, params.evaluate.episodes
    terrains = load_terrains(Path("data/terrain"), "eval")
    record = {"eval_seed": seed, "episodes": episodes, "teachers": {}}
    for name, folder in teachers.items():
        rows, symmetry = evaluate_policy(name, folder, params, terrains, (seed,), episodes)
        table = level_table(pd.DataFrame(rows), OPTIONS)
        levels = {row.level: {"contact_fraction": [float(getattr(row, column)) for column in CONTACT_COLUMNS],
                              "spread": row.contact_spread, "falls": row.falls, "velocity": row.forward_velocity}
                  for row in table.itertuples()}
        even = bool(table.gait_even.all())
        record["teachers"][name] = {"folder": str(folder), **symmetry, "gait_even": even, "levels": levels}
        print(f"{name}: mirror error {symmetry['mirror_error']:.3f}, "
              f"mean offset {symmetry['mean_course_offset_m']:+.2f} m, "
              f"gait even (all spreads <= {BAR}): {'yes' if even else 'no'}")
        for level, summary in levels.items():
            feet = " ".join(f"{value:.3f}" for value in summary["contact_fraction"])
            print(f"  {level:<14} contact {feet}  spread {summary['spread']:.3f}  falls {summary['falls']}/{episodes}"
                  f"  v {summary['velocity']:.2f} m/s")
    atomic_write_text(out, json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 3 or any("=" not in argument for argument in sys.argv[2:]):
        sys.exit("usage: symmetry.py OUT.json NAME=TEACHER_DIR [NAME=TEACHER_DIR ...]")
    main(Path(sys.argv[1]), dict(argument.split("=", 1) for argument in sys.argv[2:]))
