"""Claim statistics: rliable's estimators, the stratified bootstrap, verdicts, seeds needed, and the claims."""

import math

import numpy as np
import pandas as pd
import pytest

from pipeline.params import LEVEL_NAMES, validate_params
from pipeline.reporting.claims import all_verdicts, best_setup, combine, student_near_teacher, _Bootstrap
from pipeline.reporting.stats import (
    StatsError, compare_arms, iqm, probability_of_improvement, seeds_to_resolve, spread, stratified_bootstrap,
    iqm_difference, ratio_of_means, verdict, within_stratum_std,
)
from pipeline.seeds import seed_for


def arms(effect: float, seeds: int, rng: np.random.Generator, std: float = 1.0) -> tuple[dict, dict]:
    """Two arms of two strata each (stratum offsets 0 and 5), x shifted by `effect`."""
    x = {s: rng.normal(5.0 * s + effect, std, seeds) for s in (0, 1)}
    y = {s: rng.normal(5.0 * s, std, seeds) for s in (0, 1)}
    return x, y


def test_iqm_cuts_a_quarter_at_each_end():
    assert iqm([1, 2, 3, 4, 100, -100, 2.5, 3.5]) == pytest.approx(np.mean([2, 2.5, 3, 3.5]))
    assert iqm([1.0, 3.0]) == 2.0  # fewer than 4 scores: the mean
    assert iqm([0, 1, 2, 3, 1000]) == pytest.approx(2.0)  # floor(5 / 4) = 1 cut at each end


def test_probability_of_improvement_counts_pairs_and_ties():
    assert probability_of_improvement({0: np.array([2.0, 3.0])}, {0: np.array([0.0, 1.0])}) == 1.0
    assert probability_of_improvement({0: np.array([1.0])}, {0: np.array([1.0])}) == 0.5
    # per stratum, then averaged: stratum a gives 1, stratum b gives 0
    x, y = {"a": np.array([5.0]), "b": np.array([0.0])}, {"a": np.array([1.0]), "b": np.array([9.0])}
    assert probability_of_improvement(x, y) == 0.5


def test_spread_is_the_mean_within_stratum_std():
    assert spread({0: np.array([1.0, 3.0]), 1: np.array([10.0, 10.0])}) == pytest.approx(math.sqrt(2) / 2)
    assert math.isnan(spread({0: np.array([1.0])}))
    assert within_stratum_std({0: np.array([1.0, 3.0])}, {0: np.array([5.0, 7.0])}) == pytest.approx(math.sqrt(2))


def test_bootstrap_intervals_cover_a_known_effect():
    rng = np.random.default_rng(1)
    covered = 0
    for trial in range(20):
        x, y = arms(1.0, 10, rng)
        _, low, high = stratified_bootstrap(iqm_difference, x, y, seed=trial, resamples=400)
        covered += low <= 1.0 <= high
    assert covered >= 15  # a 95 % interval: 19 of 20 on average; percentile intervals of 20 runs run a bit narrow


def test_verdicts_on_constructed_cases():
    rng = np.random.default_rng(2)
    x, y = arms(3.0, 8, rng)
    assert compare_arms("m", "x", x, "y", y, "greater", seed=0, resamples=500).verdict == "holds"
    assert compare_arms("m", "x", x, "y", y, "less", seed=0, resamples=500).verdict == "contradicted"
    x, y = arms(0.0, 3, rng, std=2.0)
    unresolved = compare_arms("m", "x", x, "y", y, "greater", seed=0, resamples=500)
    assert unresolved.verdict == "not resolved" and unresolved.seeds_needed is not None
    assert unresolved.runs == (6, 6) and unresolved.strata == 2
    # "nearly as good": within a margin of 0.5 below, with x equal to y and little noise
    same = {0: np.full(20, 1.0) + rng.normal(0, 0.01, 20)}
    near = compare_arms("m", "x", same, "y", {0: np.full(20, 1.0)}, "greater", seed=0, resamples=500,
                        statistic="mean", threshold=-0.5)
    assert near.verdict == "holds" and near.difference[0] == pytest.approx(0.0, abs=0.01)


