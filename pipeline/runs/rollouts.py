"""The work of the `rollouts` stage: the trained teacher on every level of the training terrains."""

from pathlib import Path

import torch

from pipeline.env.observations import ObservationLayout
from pipeline.files import ensure_writable
from pipeline.hashing import config_hash
from pipeline.params import Params
from pipeline.seeds import seed_for
from pipeline.student.collect import collect_all_levels, robots_per_level
from pipeline.student.dataset import save_rollouts
from pipeline.teacher.policy import TeacherPolicy, teacher_model_hash
from pipeline.terrain.store import load_terrains
from pipeline.timing import StageClock


def run(params: Params, teacher_dir: Path, terrain_dir: Path, out: Path, timing: Path) -> dict:
    """Record the teacher on every level of the training terrains; write the dataset and `timing`; return the
    manifest."""
    torch.set_num_threads(1)
    settings = params.rollouts
    clock = StageClock()
    env_params = params.env
    teacher = TeacherPolicy(teacher_dir, deterministic=settings.deterministic,
                            layout=ObservationLayout(env_params.observation))
    terrains = load_terrains(terrain_dir, "train")
    ensure_writable(files=(timing,), folders=(out,))
    rollouts = collect_all_levels(
        env_params, terrains, robots_per_level(settings.num_envs, {}), settings.steps_per_level,
        seed_for(params, "rollouts.collection"), teacher,
    )
    metadata = {
        "observation_layout": ObservationLayout(env_params.observation).as_dict(),
        "params_hash": config_hash(env=env_params, rollouts=settings),
        "teacher_model_hash": teacher_model_hash(teacher_dir),
        "samples": rollouts.num_samples,
        "fall_rate_per_step": float(rollouts.terminated.mean()),
    }
    manifest = save_rollouts(out, rollouts, metadata)
    clock.write(timing)
    return manifest
