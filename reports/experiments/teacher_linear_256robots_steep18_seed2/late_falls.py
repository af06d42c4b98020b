"""Why the 9-18 degree seed-2 teacher falls on flat ground late in its episodes: speed, heading and side drift
over the episode, fallen against standing episodes, on the evaluation's flat level (seed 30000, 64 episodes).

Run from the repository root:
`python reports/experiments/teacher_linear_256robots_steep18_seed2/late_falls.py name=TEACHER_DIR ...`
Prints, per teacher, the mean forward speed, |y|, |yaw| and signed yaw (+: to the left) in 4-s windows for episodes that fell and that did not.
"""

import sys

import numpy as np

from pipeline.env.observations import ObservationLayout
from pipeline.env.sensing import quat_to_matrix
from pipeline.evaluation.trace import collect_traces
from pipeline.params import load_params
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains


def yaw_deg(qpos: np.ndarray) -> np.ndarray:
    """(T,) yaw of the base's x axis from the walking direction +x, degrees (the env's heading error)."""
    x_axis = quat_to_matrix(qpos[:, 3:7])[:, :, 0]
    return np.degrees(np.arctan2(x_axis[:, 1], x_axis[:, 0]))


def main(pairs: list[str]) -> None:
    params = load_params("params.yaml")
    terrains = load_terrains("data/terrain", "eval")
    for pair in pairs:
        name, folder = pair.split("=", 1)
        policy = TeacherPolicy(folder, deterministic=True, layout=ObservationLayout(params.env.observation))
        traces = collect_traces(policy, params.env, terrains, "flat", params.evaluate.episodes, params.evaluate.seed)
        steps_per_s = round(1 / traces[0].control_dt)
        episode_s = round(params.env.termination.episode_length_s)
        for fell in (True, False):
            group = [(t, yaw_deg(t.qpos)) for t in traces if bool(t.summary["fell"]) == fell]
            print(f"{name}: {'fell' if fell else 'stood'} {len(group)} of {len(traces)}")
            for start in range(0, episode_s, 4):
                window = slice(start * steps_per_s, (start + 4) * steps_per_s)
                rows = [(t, yaw) for t, yaw in group if len(t.forward_velocity) > window.start]
                if not rows:
                    continue
                speed = np.mean([t.forward_velocity[window].mean() for t, _ in rows])
                side = np.mean([np.abs(t.qpos[window, 1]).mean() for t, _ in rows])
                heading = np.mean([np.abs(yaw[window]).mean() for _, yaw in rows])
                signed = np.mean([yaw[window].mean() for _, yaw in rows])
                print(f"  {start:2d}-{start + 4:2d} s: {len(rows):2d} episodes, speed {speed:.2f} m/s, |y| {side:.2f} m,"
                      f" |yaw| {heading:.1f} deg, mean yaw {signed:+.1f} deg")


if __name__ == "__main__":
    main(sys.argv[1:])
