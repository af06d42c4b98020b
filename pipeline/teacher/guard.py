"""Divergence caught where it happens: inside a gradient step, not only between iterations.

`attach_update_guard(module, optimizer, where)` checks, at every optimizer step, that every gradient is
finite before the step (a non-finite loss shows up here first) and every parameter is finite after it (a
step that blew the weights up). The error names the tensor and where training was; the caller's last
checkpoint stays as it was.
"""

import torch
from torch import nn

from pipeline.teacher.monitor import TrainingDivergedError


def _first_non_finite(named: list[tuple[str, torch.Tensor]]) -> tuple[str, float] | None:
    for name, tensor in named:
        if tensor is not None and not bool(torch.isfinite(tensor).all()):
            return name, float(tensor[~torch.isfinite(tensor)].flatten()[0])
    return None


class UpdateGuard:
    """Counts the steps of one optimizer and raises `TrainingDivergedError` at the first non-finite one."""

    def __init__(self, module: nn.Module, where: str) -> None:
        self.module, self.where, self.steps = module, where, 0

    def _named(self, grads: bool) -> list[tuple[str, torch.Tensor]]:
        return [(name, parameter.grad if grads else parameter.detach())
                for name, parameter in self.module.named_parameters()]

    def before_step(self, optimizer, args, kwargs) -> None:
        bad = _first_non_finite(self._named(grads=True))
        if bad:
            raise TrainingDivergedError(
                f"training diverged in {self.where}, gradient step {self.steps + 1}: the gradient of {bad[0]} is "
                f"{bad[1]} (the loss was not finite; lower the learning rate or check the loss weights)")

    def after_step(self, optimizer, args, kwargs) -> None:
        self.steps += 1
        bad = _first_non_finite(self._named(grads=False))
        if bad:
            raise TrainingDivergedError(
                f"training diverged in {self.where}, gradient step {self.steps}: parameter {bad[0]} became "
                f"{bad[1]} (the step was too large; lower the learning rate or max_grad_norm)")


def attach_update_guard(module: nn.Module, optimizer: torch.optim.Optimizer, where: str) -> UpdateGuard:
    """Check every step of `optimizer` over `module`'s parameters (see the module docstring)."""
    guard = UpdateGuard(module, where)
    optimizer.register_step_pre_hook(guard.before_step)
    optimizer.register_step_post_hook(guard.after_step)
    return guard
