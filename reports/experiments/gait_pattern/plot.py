"""Footfall diagrams read back from two Rerun recordings' gait lanes (`plots/gait/<foot>`): 2 s of each.

Usage: python reports/experiments/gait_pattern/plot.py OUT.png NAME=RECORDING.rrd [NAME=RECORDING.rrd ...]
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import rerun.chunk as rrc

from pipeline.viz.episode import FOOT_NAMES, GAIT_STANCE_HEIGHT

START_S, SPAN_S, CONTROL_DT = 4.0, 2.0, 0.02


def stance(path: Path) -> np.ndarray:
    """(T, 4) bool: each foot on the ground, decoded from the recording's gait lanes."""
    lanes = {}
    for chunk in rrc.RrdReader(path).stream():
        foot = chunk.entity_path.removeprefix("/plots/gait/")
        if foot in FOOT_NAMES:
            lanes[foot] = np.concatenate(chunk.to_record_batch().column("Scalars:scalars").to_pylist())
    missing = set(FOOT_NAMES) - set(lanes)
    if missing:
        raise ValueError(f"{path}: no gait lanes for {sorted(missing)} (a recording from before the gait diagram?)")
    return np.stack([lanes[f] > len(FOOT_NAMES) - 1 - k + GAIT_STANCE_HEIGHT / 2
                     for k, f in enumerate(FOOT_NAMES)], axis=1)


recordings = [argument.split("=", 1) for argument in sys.argv[2:]]
figure, axes = plt.subplots(len(recordings), 1, figsize=(8, 1.6 * len(recordings)), sharex=True, squeeze=False)
steps = slice(int(START_S / CONTROL_DT), int((START_S + SPAN_S) / CONTROL_DT))
for axis, (name, path) in zip(axes[:, 0], recordings, strict=True):
    contact = stance(Path(path))[steps]
    times = START_S + np.arange(len(contact)) * CONTROL_DT
    for k, foot in enumerate(FOOT_NAMES):
        axis.fill_between(times, len(FOOT_NAMES) - 1 - k, len(FOOT_NAMES) - 1 - k + GAIT_STANCE_HEIGHT,
                          where=contact[:, k], step="post", color="black")
    axis.set_yticks(np.arange(len(FOOT_NAMES)) + GAIT_STANCE_HEIGHT / 2, FOOT_NAMES[::-1])
    axis.set_title(name, fontsize=9, loc="left")
axes[-1, 0].set_xlabel("time in the episode (s); black: the foot is on the ground")
figure.tight_layout()
figure.savefig(sys.argv[1], dpi=110)
