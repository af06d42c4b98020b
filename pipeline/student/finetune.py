"""Reinforcement-learning fine-tuning of the student: PPO on its action head, judged by the teacher's critic.

Imitation leaves the student copying actions the teacher chose with terrain it cannot see. Fine-tuning lets
the student's own returns decide instead (an asymmetric actor-critic): the actor is the student's MLP head on
its frozen history encoder's latent, the critic is the teacher's (it reads the privileged observation and
starts from the teacher's trained weights, with rewards scaled as the teacher's critic learned them).
"""

import time
from collections.abc import Callable

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from torch import nn

from pipeline.teacher.guard import attach_update_guard
from pipeline.teacher.policy import TeacherPolicy
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams, RewardParams
from pipeline.params.student import FinetuneParams
from pipeline.params.teacher import PPOParams
from pipeline.student.history import HistoryBuffer
from pipeline.student.network import StudentNetwork
from pipeline.student.progress import progress_text


class StudentViewEnv(VecEnvWrapper):
    """Observations [student latent | teacher-normalized full observation].

    The first `actor_dim` columns are what the student's head reads; the rest is what the teacher's critic
    reads. The student's input is what `network.spec` says; each robot's history restarts with its episode, as
    `StudentDriver` does it.
    """

    def __init__(self, venv: VecEnv, network: StudentNetwork, teacher: TeacherPolicy) -> None:
        self.network, self.spec, self.teacher = network.eval(), network.spec, teacher
        self.actor_dim = next(m for m in network.head if isinstance(m, nn.Linear)).in_features
        self.buffer = HistoryBuffer(venv.num_envs, self.spec.history_steps, self.spec.input_dim)
        size = self.actor_dim + venv.observation_space.shape[0]
        space = gymnasium.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        super().__init__(venv, observation_space=space)

    def _view(self, windows: np.ndarray, obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            actor = self.network.head_input(torch.as_tensor(windows)).numpy()
        critic = self.teacher.normalize(np.asarray(obs, np.float32))
        return np.concatenate([actor, critic], axis=1).astype(np.float32)

    def _student_input(self, obs: np.ndarray) -> np.ndarray:
        return self.spec.select_observation(obs)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.buffer.reset(np.arange(self.num_envs))
        return self._view(self.buffer.push(self._student_input(obs)), obs)

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        ended = np.flatnonzero(done)
        if ended.size:  # the critic bootstraps truncated episodes from their last observation, in this view
            terminal = np.stack([infos[i]["terminal_observation"] for i in ended])
            windows = np.concatenate([self.buffer.buffer[ended, 1:], self._student_input(terminal)[:, None]], axis=1)
            for k, view in enumerate(self._view(windows, terminal)):
                infos[ended[k]]["terminal_observation"] = view
        self.buffer.reset(ended)
        view = self._view(self.buffer.push(self._student_input(obs)), obs)
        return view, self.teacher.scale_reward(reward).astype(np.float32), done, infos


def _mlp_trunk(sizes: list[int], activation: type[nn.Module]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:], strict=True):
        layers += [nn.Linear(a, b), activation()]
    return nn.Sequential(*layers)


class SplitExtractor(nn.Module):
    """SB3's mlp_extractor contract: the actor trunk reads the first `actor_dim` columns, the critic the rest."""

    def __init__(self, actor_dim: int, actor_hidden: list[int], critic_dim: int, critic_hidden: list[int],
                 critic_activation: type[nn.Module]) -> None:
        super().__init__()
        self.actor_dim = actor_dim
        self.policy_net = _mlp_trunk([actor_dim, *actor_hidden], nn.ELU)
        self.value_net = _mlp_trunk([critic_dim, *critic_hidden], critic_activation)
        self.latent_dim_pi = actor_hidden[-1] if actor_hidden else actor_dim
        self.latent_dim_vf = critic_hidden[-1] if critic_hidden else critic_dim

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return self.policy_net(features[:, :self.actor_dim])

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.value_net(features[:, self.actor_dim:])


