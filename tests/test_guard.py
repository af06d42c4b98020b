"""Divergence inside an update is caught at the step that caused it, with the tensor named."""

from pathlib import Path

import numpy as np
import pytest
import torch
from torch import nn

from pipeline.teacher.guard import attach_update_guard
from pipeline.teacher.monitor import TrainingDivergedError
from tests.test_teacher import tiny_terrain  # noqa: F401  (a fixture)


def _model_and_optimizer(lr: float) -> tuple[nn.Module, torch.optim.Optimizer]:
    torch.manual_seed(0)
    model = nn.Sequential(nn.Linear(3, 4), nn.ELU(), nn.Linear(4, 1))
    optimizer = torch.optim.SGD(model.parameters(), lr=lr)
    attach_update_guard(model, optimizer, "a test")
    return model, optimizer


def test_a_non_finite_loss_is_caught_at_its_gradient():
    model, optimizer = _model_and_optimizer(1e-2)
    loss = model(torch.ones(2, 3)).sum() * float("inf")
    loss.backward()
    with pytest.raises(TrainingDivergedError, match=r"in a test, gradient step 1: the gradient of 0\.weight is (nan|-?inf)"):
        optimizer.step()


def test_a_step_that_blows_the_weights_up_is_caught_after_it():
    model, optimizer = _model_and_optimizer(1e30)
    (model(torch.full((2, 3), 1e3)).sum() * 1e10).backward()
    with pytest.raises(TrainingDivergedError, match=r"gradient step 1: parameter .* became -?inf"):
        optimizer.step()


def test_finite_steps_pass_and_are_counted():
    model, optimizer = _model_and_optimizer(1e-2)
    for _ in range(3):
        optimizer.zero_grad()
        model(torch.ones(2, 3)).sum().backward()
        optimizer.step()
    assert all(torch.isfinite(p).all() for p in model.parameters())


def test_ppo_update_names_an_invalid_action_distribution(tiny_terrain: Path):
    """A policy whose weights went non-finite stops with a TrainingDivergedError, not torch's ValueError."""
    from pipeline.env.vec_env import Go2VecEnv
    from pipeline.params import validate_params
    from pipeline.teacher.algorithm import make_ppo
    from pipeline.terrain.store import load_terrains
    from tests.test_teacher import TINY_TEACHER

    params = validate_params(TINY_TEACHER)
    model = make_ppo(Go2VecEnv(params.env, load_terrains(tiny_terrain)), params.teacher, params.teacher.seed)
    model.learn(64)  # fills the rollout buffer
    with torch.no_grad():
        next(model.policy.action_net.parameters()).fill_(float("nan"))
    with pytest.raises(TrainingDivergedError, match=r"training diverged in the PPO update"):
        model.train()


def test_student_training_stops_on_a_non_finite_loss():
    from pipeline.env.observations import ObservationLayout
    from pipeline.params.env import ObservationParams
    from pipeline.params.student import StudentParams
    from pipeline.student.network import StudentNetwork
    from pipeline.student.spec import StudentSpec
    from pipeline.student.train import StudentTrainer

    params = StudentParams(history_steps=4, encoder_channels=4, head_hidden=(8,), learning_rate=1.0)
    spec = StudentSpec.build(params, ObservationLayout(ObservationParams()))
    width = len(spec.indices)
    network = StudentNetwork(spec, "gru", 4, (8,), 3, torch.zeros(width), torch.ones(width))
    trainer = StudentTrainer(network, params, (np.zeros(3), np.ones(3)), seed=0)

    class HugeBatches:
        def samples(self, validation: bool) -> np.ndarray:
            return np.arange(0 if validation else 8)

        def batch(self, rows):
            return (torch.full((len(rows), 4, width), 1e30), torch.zeros(len(rows), 12),
                    torch.zeros(len(rows), 3))

    with pytest.raises(TrainingDivergedError, match=r"student training diverged in bc, epoch 1"):
        trainer.fit(HugeBatches(), 1, "bc")
