"""Behaviour cloning on teacher rollouts, then DAgger rounds; per-epoch log rows."""

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import torch
from torch import nn

from pipeline.params.student import StudentParams
from pipeline.student.dataset import Rollouts
from pipeline.student.history import HistoryBuffer, history_windows
from pipeline.student.network import StudentNetwork
from pipeline.student.spec import StudentSpec
from pipeline.teacher.guard import attach_update_guard
from pipeline.teacher.monitor import TrainingDivergedError

VALIDATION_EVERY = 10
"""Every this-th robot stream is held out for validation."""


@contextmanager
def torch_threads(count: int) -> Iterator[None]:
    """Torch uses `count` threads inside the block, then as many as before."""
    before = torch.get_num_threads()
    torch.set_num_threads(count)
    try:
        yield
    finally:
        torch.set_num_threads(before)


class StudentDriver:
    """The student acting in an environment: keeps each robot's history, resets it when an episode ends.

    `network` (a `StudentNetwork` or its TorchScript export) carries the `StudentSpec` of its input as `.spec`.
    """

    def __init__(self, network: StudentNetwork) -> None:
        self.network, self.spec = network.eval(), network.spec
        self.buffer: HistoryBuffer | None = None

    def act(self, obs: np.ndarray, done: np.ndarray) -> np.ndarray:
        """Actions (N, 12) from this step's full observations (N, observation size; the student reads what its
        spec selects) and the previous step's done flags."""
        if self.buffer is None:
            self.buffer = HistoryBuffer(len(obs), self.spec.history_steps, self.spec.input_dim)
        self.buffer.reset(np.flatnonzero(done))
        windows = self.buffer.push(self.spec.select_observation(obs))
        with torch.no_grad():
            return self.network(torch.as_tensor(windows)).numpy()

    __call__ = act

    def policy(self) -> "StudentEnvPolicy":
        """This driver as a policy of full environment observations (for evaluation)."""
        return StudentEnvPolicy(self)


class StudentEnvPolicy:
    """Full observations in, actions out; `reset(ids)` after episode ends (evaluation calls it)."""

    def __init__(self, driver: StudentDriver) -> None:
        self.driver = driver
        self._done: np.ndarray | None = None

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        done = np.ones(len(obs), bool) if self._done is None else self._done
        self._done = np.zeros(len(obs), bool)
        return self.driver.act(obs, done)

    def reset(self, ids: np.ndarray) -> None:
        """Robots `ids` start new episodes at the next call (before any call, every robot does)."""
        if self._done is not None:
            self._done[ids] = True


@dataclass
class Dataset:
    """Aggregated segments of rollouts and the index of every (segment, step, robot) sample."""

    spec: StudentSpec
    """What the student sees; each segment keeps only those proprio and command elements, once."""
    segments: list[Rollouts] = field(default_factory=list)
    student_inputs: list[np.ndarray] = field(default_factory=list)

    def add(self, segment: Rollouts) -> None:
        self.segments.append(segment)
        self.student_inputs.append(np.ascontiguousarray(self.spec.select(segment.proprio, segment.command)))

    def samples(self, validation: bool) -> np.ndarray:
        """(S, 3) rows (segment, step, robot) of the training or the held-out streams."""
        rows = []
        for k, segment in enumerate(self.segments):
            steps, robots = segment.reward.shape
            chosen = np.flatnonzero((np.arange(robots) % VALIDATION_EVERY == VALIDATION_EVERY - 1) == validation)
            t, r = np.meshgrid(np.arange(steps), chosen, indexing="ij")
            rows.append(np.stack([np.full(t.size, k), t.ravel(), r.ravel()], axis=1))
        return np.concatenate(rows) if rows else np.zeros((0, 3), int)

    def batch(self, rows: np.ndarray):
        """History windows (`spec.history_steps` long), teacher actions and privileged targets of the sample rows."""
        history = self.spec.history_steps
        windows, actions, privileged = [], [], []
        for k in np.unique(rows[:, 0]):
            part = rows[rows[:, 0] == k]
            segment = self.segments[k]
            windows.append(history_windows(self.student_inputs[k], segment.episode, part[:, 1], part[:, 2], history))
            actions.append(segment.action[part[:, 1], part[:, 2]])
            privileged.append(segment.privileged[part[:, 1], part[:, 2]])
        return (torch.as_tensor(np.concatenate(windows)), torch.as_tensor(np.concatenate(actions)),
                torch.as_tensor(np.concatenate(privileged)))


