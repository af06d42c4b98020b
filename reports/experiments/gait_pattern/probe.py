"""Probe: which feet move together? Per episode, the share of control steps on which two feet are in the same
contact state (both on the ground or both in the air), for the diagonal pairs (FL-RR, FR-RL: 1 in a trot) and
the front pair (FL-FR: 0 in a trot), and each foot's share of time on the ground. The evaluation's episodes
(evaluate.seed + level index, as the evaluate stage numbers them), 64 per level, for each teacher folder given.

Usage: python reports/experiments/gait_pattern/probe.py OUT.json NAME=TEACHER_DIR [NAME=TEACHER_DIR ...]
"""
import json
import sys
from pathlib import Path

import numpy as np
import torch

from pipeline.evaluation.trace import collect_traces
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

PAIRS = {"FL-RR": (0, 3), "FR-RL": (1, 2), "FL-FR": (0, 1)}
torch.set_num_threads(1)
params = load_params(Path("params.yaml"))
env = params.env.model_copy(update={"num_threads": 1})
terrains = load_terrains(Path("data/terrain"), "eval")
episodes = params.evaluate.episodes


def interval(values: np.ndarray) -> list[float]:
    """Mean and its normal 95 % interval over episodes."""
    mean, half = values.mean(), 1.96 * values.std(ddof=1) / np.sqrt(len(values))
    return [round(float(mean), 3), round(float(mean - half), 3), round(float(mean + half), 3)]


out = {}
for name, folder in (argument.split("=", 1) for argument in sys.argv[2:]):
    teacher = TeacherPolicy(Path(folder))
    for index, level in enumerate(LEVEL_NAMES):
        traces = collect_traces(teacher, env, terrains, level, episodes, params.evaluate.seed + index)
        row = {"episodes": len(traces), "falls": int(sum(t.fell for t in traces))}
        for pair, (a, b) in PAIRS.items():
            row[pair] = interval(np.array([np.mean(t.foot_contact[:, a] == t.foot_contact[:, b]) for t in traces]))
        row["contact_fraction"] = np.mean([t.foot_contact.mean(axis=0) for t in traces], axis=0).round(3).tolist()
        out[f"{name}/{level}"] = row
        print(name, level, row, flush=True)
Path(sys.argv[1]).parent.mkdir(parents=True, exist_ok=True)
Path(sys.argv[1]).write_text(json.dumps(out, indent=2) + "\n")
