"""Evaluate teachers of the gait-balance experiment: per level, falls (95 % Wilson interval), speed, distance
and the four feet's contact fractions with their spread (max - min), 64 episodes per level on two evaluation
seeds. Usage: python evaluate_teachers.py OUT.json NAME=TEACHER_DIR [NAME=TEACHER_DIR ...]"""

import json
import sys

import numpy as np

from pipeline.env.observations import ObservationLayout
from pipeline.evaluation.episodes import run_episodes
from pipeline.params import LEVEL_NAMES, load_params
from pipeline.reporting.stats import wilson_interval
from pipeline.teacher.policy import TeacherPolicy
from pipeline.terrain.store import load_terrains

SEEDS = (30000, 31000)
EPISODES = 64

params = load_params("params.yaml")
terrains = load_terrains("data/terrain", "eval")
results = {}
for spec in sys.argv[2:]:
    name, folder = spec.split("=", 1)
    teacher = TeacherPolicy(folder, deterministic=True, layout=ObservationLayout(params.env.observation))
    results[name] = {}
    for seed in SEEDS:
        for index, level in enumerate(LEVEL_NAMES):
            episodes = run_episodes(teacher, params.env, terrains, level, EPISODES, seed + index)
            falls = int(sum(e["fell"] for e in episodes))
            contact = np.mean([e["contact_fraction"] for e in episodes], axis=0)
            row = {"falls": falls, "episodes": EPISODES, "fall_interval": wilson_interval(falls, EPISODES),
                   "forward_velocity": float(np.mean([e["forward_velocity"] for e in episodes])),
                   "distance": float(np.mean([e["distance"] for e in episodes])),
                   "contact_fraction": contact.round(4).tolist(), "contact_spread": float(contact.max() - contact.min())}
            results[name][f"{level}@{seed}"] = row
            low, high = row["fall_interval"]
            print(f"{name:>10} {level:<14} seed {seed}: falls {falls}/{EPISODES} ({low:.0%}-{high:.0%}), "
                  f"v {row['forward_velocity']:.2f} m/s, {row['distance']:.1f} m, contact {contact.round(3).tolist()}, "
                  f"spread {row['contact_spread']:.3f}", flush=True)
json.dump(results, open(sys.argv[1], "w"), indent=2)
