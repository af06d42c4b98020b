"""Uncertainty of rates measured over few episodes."""

import math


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
