"""Parameters of the `rollouts` and `student` stages."""

from typing import Literal

from pydantic import Field, field_validator

from pipeline.params.base import StrictModel
from pipeline.params.env import LevelName, check_reward_weights


class RolloutsParams(StrictModel):
    """Teacher rollouts on every curriculum level (stage `rollouts`)."""

    seed: int = Field(0, ge=0)
    """Seed of the robots' random streams."""
    num_envs: int = Field(32, ge=1)
    """Robots per level."""
    steps_per_level: int = Field(500, ge=1)
    """Control steps each robot runs on each level (dataset size = 4 x num_envs x this)."""
    deterministic: bool = True
    """Record the teacher's mean action (True) or a sample with its exploration noise (False)."""


STUDENT_BAR_DISTANCE_RATIO = 0.9
"""The bar the student is held to: on every level, distance at least this fraction of the teacher's ..."""
STUDENT_BAR_FALL_RATE_GAP = 0.05
"""... and fall rate at most this far above the teacher's (5 points). The report's verdict uses both."""


class FinetuneParams(StrictModel):
    """PPO fine-tuning of the student's action head after DAgger, with the teacher's critic (off at 0 steps).
    The other PPO settings (gamma, lambda, clip, n_steps, minibatches, epochs) are the teacher's."""

    timesteps: int = Field(2_500_000, ge=0)
    """Environment steps of fine-tuning, summed over robots (0 = no fine-tuning; 2.5 M take about 10 min)."""
    critic_warmup_timesteps: int = Field(100_000, ge=0)
    """First steps in which only the critic learns (the student acts, its head frozen)."""
    learning_rate: float = Field(3e-4, gt=0.0, le=1.0)
    """Adam learning rate of the fine-tuning."""
    schedule: Literal["fixed", "linear"] = "fixed"
    """Learning rate over the fine-tuning: `fixed` keeps `learning_rate`; `linear` decays it to 0 over
    `timesteps` (the teacher recipe's schedule). The critic's warm-up runs at `learning_rate` either way, and the
    decay counts the warm-up's steps, so the actor starts at learning_rate x (1 - warm-up / timesteps)."""
    log_std: float = Field(-1.0, le=1.0)
    """Log standard deviation of the exploration noise around the student's action."""
    ent_coef: float = Field(0.0, ge=0.0)
    """Entropy bonus coefficient."""
    num_envs: int | None = Field(None, ge=1, le=4096)
    """Robots of the fine-tuning; None: `env.num_envs`. Each PPO update reads num_envs x `teacher.ppo.n_steps`
    samples in `teacher.ppo.num_minibatches` minibatches (64 robots: 2,048 samples; the teacher's 256: 8,192)."""
    reward_weights: dict[str, float] = {}
    """Reward weights of the fine-tuning, by term name, laid over `env.reward.weights` (empty: the teacher's
    reward). The teacher's critic starts from the teacher's reward and keeps learning (`critic_warmup_timesteps`
    first). Weights are >= 0, names as in `env.reward.weights`."""
    select_every: int = Field(500_000, ge=0)
    """Score the actor every this many steps (and before and after fine-tuning) on the training terrains and
    keep the best (0 = keep the last). A level's margin to the bar is the smaller of (distance ratio to the
    teacher - `select_min_distance_ratio`) and (`select_max_fall_rate_gap` - fall-rate gap), on the same
    episodes; the score is the worst level's margin, ties broken by the mean margin."""
    select_episodes: int = Field(32, ge=1)
    """Episodes per level for each score (the teacher's reference runs the same episodes once)."""
    select_min_distance_ratio: float = Field(STUDENT_BAR_DISTANCE_RATIO, gt=0.0)
    """The bar's distance term: student distance at least this fraction of the teacher's."""
    select_max_fall_rate_gap: float = Field(STUDENT_BAR_FALL_RATE_GAP, ge=-1.0, le=1.0)
    """The bar's fall term: student fall rate at most this far above the teacher's (0.05 = 5 points)."""

    @field_validator("reward_weights")
    @classmethod
    def _known_nonnegative_terms(cls, weights: dict[str, float]) -> dict[str, float]:
        return check_reward_weights(weights)


class StudentParams(StrictModel):
    """Proprioceptive student trained by behaviour cloning and DAgger (stage `student`)."""

    seed: int = Field(0, ge=0)
    """Seed of the network initialization, minibatch order and DAgger robots."""
    history_steps: int = Field(50, ge=1)
    """Proprioceptive history the student sees, control steps (50 = 1 s at 50 Hz)."""
    imu: bool = True
    """Include the IMU (gravity direction, gyro) in the student's input; False = joint encoders and
    previous actions only (the seed document's strict setting)."""
    encoder: Literal["tcn", "gru"] = "tcn"
    """Temporal encoder: 1-D temporal convolutions (Lee et al. 2020) or a GRU."""
    encoder_channels: int = Field(64, ge=1)
    """Channels of the temporal convolutions / hidden size of the GRU."""
    head_hidden: tuple[int, ...] = (256, 128)
    """Hidden widths of the MLP head that outputs the action."""
    learning_rate: float = Field(1e-3, gt=0.0, le=1.0)
    """Adam learning rate."""
    batch_size: int = Field(512, ge=1)
    """Minibatch size."""
    bc_epochs: int = Field(20, ge=1)
    """Epochs of behaviour cloning on the teacher rollouts."""
    dagger_rounds: int = Field(2, ge=0)
    """DAgger rounds after cloning (0 = behaviour cloning only)."""
    dagger_steps_per_level: int = Field(250, ge=1)
    """Control steps per robot per level the student drives in each DAgger round."""
    dagger_level_weights: dict[LevelName, float] = {}
    """Robots per level in each DAgger round, as a factor on `rollouts.num_envs` (levels left out: 1).
    Larger factors spend the rounds where the student falls most."""
    dagger_epochs: int = Field(8, ge=1)
    """Epochs on the aggregated data after each DAgger round."""
    train_threads: int = Field(1, ge=1, le=64)
    """Torch threads for the gradient steps (the simulation is idle then). 1 is the bit-identical setting: with
    2, oneDNN's convolution kernels sum in an order that varies between processes (measured on the default
    rollouts: two runs of 2 behaviour-cloning epochs gave different weights; with oneDNN off they agreed but
    ran 5x slower), and DAgger and fine-tuning carry the difference on. 2 threads ran those epochs 1.8x faster
    on 2 cores (about 4 more minutes of the student stage at 1)."""
    aux_weight: float = Field(0.0, ge=0.0)
    """Weight of the auxiliary loss regressing the privileged observation from the history (0 = off)."""
    finetune: FinetuneParams = FinetuneParams()
    """Optional PPO fine-tuning after DAgger (robots start uniformly on every level, adaptive curriculum)."""

    @field_validator("dagger_level_weights")
    @classmethod
    def _weights_give_robots(cls, weights: dict[str, float]) -> dict[str, float]:
        bad = {level: weight for level, weight in weights.items() if not weight > 0}
        if bad:
            raise ValueError(f"every level's weight must be > 0, got {bad}")
        return weights
