"""Shared fixtures: tiny parameters that keep every stage fast."""

from pathlib import Path

import pytest
import yaml

REPO_ROOT = Path(__file__).resolve().parents[1]

TINY_PARAMS = {
    "terrain": {"seed": 3, "eval_seed": 4, "length": 8.0, "width": 3.0, "resolution": 0.1, "spawn_pad": 1.5},
    "env": {"num_envs": 4, "termination": {"episode_length_s": 0.4}},
    "teacher": {
        "total_timesteps": 256,
        "checkpoint_every": 64,
        "log_every": 1,
        "eval_episodes": 2,
        "ppo": {"n_steps": 16, "num_minibatches": 2, "ent_coef": 0.01},
        "policy": {"actor_hidden": [16], "critic_hidden": [16]},
    },
    "rollouts": {"num_envs": 2, "steps_per_level": 12},
    "student": {
        "history_steps": 6, "encoder_channels": 8, "head_hidden": [16], "batch_size": 32, "bc_epochs": 2,
        "dagger_rounds": 1, "dagger_steps_per_level": 6, "dagger_epochs": 1,
        "dagger_level_weights": {"hills_rough": 2.0}, "train_threads": 1,
        "finetune": {"timesteps": 128, "critic_warmup_timesteps": 64, "select_every": 64, "select_episodes": 1,
                     "num_envs": 4, "schedule": "linear", "reward_weights": {"foot_clearance": 5.0}},
    },
    "evaluate": {"seed": 30000, "episodes": 2, "recording_mesh_vertices": 400},
    "ablate": {
        "schedules": ["fixed", "adaptive"], "ent_coefs": [0.0, 0.01], "seeds": [0], "total_timesteps": 128,
        "eval_episodes": 1, "eval_seed": 40_000, "num_envs": None,
    },
}
"""Every stage in seconds: small terrains, 4 robots, 0.4 s episodes, 256 teacher steps, and a 2 x 2 x 1
ablation grid of two PPO iterations (128 steps: the first episodes end in the second) per variant, on the
teacher's 4 robots (`ablate.num_envs: None`; its default, 64, would make one iteration 1,024 steps)."""


@pytest.fixture(scope="session", autouse=True)
def _sb3_logger_folder_in_pytest_tmp(tmp_path_factory):
    """Stable-Baselines3 makes a folder for its logger at every `learn` (`SB3-<time>` in the system's temporary
    folder unless SB3_LOGDIR names one), even when it logs nothing: point it into pytest's temporary folders,
    which pytest prunes, instead of leaving a folder per test behind (Ray workers inherit the variable)."""
    patch = pytest.MonkeyPatch()
    patch.setenv("SB3_LOGDIR", str(tmp_path_factory.mktemp("sb3_logger")))
    yield
    patch.undo()


@pytest.fixture
def tiny_params_file(tmp_path: Path) -> Path:
    """A params.yaml with small terrains."""
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(TINY_PARAMS))
    return path


def tiny_params_with_episodes(folder: Path, episode_length_s: float) -> Path:
    """`folder/params.yaml`: TINY_PARAMS with episodes of `episode_length_s` (long enough for a tool to see falls)."""
    path = folder / "params.yaml"
    env = {**TINY_PARAMS["env"], "termination": {"episode_length_s": episode_length_s}}
    path.write_text(yaml.safe_dump({**TINY_PARAMS, "env": env}))
    return path


@pytest.fixture(scope="session")
def tiny_trained_teacher(tmp_path_factory) -> tuple[Path, Path]:
    """(teacher folder, terrain folder) of a teacher trained on TINY_PARAMS, built once per test process."""
    from pipeline.params import validate_params
    from pipeline.runs.terrain import TerrainOutputs
    from pipeline.runs.terrain import run as build_terrains
    from pipeline.teacher.train import TeacherOutputs, train_teacher

    folder = tmp_path_factory.mktemp("tiny_teacher")
    params = validate_params(TINY_PARAMS)
    build_terrains(params.terrain, TerrainOutputs(folder / "terrain", folder / "previews", folder / "t.rrd"))
    train_teacher(params, folder / "terrain", TeacherOutputs(folder / "teacher", folder / "checkpoints",
                                                             folder / "training.csv"), show_progress=False)
    return folder / "teacher", folder / "terrain"
