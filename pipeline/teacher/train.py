"""Train the PPO teacher: environment, normalization, resume from checkpoint, log, final outputs."""

import csv
import io
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import torch
from stable_baselines3.common.vec_env import VecNormalize

from pipeline.env.vec_env import Go2VecEnv
from pipeline.files import atomic_path, atomic_write_text, exclusive_lock
from pipeline.hashing import config_hash
from pipeline.params import Params
from pipeline.seeds import seed_for
from pipeline.teacher.checkpoints import MANIFEST_FILE, MODEL_FILE, NORMALIZER_FILE, Checkpoint, CheckpointStore
from pipeline.teacher.model_file import make_reproducible
from pipeline.teacher.monitor import TrainingMonitor
from pipeline.teacher.algorithm import make_ppo, ppo_class
from pipeline.teacher.ppo import AdaptivePPO
from pipeline.terrain.store import load_terrains

OBSERVATION_CLIP = 10.0
"""Normalized observations are clipped to +-this."""
NOT_SAVED = ("start_time", "_old_distribution", "_update_kls", "ep_info_buffer", "ep_success_buffer")
"""PPO attributes left out of model.zip: the wall-clock start, the adaptive rule's per-update caches and SB3's
episode-info buffers (wall times in them). None is needed to load, resume or run the policy, and without
them the file is a function of params and code alone."""
LOCK_FILE = ".lock"
"""In the checkpoint folder: held while a process trains into it."""


@dataclass(frozen=True)
class TeacherOutputs:
    model_dir: Path
    """model.zip, vecnormalize.pkl, manifest.json."""
    checkpoint_dir: Path
    """Resumable checkpoints (persisted across `dvc repro`)."""
    log_csv: Path
    """One row per PPO iteration (DVC plots)."""


def teacher_env_params(params: Params):
    """The environment the teacher trains in: `env`, with `teacher.num_envs` robots if set."""
    if params.teacher.num_envs is None:
        return params.env
    return params.env.model_copy(update={"num_envs": params.teacher.num_envs})


def teacher_config_hash(params: Params, terrain_metadata: dict) -> str:
    """What a checkpoint must match to be resumed: env and teacher params and the training terrains."""
    return config_hash(
        env=teacher_env_params(params), teacher=params.teacher, terrain=terrain_metadata["files"]["train"]
    )


WALL_TIME_COLUMNS = ("wall_time",)
"""Log columns that hold wall times: kept in checkpoints (a resumed run continues the clock), left out of
the declared logs (see pipeline/timing.py)."""


def write_log(path: Path, rows: list[dict], with_wall_time: bool = False) -> None:
    """The training log as CSV (atomically), without its wall-time columns unless `with_wall_time`."""
    if not with_wall_time:
        rows = [{k: v for k, v in row.items() if k not in WALL_TIME_COLUMNS} for row in rows]
    if not rows:
        atomic_write_text(path, "")
        return
    buffer = io.StringIO()
    # Every column of any row, in order of first appearance: a run resumed from a checkpoint written by older
    # code has rows without the columns added since (left empty).
    writer = csv.DictWriter(buffer, fieldnames=list(dict.fromkeys(key for row in rows for key in row)), restval="")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()})
    atomic_write_text(path, buffer.getvalue())


