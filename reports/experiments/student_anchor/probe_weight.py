"""Probe (training statistics only, no evaluation episodes): how large the imitation anchor's gradient is next to
PPO's, to choose `student.finetune.imitation_weight` before the sweep. One post-DAgger student (seed 0, the
params of student_finetune_lr/), then 300 k fine-tuning steps (100 k of them critic warm-up) per weight.

    git apply reports/experiments/student_anchor/anchor.patch   # the anchor's code, on commit 97318dd
    PYTHONPATH=. python reports/experiments/student_anchor/probe_weight.py --weights 0,1,10
"""

import copy
import sys
from pathlib import Path

import numpy as np
import torch

from pipeline.params import load_params
from pipeline.runs.student import StudentOutputs, imitate, load_inputs, run_finetune

PARAMS = Path("reports/experiments/student_finetune_lr/params.yaml")
SCRATCH = Path("/tmp/anchor_probe")


def main(weights: list[float]) -> None:
    params = load_params(PARAMS)
    student = params.student.model_copy(update={"train_threads": 2})  # a probe: speed over bit-equality
    params = params.model_copy(update={"student": student})
    outputs = StudentOutputs(SCRATCH / "model", SCRATCH / "log.csv", SCRATCH / "metrics.json", SCRATCH / "ft.csv",
                             SCRATCH / "timing.json")
    inputs = load_inputs(params, Path("data/rollouts"), Path("data/teacher"), Path("data/terrain"), outputs)
    torch.set_num_threads(2)
    network, _, _ = imitate(params, inputs)
    torch.set_num_threads(1)
    for weight in weights:
        finetune = params.student.finetune.model_copy(update={
            "timesteps": 300_000, "critic_warmup_timesteps": 100_000, "select_every": 0, "imitation_weight": weight})
        probe = params.model_copy(update={"student": params.student.model_copy(update={"finetune": finetune})})
        result = run_finetune(probe, copy.deepcopy(network), inputs.teacher, inputs.train_terrains)
        rows = [row for row in result.log if np.isfinite(row["imitation_mse"])]
        early, late = rows[: len(rows) // 2], rows[len(rows) // 2:]
        def mean(part, key):
            return float(np.nanmean([row[key] for row in part]))
        print(f"weight {weight:g}: action MSE to the teacher {mean(early, 'imitation_mse'):.4f} -> "
              f"{mean(late, 'imitation_mse'):.4f}; anchor / PPO gradient norm {mean(rows, 'anchor_grad_ratio'):.3f}; "
              f"training falls per episode {mean(early, 'fall_rate'):.3f} -> {mean(late, 'fall_rate'):.3f} "
              f"({len(rows)} iterations with the actor learning)", flush=True)


if __name__ == "__main__":
    main([float(w) for w in sys.argv[sys.argv.index("--weights") + 1].split(",")])
