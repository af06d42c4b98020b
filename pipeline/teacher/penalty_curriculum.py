"""A curriculum on the reward's penalties (Hwangbo et al., "Learning agile and dynamic motor skills for legged
robots", Science Robotics 2019; Lee et al., "Learning quadrupedal locomotion over challenging terrain", 2020).

Early in training a gait that barely moves pays more in penalties (body motion, torques, heading) than it earns
in speed, so standing still is a local optimum: the teacher's training logs show both seeds at about 0 m/s for
the first 0.3 M steps, and the seed that stays there lowers its body-motion penalty from 0.34 to 0.03 per step.
The curriculum multiplies every `penalty` term's weight by a scale that starts at `start_scale` and rises
linearly to 1 over the first `ramp_steps` steps; after that the reward is the configured one. Rewards (speed,
the alive bonus, the stepping term) keep their weights throughout.

`PenaltyCurriculum` is an SB3 callback that sets the scale on the environment's reward function at the start of
every rollout, from the model's step count, so that training in segments (`learn(..., reset_num_timesteps=
False)`) follows the same schedule as one call. The pipeline's stages do not use it; `quadrl ablate-budget
--penalty-start-scale` trains with it.
"""

from stable_baselines3.common.callbacks import BaseCallback

from pipeline.env.rewards import TERMS, RewardFunction


def penalty_scale(timesteps: int, start_scale: float, ramp_steps: int) -> float:
    """The penalties' scale after `timesteps` steps: `start_scale` at 0, rising linearly to 1 at `ramp_steps`."""
    if not 0.0 <= start_scale <= 1.0:
        raise ValueError(f"start_scale must lie in [0, 1], got {start_scale}")
    if ramp_steps <= 0:
        raise ValueError(f"ramp_steps must be > 0, got {ramp_steps}")
    if timesteps < 0:
        raise ValueError(f"timesteps must be >= 0, got {timesteps}")
    return start_scale + (1.0 - start_scale) * min(timesteps / ramp_steps, 1.0)


class PenaltyCurriculum(BaseCallback):
    """Scales the penalty terms of `reward_function` by `penalty_scale(model steps, ...)` before every rollout."""

    def __init__(self, reward_function: RewardFunction, start_scale: float, ramp_steps: int) -> None:
        super().__init__()
        penalty_scale(0, start_scale, ramp_steps)  # validates the settings here, not at the first rollout
        self.reward_function = reward_function
        self.start_scale, self.ramp_steps = float(start_scale), int(ramp_steps)
        self.full_weights = dict(reward_function.weights)
        self.penalties = [name for name in self.full_weights if TERMS[name].kind == "penalty"]
        self.scale = 1.0

    def _on_rollout_start(self) -> None:
        self.scale = penalty_scale(self.model.num_timesteps, self.start_scale, self.ramp_steps)
        for name in self.penalties:
            self.reward_function.weights[name] = self.full_weights[name] * self.scale
        self.logger.record("train/penalty_scale", self.scale)

    def _on_step(self) -> bool:
        return True
