"""How fast PPO could train at best on this machine: the physics ceiling plus the PPO update's bare arithmetic.

On-policy PPO alternates: the robots wait while the networks train on the rollout they just produced. So an
iteration takes at least (simulation at the ceiling) + (the update's gradient steps with nothing else around
them), and `ppo_batched` / ceiling cannot exceed

    bound / ceiling = 1 / (1 + ceiling * bare_update_s / steps_per_iteration)

however well the rest is engineered. `bare_update_seconds` times exactly the gradient steps the teacher's PPO
takes per iteration (n_epochs x num_minibatches steps of actor and critic forward, loss, backward, clipping,
Adam) on a fresh copy of the policy, with none of SB3's bookkeeping, logging, our KL measurement or the
update guard around them. It is a benchmark figure, not a timed test.
"""

import time

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from pipeline.env.vec_env import Go2VecEnv
from pipeline.params import Params
from pipeline.runs.ppo_steps import fresh_policy, gradient_step, step_settings
from pipeline.seeds import seed_for
from pipeline.teacher.algorithm import make_ppo
from pipeline.teacher.train import OBSERVATION_CLIP
from pipeline.terrain.store import TerrainSet


def forward_macs_per_sample(policy: torch.nn.Module) -> int:
    """Multiply-accumulates of one sample's forward pass through every linear layer (actor and critic)."""
    return sum(layer.in_features * layer.out_features for layer in policy.modules() if isinstance(layer, torch.nn.Linear))


def _gradient_steps(policy, samples: list, settings: tuple[float, float, float, float]) -> None:
    for batch in samples:
        gradient_step(policy, batch, *settings)


def bare_update_seconds(model, threads: int, repeats: int = 3) -> float:
    """Mean seconds of one iteration's PPO gradient steps (every epoch's minibatches of the model's last
    rollout) on `threads` torch threads, after one warm-up iteration."""
    samples = [batch for _ in range(model.n_epochs) for batch in model.rollout_buffer.get(model.batch_size)]
    policy, settings = fresh_policy(model), step_settings(model)
    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        _gradient_steps(policy, samples, settings)
        start = time.perf_counter()
        for _ in range(repeats):
            _gradient_steps(policy, samples, settings)
        return (time.perf_counter() - start) / repeats
    finally:
        torch.set_num_threads(previous)


def teacher_ppo(env: VecEnv, params: Params):
    """The teacher's PPO on `env`, normalized as training normalizes it (the mirror loss needs the normalizer)."""
    normalized = VecNormalize(env, norm_obs=True, norm_reward=True, clip_obs=OBSERVATION_CLIP,
                              gamma=params.teacher.ppo.gamma)
    return make_ppo(normalized, params.teacher, seed_for(params, "teacher.training"))


def update_bound(params: Params, terrains: TerrainSet, ceiling: float, sb3_update_s: float,
                 thread_counts: tuple[int, ...]) -> dict:
    """The bound on `ppo_batched` / ceiling from the update's bare arithmetic: for each thread count, the
    seconds of one iteration's gradient steps and the FLOP rate they reach; then the bound with the fastest,
    and the share of SB3's measured update (`sb3_update_s`, from the iteration profile) that is bookkeeping."""
    env = Go2VecEnv(params.env, terrains)
    model = teacher_ppo(env, params)
    steps_per_iteration = model.n_steps * env.num_envs
    model.learn(total_timesteps=steps_per_iteration)  # fills the rollout buffer the timed steps train on
    macs = forward_macs_per_sample(model.policy)
    # forward + backward is about 3 forward passes; every sample is trained on in each epoch
    flop_per_iteration = 2 * 3 * macs * model.n_epochs * steps_per_iteration
    seconds = {threads: bare_update_seconds(model, threads) for threads in thread_counts}
    fastest = min(seconds.values())
    bound = 1.0 / (1.0 / ceiling + fastest / steps_per_iteration)
    return {
        "forward_macs_per_sample": macs,
        "gradient_steps_per_iteration": model.n_epochs * (steps_per_iteration // model.batch_size),
        "flop_per_env_step": flop_per_iteration / steps_per_iteration,
        "bare_update_s": {str(threads): value for threads, value in seconds.items()},
        "gflop_per_s": {str(threads): flop_per_iteration / value / 1e9 for threads, value in seconds.items()},
        "sb3_update_s": sb3_update_s,
        "sb3_overhead_share": float(np.clip(1.0 - fastest / sb3_update_s, 0.0, 1.0)) if sb3_update_s > 0 else 0.0,
        "steps_per_iteration": steps_per_iteration,
        "ppo_bound": bound,
        "ppo_bound_vs_ceiling": bound / ceiling,
    }


def format_bound(bound: dict, ceiling: float) -> str:
    per_thread = ", ".join(f"{threads} thread(s) {seconds:.3f} s ({bound['gflop_per_s'][threads]:.1f} GFLOP/s)"
                           for threads, seconds in bound["bare_update_s"].items())
    return (f"The update's bare arithmetic, per iteration of {bound['steps_per_iteration']:,} steps "
            f"({bound['gradient_steps_per_iteration']} gradient steps, {bound['flop_per_env_step'] / 1e6:.2f} MFLOP "
            f"per environment step): {per_thread}; SB3's update takes {bound['sb3_update_s']:.3f} s, "
            f"{bound['sb3_overhead_share']:.0%} of it bookkeeping. With the physics at the ceiling "
            f"({ceiling:,.0f} steps/s) and the fastest bare update, PPO could reach at most "
            f"{bound['ppo_bound']:,.0f} steps/s: bound / ceiling = {bound['ppo_bound_vs_ceiling']:.2f}.")
