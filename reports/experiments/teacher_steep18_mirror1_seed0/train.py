"""Train the teacher stage with PPO plus the mirror-symmetry loss, for the issue-16 probe of this folder.

When these probes ran, `quadrl teacher` could not switch the mirror loss on, and `quadrl gait-check` evaluates on
the training terrain's own evaluation split, which here is the 9-18 degree one. This script runs exactly the
teacher stage's work (`pipeline.runs.teacher.run`: train, then the stage's 16-episode check) with
`teacher.ppo.mirror_weight` set to the given weight, so that the PPO is `pipeline.teacher.symmetry.MirrorPPO` of
that weight (the probes ran it inside the block `quadrl gait-check` then trained in, which built the same PPO).
The pre-registered evaluation is `quadrl evaluate` on data/terrain afterwards (see PREREGISTERED.md).

Run from the repository root:
    python reports/experiments/teacher_steep18_mirror1_seed0/train.py FOLDER --mirror-weight 1 \
        --terrain data/terrain_steep18 --checkpoints data/checkpoints/NAME
It writes FOLDER/teacher (model), FOLDER/training.csv, FOLDER/metrics.json and FOLDER/timing.json, from
FOLDER/params.yaml.
"""

import argparse
from pathlib import Path

from pipeline.params import load_params
from pipeline.runs import teacher as stage
from pipeline.runs.gait_check import with_mirror_weight
from pipeline.teacher.train import TeacherOutputs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="experiment folder holding params.yaml")
    parser.add_argument("--mirror-weight", type=float, required=True, help="weight of the mirror loss (> 0)")
    parser.add_argument("--terrain", type=Path, required=True, help="training terrain folder (quadrl terrain)")
    parser.add_argument("--checkpoints", type=Path, required=True, help="resumable checkpoints of this run")
    args = parser.parse_args()
    if args.mirror_weight <= 0:
        parser.error(f"--mirror-weight must be > 0 (got {args.mirror_weight}); weight 0 is plain `quadrl teacher`")
    params = load_params(args.folder / "params.yaml")
    outputs = TeacherOutputs(args.folder / "teacher", args.checkpoints, args.folder / "training.csv")
    results = stage.run(with_mirror_weight(params, args.mirror_weight), args.terrain, outputs,
                        args.folder / "metrics.json", args.folder / "timing.json", show_progress=False)
    print(f"{args.folder}: {results['timesteps']} steps in {results['timing']['training_wall_time_s'] / 60:.1f} min")
    for level, summary in results["levels"].items():
        print(f"  {level:<14} v {summary['forward_velocity']:5.2f} m/s  falls {summary['fall_rate']:4.2f}")


if __name__ == "__main__":
    main()
