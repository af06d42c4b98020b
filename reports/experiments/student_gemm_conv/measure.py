"""One behaviour-cloning epoch of the default student on the committed rollouts, with the encoder's convolutions
as `TimeMajorConv1d` (MKL's matrix product, "gemm") or as main's `nn.Conv1d` (oneDNN), at 1 and 2 torch threads, with and without a
oneDNN instruction-set cap. Prints a table: seconds per epoch, and a hash of the weights after the epoch.

Run from the repository root with the patch applied (the network must have `TimeMajorConv1d`):
    .venv/bin/python reports/experiments/student_gemm_conv/measure.py [--rounds 3] [--cap AVX]
Every run is its own process (oneDNN reads its cap once per process). It reads data/rollouts, data/teacher and
data/terrain as `dvc repro` builds them.
"""

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path


def one_epoch(implementation: str, threads: int) -> dict:
    """The stage's imitation (`pipeline.runs.student.imitate`) cut to one behaviour-cloning epoch and no DAgger
    round; its time, loss and weight hash."""
    import torch
    from torch import nn

    from pipeline.params import load_params
    from pipeline.runs import student as student_run
    from pipeline.student import network as student_network

    if implementation == "onednn":  # the same weights through nn.Conv1d's kernel (main's code), time-major views
        class OneDnnConv1d(student_network.TimeMajorConv1d):
            def forward(self, input: torch.Tensor) -> torch.Tensor:
                return nn.functional.conv1d(input.transpose(1, 2), self.weight, self.bias, self.stride).transpose(1, 2)

        student_network.TimeMajorConv1d = OneDnnConv1d  # what TemporalConvEncoder builds its layers from
    params = load_params("params.yaml")
    settings = params.student.model_copy(update={"train_threads": threads, "bc_epochs": 1, "dagger_rounds": 0})
    params = params.model_copy(update={"student": settings})
    scratch = Path("/tmp/measure_gemm_conv")
    outputs = student_run.StudentOutputs(scratch / "model", scratch / "training.csv", scratch / "metrics.json",
                                         scratch / "finetune.csv", scratch / "timing.json")
    inputs = student_run.load_inputs(params, Path("data/rollouts"), Path("data/teacher"), Path("data/terrain"),
                                     outputs)
    start = time.perf_counter()
    network, trainer, _ = student_run.imitate(params, inputs)
    seconds = time.perf_counter() - start
    weights = b"".join(p.detach().numpy().tobytes() for p in network.parameters())
    return {"seconds": seconds, "train_action_mse": repr(trainer.rows[-1]["train_action_mse"]),
            "hash": hashlib.sha256(weights).hexdigest()[:16], "torch_capability": torch.backends.cpu.get_cpu_capability()}


def run_child(implementation: str, threads: int, cap: str | None) -> dict:
    environment = {key: value for key, value in os.environ.items() if key != "ONEDNN_MAX_CPU_ISA"}
    if cap:
        environment["ONEDNN_MAX_CPU_ISA"] = cap
    done = subprocess.run([sys.executable, __file__, "--child", implementation, str(threads)], env=environment,
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds of the four uncapped runs")
    parser.add_argument("--cap", default="AVX", help="oneDNN instruction-set cap of the extra round")
    parser.add_argument("--child", nargs=2, metavar=("IMPLEMENTATION", "THREADS"), help=argparse.SUPPRESS)
    arguments = parser.parse_args()
    if arguments.child:
        print(json.dumps(one_epoch(arguments.child[0], int(arguments.child[1]))))
        return
    configurations = [(implementation, threads) for threads in (1, 2) for implementation in ("onednn", "gemm")]
    results: dict[tuple, list[dict]] = {}
    for _ in range(arguments.rounds):
        for implementation, threads in configurations:
            results.setdefault((implementation, threads, None), []).append(run_child(implementation, threads, None))
    for implementation, threads in configurations:
        key = (implementation, threads, arguments.cap)
        results[key] = [run_child(implementation, threads, arguments.cap)]
    capability = next(iter(results.values()))[0]["torch_capability"]
    print(f"One behaviour-cloning epoch of the default student (params.yaml, data/rollouts); torch CPU capability "
          f"{capability}; {arguments.rounds} interleaved rounds uncapped, 1 round under ONEDNN_MAX_CPU_ISA="
          f"{arguments.cap}\n")
    print("| convolution | torch threads | oneDNN cap | runs | s per epoch (median) | weight hash(es) | "
          "epoch-1 train action MSE |")
    print("|---|---:|---|---:|---:|---|---|")
    for (implementation, threads, cap), runs in results.items():
        hashes = sorted({run["hash"] for run in runs})
        losses = sorted({run["train_action_mse"] for run in runs})
        median = statistics.median(run["seconds"] for run in runs)
        print(f"| {implementation} | {threads} | {cap or 'none'} | {len(runs)} | {median:.1f} | {', '.join(hashes)} "
              f"| {', '.join(losses)} |")
    print()
    for threads in (1, 2):
        old = statistics.median(run["seconds"] for run in results[("onednn", threads, None)])
        new = statistics.median(run["seconds"] for run in results[("gemm", threads, None)])
        print(f"{threads} thread(s): gemm takes {new / old:.2f}x oneDNN's time per epoch")
    one = statistics.median(run["seconds"] for run in results[("gemm", 1, None)])
    two = statistics.median(run["seconds"] for run in results[("gemm", 2, None)])
    print(f"gemm: 2 threads take {two / one:.2f}x the time of 1 thread")


if __name__ == "__main__":
    main()
