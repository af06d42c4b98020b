"""PPO's gradient step on its own, for the benchmarks that time it or watch what it does to the policy.

`gradient_step` is the step SB3's PPO takes on one minibatch (clipped surrogate, value loss, entropy bonus,
gradient clipping, Adam) without SB3's bookkeeping and without the hooks our PPO attaches (the KL-adaptive
rate and the update guard); `fresh_policy` gives a copy of a model's policy to take it on.
"""

import copy

import torch


def fresh_policy(model, learning_rate: float | None = None, optimizer_state: bool = False):
    """A copy of the model's policy with its own Adam optimizer (at `learning_rate`, default the model's
    first rate), free of the hooks our PPO attaches; with `optimizer_state`, Adam continues from the model's
    moment estimates, as the model's next update would."""
    policy = type(model.policy)(model.observation_space, model.action_space, model.lr_schedule, **model.policy_kwargs)
    policy.load_state_dict(model.policy.state_dict())
    if optimizer_state:
        # a copy: torch would share the moment tensors, and the copy's steps would change the model's Adam state
        policy.optimizer.load_state_dict(copy.deepcopy(model.policy.optimizer.state_dict()))
    if learning_rate is not None:
        for group in policy.optimizer.param_groups:
            group["lr"] = learning_rate
    return policy


def gradient_step(policy, batch, clip_range: float, ent_coef: float, vf_coef: float, max_grad_norm: float) -> None:
    """One PPO minibatch step on `batch` (SB3's RolloutBufferSamples), as SB3's `PPO.train` takes it."""
    values, log_prob, entropy = policy.evaluate_actions(batch.observations, batch.actions)
    advantages = (batch.advantages - batch.advantages.mean()) / (batch.advantages.std() + 1e-8)
    ratio = torch.exp(log_prob - batch.old_log_prob)
    policy_loss = -torch.min(advantages * ratio, advantages * torch.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean()
    value_loss = torch.nn.functional.mse_loss(batch.returns, values.flatten())
    loss = policy_loss - ent_coef * entropy.mean() + vf_coef * value_loss
    policy.optimizer.zero_grad()
    loss.backward()
    torch.nn.utils.clip_grad_norm_(policy.parameters(), max_grad_norm)
    policy.optimizer.step()


def step_settings(model) -> tuple[float, float, float, float]:
    """(clip_range, ent_coef, vf_coef, max_grad_norm) of `model`, as `gradient_step` takes them."""
    return float(model.clip_range(1.0)), float(model.ent_coef), float(model.vf_coef), float(model.max_grad_norm)
