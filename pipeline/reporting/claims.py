"""Verdicts on the seed document's four claims, each from stratified-bootstrap intervals (`stats`).

Every claim is one or more comparisons (`stats.Comparison`); a claim **holds** when every comparison holds,
is **contradicted** when any is contradicted, and is otherwise **not resolved**. The ablation's comparisons
are over runs, stratified by the cell of the factor not compared (the entropy coefficient when schedules are
compared, the schedule when entropy coefficients are); the student's are over evaluation episodes,
stratified by level. Comparison i draws its resamples from stream `report.bootstrap`, index i.

1. adaptive vs fixed learning rate: higher peak return (IQM), smaller spread of the final return over seeds,
   and farther on the hardest level (IQM of the evaluation distance);
2. entropy c2 = 0.01 vs 0: higher success, averaged over levels and on the hardest level, where success
   needs no fall and `ablate.success_min_distance_m` of forward distance, and higher success under
   perturbation, averaged over `ablate.perturbation.levels`: under pushes harder and more frequent than in
   training, and on low-friction ground (`pipeline.evaluation.perturbation`; skipped, with a note to rerun
   the ablation, for summaries written before it was measured);
3. value-function L2 error lower in the best setup (the cell other than the baseline with the highest IQM
   of the peak return; chosen from these same runs, so the comparison favours it) than in the baseline
   (fixed rate, c2 = 0: plain PPO), measured under the stochastic policy against the GAE(lambda) targets the
   critic was trained on (`pipeline.teacher.value_error`);
4. the student nearly as good as the teacher, over the evaluation episodes of every level (the evaluate
   stage's `episodes.csv`): success per episode (no fall) at most the student bar's fall-rate gap below the
   teacher's, and distance per episode at least the bar's fraction of the teacher's (ratio of the means,
   non-inferiority margins both). The evidence gives each level's distance ratio with its interval.
"""

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pipeline.evaluation.comparison import compare_with_teacher, meets_bar
from pipeline.params import LEVEL_NAMES, Params
from pipeline.params.evaluate import PerturbationParams
from pipeline.params.student import STUDENT_BAR_DISTANCE_RATIO, STUDENT_BAR_FALL_RATE_GAP
from pipeline.reporting.stats import Comparison, compare_arms, iqm, ratio_of_means, stratified_bootstrap
from pipeline.seeds import seed_for

BASELINE = ("fixed", 0.0)
"""(schedule, c2) of the baseline of claim 3: plain PPO with a fixed rate and no entropy bonus."""


@dataclass(frozen=True)
class Verdict:
    claim: str
    verdict: str
    """`holds`, `contradicted` or `not resolved`."""
    evidence: str
    comparisons: tuple[Comparison, ...] = field(default=())
    unit: str = "seeds per cell"
    """What `Comparison.seeds_needed` counts for this claim."""


def combine(comparisons: list[Comparison]) -> str:
    """The claim's verdict from its comparisons' (module docstring)."""
    verdicts = [c.verdict for c in comparisons]
    if verdicts and all(v == "holds" for v in verdicts):
        return "holds"
    return "contradicted" if "contradicted" in verdicts else "not resolved"


class _Bootstrap:
    """Numbers the comparisons of one report, each with its own seed from stream `report.bootstrap`."""

    def __init__(self, params: Params) -> None:
        self.params, self.index = params, 0

    def _next_seed(self) -> int:
        seed = seed_for(self.params, "report.bootstrap", self.index)
        self.index += 1
        return seed

    def compare(self, *args, **kwargs) -> Comparison:
        return compare_arms(*args, seed=self._next_seed(), resamples=self.params.ablate.bootstrap_resamples,
                            **kwargs)

    def interval(self, statistic, x, y) -> tuple[float, float, float]:
        """`stats.stratified_bootstrap` of `statistic`, with the next seed of the stream."""
        return stratified_bootstrap(statistic, x, y, self._next_seed(), self.params.ablate.bootstrap_resamples)


def arm(runs: pd.DataFrame, column: str, stratum: str) -> dict[object, np.ndarray]:
    """Stratum value -> `column` of `runs` in it."""
    return {key: group[column].to_numpy(float) for key, group in runs.groupby(stratum, sort=True)}


