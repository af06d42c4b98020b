"""Stable-baselines3 PPO with the KL-adaptive learning rate built in (`pipeline.teacher.algorithm` builds it
from `TeacherParams`).

SB3 has no adaptive rule. `AdaptivePPO` owns it cleanly: a torch optimizer step pre-hook computes rsl_rl's
Gaussian KL (`schedules.gaussian_kl`) between the rollout policy and the current policy on the minibatch about
to be applied, asks `KLAdaptiveLR` for the new rate and writes it into the optimizer. Everything else is SB3's
PPO. The KL is measured under every schedule (a fixed run logs it too, for comparison) and logged per update
as `train/adaptive_kl` (mean over the update's minibatches) and `train/adaptive_kl_last` (its last minibatch,
the one that set the rate the update ends with); only the adaptive schedule acts on it.
"""

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer

from pipeline.teacher.guard import attach_update_guard
from pipeline.teacher.monitor import TrainingDivergedError
from pipeline.teacher.schedules import KLAdaptiveLR, gaussian_kl

class IndexedRolloutBuffer(RolloutBuffer):
    """A rollout buffer that remembers which samples the last minibatch held."""

    last_batch_indices: np.ndarray | None = None

    def _get_samples(self, batch_inds, env=None):
        self.last_batch_indices = batch_inds
        return super()._get_samples(batch_inds, env)


class AdaptivePPO(PPO):
    """PPO whose learning rate follows `KLAdaptiveLR` minibatch by minibatch (when `kl_schedule` is set)."""

    def __init__(self, *args, kl_schedule: KLAdaptiveLR | None = None, **kwargs) -> None:
        self.kl_schedule = kl_schedule
        self.last_kl = float("nan")
        self._update_kls: list[float] = []
        self._old_distribution: tuple[torch.Tensor, torch.Tensor] | None = None
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        # Also runs when SB3 loads a saved model (after restoring kl_schedule): the hook lives with the optimizer,
        # and SB3's own schedule must read the same KLAdaptiveLR object (saving copies each attribute).
        if getattr(self, "kl_schedule", None) is not None:
            self.learning_rate = self.kl_schedule
        super()._setup_model()
        self.policy.optimizer.register_step_pre_hook(self._adapt_learning_rate)
        attach_update_guard(self.policy, self.policy.optimizer, "the PPO update")

    def train(self) -> None:
        self._old_distribution = None
        self._update_kls = []
        try:
            super().train()
        except ValueError as error:  # torch.distributions refuses a non-finite mean or a zero std
            if "Expected parameter" not in str(error):
                raise
            raise TrainingDivergedError(f"training diverged in the PPO update at {self.num_timesteps} steps: the "
                                        f"policy's action distribution became invalid ({error})") from None
        self.logger.record("train/adaptive_kl", float(np.mean(self._update_kls)) if self._update_kls else np.nan)
        self.logger.record("train/adaptive_kl_last", self.last_kl)
        if self.kl_schedule is not None:
            self.logger.record("train/learning_rate", self.kl_schedule.lr)

    def _distribution(self, observations: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        distribution = self.policy.get_distribution(observations).distribution
        return distribution.mean, distribution.stddev

    def _adapt_learning_rate(self, optimizer, args, kwargs) -> None:
        buffer = self.rollout_buffer
        if getattr(buffer, "last_batch_indices", None) is None:  # not our buffer: no minibatch to measure on
            return
        with torch.no_grad():
            if self._old_distribution is None:  # first minibatch: parameters are still the rollout policy's
                observations = torch.as_tensor(buffer.observations, device=self.device)
                self._old_distribution = self._distribution(observations)
            indices = torch.as_tensor(buffer.last_batch_indices, device=self.device)
            old_mean, old_std = (tensor[indices] for tensor in self._old_distribution)
            mean, std = self._distribution(torch.as_tensor(buffer.observations[buffer.last_batch_indices]))
            self.last_kl = float(gaussian_kl(old_mean, old_std, mean, std))
        self._update_kls.append(self.last_kl)
        if self.kl_schedule is None:
            return
        lr = self.kl_schedule.update(self.last_kl)
        for group in optimizer.param_groups:
            group["lr"] = lr
