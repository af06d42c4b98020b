"""Parameters of the `teacher` stage: PPO on the batched environment with privileged observations."""

from typing import Literal, Self

from pydantic import Field, model_validator

from pipeline.params.base import StrictModel


class PPOParams(StrictModel):
    """PPO hyperparameters. Defaults are the seed document's (gamma, lambda, clip, c1, c2, lr, epochs)."""

    learning_rate: float = Field(5e-4, gt=0.0, le=1.0)
    """Adam learning rate (initial value for the `linear` and `adaptive` schedules)."""
    schedule: Literal["fixed", "linear", "adaptive"] = "adaptive"
    """`fixed`; `linear` decay to 0 over training; `adaptive`: rsl_rl's KL rule (lr / 1.5 when KL > 2 x target,
    x 1.5 when KL < target / 2, within [1e-5, 1e-2]) after every minibatch."""
    target_kl: float = Field(0.01, gt=0.0)
    """Target KL divergence of the `adaptive` schedule."""
    gamma: float = Field(0.996, gt=0.0, le=1.0)
    """Reward discount factor."""
    gae_lambda: float = Field(0.95, ge=0.0, le=1.0)
    """GAE parameter lambda."""
    clip_range: float = Field(0.2, gt=0.0)
    """Clip ratio epsilon."""
    vf_coef: float = Field(0.5, ge=0.0)
    """Value function coefficient c1."""
    ent_coef: float = Field(0.01, ge=0.0)
    """Entropy coefficient c2."""
    n_epochs: int = Field(4, ge=1)
    """Adam epochs per rollout."""
    n_steps: int = Field(32, ge=2)
    """Rollout length per robot, control steps."""
    num_minibatches: int = Field(4, ge=1)
    """Minibatches per epoch (minibatch size = num_envs x n_steps / this)."""
    max_grad_norm: float = Field(1.0, gt=0.0)
    """Gradient clipping norm."""
    initial_log_std: float = Field(-0.5, ge=-10.0, le=1.0)
    """Initial log standard deviation of the Gaussian policy."""
    mirror_weight: float = Field(0.0, ge=0.0)
    """Weight of the mirror-symmetry loss (`pipeline.teacher.symmetry`: the mean squared difference between the
    executed action and the mirror image of the mirrored state's action); 0: plain PPO."""


class PolicyParams(StrictModel):
    """Actor and critic networks (both read proprio + privileged)."""

    actor_hidden: tuple[int, ...] = (256, 128, 64)
    """Hidden layer widths of the actor."""
    critic_hidden: tuple[int, ...] = (256, 128, 64)
    """Hidden layer widths of the critic."""
    activation: Literal["elu", "tanh", "relu"] = "elu"
    """Hidden activation."""

    @model_validator(mode="after")
    def _widths_positive(self) -> Self:
        for name in ("actor_hidden", "critic_hidden"):
            if not getattr(self, name) or min(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be a non-empty list of positive widths, got {getattr(self, name)}")
        return self


class TeacherParams(StrictModel):
    """PPO teacher training (stage `teacher`)."""

    seed: int = Field(0, ge=0)
    """Seed of the networks, the environment and PPO's minibatch order."""
    total_timesteps: int = Field(6_000_000, ge=1)
    """Environment steps of training, summed over robots."""
    num_envs: int | None = Field(None, ge=1)
    """Robots for training; None: `env.num_envs`."""
    ppo: PPOParams = PPOParams()
    """PPO hyperparameters."""
    policy: PolicyParams = PolicyParams()
    """Network sizes."""
    checkpoint_every: int = Field(500_000, ge=1)
    """Save a resumable checkpoint every this many environment steps."""
    log_every: int = Field(5, ge=1)
    """Print a one-line summary every this many PPO iterations."""
    eval_episodes: int = Field(16, ge=1)
    """After training: episodes per level on the evaluation terrains for `reports/teacher/metrics.json`."""


def minibatch_problem(robots: int, robots_key: str, ppo: PPOParams) -> str | None:
    """Why `ppo.num_minibatches` cannot split a rollout of `robots` x `ppo.n_steps` (None: it can)."""
    rollout = robots * ppo.n_steps
    if rollout % ppo.num_minibatches == 0:
        return None
    return (f"teacher.ppo.num_minibatches ({ppo.num_minibatches}) must divide {robots_key} x teacher.ppo.n_steps "
            f"({robots} x {ppo.n_steps} = {rollout})")