def adaptive_beats_fixed(runs: pd.DataFrame, bootstrap: _Bootstrap) -> Verdict:
    """Seed claim 1: higher peak reward, more consistent convergence, especially on the hard levels."""
    claim = ("The adaptive learning rate reaches a higher peak reward and converges more consistently than a "
             "fixed one, especially on the hardest level")
    adaptive, fixed = runs[runs.schedule == "adaptive"], runs[runs.schedule == "fixed"]
    if adaptive.empty or fixed.empty:
        return Verdict(claim, "not resolved", "the ablation has no adaptive or no fixed runs")
    comparisons = [
        bootstrap.compare("peak training return", "adaptive", arm(adaptive, "peak_return", "ent_coef"),
                          "fixed", arm(fixed, "peak_return", "ent_coef"), "greater"),
        bootstrap.compare("spread over seeds of the final training return", "adaptive",
                          arm(adaptive, "final_return", "ent_coef"), "fixed", arm(fixed, "final_return", "ent_coef"),
                          "less", statistic="spread"),
        bootstrap.compare(f"distance on {LEVEL_NAMES[-1]} (m)", "adaptive",
                          arm(adaptive, "hardest_level_distance", "ent_coef"), "fixed",
                          arm(fixed, "hardest_level_distance", "ent_coef"), "greater"),
    ]
    cells = ", ".join(f"c2={key:g}: {len(group)} adaptive / {(fixed.ent_coef == key).sum()} fixed"
                      for key, group in adaptive.groupby("ent_coef"))
    return Verdict(claim, combine(comparisons), f"Runs per cell ({cells}).", tuple(comparisons))


PERTURBED_COLUMNS = ("pushes_success", "low_friction_success")
"""Columns of the runs with the success under each perturbation, mean over `ablate.perturbation.levels`."""


def perturbed_metrics(perturbation: PerturbationParams) -> dict[str, str]:
    """Column of `PERTURBED_COLUMNS` -> the name of its comparison in claim 2, with the perturbation's values."""
    return {"pushes_success": f"success under pushes (up to {perturbation.push_velocity:g} m/s every "
                              f"{perturbation.push_interval_s:g} s)",
            "low_friction_success": f"success on ground of friction {perturbation.friction:g}"}


def entropy_gives_robust_gaits(runs: pd.DataFrame, bootstrap: _Bootstrap, min_distance_m: float,
                               perturbation: PerturbationParams) -> Verdict:
    """Seed claim 2: c2 = 0.01 finds more robust gaits than c2 = 0 (success = no fall and a distance), also
    under pushes and on low friction (`perturbation`: the settings the runs were evaluated with)."""
    claim = (f"Entropy regularization (c2 = 0.01 against 0) gives more robust gaits (success: no fall and at "
             f"least {min_distance_m:g} m forward)")
    with_entropy, without = runs[runs.ent_coef > 0], runs[runs.ent_coef == 0]
    if with_entropy.empty or without.empty:
        return Verdict(claim, "not resolved", "the ablation lacks runs with or without entropy")
    compared = {"mean_success": "success averaged over the levels",
                "hardest_level_success": f"success on {LEVEL_NAMES[-1]}"}
    perturbed = all(column in runs and runs[column].notna().all() for column in PERTURBED_COLUMNS)
    if perturbed:
        compared.update(perturbed_metrics(perturbation))
    comparisons = [bootstrap.compare(metric, "c2>0", arm(with_entropy, column, "schedule"),
                                     "c2=0", arm(without, column, "schedule"), "greater")
                   for column, metric in compared.items()]
    if runs.success_min_distance_m.isna().any():
        evidence = ("These summaries were written before success needed a distance: here success is only no fall, "
                    "and a robot that stands still succeeds (rerun the ablation).")
    else:
        evidence = f"Success needs no fall and at least {min_distance_m:g} m forward in the episode."
    levels = " and ".join(perturbation.levels)
    if perturbed:
        evidence += (f" Under perturbation: the mean success over {levels}, with pushes of up to "
                     f"{perturbation.push_velocity:g} m/s every {perturbation.push_interval_s:g} s, and on ground of "
                     f"friction {perturbation.friction:g}; mass and motor strength randomized as in training.")
    else:
        evidence += (" These summaries carry no evaluation under perturbation (written by an older `quadrl "
                     "ablate`): the comparisons under pushes and low friction are skipped (rerun the ablation).")
    return Verdict(claim, combine(comparisons), evidence, tuple(comparisons))


def best_setup(runs: pd.DataFrame) -> tuple[str, float] | None:
    """The (schedule, c2) cell other than `BASELINE` with the highest IQM of the peak return."""
    cells = {key: iqm(group.peak_return) for key, group in runs.groupby(["schedule", "ent_coef"], sort=True)
             if (key[0], float(key[1])) != BASELINE}
    return max(cells, key=cells.get) if cells else None