class StudentActorCriticPolicy(ActorCriticPolicy):
    """An ActorCriticPolicy whose extractor is a `SplitExtractor` (built from `split` keyword arguments)."""

    def __init__(self, *args, split: dict, **kwargs) -> None:
        self.split = split
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = SplitExtractor(**self.split)


def head_layers(network: StudentNetwork) -> tuple[list[nn.Linear], nn.Linear]:
    """The student head's hidden linear layers and its output layer."""
    linears = [module for module in network.head if isinstance(module, nn.Linear)]
    return linears[:-1], linears[-1]


def copy_head_into_policy(network: StudentNetwork, teacher: TeacherPolicy, policy: ActorCriticPolicy) -> None:
    """Start the actor from the student's head and the critic from the teacher's critic."""
    hidden, output = head_layers(network)
    policy_linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    for source, target in zip(hidden, policy_linears, strict=True):
        target.load_state_dict(source.state_dict())
    policy.action_net.load_state_dict(output.state_dict())
    teacher_policy = teacher.model.policy
    policy.mlp_extractor.value_net.load_state_dict(teacher_policy.mlp_extractor.value_net.state_dict())
    policy.value_net.load_state_dict(teacher_policy.value_net.state_dict())


def copy_policy_into_head(policy: ActorCriticPolicy, network: StudentNetwork) -> None:
    """Write the fine-tuned actor back into the student's head (the encoder stays as it was)."""
    hidden, output = head_layers(network)
    policy_linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    for source, target in zip(policy_linears, hidden, strict=True):
        target.load_state_dict(source.state_dict())
    output.load_state_dict(policy.action_net.state_dict())


def _set_actor_trainable(policy: ActorCriticPolicy, trainable: bool) -> None:
    for parameter in [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters(), policy.log_std]:
        parameter.requires_grad_(trainable)


