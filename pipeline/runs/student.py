"""The work of the `student` stage: behaviour cloning, DAgger, PPO fine-tuning, export, comparison."""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import CallbackList

from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.comparison import compare_with_teacher
from pipeline.evaluation.episodes import evaluate_levels
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import LEVEL_NAMES, Params
from pipeline.seeds import seed_for
from pipeline.student.collect import collect_all_levels, robots_per_level
from pipeline.student.dataset import DatasetError, Rollouts, load_rollouts
from pipeline.student.export import export_student
from pipeline.student.finetune import (
    FinetuneMonitor, StudentViewEnv, copy_policy_into_head, finetune, finetune_env_params, make_finetune_ppo,
)
from pipeline.student.network import StudentNetwork
from pipeline.student.progress import progress_text
from pipeline.student.selection import CandidateSelector, evaluate_student_levels
from pipeline.student.spec import StudentSpec
from pipeline.student.train import Dataset, StudentDriver, StudentTrainer, build_network
from pipeline.teacher.policy import TeacherPolicy, teacher_model_hash
from pipeline.teacher.train import write_log
from pipeline.terrain.store import TerrainSet, load_terrains
from pipeline.timing import StageClock

def print_plan(params: Params) -> None:
    """The stage's parts and their sizes, printed before it starts (each progress line then says how far it is)."""
    settings = params.student
    parts = [f"behaviour cloning {settings.bc_epochs} epochs",
             f"{settings.dagger_rounds} DAgger rounds of {settings.dagger_epochs} epochs",
             f"PPO fine-tuning {settings.finetune.timesteps} steps" if settings.finetune.timesteps else "no fine-tuning",
             f"evaluation of teacher and student, {params.teacher.eval_episodes} episodes per level"]
    print("student: " + ", then ".join(parts), flush=True)


def imitation_epochs(params: Params) -> int:
    """Epochs of behaviour cloning and DAgger together (the denominator of their progress lines)."""
    return params.student.bc_epochs + params.student.dagger_rounds * params.student.dagger_epochs


def print_phase(row: dict, total_epochs: int, visited: Rollouts | None = None) -> None:
    """One progress line after behaviour cloning and after each DAgger round: epochs done of `total_epochs`
    and the time left for the imitation (extrapolated per epoch, DAgger's driving included)."""
    line = (f"student: {row['phase']:<9} epoch {row['epoch']}/{total_epochs} | {row['samples']:>7} training samples | "
            f"action MSE train {row['train_action_mse']:.4f} validation {row['validation_action_mse']:.4f} | "
            f"{progress_text(row['epoch'], total_epochs, row['wall_time'], 'imitation')}")
    if visited is not None:  # how often the student fell while it drove, per level
        falls = [f"{LEVEL_NAMES[level]} {visited.terminated[:, visited.level == level].sum()}"
                 for level in np.unique(visited.level)]
        line += " | student falls while driving: " + ", ".join(falls)
    print(line, flush=True)


@dataclass(frozen=True)
class StudentOutputs:
    model_dir: Path
    """student.pt (weights + config), student_script.pt (TorchScript), normalization.json."""
    log_csv: Path
    metrics: Path
    finetune_csv: Path
    timing: Path
    """Wall times of the stage (see pipeline/timing.py)."""
    """One row per PPO iteration of the fine-tuning (empty when `student.finetune.timesteps` is 0)."""


@dataclass(frozen=True)
class FinetuneResult:
    log: list[dict]
    """One row per PPO iteration."""
    candidates: list[dict]
    """One row per scored candidate (empty without selection)."""
    trained_timesteps: int
    kept_timesteps: int
    """Fine-tuning steps of the student kept (the best candidate, or the last without selection)."""


def run_finetune(params: Params, network: StudentNetwork, teacher: TeacherPolicy, terrains) -> FinetuneResult:
    """PPO fine-tuning of the student's head with the teacher's critic (`student.finetune`); keeps the best
    candidate in `network` when `select_every` is set."""
    settings = params.student.finetune
    if settings.timesteps == 0:
        return FinetuneResult([], [], 0, 0)
    env_params = finetune_env_params(params.env, settings.num_envs, settings.reward_weights)
    env = Go2VecEnv(env_params, terrains, seed=seed_for(params, "student.finetune_env"))
    view = StudentViewEnv(env, network, teacher)
    model = make_finetune_ppo(view, network, teacher, settings, params.teacher.ppo,
                              seed_for(params, "student.training"))
    monitor = FinetuneMonitor(view, settings.timesteps)
    selector = None
    if settings.select_every:
        selection_seed = seed_for(params, "student.selection")

        def evaluate(candidate: StudentNetwork) -> dict[str, dict]:
            return evaluate_student_levels(candidate, params.env, terrains, settings.select_episodes, selection_seed)

        reference = evaluate_levels(teacher, params.env, terrains, settings.select_episodes, selection_seed)
        selector = CandidateSelector(network, evaluate, reference, settings.select_every,
                                     min_distance_ratio=settings.select_min_distance_ratio,
                                     max_fall_rate_gap=settings.select_max_fall_rate_gap)
        selector.consider(0)
    finetune(model, settings, CallbackList([monitor] + ([selector] if selector else [])))
    copy_policy_into_head(model.policy, network)
    trained = int(model.num_timesteps)
    if selector is None:
        return FinetuneResult(monitor.rows, [], trained, trained)
    if selector.rows[-1]["timesteps"] != trained:
        selector.consider(trained)
    kept = selector.restore_best()
    print(f"student: kept the candidate at {kept} fine-tuning steps", flush=True)
    return FinetuneResult(monitor.rows, selector.rows, trained, kept)


