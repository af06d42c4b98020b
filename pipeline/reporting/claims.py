"""Plain verdicts on the seed document's three claims, computed from the stage outputs.

A comparison "holds" when the difference of means is in the claimed direction and larger than twice its
standard error over runs; it "does not hold" when it is that large the other way; otherwise the runs here
cannot tell the two apart ("not resolved"). With one run per side there is no spread, so the verdict says
so and rests on the sign alone.
"""

from dataclasses import dataclass

import numpy as np

from pipeline.evaluation.comparison import compare_with_teacher, meets_bar
from pipeline.params import LEVEL_NAMES
from pipeline.params.student import STUDENT_BAR_DISTANCE_RATIO, STUDENT_BAR_FALL_RATE_GAP
from pipeline.reporting.stats import one_fall_in_points


@dataclass(frozen=True)
class Verdict:
    claim: str
    verdict: str
    """`holds`, `does not hold` or `not resolved`."""
    evidence: str


def compare(better: np.ndarray, worse: np.ndarray) -> tuple[str, float, float]:
    """(verdict, difference of means, its standard error) for the claim mean(better) > mean(worse)."""
    better, worse = np.asarray(better, float), np.asarray(worse, float)
    difference = float(better.mean() - worse.mean())
    variance = sum(v.var(ddof=1) / len(v) for v in (better, worse) if len(v) > 1)
    error = float(np.sqrt(variance))
    if error == 0.0:
        verdict = "holds" if difference > 0 else "does not hold" if difference < 0 else "not resolved"
    elif difference > 2 * error:
        verdict = "holds"
    elif difference < -2 * error:
        verdict = "does not hold"
    else:
        verdict = "not resolved"
    return verdict, difference, error


def adaptive_beats_fixed(runs) -> Verdict:
    """Seed claim: the adaptive schedule reaches a higher peak reward and converges more consistently."""
    claim = "The adaptive learning rate reaches a higher peak reward than a fixed one"
    adaptive, fixed = runs[runs.schedule == "adaptive"], runs[runs.schedule == "fixed"]
    if adaptive.empty or fixed.empty:
        return Verdict(claim, "not resolved", "the ablation has no adaptive or no fixed runs")
    verdict, difference, error = compare(adaptive.peak_return, fixed.peak_return)
    consistency = (
        f"Spread of the final return over runs (std): adaptive {adaptive.final_return.std(ddof=1):.1f}, "
        f"fixed {fixed.final_return.std(ddof=1):.1f}." if min(len(adaptive), len(fixed)) > 1 else ""
    )
    evidence = (
        f"Peak return, mean over {len(adaptive)} adaptive and {len(fixed)} fixed runs: "
        f"{adaptive.peak_return.mean():.1f} vs {fixed.peak_return.mean():.1f} "
        f"(difference {difference:+.1f} ± {error:.1f} standard error). {consistency}"
    )
    return Verdict(claim, verdict, evidence.strip())


def entropy_gives_robust_gaits(runs) -> Verdict:
    """Seed claim: c2 = 0.01 finds more robust gaits than no entropy bonus (success over levels)."""
    claim = "Entropy regularization (c2 > 0; the seed's 0.01) gives more robust gaits than c2 = 0"
    with_entropy, without = runs[runs.ent_coef > 0], runs[runs.ent_coef == 0]
    if with_entropy.empty or without.empty:
        return Verdict(claim, "not resolved", "the ablation lacks runs with or without entropy")
    verdict, difference, error = compare(with_entropy.mean_success, without.mean_success)
    evidence = (
        f"Success rate (no fall) averaged over the four levels, mean over {len(with_entropy)} runs with and "
        f"{len(without)} without: {with_entropy.mean_success.mean():.2f} vs {without.mean_success.mean():.2f} "
        f"(difference {difference:+.2f} ± {error:.2f}); on the hardest level "
        f"{with_entropy.hardest_level_success.mean():.2f} vs {without.hardest_level_success.mean():.2f}. "
        f"Distance per episode, mean over levels: {with_entropy.mean_distance.mean():.1f} m vs "
        f"{without.mean_distance.mean():.1f} m."
    )
    return Verdict(claim, verdict, evidence)


def student_near_teacher(metrics: dict) -> Verdict:
    """Seed claim: the proprioceptive student performs nearly as well as the teacher (the issue's bar)."""
    claim = (f"The student performs nearly as well as the teacher (per level: distance ≥ "
             f"{STUDENT_BAR_DISTANCE_RATIO:.0%} of the teacher's, fall rate at most "
             f"{STUDENT_BAR_FALL_RATE_GAP * 100:.0f} points higher)")
    comparison = compare_with_teacher(metrics["student"], metrics["teacher"])
    passed, parts = [], []
    for level in LEVEL_NAMES:
        row = comparison[level]
        ok = meets_bar(row)
        passed.append(ok)
        ratio_text = "n/a" if row["distance_ratio"] is None else f"{row['distance_ratio']:.2f}"
        parts.append(f"{level} {ratio_text} / {row['fall_rate_gap'] * 100:+.0f} pts{'' if ok else ' (misses)'}")
    verdict = "holds" if all(passed) else "does not hold"
    episodes = metrics["teacher"][LEVEL_NAMES[0]].get("episodes")
    resolution = f" {one_fall_in_points(episodes)}" if episodes else ""
    evidence = (f"Met on {sum(passed)} of {len(passed)} levels. Distance ratio / fall-rate gap: " + "; ".join(parts)
                + "." + resolution)
    return Verdict(claim, verdict, evidence)
