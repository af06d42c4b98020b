"""The work of `quadrl record` (a tool, not a stage): one evaluation episode of one policy on one level, as
a Rerun recording."""

from pathlib import Path

import torch

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.trace import EpisodeTrace
from pipeline.files import ensure_writable
from pipeline.params import Params
from pipeline.runs.evaluate import evaluate_policy_on_level
from pipeline.scene import build_scene
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains
from pipeline.viz.episode import record_episode


def run(params: Params, policy: str, level: str, teacher_dir: Path, student_dir: Path, terrain_dir: Path,
        out: Path) -> EpisodeTrace:
    """Run the first evaluation episode of `policy` on `level` (the seed `quadrl evaluate` uses), record it to
    `out` and return its trace."""
    terrains = load_terrains(terrain_dir, "eval")
    torch.set_num_threads(1)
    teacher = (TeacherPolicy(teacher_dir, layout=ObservationLayout(params.env.observation)) if policy == "teacher"
               else None)
    ensure_writable(files=(out,))
    _, traces = evaluate_policy_on_level(policy, teacher, student_dir, params, terrains, level, episodes=1)
    record_episode(out, traces[0], terrains.levels[level], build_scene(terrains.levels[level]),
                   f"{policy} on {level}", params.evaluate.recording_mesh_vertices)
    return traces[0]
