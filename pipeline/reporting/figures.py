"""Report figures (matplotlib, Agg backend), each written atomically as a PNG."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pipeline.files import atomic_path  # noqa: E402
from pipeline.params import LEVEL_NAMES  # noqa: E402

POLICY_COLORS = {"teacher": "#1f77b4", "student": "#ff7f0e"}
SMOOTHING_UPDATES = 20
"""Updates in the rolling median of the learning-rate and KL curves."""


def _save(figure: plt.Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    with atomic_path(path) as temporary:
        figure.savefig(temporary, dpi=110, format="png")
    plt.close(figure)
    return path


def teacher_training(log: pd.DataFrame, path: Path) -> Path:
    """Return, forward velocity, fall rate and curriculum levels against environment steps."""
    figure, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    steps = log["timesteps"] / 1e6
    panels = [("mean_return", "mean episode return"), ("forward_velocity", "forward velocity (m/s)"),
              ("fall_rate", "fall rate (episodes ending in a fall)")]
    for axis, (column, title) in zip(axes.flat, panels, strict=False):
        axis.plot(steps, log[column], lw=1)
        axis.set_title(title)
        axis.grid(alpha=0.3)
    curriculum = axes.flat[3]
    levels = [f"level_{name}" for name in LEVEL_NAMES if f"level_{name}" in log]
    curriculum.stackplot(steps, *[log[column] for column in levels], labels=[c[6:] for c in levels], alpha=0.8)
    curriculum.set_title("robots per curriculum level")
    curriculum.legend(loc="upper left", fontsize=8)
    for axis in axes[1]:
        axis.set_xlabel("environment steps (millions)")
    return _save(figure, path)


def student_training(log: pd.DataFrame, finetune: pd.DataFrame, path: Path) -> Path:
    """Action MSE to the teacher per epoch, with the DAgger rounds marked; then, if it ran, the PPO
    fine-tuning's falls per episode and distance (averaged over 20 iterations, weighted by episodes)."""
    panels = 1 if finetune.empty else 2
    figure, axes = plt.subplots(1, panels, figsize=(8 * panels, 4), squeeze=False)
    axis = axes[0, 0]
    epochs = np.arange(1, len(log) + 1)
    for column in ("train_action_mse", "validation_action_mse"):
        if column in log:
            axis.plot(epochs, log[column], label=column.replace("_", " "))
    if "phase" in log:
        starts = [i for i in range(1, len(log)) if log["phase"].iloc[i] != log["phase"].iloc[i - 1]]
        for start in starts:
            axis.axvline(start + 0.5, color="grey", lw=0.8, ls="--")
    axis.set_yscale("log")
    axis.set_xlabel("epoch (dashed: a DAgger round adds student-visited states)")
    axis.set_ylabel("action MSE")
    axis.legend()
    axis.grid(alpha=0.3)
    if not finetune.empty:
        falls_axis = axes[0, 1]
        weights = finetune["episodes"].rolling(20, min_periods=1).sum().replace(0, np.nan)
        steps = finetune["timesteps"] / 1e6
        for column, color, target in (("fall_rate", "tab:red", falls_axis), ("distance", "tab:green", falls_axis.twinx())):
            weighted = (finetune[column].fillna(0) * finetune["episodes"]).rolling(20, min_periods=1).sum() / weights
            target.plot(steps, weighted, color=color)
            target.set_ylabel(f"{column.replace('_', ' ')} per episode" + (" (m)" if column == "distance" else ""), color=color)
        falls_axis.set_xlabel("fine-tuning environment steps (millions)")
        falls_axis.set_title("PPO fine-tuning (training episodes, curriculum levels mixed)")
        falls_axis.grid(alpha=0.3)
    return _save(figure, path)


def teacher_vs_student(metrics: dict, path: Path) -> Path:
    """Distance, success rate and forward velocity per level, teacher beside student."""
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    x = np.arange(len(LEVEL_NAMES))
    for axis, (key, title) in zip(axes, [("distance", "distance per episode (m)"), ("success_rate", "success rate"),
                                         ("forward_velocity", "forward velocity (m/s)")], strict=True):
        for k, policy in enumerate(("teacher", "student")):
            values = [metrics[policy][level][key] for level in LEVEL_NAMES]
            axis.bar(x + (k - 0.5) * 0.38, values, 0.38, label=policy, color=POLICY_COLORS[policy])
        axis.set_xticks(x, [name.replace("_", "\n") for name in LEVEL_NAMES], fontsize=8)
        axis.set_title(title)
        axis.grid(axis="y", alpha=0.3)
    axes[0].legend()
    return _save(figure, path)