def test_spread_comparison_judges_consistency():
    steady = {0: np.array([10.0, 10.1, 9.9, 10.0, 10.05]), 1: np.array([20.0, 20.1, 19.9, 20.0, 19.95])}
    noisy = {0: np.array([0.0, 20.0, 5.0, 15.0, 10.0]), 1: np.array([10.0, 30.0, 15.0, 25.0, 20.0])}
    result = compare_arms("m", "steady", steady, "noisy", noisy, "less", seed=0, resamples=500, statistic="spread")
    assert result.verdict == "holds" and result.probability is None and result.difference[0] < 0


def test_verdict_rule_and_its_errors():
    assert verdict(0.1, 2.0) == "holds" and verdict(-2.0, -0.1) == "contradicted"
    assert verdict(-0.1, 0.1) == "not resolved" and verdict(-2.0, -0.1, "less") == "holds"
    assert verdict(-0.04, 0.0, "greater", threshold=-0.05) == "holds"
    assert verdict(math.nan, math.nan) == "not resolved"
    with pytest.raises(StatsError, match="direction must be one of"):
        verdict(0.0, 1.0, "bigger")
    with pytest.raises(StatsError, match="above high"):
        verdict(1.0, 0.0)


def test_bootstrap_is_deterministic_under_a_seed():
    x, y = arms(0.5, 5, np.random.default_rng(3))
    first = compare_arms("m", "x", x, "y", y, "greater", seed=7, resamples=300)
    assert compare_arms("m", "x", x, "y", y, "greater", seed=7, resamples=300) == first
    assert compare_arms("m", "x", x, "y", y, "greater", seed=8, resamples=300).difference != first.difference
    params = validate_params({"ablate": {"bootstrap_seed": 5}})
    assert [seed_for(params, "report.bootstrap", i) for i in range(3)] == [5, 15, 25]


def test_seeds_to_resolve_formula():
    # n_arm = 2 (1.96 + 0.84)^2 s^2 / d^2 = 15.7 runs per arm for d = s = 1: 8 seeds in each of 2 cells
    assert seeds_to_resolve(1.0, 1.0, strata=2) == 8
    assert seeds_to_resolve(-1.0, 1.0, strata=2) == 8  # either direction
    assert seeds_to_resolve(1.0, 0.1, strata=2) == 2  # at least two, for a spread to exist
    assert seeds_to_resolve(0.0, 1.0, 2) is None and seeds_to_resolve(1.0, math.nan, 2) is None
    with pytest.raises(StatsError, match="strata must be positive"):
        seeds_to_resolve(1.0, 1.0, 0)


def test_bad_input_is_named():
    good = {0: np.array([1.0, 2.0])}
    with pytest.raises(StatsError, match="x: expected a non-empty mapping"):
        compare_arms("m", "x", {}, "y", good, "greater", seed=0)
    with pytest.raises(StatsError, match=r"y, stratum 0: non-finite scores \[nan\]"):
        compare_arms("m", "x", good, "y", {0: np.array([1.0, np.nan])}, "greater", seed=0)
    with pytest.raises(StatsError, match=r"x, stratum 1: no scores"):
        compare_arms("m", "x", {1: []}, "y", good, "greater", seed=0)
    with pytest.raises(StatsError, match="statistic must be one of"):
        compare_arms("m", "x", good, "y", good, "greater", seed=0, statistic="median")
    with pytest.raises(StatsError, match="share no stratum"):
        probability_of_improvement({"a": np.array([1.0])}, {"b": np.array([1.0])})
    with pytest.raises(StatsError, match="resamples must be positive"):
        stratified_bootstrap(iqm_difference, good, good, seed=0, resamples=0)


