"""Which fine-tuned student to keep: candidates scored against the teacher on the training terrains.

PPO fine-tuning does not improve monotonically: the curriculum moves robots between levels and the policy
can get worse for a while. So the actor is scored every `student.finetune.select_every` steps (and before
and after fine-tuning) on the training terrains, never on the evaluation terrains, and the best is kept.
"""

from collections.abc import Callable, Mapping

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

from pipeline.evaluation.comparison import bar_margins, compare_with_teacher
from pipeline.evaluation.episodes import run_episodes, summarize
from pipeline.params import LEVEL_NAMES
from pipeline.params.env import EnvParams
from pipeline.student.finetune import copy_policy_into_head
from pipeline.student.network import StudentNetwork
from pipeline.student.train import StudentDriver
from pipeline.terrain.store import TerrainSet

def evaluate_student_levels(
    network: StudentNetwork, env_params: EnvParams, terrains: TerrainSet, episodes: int, seed: int,
) -> dict[str, dict]:
    """`summarize(run_episodes(...))` of the student (reading what `network.spec` says) on every level, each
    level with a fresh history."""
    results = {}
    for index, level in enumerate(LEVEL_NAMES):
        policy = StudentDriver(network).policy()
        results[level] = summarize(run_episodes(policy, env_params, terrains, level, episodes, seed + index))
    return results


def candidate_score(margins: Mapping[str, float]) -> tuple[float, float]:
    """(worst level's margin, mean margin): compared in that order, so the candidate whose weakest level
    is strongest wins, and among equals the one that clears the bar by more on average."""
    values = list(margins.values())
    return float(min(values)), float(np.mean(values))


class CandidateSelector(BaseCallback):
    """Scores the actor every `every` steps (0: only when asked) and remembers the best head.

    `evaluate(network)` gives the per-level summaries of a student whose head holds the candidate; the
    selector writes each candidate into `network` (whose encoder fine-tuning never changes) and, with
    `restore_best`, puts the best one back.
    """

    def __init__(self, network: StudentNetwork, evaluate: Callable[[StudentNetwork], dict[str, dict]],
                 teacher_reference: Mapping[str, dict], every: int, *, min_distance_ratio: float,
                 max_fall_rate_gap: float) -> None:
        super().__init__()
        self.network, self.evaluate, self.reference, self.every = network, evaluate, teacher_reference, every
        self.bar = (min_distance_ratio, max_fall_rate_gap)
        self.rows: list[dict] = []
        """One row per candidate: fine-tuning steps, score (worst margin), mean margin, and per level the
        distance ratio and fall-rate gap."""
        self.best: tuple[tuple[float, float], int, dict] | None = None
        self._next = every

    def consider(self, timesteps: int) -> None:
        """Score the head `network` holds now, as the candidate after `timesteps` fine-tuning steps."""
        comparison = compare_with_teacher(self.evaluate(self.network), self.reference)
        score = candidate_score(bar_margins(comparison, *self.bar))
        row = {"timesteps": int(timesteps), "score": round(score[0], 4), "mean_margin": round(score[1], 4)}
        for level, terms in comparison.items():
            for name, value in terms.items():
                row[f"{level}_{name}"] = None if value is None else round(value, 4)
        self.rows.append(row)
        print(f"student: candidate at {timesteps:>9} fine-tuning steps | worst margin to the bar {score[0]:+.3f}, "
              f"mean {score[1]:+.3f}", flush=True)
        if self.best is None or score > self.best[0]:
            state = {key: value.clone() for key, value in self.network.head.state_dict().items()}
            self.best = (score, int(timesteps), state)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:  # the policy has now been trained on every step collected so far
        if self.every and self.model.num_timesteps >= self._next:
            self._next += self.every
            copy_policy_into_head(self.model.policy, self.network)
            self.consider(self.model.num_timesteps)

    def restore_best(self) -> int:
        """Put the best head into `network`; return the fine-tuning steps it had."""
        if self.best is None:
            raise RuntimeError("no candidate was scored")
        with torch.no_grad():
            self.network.head.load_state_dict(self.best[2])
        return self.best[1]