def build_network(spec: StudentSpec, params: StudentParams, bc_data: Rollouts, seed: int) -> StudentNetwork:
    """A fresh student reading `spec` (initial weights from `seed`) whose input normalization comes from the
    behaviour-cloning data."""
    inputs = spec.select(bc_data.proprio, bc_data.command).reshape(-1, spec.input_dim)
    mean, std = inputs.mean(0), inputs.std(0) + 1e-3
    torch.manual_seed(seed)
    return StudentNetwork(
        spec, params.encoder, params.encoder_channels, params.head_hidden, bc_data.privileged.shape[-1],
        torch.as_tensor(mean), torch.as_tensor(std),
    )


class StudentTrainer:
    """Adam on the MSE to the teacher's actions (+ aux_weight x MSE to the standardized privileged obs)."""

    def __init__(self, network: StudentNetwork, params: StudentParams, privileged_stats, seed: int) -> None:
        self.network, self.params = network, params
        self.optimizer = torch.optim.Adam(network.parameters(), lr=params.learning_rate)
        attach_update_guard(network, self.optimizer, "the student's imitation training")
        self.privileged_mean, self.privileged_std = (torch.as_tensor(s) for s in privileged_stats)
        self.generator = np.random.default_rng(seed)  # the order of the batches
        self.rows: list[dict] = []
        self.start = time.perf_counter()

    def _losses(self, dataset: Dataset, rows: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        windows, actions, privileged = dataset.batch(rows)
        action_loss = nn.functional.mse_loss(self.network(windows), actions)
        if self.params.aux_weight == 0:
            return action_loss, torch.zeros(())
        target = (privileged - self.privileged_mean) / self.privileged_std
        return action_loss, nn.functional.mse_loss(self.network.auxiliary(windows), target)

    def fit(self, dataset: Dataset, epochs: int, phase: str) -> None:
        with torch_threads(self.params.train_threads):  # no simulation runs during the gradient steps
            self._fit(dataset, epochs, phase)

    def _fit(self, dataset: Dataset, epochs: int, phase: str) -> None:
        train_rows, validation_rows = dataset.samples(False), dataset.samples(True)
        size = self.params.batch_size
        for epoch in range(1, epochs + 1):
            self.network.train()
            order = self.generator.permutation(len(train_rows))
            totals = []
            for start in range(0, len(order), size):
                action_loss, aux_loss = self._losses(dataset, train_rows[order[start:start + size]])
                loss = action_loss + self.params.aux_weight * aux_loss
                if not torch.isfinite(loss):
                    raise TrainingDivergedError(
                        f"student training diverged in {phase}, epoch {epoch}: the loss is {loss.item()} (action "
                        f"{action_loss.item()}, auxiliary {aux_loss.item()}); lower student.learning_rate")
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                totals.append((action_loss.item(), aux_loss.item()))
            self.network.eval()
            with torch.no_grad():
                validation = [float(self._losses(dataset, validation_rows[s:s + 4096])[0])
                              for s in range(0, len(validation_rows), 4096)]
            mean_train = np.mean(totals, axis=0)
            self.rows.append({
                "phase": phase, "epoch": len(self.rows) + 1, "phase_epoch": epoch,
                "samples": len(train_rows), "train_action_mse": float(mean_train[0]),
                "train_aux_mse": float(mean_train[1]),
                "validation_action_mse": float(np.mean(validation)) if validation else float("nan"),
                "wall_time": round(time.perf_counter() - self.start, 2),
            })
