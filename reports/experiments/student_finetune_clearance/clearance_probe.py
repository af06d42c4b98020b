"""How high the feet swing: the mechanism check of PREREGISTERED.md (descriptive, not a rule).

For each policy, whole episodes on evaluation levels (the episodes of `quadrl evaluate`: level k uses seed + k),
every swing (a run of control steps with the foot off the ground, at least 2 steps) gives its apex: the foot's
largest height above the terrain under it. Prints the median and 10th percentile apex, and the share of swings
whose apex stays below the penalty's clearance height (0.08 m), per policy and level.

    python reports/experiments/student_finetune_clearance/clearance_probe.py --episodes 32 \
        teacher=data/teacher r0=<256-robot student s0> c0=<clearance student s0> ...
"""

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.fall_trace import collect_fall_traces
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.runs.evaluate import make_policy
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

CLEARANCE_M = 0.08
MIN_SWING_STEPS = 2


def swing_apexes(foot_z_above_ground: np.ndarray, contact: np.ndarray) -> list[float]:
    """Apex of every complete swing of every foot: (T, 4) heights and contacts of one episode."""
    apexes = []
    for foot in range(contact.shape[1]):
        airborne = ~contact[:, foot]
        start = None
        for t, up in enumerate(airborne):
            if up and start is None:
                start = t
            elif not up and start is not None:
                if start > 0 and t - start >= MIN_SWING_STEPS:  # a swing that began and ended in the episode
                    apexes.append(float(foot_z_above_ground[start:t, foot].max()))
                start = None
    return apexes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="+", help="name=folder; the name 'teacher' reads a teacher folder")
    parser.add_argument("--params", default="params.yaml")
    parser.add_argument("--terrain", default="data/terrain")
    parser.add_argument("--levels", default="flat,steep_slopes")
    parser.add_argument("--episodes", type=int, default=32)
    parser.add_argument("--seed", type=int, default=30000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = load_params(Path(args.params))
    terrains = load_terrains(Path(args.terrain), "eval")
    layout = ObservationLayout(params.env.observation)
    rows = []
    for spec in args.policies:
        name, folder = spec.split("=", 1)
        for level in args.levels.split(","):
            if name == "teacher":
                policy = make_policy("teacher", TeacherPolicy(Path(folder), deterministic=True, layout=layout),
                                     Path(folder), layout)
            else:
                policy = make_policy("student", None, Path(folder), layout)
            seed = args.seed + LEVEL_NAMES.index(level)
            traces = collect_fall_traces(policy, params.env, terrains, level, args.episodes, seed)
            field = terrains.levels[level]
            apexes = []
            for trace in traces:
                feet = trace.foot_position
                ground = field.height_at(feet[:, :, 0].ravel(), feet[:, :, 1].ravel()).reshape(feet.shape[:2])
                apexes += swing_apexes(feet[:, :, 2] - ground, trace.foot_contact)
            apexes = np.asarray(apexes)
            rows.append({"policy": name, "level": level, "seed": seed, "episodes": args.episodes,
                         "falls": sum(trace.fell for trace in traces), "swings": len(apexes),
                         "apex_median_m": np.median(apexes), "apex_p10_m": np.percentile(apexes, 10),
                         f"below_{CLEARANCE_M}_m": float(np.mean(apexes < CLEARANCE_M))})
            print(rows[-1], flush=True)
    print(pd.DataFrame(rows).to_markdown(index=False, floatfmt=".3f"))


if __name__ == "__main__":
    main()
