"""Learning-rate schedules: fixed, linear decay, and rsl_rl's KL-adaptive rule."""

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


def gaussian_kl(old_mean: torch.Tensor, old_std: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """Mean over samples of the exact KL(old || new) between diagonal Gaussians (summed over action dims)."""
    per_dim = torch.log(std / old_std) + (old_std**2 + (old_mean - mean) ** 2) / (2.0 * std**2) - 0.5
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
