"""Statistics of the claims: rliable's estimators (Agarwal et al., NeurIPS 2021) with a stratified bootstrap,
the verdict rule, a seeds-needed estimate, and the Wilson interval of rates measured over few episodes.

An *arm* of a comparison is a mapping stratum -> the scores of its runs in that stratum (a stratum is a cell
of the other factors: the entropy coefficient when schedules are compared, a level when episodes are). The
bootstrap resamples runs with replacement inside every stratum of both arms independently, so every
resample keeps each stratum's run count (rliable's `StratifiedBootstrap`). Intervals are the percentile
intervals of the resampled statistic.

Estimators:
- interquartile mean (IQM): the mean of the middle half of the pooled scores (`scipy.stats.trim_mean` with
  0.25: `floor(n / 4)` scores cut at each end; with fewer than 4 scores it is the plain mean);
- IQM difference: IQM(x) - IQM(y);
- probability of improvement P(X > Y): inside each stratum present in both arms, the fraction of pairs (one
  run of x, one of y) where x's score is higher, ties counting one half (the Mann-Whitney U over the pair
  count); then the mean over strata;
- spread: the mean over strata of the standard deviation over runs inside a stratum (a stratum needs two
  runs); "converges more consistently" is a smaller spread;
- ratio of means: mean(x) / mean(y) of the pooled scores, for "x reaches at least a fraction of y" (the
  student's distance against the teacher's); its "difference" is the ratio, judged against the fraction.

Verdict of a claim "x is greater (less) than y [by more than -margin]": **holds** when the whole 95 % interval
of the difference lies on the claimed side of the threshold (0, or -margin for a "nearly as good" claim),
**contradicted** when it lies wholly on the other side, otherwise **not resolved**.

With few runs a stratum the bootstrap has few distinct resamples (3 for 2 runs) and its percentile interval is
too narrow; `FEW_RUNS` is the count below which the report says so beside the interval.

Seeds needed (`seeds_to_resolve`): the normal-approximation sample size of a two-sided test at level 0.05 with
power 0.8 for the observed difference d and the within-stratum standard deviation s of the runs (pooled over
both arms): n_arm = 2 (z_0.975 + z_0.8)^2 s^2 / d^2 runs per arm, i.e. ceil(n_arm / strata) seeds per
stratum (cell). It treats the IQM difference like a difference of means, so read it as the order of magnitude.
"""

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from pipeline.errors import PipelineError

Arm = Mapping[object, np.ndarray]
"""Stratum -> the scores of one arm's runs in it."""
Z_95 = 1.959963984540054
"""Two-sided 95 % normal quantile."""
Z_POWER_80 = 0.8416212335729143
"""One-sided 80 % normal quantile (power 0.8)."""
FEW_RUNS = 5
"""Below this many runs in a stratum the report marks the interval as too narrow to trust."""
VERDICTS = ("holds", "contradicted", "not resolved")
DIRECTIONS = ("greater", "less")


class StatsError(PipelineError, ValueError):
    """Bad input to a statistic: empty arms, non-finite scores, an unknown direction."""


def _scores(values, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float).ravel()
    if array.size == 0:
        raise StatsError(f"{what}: no scores")
    if not np.all(np.isfinite(array)):
        raise StatsError(f"{what}: non-finite scores {array[~np.isfinite(array)].tolist()}")
    return array


def check_arm(arm: Arm, name: str = "arm") -> dict[object, np.ndarray]:
    """`arm` as stratum -> finite 1-D float array; raises `StatsError` on an empty arm or stratum."""
    if not isinstance(arm, Mapping) or not arm:
        raise StatsError(f"{name}: expected a non-empty mapping stratum -> scores, got {arm!r}")
    return {stratum: _scores(values, f"{name}, stratum {stratum!r}") for stratum, values in arm.items()}


def _iqm(array: np.ndarray) -> np.ndarray:
    """IQM along the last axis (one value per bootstrap resample when `array` is (resamples, n))."""
    array = np.sort(array, axis=-1)
    cut = int(0.25 * array.shape[-1])
    return array[..., cut: array.shape[-1] - cut].mean(axis=-1)


def iqm(values) -> float:
    """Interquartile mean: the mean after cutting floor(n / 4) scores at each end."""
    return float(_iqm(_scores(values, "iqm")))


def pooled(arm: Arm) -> np.ndarray:
    """Every stratum's scores side by side (along the last axis)."""
    return np.concatenate(list(arm.values()), axis=-1)


# The statistics below take arms whose strata hold 1-D arrays (the data) or (resamples, n) arrays (every
# bootstrap resample at once) and work along the last axis.

def iqm_difference(x: Arm, y: Arm):
    """IQM of x's pooled scores minus IQM of y's."""
    return _iqm(pooled(x)) - _iqm(pooled(y))


def mean_difference(x: Arm, y: Arm):
    """Mean of x's pooled scores minus y's (for 0/1 scores such as per-episode success, where the IQM of a
    rate above 75 % is 1)."""
    return pooled(x).mean(axis=-1) - pooled(y).mean(axis=-1)