def make_finetune_ppo(env: StudentViewEnv, network: StudentNetwork, teacher: TeacherPolicy,
                      settings: FinetuneParams, ppo: PPOParams, seed: int) -> PPO:
    """SB3 PPO whose actor is the student's head and whose critic is the teacher's, both copied in; `ppo`
    gives the teacher's discount, GAE, clipping, rollout and minibatch settings."""
    rollout = env.num_envs * ppo.n_steps
    teacher_critic = teacher.model.policy.mlp_extractor.value_net  # its layout is the saved teacher's
    split = {
        "actor_dim": env.actor_dim, "actor_hidden": [layer.out_features for layer in head_layers(network)[0]],
        "critic_dim": env.observation_space.shape[0] - env.actor_dim,
        "critic_hidden": [layer.out_features for layer in teacher_critic if isinstance(layer, nn.Linear)],
        "critic_activation": type(teacher_critic[1]),
    }
    model = PPO(
        StudentActorCriticPolicy, env, learning_rate=settings.learning_rate, n_steps=ppo.n_steps,
        batch_size=max(1, rollout // ppo.num_minibatches), n_epochs=ppo.n_epochs, gamma=ppo.gamma,
        gae_lambda=ppo.gae_lambda, clip_range=ppo.clip_range, ent_coef=settings.ent_coef, vf_coef=ppo.vf_coef,
        max_grad_norm=ppo.max_grad_norm,
        policy_kwargs={"split": split, "ortho_init": False, "log_std_init": settings.log_std},
        seed=seed, device="cpu",
    )
    copy_head_into_policy(network, teacher, model.policy)
    attach_update_guard(model.policy, model.policy.optimizer, "the student's PPO fine-tuning")
    return model


def finetune(model: PPO, settings: FinetuneParams, progress: BaseCallback | None = None) -> None:
    """Train the critic alone for `critic_warmup_timesteps` (the student acts, the actor is frozen), then both."""
    warmup = min(settings.critic_warmup_timesteps, settings.timesteps)
    if warmup:
        _set_actor_trainable(model.policy, False)
        model.learn(warmup, callback=progress)
        _set_actor_trainable(model.policy, True)
    if settings.timesteps > warmup:
        if settings.schedule == "linear":
            model.lr_schedule = linear_decay_after_warmup(settings.learning_rate)
        model.learn(settings.timesteps - warmup, callback=progress, reset_num_timesteps=False)


def linear_decay_after_warmup(rate: float) -> Callable[[float], float]:
    """`rate` x (1 - steps / timesteps) as an SB3 schedule of `progress_remaining`, for the phase after the
    warm-up: SB3 adds the warm-up's steps to that phase's total, so its progress counts from the start of the
    fine-tuning. The last rollout may overshoot the total; the rate is 0 there."""
    return lambda progress_remaining: rate * max(progress_remaining, 0.0)


def finetune_env_params(env_params: EnvParams, num_envs: int | None = None,
                        reward_weights: dict[str, float] | None = None) -> EnvParams:
    """The fine-tuning environment: `env`, with robots starting uniformly on every level (adaptive curriculum),
    `num_envs` robots if given (`student.finetune.num_envs`), and `reward_weights` laid over
    `env.reward.weights` (`student.finetune.reward_weights`)."""
    curriculum = env_params.curriculum.model_copy(update={"mode": "adaptive", "initial_level": LEVEL_NAMES[-1]})
    robots = env_params.num_envs if num_envs is None else num_envs
    reward = env_params.reward
    if reward_weights:
        reward = RewardParams.model_validate(
            {**reward.model_dump(), "weights": {**reward.weights, **reward_weights}})
    return env_params.model_copy(update={"curriculum": curriculum, "num_envs": robots, "reward": reward})


class FinetuneMonitor(BaseCallback):
    """One log row (and, every `print_every`-th, a progress line) per PPO iteration of the fine-tuning."""

    def __init__(self, env: VecEnv, total_timesteps: int, print_every: int = 50) -> None:
        super().__init__()
        self.env, self.total_timesteps, self.print_every = env, total_timesteps, print_every
        self.rows: list[dict] = []
        self._episodes: list[dict] = []
        self.start = time.perf_counter()

    def _on_step(self) -> bool:
        self._episodes += [info["episode"] for info in self.locals["infos"] if "episode" in info]
        return True

    def _on_rollout_end(self) -> None:
        ended, self._episodes = self._episodes, []
        levels = self.env.get_attr("level_distribution", [0])[0]
        row = {
            "iteration": len(self.rows) + 1, "timesteps": int(self.model.num_timesteps),
            "episodes": len(ended),
            "fall_rate": float(np.mean([e["fell"] for e in ended])) if ended else float("nan"),
            "distance": float(np.mean([e["distance"] for e in ended])) if ended else float("nan"),
            **{f"share_{name}": float(share) for name, share in zip(LEVEL_NAMES, levels, strict=True)},
            "value_loss": float(self.model.logger.name_to_value.get("train/value_loss", float("nan"))),
            "wall_time": round(time.perf_counter() - self.start, 2),
        }
        self.rows.append(row)
        if row["iteration"] % self.print_every == 0:
            recent = [r for r in self.rows[-self.print_every:] if r["episodes"]]
            falls = np.average([r["fall_rate"] for r in recent], weights=[r["episodes"] for r in recent]) if recent else np.nan
            shares = " ".join(f"{name} {row[f'share_{name}']:.2f}" for name in LEVEL_NAMES)
            done, total = row["timesteps"], self.total_timesteps
            print(f"student: finetune {done:>9}/{total} steps ({done / total:4.0%}) | falls per episode {falls:.2f} | "
                  f"robots on {shares} | {progress_text(done, total, row['wall_time'], 'fine-tuning')}", flush=True)
