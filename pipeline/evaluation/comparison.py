"""The student against the teacher, per level: distance ratio, fall-rate gap, the bar and the margins to it.

The bar (pipeline/params/student.py): on a level, the student's distance is at least
`STUDENT_BAR_DISTANCE_RATIO` of the teacher's and its fall rate at most `STUDENT_BAR_FALL_RATE_GAP` above
the teacher's. A level where the teacher did not move (distance <= 0) has no ratio (None), and misses the bar.
The selection of the fine-tuned student, its stage metrics and the report all compare through this module.
"""

from collections.abc import Mapping

from pipeline.params.student import STUDENT_BAR_DISTANCE_RATIO, STUDENT_BAR_FALL_RATE_GAP

FALL_RATE_GAP_TOLERANCE = 1e-9
"""`meets_bar` lets the fall-rate gap exceed its limit by this much (the rounding of a difference of rates)."""


def distance_ratio(student_distance: float, teacher_distance: float) -> float | None:
    """Student's distance over the teacher's; None where the teacher did not move (distance <= 0)."""
    return student_distance / teacher_distance if teacher_distance > 0 else None


def compare_with_teacher(student: Mapping[str, dict], teacher: Mapping[str, dict]) -> dict[str, dict]:
    """Per level of `teacher`: the student's distance ratio to the teacher (None where the teacher did not
    move) and its fall-rate gap (student minus teacher). Both map levels to per-level summaries with at
    least `distance` and `fall_rate`."""
    return {
        level: {
            "distance_ratio": distance_ratio(student[level]["distance"], reference["distance"]),
            "fall_rate_gap": student[level]["fall_rate"] - reference["fall_rate"],
        }
        for level, reference in teacher.items()
    }


def meets_bar(row: Mapping[str, float | None], min_distance_ratio: float = STUDENT_BAR_DISTANCE_RATIO,
              max_fall_rate_gap: float = STUDENT_BAR_FALL_RATE_GAP) -> bool:
    """Whether one level of a `compare_with_teacher` result clears the bar: a distance ratio (not None) of
    at least `min_distance_ratio` and a fall-rate gap of at most `max_fall_rate_gap` (plus the tolerance)."""
    ratio = row["distance_ratio"]
    return (ratio is not None and ratio >= min_distance_ratio
            and row["fall_rate_gap"] <= max_fall_rate_gap + FALL_RATE_GAP_TOLERANCE)


def bar_margins(comparison: Mapping[str, dict], min_distance_ratio: float = STUDENT_BAR_DISTANCE_RATIO,
                max_fall_rate_gap: float = STUDENT_BAR_FALL_RATE_GAP) -> dict[str, float]:
    """Per level of a `compare_with_teacher` result, how far the student clears the bar (negative: misses
    it): the smaller of its distance ratio's excess over `min_distance_ratio` (a ratio of None counts as 0)
    and its fall-rate gap's room below `max_fall_rate_gap`."""
    return {
        level: float(min((row["distance_ratio"] or 0.0) - min_distance_ratio, max_fall_rate_gap - row["fall_rate_gap"]))
        for level, row in comparison.items()
    }
