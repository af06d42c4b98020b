"""The student stage's imitation (behaviour cloning, then the DAgger rounds) of params.yaml at a given
`student.train_threads`; prints its wall time, a hash of the student's state dict and of its training log.

    .venv/bin/python reports/experiments/student_gemm_conv/imitation_threads.py THREADS
Needs data/rollouts, data/teacher and data/terrain as `dvc repro` builds them.
"""

import hashlib
import json
import sys
import time
from pathlib import Path

import torch

from pipeline.params import load_params
from pipeline.runs.student import StudentOutputs, imitate, load_inputs


def main(threads: int) -> None:
    params = load_params("params.yaml")
    params = params.model_copy(update={"student": params.student.model_copy(update={"train_threads": threads})})
    scratch = Path(f"/tmp/imitation_threads_{threads}")
    outputs = StudentOutputs(model_dir=scratch / "model", log_csv=scratch / "training.csv",
                             metrics=scratch / "metrics.json", finetune_csv=scratch / "finetune.csv",
                             timing=scratch / "timing.json")
    inputs = load_inputs(params, Path("data/rollouts"), Path("data/teacher"), Path("data/terrain"), outputs)
    start = time.perf_counter()
    network, trainer, _ = imitate(params, inputs)
    seconds = time.perf_counter() - start
    weights = b"".join(tensor.numpy().tobytes() for tensor in network.state_dict().values())
    log = json.dumps([{k: v for k, v in row.items() if k != "wall_time"} for row in trainer.rows]).encode()
    print(json.dumps({"train_threads": threads, "seconds": round(seconds, 1), "epochs": len(trainer.rows),
                      "state_dict_sha256": hashlib.sha256(weights).hexdigest(),
                      "log_sha256": hashlib.sha256(log).hexdigest(),
                      "final_validation_action_mse": repr(trainer.rows[-1]["validation_action_mse"]),
                      "torch_capability": torch.backends.cpu.get_cpu_capability()}))


if __name__ == "__main__":
    main(int(sys.argv[1]))