def ratio_of_means(x: Arm, y: Arm):
    """Mean of x's pooled scores over y's (NaN where y's mean is 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(pooled(y).mean(axis=-1) != 0, pooled(x).mean(axis=-1) / pooled(y).mean(axis=-1), np.nan)


def _pair_probability(a: np.ndarray, b: np.ndarray):
    a, b = a[..., :, None], b[..., None, :]
    return (a > b).mean(axis=(-2, -1)) + 0.5 * (a == b).mean(axis=(-2, -1))


def probability_of_improvement(x: Arm, y: Arm):
    """P(X > Y) + P(X = Y) / 2 per shared stratum, averaged over the shared strata."""
    shared = [stratum for stratum in x if stratum in y]
    if not shared:
        raise StatsError(f"probability of improvement: the arms share no stratum ({list(x)} vs {list(y)})")
    return np.mean([_pair_probability(np.asarray(x[s], float), np.asarray(y[s], float)) for s in shared], axis=0)


def spread(arm: Arm):
    """Mean over strata of the standard deviation (ddof 1) of the runs in each; NaN if no stratum has 2 runs."""
    stds = [np.std(values, axis=-1, ddof=1) for values in arm.values() if np.shape(values)[-1] > 1]
    return np.mean(stds, axis=0) if stds else math.nan


def spread_difference(x: Arm, y: Arm):
    return spread(x) - spread(y)


def within_stratum_std(*arms: Arm) -> float:
    """Standard deviation of the runs around their stratum's mean, pooled over every stratum of `arms`."""
    residuals, dof = 0.0, 0
    for arm in arms:
        for values in arm.values():
            values = np.asarray(values, float)
            residuals += float(((values - values.mean()) ** 2).sum())
            dof += len(values) - 1
    return math.sqrt(residuals / dof) if dof > 0 else math.nan


def _resample(arm: dict[object, np.ndarray], resamples: int, rng: np.random.Generator) -> dict[object, np.ndarray]:
    """Every resample at once: stratum -> (resamples, n) scores drawn with replacement from its n runs."""
    return {stratum: values[rng.integers(0, len(values), (resamples, len(values)))] for stratum, values in arm.items()}


def stratified_bootstrap(
    statistic: Callable[[Arm, Arm], float], x: Arm, y: Arm, seed: int, resamples: int = 2000,
    confidence: float = 0.95,
) -> tuple[float, float, float]:
    """(point estimate, low, high): `statistic(x, y)` and its percentile interval over `resamples` stratified
    bootstrap resamples, drawn from `numpy.random.default_rng(seed)` (the same seed gives the same interval).
    `statistic` works along the last axis (it gets every resample at once). Resamples whose statistic is NaN
    (a spread with one run left in every stratum) are left out."""
    if resamples < 1:
        raise StatsError(f"resamples must be positive, got {resamples}")
    if not 0.0 < confidence < 1.0:
        raise StatsError(f"confidence must lie in (0, 1), got {confidence}")
    x, y = check_arm(x, "x"), check_arm(y, "y")
    point = float(statistic(x, y))
    rng = np.random.default_rng(seed)
    samples = np.broadcast_to(np.asarray(statistic(_resample(x, resamples, rng), _resample(y, resamples, rng)),
                                         float), (resamples,))
    samples = samples[np.isfinite(samples)]
    if samples.size == 0:
        return point, math.nan, math.nan
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(samples, [alpha, 1.0 - alpha])
    return point, float(low), float(high)


def verdict(low: float, high: float, direction: str = "greater", threshold: float = 0.0) -> str:
    """`holds` when [low, high] lies wholly on the claimed side of `threshold` ("greater": above it), `contradicted`
    when wholly on the other side, `not resolved` otherwise (also for a NaN interval)."""
    if direction not in DIRECTIONS:
        raise StatsError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    if not (math.isfinite(low) and math.isfinite(high)):
        return "not resolved"
    if low > high:
        raise StatsError(f"interval low {low} above high {high}")
    above, below = low > threshold, high < threshold
    if direction == "less":
        above, below = below, above
    return "holds" if above else "contradicted" if below else "not resolved"


def seeds_to_resolve(difference: float, std: float, strata: int) -> int | None:
    """Seeds per stratum that would resolve `difference` with runs of standard deviation `std` (module
    docstring); None when the difference is 0 or the spread is unknown (one run per cell) or 0."""
    if strata < 1:
        raise StatsError(f"strata must be positive, got {strata}")
    if not (math.isfinite(difference) and math.isfinite(std)) or difference == 0.0 or std <= 0.0:
        return None
    per_arm = 2.0 * (Z_95 + Z_POWER_80) ** 2 * std**2 / difference**2
    return max(2, math.ceil(per_arm / strata))


