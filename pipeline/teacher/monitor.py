"""What happens around PPO's iterations: the training log, progress, the divergence guard, checkpoints."""

import math
import time
from collections import deque
from collections.abc import Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from pipeline.params import LEVEL_NAMES
from pipeline.errors import PipelineError

EPISODE_WINDOW = 100
"""Episode statistics in the log are means over the last this many finished episodes (as SB3 logs them)."""
TRAIN_METRICS = {
    "value_loss": "train/value_loss",
    "explained_variance": "train/explained_variance",
    "entropy_loss": "train/entropy_loss",
    "policy_gradient_loss": "train/policy_gradient_loss",
    "approx_kl": "train/approx_kl",
    "adaptive_kl": "train/adaptive_kl",
    "adaptive_kl_last": "train/adaptive_kl_last",
    "clip_fraction": "train/clip_fraction",
    "std": "train/std",
}
"""Log column: SB3 logger key of what PPO's last update measured."""


class TrainingDivergedError(PipelineError, RuntimeError):
    """NaN or inf appeared in training; the message says where."""


def _check_finite(name: str, values: np.ndarray, describe_column: Callable[[int], str] | None = None) -> None:
    values = np.asarray(values)
    if np.all(np.isfinite(values)):
        return
    bad = np.argwhere(~np.isfinite(values))[0]
    where = f" at index {tuple(int(i) for i in bad)}"
    if describe_column is not None and values.ndim == 2:
        where += f" (robot {bad[0]}, {describe_column(int(bad[1]))})"
    raise TrainingDivergedError(f"training diverged: {name} is {values[tuple(bad)]}{where}")


class TrainingMonitor(BaseCallback):
    """Logs one row per PPO iteration, shows progress, stops on NaN/inf, saves checkpoints.

    `rows` holds the log so far (resumed runs pass the rows of their checkpoint). `checkpoint(monitor)` is
    called at iteration boundaries once `checkpoint_every` more steps have passed.
    """

    def __init__(
        self,
        total_timesteps: int,
        term_names: list[str],
        describe_obs_column: Callable[[int], str],
        checkpoint: Callable[["TrainingMonitor"], None],
        checkpoint_every: int,
        log_every: int,
        rows: list[dict] | None = None,
        wall_time_offset: float = 0.0,
        show_progress: bool = True,
    ) -> None:
        super().__init__()
        self.total_timesteps, self.term_names = total_timesteps, term_names
        self.describe_obs_column = describe_obs_column
        self.checkpoint_fn, self.checkpoint_every, self.log_every = checkpoint, checkpoint_every, log_every
        self.rows = list(rows or [])
        self.wall_time_offset = wall_time_offset
        self.show_progress = show_progress
        self.episodes: deque[dict] = deque(maxlen=EPISODE_WINDOW)
        self.iteration = len(self.rows)
        self.last_checkpoint = 0
        self.last_logged = -1
        self.progress: tqdm | None = None

    @property
    def wall_time(self) -> float:
        return self.wall_time_offset + time.perf_counter() - self._start

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()
        self._start_timesteps = self.num_timesteps
        self.last_checkpoint = self.num_timesteps
        self.last_logged = self.num_timesteps  # a resumed run has logged its checkpoint's iterations
        if self.show_progress:
            self.progress = tqdm(
                total=self.total_timesteps, initial=self.num_timesteps, unit="step", unit_scale=True,
                desc="teacher", dynamic_ncols=True, smoothing=0.05,
            )

    def _on_step(self) -> bool:
        _check_finite("an action", self.locals["actions"])
        _check_finite("an observation", self.locals["new_obs"], self.describe_obs_column)
        _check_finite("a reward", self.locals["rewards"])
        for info in self.locals["infos"]:
            if "episode" in info:
                self.episodes.append(info["episode"])
        if self.progress is not None:
            self.progress.update(self.training_env.num_envs)
        return True

    def _on_rollout_start(self) -> None:
        # The previous iteration's update has just finished: its losses are in the logger.
        if self.num_timesteps == 0 or self.num_timesteps == self.last_logged:
            return
        self._finish_iteration()

    def _finish_iteration(self) -> None:
        train = self.model.logger.name_to_value
        for column, key in TRAIN_METRICS.items():
            if key in train:
                _check_finite(f"the {column} of the last update", np.array(train[key]))
        for name, parameter in self.model.policy.named_parameters():
            _check_finite(f"policy parameter {name}", parameter.detach().numpy())
        self.iteration += 1
        self.last_logged = self.num_timesteps
        row = self._row(train)
        self.rows.append(row)
        if self.iteration % self.log_every == 0:
            self._print_summary(row)
        if self.num_timesteps - self.last_checkpoint >= self.checkpoint_every:
            self.checkpoint_fn(self)
            self.last_checkpoint = self.num_timesteps

    def _on_training_end(self) -> None:
        if self.num_timesteps != self.last_logged:
            self._finish_iteration()
        if self.progress is not None:
            self.progress.close()

    def _row(self, train: dict) -> dict:
        episodes = list(self.episodes)
        row: dict[str, float] = {
            "iteration": self.iteration,
            "timesteps": self.num_timesteps,
            "wall_time": round(self.wall_time, 2),
        }

        def mean(values) -> float:
            return float(np.mean(values)) if episodes else math.nan

        row["mean_return"] = mean([e["r"] for e in episodes])
        row["episode_length"] = mean([e["l"] for e in episodes])
        row["fall_rate"] = mean([e["fell"] for e in episodes])
        row["forward_velocity"] = mean([e["forward_velocity"] for e in episodes])
        row["distance"] = mean([e["distance"] for e in episodes])
        for name in self.term_names:
            row[f"term_{name}"] = mean([e["terms"][name] / max(e["l"], 1) for e in episodes])
        distribution = self.model.get_env().get_attr("level_distribution", [0])[0]
        for name, fraction in zip(LEVEL_NAMES, distribution, strict=True):
            row[f"level_{name}"] = float(fraction)
        for column, key in TRAIN_METRICS.items():
            row[column] = float(train.get(key, math.nan))
        row["learning_rate"] = float(self.model.policy.optimizer.param_groups[0]["lr"])
        return row

    def _print_summary(self, row: dict) -> None:
        levels = " ".join(f"{row[f'level_{n}']:.2f}" for n in LEVEL_NAMES)
        elapsed = time.perf_counter() - self._start
        rate = (self.num_timesteps - self._start_timesteps) / max(elapsed, 1e-9)
        eta = (self.total_timesteps - self.num_timesteps) / max(rate, 1e-9)
        message = (
            f"it {row['iteration']:5d} | {row['timesteps'] / 1e6:6.2f}M steps | {rate:5.0f} steps/s | "
            f"{row['wall_time'] / 60:5.1f} min, ETA {eta / 60:5.1f} min | "
            f"return {row['mean_return']:8.2f} | v {row['forward_velocity']:5.2f} m/s | "
            f"falls {row['fall_rate']:4.2f} | levels {levels} | lr {row['learning_rate']:.1e} | "
            f"kl {row['approx_kl']:.4f} | ev {row['explained_variance']:5.2f}"
        )
        (self.progress.write if self.progress is not None else print)(message)
