"""The work of `quadrl kl-probe` (a tool, not a stage): why the KL-adaptive rate falls to its floor.

rsl_rl's rule divides the rate by 1.5 whenever the KL between the rollout policy and the current one, measured
before a minibatch step, exceeds twice the target (0.02), and multiplies it by 1.5 below half the target. Where
the rate settles is therefore set by how much KL one PPO update causes at a given rate. This probe measures
that directly on one rollout of the teacher's task: for each initial action noise (`log_stds`), it collects a
rollout, then takes the teacher's update (n_epochs x minibatches, `pipeline.runs.ppo_steps`) from that same
policy at each learning rate and minibatch count, recording the KL before every step exactly as the rule sees
it (`pipeline.teacher.schedules.gaussian_kl`). Every setting starts from the same policy and rollout and the
same minibatch order, and Adam continues from the model's own moment estimates (empty for a fresh policy).

Writes `<out>/kl.csv` (one row per setting: mean, last and largest KL over the update's steps, and the share
of steps above 0.02) and `<out>/summary.md`.
"""

import numpy as np
import pandas as pd
import torch
from pydantic import Field, field_validator
from stable_baselines3.common.vec_env import VecNormalize

from pipeline.env.vec_env import Go2VecEnv
from pipeline.files import atomic_write_text, ensure_writable
from pipeline.params import Params
from pipeline.params.base import StrictModel
from pipeline.reporting.tables import markdown_table
from pipeline.runs.ppo_steps import fresh_policy, gradient_step, step_settings
from pipeline.seeds import seed_for
from pipeline.teacher.algorithm import make_ppo
from pipeline.teacher.schedules import gaussian_kl
from pipeline.teacher.train import OBSERVATION_CLIP
from pipeline.terrain.store import TerrainSet, generate_terrain_set


class KLProbeSettings(StrictModel):
    """What `quadrl kl-probe` sweeps."""

    learning_rates: tuple[float, ...] = Field((1e-5, 3e-5, 1e-4, 3e-4, 1e-3), min_length=1)
    """Adam rates of the probed update (the rule's floor is 1e-5)."""
    log_stds: tuple[float, ...] = Field((-1.0, 0.0), min_length=1)
    """Initial log standard deviations of the policy: today's teacher (-1.0, std 0.37) and rsl_rl's (0, std 1)."""
    num_minibatches: tuple[int, ...] = Field((4, 1), min_length=1)
    """Minibatches per epoch: today's 4 (512 samples each at 64 robots x 32 steps), and 1 (the whole rollout)."""
    warmup_iterations: int = Field(0, ge=0)
    """PPO iterations at the teacher's settings before the probed rollout (0: the freshly initialized policy,
    where the ablation's adaptive runs lost most of their rate)."""
    target_kl: float = Field(0.01, gt=0.0)
    """The rule's target: it cuts the rate above 2 x target and raises it below target / 2."""

    @field_validator("learning_rates")
    @classmethod
    def _positive_rates(cls, rates: tuple[float, ...]) -> tuple[float, ...]:
        if min(rates) <= 0.0:
            raise ValueError(f"learning rates must be positive, got {list(rates)}")
        return rates

    @field_validator("num_minibatches")
    @classmethod
    def _positive_counts(cls, counts: tuple[int, ...]) -> tuple[int, ...]:
        if min(counts) < 1:
            raise ValueError(f"minibatch counts must be >= 1, got {list(counts)}")
        return counts


def rollout_model(params: Params, terrains: TerrainSet, log_std: float, warmup_iterations: int):
    """The teacher's PPO on its normalized environment (as `quadrl teacher` trains it), started at `log_std`, trained `warmup_iterations` iterations, with a fresh rollout
    of its current policy in its buffer (collected without training on it)."""
    ppo = params.teacher.ppo.model_copy(update={"initial_log_std": log_std, "schedule": "fixed"})
    teacher = params.teacher.model_copy(update={"ppo": ppo})
    seed = seed_for(params, "teacher.training")
    env = Go2VecEnv(params.env, terrains, seed=seed)
    normalizer = VecNormalize(env, norm_obs=True, norm_reward=True, clip_obs=OBSERVATION_CLIP, gamma=ppo.gamma)
    model = make_ppo(normalizer, teacher, seed)
    per_iteration = model.n_steps * env.num_envs
    if warmup_iterations:
        model.learn(total_timesteps=warmup_iterations * per_iteration)
    model.train = lambda: None  # the next iteration only collects, so the buffer matches the policy
    model.learn(total_timesteps=per_iteration, reset_num_timesteps=warmup_iterations == 0)
    return model