@dataclass(frozen=True)
class StudentInputs:
    """Everything the stage reads, loaded and checked before any training."""

    rollouts: Rollouts
    teacher: TeacherPolicy
    train_terrains: TerrainSet
    eval_terrains: TerrainSet


def load_inputs(params: Params, rollouts_dir: Path, teacher_dir: Path, terrain_dir: Path,
                outputs: StudentOutputs) -> StudentInputs:
    """Read and check every input, and check that every output can be written, before the expensive work."""
    layout = ObservationLayout(params.env.observation)
    rollouts, manifest = load_rollouts(rollouts_dir, expected_layout=layout.as_dict())
    if manifest["teacher_model_hash"] != teacher_model_hash(teacher_dir):
        raise DatasetError(
            f"{rollouts_dir}: recorded with another teacher (model hash {manifest['teacher_model_hash']}, "
            f"current {teacher_model_hash(teacher_dir)}); rerun `quadrl rollouts`"
        )
    inputs = StudentInputs(rollouts, TeacherPolicy(teacher_dir, deterministic=True, layout=layout),
                           load_terrains(terrain_dir, "train"), load_terrains(terrain_dir, "eval"))
    ensure_writable(files=(outputs.log_csv, outputs.metrics, outputs.finetune_csv, outputs.timing),
                    folders=(outputs.model_dir,))
    return inputs


def imitate(params: Params, inputs: StudentInputs) -> tuple[StudentNetwork, StudentTrainer, Dataset]:
    """Behaviour cloning on the teacher's rollouts, then `student.dagger_rounds` DAgger rounds."""
    settings, bc_data = params.student, inputs.rollouts
    spec = StudentSpec.build(settings, ObservationLayout(params.env.observation))
    network = build_network(spec, settings, bc_data, seed_for(params, "student.training"))
    privileged = bc_data.privileged.reshape(-1, bc_data.privileged.shape[-1])
    trainer = StudentTrainer(network, settings, (privileged.mean(0), privileged.std(0) + 1e-3),
                             seed_for(params, "student.training"))
    dataset = Dataset(spec)
    dataset.add(bc_data)
    total_epochs = imitation_epochs(params)
    trainer.fit(dataset, settings.bc_epochs, "bc")
    print_phase(trainer.rows[-1], total_epochs)
    dagger_robots = robots_per_level(params.rollouts.num_envs, settings.dagger_level_weights)
    for round_index in range(1, settings.dagger_rounds + 1):
        visited = collect_all_levels(
            params.env, inputs.train_terrains, dagger_robots, settings.dagger_steps_per_level,
            seed_for(params, "student.dagger", round_index), inputs.teacher,
            driver_factory=lambda: StudentDriver(network),
        )
        dataset.add(visited)
        trainer.fit(dataset, settings.dagger_epochs, f"dagger_{round_index}")
        print_phase(trainer.rows[-1], total_epochs, visited)
    return network, trainer, dataset


def run(params: Params, rollouts_dir: Path, teacher_dir: Path, terrain_dir: Path, outputs: StudentOutputs) -> dict:
    """Behaviour cloning, DAgger, PPO fine-tuning with candidate selection, export, and the per-level
    comparison with the teacher."""
    torch.set_num_threads(1)
    clock = StageClock()
    settings = params.student
    inputs = load_inputs(params, rollouts_dir, teacher_dir, terrain_dir, outputs)
    print_plan(params)
    network, trainer, dataset = imitate(params, inputs)
    tuned = run_finetune(params, network, inputs.teacher, inputs.train_terrains)
    export_student(network, outputs.model_dir, settings.model_dump(mode="json"))
    write_log(outputs.log_csv, trainer.rows)
    write_log(outputs.finetune_csv, tuned.log)
    episodes, seed = params.teacher.eval_episodes, seed_for(params, "student.evaluation")
    print(f"student: evaluating teacher and student, {episodes} episodes per level | {clock.elapsed_s / 60:.1f} min",
          flush=True)
    results = {
        "teacher": evaluate_levels(inputs.teacher, params.env, inputs.eval_terrains, episodes, seed),
        "student": evaluate_student_levels(network, params.env, inputs.eval_terrains, episodes, seed),
    }
    metrics = {"levels": results, "student_vs_teacher": compare_with_teacher(results["student"], results["teacher"]),
               "dagger_rounds": settings.dagger_rounds, "imu": settings.imu,
               "samples": int(sum(seg.num_samples for seg in dataset.segments)),
               "finetune_timesteps": tuned.trained_timesteps, "finetune_kept_timesteps": tuned.kept_timesteps,
               "finetune_candidates": tuned.candidates}
    atomic_write_text(outputs.metrics, json.dumps(metrics, indent=2) + "\n")
    return {**metrics, "timing": clock.write(outputs.timing)}
