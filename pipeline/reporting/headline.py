"""`reports/headline.json`: the few numbers `dvc metrics show` and `dvc exp show` lead with.

From the evaluate stage's results (every policy on every level, `evaluate.episodes` episodes each), per level:
the teacher's and the student's distance (m per episode) and fall rate (share of episodes that ended in a
fall), the student's distance ratio to the teacher and its fall-rate gap (student minus teacher, a share, not
points), and the verdict on each of the seed document's claims as the report states it.
"""

from collections.abc import Mapping

from pipeline.evaluation.comparison import compare_with_teacher

DIGITS = 4
"""Rounding of every number: a metrics table reads at a glance, and 1/64 of a fall rate is still 0.0156."""


def _rounded(value: float | None) -> float | None:
    return None if value is None else round(float(value), DIGITS)


def headline_metrics(evaluation: Mapping[str, Mapping[str, dict]], verdicts: Mapping[str, str]) -> dict:
    """`{"claims": {name: verdict}, "episodes": n, <level>: {distance_ratio, fall_rate_gap, teacher_distance,
    student_distance, teacher_fall_rate, student_fall_rate}}`, levels in the evaluation's order.

    `evaluation` is the evaluate stage's `{policy: {level: summary}}` (at least `distance`, `fall_rate` and
    `episodes` per level); `verdicts` maps a short claim name to its verdict string (`holds`, ...). A level
    where the teacher did not move has a distance ratio of None (JSON null)."""
    teacher, student = evaluation["teacher"], evaluation["student"]
    comparison = compare_with_teacher(student, teacher)
    levels = {
        level: {
            "distance_ratio": _rounded(comparison[level]["distance_ratio"]),
            "fall_rate_gap": _rounded(comparison[level]["fall_rate_gap"]),
            "teacher_distance": _rounded(teacher[level]["distance"]),
            "student_distance": _rounded(student[level]["distance"]),
            "teacher_fall_rate": _rounded(teacher[level]["fall_rate"]),
            "student_fall_rate": _rounded(student[level]["fall_rate"]),
        }
        for level in teacher
    }
    episodes = next(iter(teacher.values())).get("episodes")
    return {"claims": dict(verdicts), "episodes": episodes, **levels}