def ablation_curves(curves: dict[tuple[str, float], pd.DataFrame], path: Path) -> Path:
    """Mean return against steps per (schedule, entropy), mean over seeds with the min-max band."""
    figure, axis = plt.subplots(figsize=(8, 4.5))
    for (schedule, ent_coef), curve in curves.items():
        steps = curve.index.to_numpy() / 1e6
        smooth = curve.rolling(10, min_periods=1).mean()
        line, = axis.plot(steps, smooth.mean(axis=1), label=f"{schedule}, c2={ent_coef:g} ({curve.shape[1]} seeds)",
                          ls="-" if schedule == "adaptive" else "--")
        axis.fill_between(steps, smooth.min(axis=1), smooth.max(axis=1), color=line.get_color(), alpha=0.15)
    axis.set_xlabel("environment steps (millions)")
    axis.set_ylabel("mean episode return (10-iteration average)")
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)
    return _save(figure, path)


def ablation_bars(summary: pd.DataFrame, path: Path) -> Path:
    """Final return and success rates per variant group: mean over seeds, bars from min to max."""
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    labels = [f"{row.schedule}\nc2={row.ent_coef:g}" for row in summary.itertuples()]
    x = np.arange(len(summary))
    for axis, (column, title) in zip(axes, [("final_return", "final return"), ("mean_success", "success, mean of levels"),
                                            ("hardest_level_success", "success, hardest level")], strict=True):
        mean = summary[f"{column}_mean"].to_numpy()
        low, high = mean - summary[f"{column}_min"].to_numpy(), summary[f"{column}_max"].to_numpy() - mean
        axis.bar(x, mean, 0.6, yerr=[low, high], capsize=4, color="#8c9fcb")
        axis.set_xticks(x, labels, fontsize=8)
        axis.set_title(title)
        axis.grid(axis="y", alpha=0.3)
    return _save(figure, path)


def adaptive_rate_curves(curves: dict[str, pd.DataFrame], target_kl: float, floor: float, path: Path) -> Path:
    """Every adaptive run's learning rate at the end of each update (log scale, the rule's floor dashed) and
    the KL the rule saw, the update's mean and its last minibatch (log scale; 2 x target and target / 2, the
    rule's thresholds, dashed); each per update (faint) and as a rolling median. Logs without the rule's KL
    show SB3's approx_kl instead."""
    figure, (rate_axis, kl_axis) = plt.subplots(1, 2, figsize=(12, 4.2), sharex=True)
    for index, (name, log) in enumerate(sorted(curves.items())):
        color = plt.cm.tab10(index % 10)
        steps = log["timesteps"] / 1e6
        def draw(axis, values, label, **style):  # faint per update, bold as a 20-update rolling median
            axis.plot(steps, values, lw=0.5, alpha=0.25, color=color, **style)
            axis.plot(steps, values.rolling(SMOOTHING_UPDATES, min_periods=1).median(), lw=1.2, color=color,
                      label=label, **style)

        draw(rate_axis, log["learning_rate"], name)
        if log["adaptive_kl"].notna().any():
            draw(kl_axis, log["adaptive_kl"], f"{name} mean")
            draw(kl_axis, log["adaptive_kl_last"], f"{name} last minibatch", ls=":")
        else:
            draw(kl_axis, log["approx_kl"], f"{name} (SB3 approx_kl)")
    rate_axis.axhline(floor, ls="--", color="grey", lw=1)
    for value in (2 * target_kl, target_kl / 2):
        kl_axis.axhline(value, ls="--", color="grey", lw=1)
    rate_axis.set(yscale="log", title="learning rate after each update", xlabel="environment steps (millions)")
    kl_axis.set(yscale="log", title="KL(rollout policy || current policy)", xlabel="environment steps (millions)")
    for axis in (rate_axis, kl_axis):
        axis.grid(alpha=0.3)
    rate_axis.legend(fontsize=7)
    kl_axis.legend(fontsize=6, ncol=2)
    return _save(figure, path)