def runs_frame(adaptive_peak: float, fixed_peak: float, seeds: int = 5, perturbed_effect: float = 0.4) -> pd.DataFrame:
    """Runs of a 2 x 2 grid; entropy adds 0.4 to every unperturbed success and `perturbed_effect` to the
    success under pushes and on low friction."""
    rng = np.random.default_rng(4)
    rows = []
    for schedule, peak in (("adaptive", adaptive_peak), ("fixed", fixed_peak)):
        for ent_coef in (0.0, 0.01):
            for seed in range(seeds):
                rows.append({"variant": f"{schedule}-ent{ent_coef}-seed{seed}", "schedule": schedule,
                             "ent_coef": ent_coef, "seed": seed, "peak_return": peak + rng.normal(0, 1),
                             "final_return": peak + rng.normal(0, 5 if schedule == "fixed" else 0.5),
                             "hardest_level_distance": 3.0 + (schedule == "adaptive") * 10 + rng.normal(0, 0.5),
                             "mean_success": 0.5 + 0.4 * (ent_coef > 0) + rng.normal(0, 0.02),
                             "hardest_level_success": 0.4 + 0.4 * (ent_coef > 0) + rng.normal(0, 0.02),
                             "value_l2_error": (0.1 if (schedule, ent_coef) == ("adaptive", 0.01)
                                                else 0.5 + rng.normal(0, 0.01)),
                             "pushes_success": 0.3 + perturbed_effect * (ent_coef > 0) + rng.normal(0, 0.02),
                             "low_friction_success": 0.2 + perturbed_effect * (ent_coef > 0) + rng.normal(0, 0.02),
                             "success_min_distance_m": 5.0})
    return pd.DataFrame(rows)


def perfect_evaluation(student_success: float) -> dict:
    def level(success):
        return {"episodes": 64, "success_rate": success, "fall_rate": 1 - success, "distance": 20.0}

    return {"teacher": {name: level(1.0) for name in LEVEL_NAMES},
            "student": {name: level(student_success) for name in LEVEL_NAMES}}


def episodes_of(evaluation: dict, student_distance: float = 20.0) -> pd.DataFrame:
    """Per-episode rows of `perfect_evaluation`: the falls first, distances around the level's mean."""
    rng = np.random.default_rng(2)
    rows = []
    for policy, levels in evaluation.items():
        for level, m in levels.items():
            falls = round(m["fall_rate"] * m["episodes"])
            mean = student_distance if policy == "student" else m["distance"]
            rows += [{"policy": policy, "level": level, "episode": i, "distance": mean + rng.normal(0, 1),
                      "fell": i < falls} for i in range(m["episodes"])]
    return pd.DataFrame(rows)


def test_claims_on_constructed_runs():
    params = validate_params({"ablate": {"bootstrap_resamples": 300}})
    first, second, third, fourth = all_verdicts(params, runs_frame(200.0, 100.0), perfect_evaluation(1.0),
                                                episodes_of(perfect_evaluation(1.0)))
    assert [c.verdict for c in first.comparisons] == ["holds"] * 3 and first.verdict == "holds"
    assert second.verdict == "holds" and third.verdict == "holds" and fourth.verdict == "holds"
    assert "adaptive, c2=0.01" in third.evidence
    contradicted = all_verdicts(params, runs_frame(100.0, 200.0), perfect_evaluation(0.5),
                                episodes_of(perfect_evaluation(0.5)))
    assert contradicted[0].comparisons[0].verdict == "contradicted" and contradicted[0].verdict == "contradicted"
    assert contradicted[3].verdict == "contradicted"  # 50 points below the teacher: beyond the 5-point margin
    assert best_setup(runs_frame(100.0, 200.0)) == ("fixed", 0.01)


def test_entropy_claim_compares_success_under_pushes_and_low_friction():
    params = validate_params({"ablate": {"bootstrap_resamples": 300, "perturbation": {"friction": 0.25}}})
    second = all_verdicts(params, runs_frame(200.0, 100.0), perfect_evaluation(1.0),
                          episodes_of(perfect_evaluation(1.0)))[1]
    metrics = [c.metric for c in second.comparisons]
    assert metrics == ["success averaged over the levels", "success on hills_rough",
                       "success under pushes (up to 1 m/s every 4 s)", "success on ground of friction 0.25"]
    assert [c.verdict for c in second.comparisons] == ["holds"] * 4 and second.verdict == "holds"
    assert all(c.strata == 2 and c.runs == (10, 10) for c in second.comparisons)  # stratified by schedule
    assert "the mean success over steep_slopes and hills_rough" in second.evidence
    # entropy that helps without perturbation but hurts under it: the perturbed comparisons decide the verdict
    hurt = all_verdicts(params, runs_frame(200.0, 100.0, perturbed_effect=-0.2), perfect_evaluation(1.0),
                        episodes_of(perfect_evaluation(1.0)))[1]
    assert [c.verdict for c in hurt.comparisons] == ["holds", "holds", "contradicted", "contradicted"]
    assert hurt.verdict == "contradicted"


