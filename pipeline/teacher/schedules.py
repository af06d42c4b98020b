"""Learning-rate schedules: fixed, linear decay, and rsl_rl's KL-adaptive rule.

The adaptive rule is rsl_rl's (`rsl_rl/algorithms/ppo.py`, `PPO.update`): before every minibatch's optimizer
step, the KL divergence between the rollout policy (the Gaussian the actions were sampled from) and the
current policy, on that minibatch's observations, summed over action dimensions and averaged over samples;
lr / 1.5 when it exceeds 2 x target, lr x 1.5 when it lies in (0, target / 2), clamped to [1e-5, 1e-2].
rsl_rl computes the log-ratio term as log(sigma / sigma_old + 1e-5); `gaussian_kl` keeps that epsilon, so the
first minibatch of every update, where the two policies are still equal, measures 1e-5 per action dimension
(> 0) and raises the rate x 1.5 as rsl_rl does (with the exact KL of 0 it was left unchanged).

The KL is measured against the rollout policy, so it is the distance already travelled in this update: once it
passes 2 x target, lowering the rate cannot bring it back and every remaining minibatch cuts the rate again
(a ratchet). With this project's rollouts (64 robots x 32 steps, 4 minibatches of 512 samples, 4 epochs) one
Adam step at 3e-4 moves a trained teacher's policy by KL 0.008 and, at that rate, the KL passes 0.02 by the
third of the 16 minibatches and stays there: 14 of the 16 would cut the rate. The rule therefore ends most
updates far below where it started them, and climbs back x 1.5 per minibatch in the next update while the KL
is below target / 2. The logged end-of-update rate therefore sits at 1e-5 to 1e-4
(a KL of 0.02 at the end of an update needs ~1e-4). rsl_rl's minibatches are ~50 x larger.
"""

from dataclasses import dataclass

import torch


@dataclass
class KLAdaptiveLR:
    """rsl_rl's rule, applied after every minibatch: KL > 2 x target -> lr / factor (floor `min_lr`);
    KL < target / 2 -> lr x factor (cap `max_lr`); otherwise unchanged.

    Also callable as an SB3 learning-rate schedule: it returns the current value whatever the progress.
    """

    lr: float
    target_kl: float
    factor: float = 1.5
    min_lr: float = 1e-5
    max_lr: float = 1e-2

    def update(self, kl: float) -> float:
        """Adjust and return the learning rate after a minibatch whose KL was `kl`."""
        if kl > 2.0 * self.target_kl:
            self.lr = max(self.min_lr, self.lr / self.factor)
        elif 0.0 < kl < self.target_kl / 2.0:
            self.lr = min(self.max_lr, self.lr * self.factor)
        return self.lr

    def __call__(self, progress_remaining: float) -> float:
        return self.lr


RSL_RL_LOG_EPSILON = 1e-5
"""Added to sigma / sigma_old inside the log of the KL, as rsl_rl does."""


def gaussian_kl(old_mean: torch.Tensor, old_std: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """Mean over samples of KL(old || new) between diagonal Gaussians (summed over action dims), computed as
    rsl_rl computes it: exact but for `RSL_RL_LOG_EPSILON` in the log term (about 1e-5 per dimension)."""
    per_dim = (torch.log(std / old_std + RSL_RL_LOG_EPSILON)
               + (old_std**2 + (old_mean - mean) ** 2) / (2.0 * std**2) - 0.5)
    return per_dim.sum(dim=-1).mean()


@dataclass(frozen=True)
class FixedLR:
    """A constant schedule. A module-level class, not a lambda: SB3 pickles the schedule into model.zip, and
    a lambda is pickled by value together with the path of this file, which would make the model's bytes
    depend on where the code is installed (an ablation variant run by a Ray worker imports it from the
    driver's working directory)."""

    lr: float

    def __call__(self, progress_remaining: float) -> float:
        return self.lr


@dataclass(frozen=True)
class LinearLR:
    """Linear decay from `lr` to 0 over training (progress_remaining goes 1 -> 0); a class for the same
    reason as `FixedLR`."""

    lr: float

    def __call__(self, progress_remaining: float) -> float:
        return self.lr * progress_remaining


def fixed(lr: float) -> FixedLR:
    """A constant schedule."""
    return FixedLR(lr)


def linear(lr: float) -> LinearLR:
    """Linear decay from `lr` to 0 over training (progress_remaining goes 1 -> 0)."""
    return LinearLR(lr)
