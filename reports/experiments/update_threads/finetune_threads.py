"""The student's PPO fine-tuning on the student stage's settings: steps per second with its update on one torch
thread and with `use_update_threads` (2), and whether the two end with the same bits.

Run from the repository root with `code.patch` applied (main has no `pipeline.teacher.update_threads`), with the
committed teacher and student (data/teacher, data/student):
    .venv/bin/python reports/experiments/update_threads/finetune_threads.py [warm-up iterations] [iterations]
Each run: the stage's fine-tuning model from the committed student and teacher, `warm-up iterations` PPO
iterations with the actor frozen (the critic warm-up), then `iterations` with the actor training. The time per
iteration leaves out each phase's first iteration (it holds the check). Prints one table.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

from pipeline.env.observations import ObservationLayout
from pipeline.env.vec_env import Go2VecEnv
from pipeline.params import load_params
from pipeline.seeds import seed_for
from pipeline.student.export import load_spec
from pipeline.student.finetune import (StudentViewEnv, _set_actor_trainable, finetune_env_params,
                                       make_finetune_ppo)
from pipeline.student.network import StudentNetwork
from pipeline.teacher.policy import TeacherPolicy
from pipeline.teacher.update_threads import use_update_threads
from pipeline.terrain.store import load_terrains


def committed_student(params, folder: Path) -> StudentNetwork:
    layout = ObservationLayout(params.env.observation)
    saved = torch.load(folder / "student.pt", map_location="cpu")
    config = saved["config"]
    stats = json.loads((folder / "normalization.json").read_text())
    network = StudentNetwork(load_spec(folder, layout), config["encoder"], config["encoder_channels"],
                             tuple(config["head_hidden"]), config["privileged_dim"],
                             torch.as_tensor(stats["mean"]), torch.as_tensor(stats["std"]))
    network.load_state_dict(saved["state_dict"])
    return network


def run(threads: int | None, warmup: int, iterations: int) -> tuple[list[float], np.ndarray, str]:
    params = load_params("params.yaml")
    settings = params.student.finetune
    network = committed_student(params, Path("data/student"))
    teacher = TeacherPolicy(Path("data/teacher"))
    env_params = finetune_env_params(params.env, settings.num_envs, settings.reward_weights)
    env = Go2VecEnv(env_params, load_terrains(Path("data/terrain"), "train"), seed=seed_for(params, "student.finetune_env"))
    model = make_finetune_ppo(StudentViewEnv(env, network, teacher), network, teacher, settings, params.teacher.ppo,
                              seed_for(params, "student.training"))
    lines = []
    if threads is not None:
        use_update_threads(model, threads, log=lines.append)
    per_iteration = model.n_steps * env.num_envs
    seconds = []
    for phase, count in (("warm-up", warmup), ("full", iterations)):
        _set_actor_trainable(model.policy, phase == "full")
        marks = []
        for k in range(count):
            start = time.perf_counter()
            model.learn(per_iteration, reset_num_timesteps=False)
            marks.append(time.perf_counter() - start)
        seconds.append(float(np.mean(marks[1:])))
    parameters = torch.cat([p.detach().flatten() for p in model.policy.parameters()]).numpy()
    return seconds, parameters, " / ".join(lines) or "update on 1 torch thread, unchecked"


if __name__ == "__main__":
    torch.set_num_threads(1)
    warmup, iterations = (int(value) for value in sys.argv[1:3]) if len(sys.argv) > 2 else (4, 6)
    one, one_parameters, _ = run(None, warmup, iterations)
    two, two_parameters, verdict = run(2, warmup, iterations)
    print(f"Student fine-tuning, {warmup} warm-up + {iterations} full PPO iterations of 8,192 steps per run "
          f"(each phase's first iteration not timed); {verdict}\n")
    print("| phase | 1 thread (s per iteration) | checked 2 threads | ratio |")
    print("|---|---:|---:|---:|")
    for name, a, b in zip(("critic warm-up", "full"), one, two, strict=True):
        print(f"| {name} | {a:.2f} | {b:.2f} | {a / b:.2f} |")
    print(f"\nSame parameters at the end, bit for bit: {np.array_equal(one_parameters, two_parameters)}")