def update_kls(model, learning_rate: float, num_minibatches: int, seed: int) -> list[float]:
    """The KL (rollout policy || current policy, on the coming minibatch) before each step of one PPO update
    of `model`'s last rollout at `learning_rate` with `num_minibatches` per epoch."""
    buffer = model.rollout_buffer
    batch_size = buffer.buffer_size * buffer.n_envs // num_minibatches
    np.random.seed(seed)  # SB3's buffer draws its minibatch order from numpy's global stream
    samples = [batch for _ in range(model.n_epochs) for batch in buffer.get(batch_size)]
    policy, settings = fresh_policy(model, learning_rate, optimizer_state=True), step_settings(model)
    with torch.no_grad():
        old = [policy.get_distribution(batch.observations).distribution for batch in samples]
        old = [(distribution.mean, distribution.stddev) for distribution in old]
    kls = []
    for batch, (old_mean, old_std) in zip(samples, old, strict=True):
        with torch.no_grad():
            current = policy.get_distribution(batch.observations).distribution
            kls.append(float(gaussian_kl(old_mean, old_std, current.mean, current.stddev)))
        gradient_step(policy, batch, *settings)
    return kls


def run(params: Params, settings: KLProbeSettings, out=None) -> pd.DataFrame:
    """Every setting's KL figures on the training terrains of `params` (generated in memory); with `out`,
    kl.csv and summary.md there."""
    torch.set_num_threads(1)
    terrains = generate_terrain_set(params.terrain, "train")
    if out is not None:
        files = (out / "kl.csv", out / "summary.md")
        ensure_writable(files=files)
    high = 2.0 * settings.target_kl
    rows = []
    for log_std in settings.log_stds:
        model = rollout_model(params, terrains, log_std, settings.warmup_iterations)
        std = float(torch.exp(model.policy.log_std).mean())
        for count in settings.num_minibatches:
            for rate in settings.learning_rates:
                kls = update_kls(model, rate, count, seed=0)
                steps = kls[1:]  # the first step's KL is 0: nothing has moved yet
                rows.append({"initial_log_std": log_std, "std": std, "num_minibatches": count,
                             "minibatch_size": model.n_steps * model.n_envs // count, "steps": len(kls),
                             "learning_rate": rate, "kl_mean": float(np.mean(kls)), "kl_last": kls[-1],
                             "kl_max": float(np.max(kls)),
                             "share_above_cut": float(np.mean(np.asarray(steps) > high)) if steps else 0.0})
    table = pd.DataFrame(rows)
    if out is not None:
        atomic_write_text(files[0], table.to_csv(index=False))
        atomic_write_text(files[1], format_summary(table, settings))
    return table


def format_summary(table: pd.DataFrame, settings: KLProbeSettings) -> str:
    lines = [f"KL before each step of one PPO update, from one rollout per initial noise "
             f"({settings.warmup_iterations} warm-up iterations); the rule cuts the rate when a step's KL exceeds "
             f"{2 * settings.target_kl:g} and raises it below {settings.target_kl / 2:g}:", ""]
    lines.append(markdown_table(
        ["initial log std", "std", "minibatch size", "learning rate", "KL mean", "KL last", "KL max",
         "steps above cut"],
        [[row.initial_log_std, row.std, row.minibatch_size, f"{row.learning_rate:.0e}", f"{row.kl_mean:.4f}",
          f"{row.kl_last:.4f}", f"{row.kl_max:.4f}", f"{row.share_above_cut:.0%}"] for row in table.itertuples()]))
    return "\n".join(lines)
