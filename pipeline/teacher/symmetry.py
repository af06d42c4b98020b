"""PPO with a mirror-symmetry loss (Yu, Turk & Liu, "Learning Symmetric and Low-Energy Locomotion", 2018).

The loss asks the policy's action to be equivariant under the robot's left-right reflection
(`pipeline.env.mirror`): `weight * mean((a(o) - M_a a(M_o o))^2)` over the minibatch's observations and the
12 actions, where `a` is the actor's mean clipped to the action space, the action the robot executes. It is
the form rsl_rl calls `use_mirror_loss`, but on the executed action: the teacher's means lie far outside
[-1, 1] (mean |mu| 5.3 on flat), and differences beyond the clip change nothing the robot does. The PPO
objective, the rollout and the critic are unchanged.

SB3's `PPO.train` composes its loss inside one method, so `MirrorPPO` adds the term where it can without
rewriting that method: in an optimizer step pre-hook, on the minibatch SB3 just differentiated (the indexed
rollout buffer names it). The hook backpropagates the mirror loss into the gradients, which SB3 has already
clipped to `max_grad_norm`, and clips the sum to `max_grad_norm` again. It runs after the update guard's
finiteness check, so it checks its own loss.

Observations in the buffer are normalized (`VecNormalize`). The reflection acts on the raw observation, so
the hook undoes the normalization with the normalizer's current statistics, mirrors, and normalizes again
(clipped as VecNormalize clips). The teacher trains with this class when `teacher.ppo.mirror_weight` > 0
(`pipeline.teacher.algorithm.ppo_class`).
"""

import numpy as np
import torch

from pipeline.env.mirror import ACTION_MIRROR, SignedPermutation, observation_mirror
from pipeline.teacher.monitor import TrainingDivergedError
from pipeline.teacher.ppo import AdaptivePPO


class MirrorPPO(AdaptivePPO):
    """`AdaptivePPO` plus the mirror loss (module docstring), weighted by `mirror_weight`."""

    mirror_weight: float = 0.0
    """Weight of the mirror loss; a subclass or the constructor sets it (0: plain AdaptivePPO)."""

    def __init__(self, *args, mirror_weight: float | None = None, **kwargs) -> None:
        if mirror_weight is not None:
            self.mirror_weight = mirror_weight
        if not self.mirror_weight >= 0.0:
            raise ValueError(f"mirror_weight must be >= 0, got {self.mirror_weight}")
        self._mirror_losses: list[float] = []
        self._observation_mirror: SignedPermutation | None = None
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self._mirror_losses = []
        self._observation_mirror = None
        self.policy.optimizer.register_step_pre_hook(self._add_mirror_gradient)

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_mirror_losses", "_observation_mirror"]

    def train(self) -> None:
        self._mirror_losses = []
        super().train()
        self.logger.record("train/mirror_loss", float(np.mean(self._mirror_losses)) if self._mirror_losses else np.nan)

    def _normalizer(self):
        normalizer = self.get_vec_normalize_env()
        if normalizer is None:
            raise ValueError("MirrorPPO needs its environment wrapped in VecNormalize (the teacher's setup)")
        return normalizer

    def mirrored_observations(self, observations: torch.Tensor) -> torch.Tensor:
        """Normalized observations -> the normalized observations of the mirrored states."""
        normalizer = self._normalizer()
        if self._observation_mirror is None:
            self._observation_mirror = observation_mirror(normalizer.venv.layout)
        mean = torch.as_tensor(normalizer.obs_rms.mean, dtype=observations.dtype)
        scale = torch.as_tensor(np.sqrt(normalizer.obs_rms.var + normalizer.epsilon), dtype=observations.dtype)
        raw = observations * scale + mean
        mirrored = self._observation_mirror.apply(raw)
        return torch.clamp((mirrored - mean) / scale, -normalizer.clip_obs, normalizer.clip_obs)

    def mirror_loss(self, observations: torch.Tensor) -> torch.Tensor:
        """The unweighted mirror loss on a batch of normalized observations (differentiable)."""
        action = executed_action(self, observations)
        mirrored = executed_action(self, self.mirrored_observations(observations))
        return torch.mean((action - ACTION_MIRROR.apply(mirrored)) ** 2)

    def _add_mirror_gradient(self, optimizer, args, kwargs) -> None:
        indices = getattr(self.rollout_buffer, "last_batch_indices", None)
        if self.mirror_weight == 0.0 or indices is None:
            return
        with torch.enable_grad():
            loss = self.mirror_loss(torch.as_tensor(self.rollout_buffer.observations[indices], device=self.device))
            if not bool(torch.isfinite(loss)):
                raise TrainingDivergedError(
                    f"the mirror loss became {float(loss.detach())} at {self.num_timesteps} steps")
            (self.mirror_weight * loss).backward()
        torch.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
        self._mirror_losses.append(float(loss.detach()))


def executed_action(model, observations: torch.Tensor) -> torch.Tensor:
    """The actor's mean on normalized `observations`, clipped to the action space as SB3 clips it before a
    step."""
    mean = model.policy.get_distribution(observations).distribution.mean
    space = model.action_space
    low, high = (torch.as_tensor(bound, dtype=mean.dtype) for bound in (space.low, space.high))
    return torch.clamp(mean, low, high)


def mirror_error(model: AdaptivePPO, normalize, layout, raw_observations: np.ndarray) -> float:
    """How far a trained actor is from equivariance: the root mean square, over `raw_observations` (N, D)
    and the 12 actions, of `a(o) - M_a a(M_o o)`, `a` the executed (clipped) deterministic action (action
    units, the action space being [-1, 1]). `normalize` maps raw observations to the network's input (the
    teacher's VecNormalize). 0 for a perfectly symmetric policy."""
    mirror = observation_mirror(layout)
    with torch.no_grad():
        def action(raw: np.ndarray) -> torch.Tensor:
            return executed_action(model, torch.as_tensor(np.asarray(normalize(raw), dtype=np.float32)))

        difference = action(raw_observations) - ACTION_MIRROR.apply(action(mirror.apply(raw_observations)))
        return float(torch.sqrt(torch.mean(difference**2)))