@pytest.mark.parametrize("missing", ["column", "nan"])
def test_entropy_claim_on_summaries_without_perturbation_skips_those_comparisons(missing):
    runs = runs_frame(200.0, 100.0, perturbed_effect=-0.2)
    runs = (runs.drop(columns=["pushes_success", "low_friction_success"]) if missing == "column"
            else runs.assign(pushes_success=np.nan, low_friction_success=np.nan))
    second = all_verdicts(validate_params({"ablate": {"bootstrap_resamples": 100}}), runs, perfect_evaluation(1.0),
                          episodes_of(perfect_evaluation(1.0)))[1]
    assert [c.metric for c in second.comparisons] == ["success averaged over the levels", "success on hills_rough"]
    assert second.verdict == "holds"
    assert "no evaluation under perturbation" in second.evidence and "rerun the ablation" in second.evidence


def test_claims_without_value_errors_say_so():
    runs = runs_frame(200.0, 100.0).assign(value_l2_error=np.nan)
    third = all_verdicts(validate_params({"ablate": {"bootstrap_resamples": 100}}), runs, perfect_evaluation(1.0),
                         episodes_of(perfect_evaluation(1.0)))[2]
    assert third.verdict == "not resolved" and "rerun the ablation" in third.evidence


def test_student_claim_is_judged_over_episodes():
    bootstrap = _Bootstrap(validate_params({"ablate": {"bootstrap_resamples": 300}}))
    evaluation = perfect_evaluation(0.97)
    result = student_near_teacher(episodes_of(evaluation), evaluation, bootstrap)
    assert result.unit == "episodes per level" and result.comparisons[0].runs == (256, 256)
    assert result.comparisons[0].difference[0] == pytest.approx(62 / 64 - 1)  # 62 of 64 successes per level
    distance = result.comparisons[1]
    assert distance.statistic == "ratio" and distance.threshold == 0.9
    low, high = distance.difference[1:]
    assert low < 1.0 < high and high - low < 0.05  # 256 episodes of sd 1 m around 20 m
    assert "; gentle_slopes 1.00 [0.98, 1.02]" in result.evidence  # each level with its interval
    assert combine([]) == "not resolved"


def test_student_distance_claim_follows_the_ratio():
    bootstrap = _Bootstrap(validate_params({"ablate": {"bootstrap_resamples": 300}}))
    evaluation = perfect_evaluation(1.0)
    short = student_near_teacher(episodes_of(evaluation, student_distance=14.0), evaluation, bootstrap)
    assert short.comparisons[1].verdict == "contradicted" and short.verdict == "contradicted"  # 0.7 of the teacher
    near = student_near_teacher(episodes_of(evaluation, student_distance=18.0), evaluation, bootstrap)
    assert near.comparisons[1].verdict == "not resolved"  # 0.9 exactly: the interval straddles the margin
    assert near.comparisons[1].seeds_needed is None or near.comparisons[1].seeds_needed >= 2


def test_ratio_statistic_and_its_errors():
    x, y = {0: np.array([2.0, 4.0])}, {0: np.array([4.0, 4.0])}
    assert float(ratio_of_means(x, y)) == pytest.approx(0.75)
    assert np.isnan(ratio_of_means(x, {0: np.zeros(2)}))
    result = compare_arms("m", "x", {0: np.full(30, 19.0)}, "y", {0: np.full(30, 20.0)}, "greater", seed=0,
                          resamples=200, statistic="ratio", threshold=0.9)
    assert result.difference == pytest.approx((0.95, 0.95, 0.95)) and result.verdict == "holds"