@dataclass(frozen=True)
class Comparison:
    """One claim's comparison of arm x against arm y under one statistic."""

    metric: str
    """What the scores are, with units."""
    x_name: str
    y_name: str
    direction: str
    """The claim: x's statistic is `greater` or `less` than y's."""
    x_estimate: tuple[float, float, float]
    y_estimate: tuple[float, float, float]
    """(estimate, low, high) of each arm's own `statistic` (one-arm stratified bootstrap)."""
    difference: tuple[float, float, float]
    """(estimate, low, high) of the compared statistic's difference x - y."""
    probability: tuple[float, float, float] | None
    """(estimate, low, high) of P(X > Y); None for a spread comparison."""
    verdict: str
    runs: tuple[int, int]
    strata: int
    seeds_needed: int | None
    """Runs per stratum that would resolve the observed difference (None when it is resolved or unknowable)."""
    fewest_runs: int = 0
    """The fewest runs in any stratum of either arm (below `FEW_RUNS`, the interval is too narrow)."""
    statistic: str = "IQM"
    """`IQM`, `mean`, `spread` or `ratio`: what is compared."""
    threshold: float = 0.0
    """The difference the claim must clear (0, or -margin for "nearly as good")."""


STATISTICS = {"IQM": iqm_difference, "mean": mean_difference, "spread": spread_difference, "ratio": ratio_of_means}
"""Compared statistic -> its difference x - y (for "ratio", the ratio x / y)."""


def _one_arm(arm: dict, statistic: str, seed: int, resamples: int) -> tuple[float, float, float]:
    mean = lambda a: pooled(a).mean(axis=-1)  # noqa: E731
    location = {"IQM": lambda a: _iqm(pooled(a)), "mean": mean, "spread": spread, "ratio": mean}
    return stratified_bootstrap(lambda a, _: location[statistic](a), arm, arm, seed, resamples)


def compare_arms(
    metric: str, x_name: str, x: Arm, y_name: str, y: Arm, direction: str, seed: int, resamples: int = 2000,
    statistic: str = "IQM", threshold: float = 0.0,
) -> Comparison:
    """The claim "x's `statistic` (IQM, mean or spread) is `direction` than y's [by more than `threshold`]",
    or for "ratio" "mean(x) / mean(y) is `direction` than `threshold`", judged by the stratified-bootstrap
    interval of the difference (ratio) (module docstring). The arms' own estimates are their IQMs (means for
    "mean" and "ratio")."""
    if statistic not in STATISTICS:
        raise StatsError(f"statistic must be one of {sorted(STATISTICS)}, got {statistic!r}")
    if direction not in DIRECTIONS:
        raise StatsError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    x, y = check_arm(x, x_name), check_arm(y, y_name)
    difference = stratified_bootstrap(STATISTICS[statistic], x, y, seed, resamples)
    probability = None if statistic == "spread" else stratified_bootstrap(
        probability_of_improvement, x, y, seed + 1, resamples)
    judged = verdict(difference[1], difference[2], direction, threshold)
    needed = None
    if judged == "not resolved" and statistic != "spread":
        # a ratio's distance to its threshold, in the scores' units: mean(x) - threshold x mean(y)
        gap = (pooled(x).mean() - threshold * pooled(y).mean() if statistic == "ratio"
               else difference[0] - threshold)
        needed = seeds_to_resolve(gap, within_stratum_std(x, y), max(len(x), len(y)))
    return Comparison(
        metric=metric, x_name=x_name, y_name=y_name, direction=direction,
        x_estimate=_one_arm(x, statistic, seed + 2, resamples), y_estimate=_one_arm(y, statistic, seed + 3, resamples),
        difference=difference, probability=probability, verdict=judged,
        runs=(len(pooled(x)), len(pooled(y))), strata=max(len(x), len(y)), seeds_needed=needed,
        fewest_runs=min(len(values) for values in (*x.values(), *y.values())), statistic=statistic,
        threshold=threshold,
    )


def wilson_interval(events: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a rate seen `events` times in `trials` (95 % for z = 1.96).

    Unlike the normal approximation it stays inside [0, 1] and is not empty at 0 or `trials` events, which is
    where fall rates over 16 episodes often lie."""
    if trials <= 0:
        raise ValueError(f"trials must be positive, got {trials}")
    if not 0 <= events <= trials:
        raise ValueError(f"events must lie in [0, {trials}], got {events}")
    rate = events / trials
    scale = 1 + z * z / trials
    centre = (rate + z * z / (2 * trials)) / scale
    half = z * math.sqrt(rate * (1 - rate) / trials + z * z / (4 * trials * trials)) / scale
    return max(0.0, centre - half), min(1.0, centre + half)


def rate_with_interval(rate: float, trials: int) -> str:
    """`rate` of `trials` episodes as "38 % (18–61)": the percentage and its 95 % Wilson interval."""
    low, high = wilson_interval(round(rate * trials), trials)
    return f"{100 * rate:.0f} % ({100 * low:.0f}–{100 * high:.0f})"


def one_fall_in_points(episodes: int) -> str:
    """How far one fall moves a fall rate measured over `episodes` episodes, as a sentence."""
    return f"With {episodes} episodes a level, one fall is {100 / episodes:.3g} points."