def read_log(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return [{k: float(v) if v != "" else math.nan for k, v in row.items()} for row in csv.DictReader(handle)]


def read_checkpoint_log(path: Path) -> list[dict]:
    """The log of a checkpoint: empty (nothing logged yet) or rows with their iteration and wall time (the
    resumed run numbers its iterations and clocks on from the last row)."""
    if path.stat().st_size == 0:
        return []
    rows = read_log(path)
    if not rows or not {"iteration", "wall_time"} <= set(rows[-1]):
        raise ValueError("not a training log with iteration and wall_time columns")
    return rows


def _save_model_files(model: AdaptivePPO, normalizer: VecNormalize, folder: Path) -> None:
    with atomic_path(folder / MODEL_FILE) as temporary:  # the temporary name ends in .zip, as SB3 wants
        model.save(temporary, exclude=list(NOT_SAVED))
        make_reproducible(temporary)
    with atomic_path(folder / NORMALIZER_FILE) as temporary:
        normalizer.save(temporary)


def train_teacher(params: Params, terrain_dir: Path, outputs: TeacherOutputs, show_progress: bool = True) -> dict:
    """Train the teacher (resuming a killed run of the same configuration; a finished one is never resumed);
    write the model, normalizer, manifest and log. Returns the manifest with the wall times (which
    the written manifest leaves out). A second process training into the
    same checkpoint folder is refused."""
    with exclusive_lock(Path(outputs.checkpoint_dir) / LOCK_FILE, f"the teacher checkpoint folder {outputs.checkpoint_dir}"):
        return _train(params, terrain_dir, outputs, show_progress)


def _train(params: Params, terrain_dir: Path, outputs: TeacherOutputs, show_progress: bool) -> dict:
    torch.set_num_threads(1)  # two torch threads beside the simulation threads run PPO ~40x slower on 2 cores
    terrains = load_terrains(terrain_dir, "train")
    settings = params.teacher
    digest = teacher_config_hash(params, terrains.metadata)
    store = CheckpointStore(outputs.checkpoint_dir, digest)
    seed = seed_for(params, "teacher.training")
    env = Go2VecEnv(teacher_env_params(params), terrains, seed=seed)
    resumed: Checkpoint | None = store.latest()
    if resumed is not None:
        normalizer = resumed.load(resumed.normalizer, lambda path: VecNormalize.load(str(path), env))
        algorithm = ppo_class(settings.ppo)
        model = resumed.load(resumed.model, lambda path: algorithm.load(path, env=normalizer, device="cpu"))
        rows = resumed.load(resumed.log, read_checkpoint_log)
        print(f"teacher: resuming from {resumed.folder} at {resumed.timesteps} steps")
    else:
        normalizer = VecNormalize(env, norm_obs=True, norm_reward=True, clip_obs=OBSERVATION_CLIP, gamma=settings.ppo.gamma)
        model = make_ppo(normalizer, settings, seed)
        rows = []
    offset = rows[-1]["wall_time"] if rows else 0.0

    def checkpoint(monitor: TrainingMonitor) -> None:
        def write(folder: Path) -> None:
            _save_model_files(model, normalizer, folder)
            write_log(folder / "log.csv", monitor.rows, with_wall_time=True)

        store.save(monitor.num_timesteps, write, {"wall_time": monitor.wall_time})

    layout = env.layout
    monitor = TrainingMonitor(
        total_timesteps=settings.total_timesteps,
        term_names=env.core.reward_function.term_names,
        describe_obs_column=lambda column: next(
            f"{key}[{column - s.start}]" for key, s in layout.slices.items() if s.start <= column < s.stop
        ),
        checkpoint=checkpoint,
        checkpoint_every=settings.checkpoint_every,
        log_every=settings.log_every,
        rows=rows,
        wall_time_offset=offset,
        show_progress=show_progress,
    )
    remaining = settings.total_timesteps - model.num_timesteps
    start = time.perf_counter()
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=monitor, reset_num_timesteps=False)
    outputs.model_dir.mkdir(parents=True, exist_ok=True)
    _save_model_files(model, normalizer, outputs.model_dir)
    write_log(outputs.log_csv, monitor.rows)
    store.finish(int(model.num_timesteps))
    manifest = {
        "config_hash": digest,
        "timesteps": int(model.num_timesteps),
        "resumed_from": resumed.timesteps if resumed else None,
        "observation_layout": layout.as_dict(),
        "observation_groups": list(layout.groups),
        "reward_terms": env.core.reward_function.term_names,
        "num_envs": env.num_envs,
    }
    atomic_write_text(outputs.model_dir / MANIFEST_FILE, json.dumps(manifest, indent=2) + "\n")
    return {**manifest, "wall_time_s": round(monitor.wall_time if remaining > 0 else offset, 1),
            "this_run_wall_time_s": round(time.perf_counter() - start, 1)}
