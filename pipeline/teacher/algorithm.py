"""The PPO that trains a teacher, built from `TeacherParams`: `AdaptivePPO` (`pipeline.teacher.ppo`), or
`MirrorPPO` (`pipeline.teacher.symmetry`) when `teacher.ppo.mirror_weight` > 0."""

import torch
from stable_baselines3.common.vec_env import VecEnv

from pipeline.params.teacher import PPOParams, TeacherParams, minibatch_problem
from pipeline.teacher.ppo import AdaptivePPO, IndexedRolloutBuffer
from pipeline.teacher.schedules import KLAdaptiveLR, fixed, linear
from pipeline.teacher.symmetry import MirrorPPO

ACTIVATIONS = {"elu": torch.nn.ELU, "tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}


def ppo_class(ppo: PPOParams) -> type[AdaptivePPO]:
    """The PPO class that trains, and resumes, a teacher of `ppo`: `AdaptivePPO`, or `MirrorPPO` when the mirror
    loss is weighted (a loaded `MirrorPPO` restores its weight from the file)."""
    return AdaptivePPO if ppo.mirror_weight == 0.0 else MirrorPPO


def make_ppo(env: VecEnv, params: TeacherParams, seed: int, verbose: int = 0) -> AdaptivePPO:
    """PPO on `env` with the teacher's hyperparameters, networks, learning-rate schedule and mirror loss."""
    ppo = params.ppo
    problem = minibatch_problem(env.num_envs, "the number of robots", ppo)
    if problem:
        raise ValueError(problem)
    rollout = env.num_envs * ppo.n_steps
    kl_schedule = None
    if ppo.schedule == "fixed":
        learning_rate = fixed(ppo.learning_rate)
    elif ppo.schedule == "linear":
        learning_rate = linear(ppo.learning_rate)
    else:  # adaptive: the schedule object reports its current rate to SB3 and adjusts it per minibatch
        learning_rate = kl_schedule = KLAdaptiveLR(ppo.learning_rate, ppo.target_kl)
    mirror = {"mirror_weight": ppo.mirror_weight} if ppo.mirror_weight else {}
    return ppo_class(ppo)(
        "MlpPolicy",
        env,
        kl_schedule=kl_schedule,
        **mirror,
        learning_rate=learning_rate,
        n_steps=ppo.n_steps,
        batch_size=rollout // ppo.num_minibatches,
        n_epochs=ppo.n_epochs,
        gamma=ppo.gamma,
        gae_lambda=ppo.gae_lambda,
        clip_range=ppo.clip_range,
        ent_coef=ppo.ent_coef,
        vf_coef=ppo.vf_coef,
        max_grad_norm=ppo.max_grad_norm,
        rollout_buffer_class=IndexedRolloutBuffer,
        policy_kwargs={
            "net_arch": {"pi": list(params.policy.actor_hidden), "vf": list(params.policy.critic_hidden)},
            "activation_fn": ACTIVATIONS[params.policy.activation],
            "log_std_init": ppo.initial_log_std,
        },
        seed=seed,
        device="cpu",
        verbose=verbose,
    )