def value_error_lower_in_best_setup(runs: pd.DataFrame, bootstrap: _Bootstrap) -> Verdict:
    """Seed claim 3: the best setup's critic has a lower L2 error than the baseline's."""
    claim = "The value function's L2 error is lower in the best setup than in the baseline (fixed rate, c2 = 0)"
    if "value_l2_error" not in runs or runs.value_l2_error.isna().any():
        return Verdict(claim, "not resolved", "the ablation's summaries carry no value error (written by an older "
                       "`quadrl ablate`; rerun the ablation)")
    best = best_setup(runs)
    baseline = runs[(runs.schedule == BASELINE[0]) & (runs.ent_coef == BASELINE[1])]
    if best is None or baseline.empty:
        return Verdict(claim, "not resolved", "the ablation lacks the baseline cell or any other cell")
    chosen = runs[(runs.schedule == best[0]) & (runs.ent_coef == best[1])]
    name = f"{best[0]}, c2={best[1]:g}"
    comparison = bootstrap.compare("critic L2 error against its GAE(lambda) targets, stochastic policy",
                                   name, {"cell": chosen.value_l2_error.to_numpy(float)}, "baseline",
                                   {"cell": baseline.value_l2_error.to_numpy(float)}, "less")
    evidence = (f"Best setup by the IQM of the peak return: {name} (picked from these runs, which favours it). "
                f"Error in the critic's scaled-reward units, mean over the levels' evaluation episodes.")
    return Verdict(claim, comparison.verdict, evidence, (comparison,))


def episode_arm(episodes: pd.DataFrame, policy: str, column: str) -> dict[str, np.ndarray]:
    """Level -> `column` of `policy`'s evaluation episodes there, in curriculum order."""
    rows = episodes[episodes.policy == policy]
    return {level: rows.loc[rows.level == level, column].to_numpy(float) for level in LEVEL_NAMES}


def student_near_teacher(episodes: pd.DataFrame, evaluation: dict, bootstrap: _Bootstrap) -> Verdict:
    """Seed claim 4: the proprioceptive student performs nearly as well as the teacher."""
    claim = (f"The student performs nearly as well as the teacher (success per episode at most "
             f"{STUDENT_BAR_FALL_RATE_GAP * 100:.0f} points below the teacher's and distance at least "
             f"{STUDENT_BAR_DISTANCE_RATIO:.2f} of it, over the levels)")
    success = {policy: {level: 1.0 - falls for level, falls in episode_arm(episodes, policy, "fell").items()}
               for policy in ("student", "teacher")}
    distance = {policy: episode_arm(episodes, policy, "distance") for policy in ("student", "teacher")}
    comparisons = [
        bootstrap.compare("success per evaluation episode (no fall)", "student", success["student"], "teacher",
                          success["teacher"], "greater", statistic="mean", threshold=-STUDENT_BAR_FALL_RATE_GAP),
        bootstrap.compare("distance per evaluation episode (m)", "student", distance["student"], "teacher",
                          distance["teacher"], "greater", statistic="ratio", threshold=STUDENT_BAR_DISTANCE_RATIO),
    ]
    rows = compare_with_teacher(evaluation["student"], evaluation["teacher"])
    per_level = []
    for level in LEVEL_NAMES:
        ratio, low, high = bootstrap.interval(ratio_of_means, {level: distance["student"][level]},
                                              {level: distance["teacher"][level]})
        per_level.append(f"{level} {ratio:.2f} [{low:.2f}, {high:.2f}]"
                         f"{'' if meets_bar(rows[level]) else ' (misses the bar)'}")
    evidence = (f"Episodes resampled inside each level (margins {-STUDENT_BAR_FALL_RATE_GAP:+.2f} of success and a "
                f"distance ratio of {STUDENT_BAR_DISTANCE_RATIO:.2f}). Distance ratio per level, student over "
                f"teacher [95 %], and the student bar (ratio and fall gap, means): " + "; ".join(per_level) + ".")
    return Verdict(claim, combine(comparisons), evidence, tuple(comparisons), unit="episodes per level")


CLAIM_NAMES = ("adaptive_lr", "entropy", "value_error", "student_near_teacher")
"""Short names of the four claims, in `all_verdicts`' order (the keys of `reports/headline.json`'s claims)."""


def all_verdicts(params: Params, runs: pd.DataFrame, evaluation: dict, episodes: pd.DataFrame) -> list[Verdict]:
    """The four claims, in the seed document's order, with one bootstrap stream numbering their comparisons
    (`runs`: the ablation's, `evaluation` and `episodes`: the evaluate stage's metrics and episodes table)."""
    bootstrap = _Bootstrap(params)
    return [
        adaptive_beats_fixed(runs, bootstrap),
        entropy_gives_robust_gaits(runs, bootstrap, params.ablate.success_min_distance_m, params.ablate.perturbation),
        value_error_lower_in_best_setup(runs, bootstrap),
        student_near_teacher(episodes, evaluation, bootstrap),
    ]
