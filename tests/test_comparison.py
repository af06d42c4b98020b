"""The student-vs-teacher comparison: ratio and gap per level, the bar and the margins to it."""

import pytest

from pipeline.evaluation.comparison import bar_margins, compare_with_teacher, distance_ratio, meets_bar
from pipeline.params.student import STUDENT_BAR_DISTANCE_RATIO, STUDENT_BAR_FALL_RATE_GAP


def level(distance: float, fall_rate: float) -> dict:
    return {"distance": distance, "fall_rate": fall_rate}


def test_ratio_and_gap_per_level_of_the_teacher():
    teacher = {"a": level(20.0, 0.25), "b": level(10.0, 0.0)}
    student = {"a": level(19.0, 0.5), "b": level(12.0, 0.0), "extra": level(1.0, 1.0)}
    comparison = compare_with_teacher(student, teacher)
    assert list(comparison) == ["a", "b"]  # the teacher's levels, in its order
    assert comparison["a"] == pytest.approx({"distance_ratio": 0.95, "fall_rate_gap": 0.25})
    assert comparison["b"] == pytest.approx({"distance_ratio": 1.2, "fall_rate_gap": 0.0})


@pytest.mark.parametrize("teacher_distance", [0.0, -0.3])
def test_no_ratio_when_the_teacher_did_not_move(teacher_distance):
    assert distance_ratio(5.0, teacher_distance) is None
    row = compare_with_teacher({"a": level(5.0, 0.0)}, {"a": level(teacher_distance, 0.0)})["a"]
    assert row["distance_ratio"] is None and not meets_bar(row)
    assert bar_margins({"a": row}) == {"a": pytest.approx(-STUDENT_BAR_DISTANCE_RATIO)}  # None counts as 0


def test_the_bar_includes_its_boundaries():
    assert meets_bar({"distance_ratio": STUDENT_BAR_DISTANCE_RATIO, "fall_rate_gap": STUDENT_BAR_FALL_RATE_GAP})
    assert not meets_bar({"distance_ratio": STUDENT_BAR_DISTANCE_RATIO - 1e-6, "fall_rate_gap": 0.0})
    assert not meets_bar({"distance_ratio": 1.0, "fall_rate_gap": STUDENT_BAR_FALL_RATE_GAP + 1e-6})
    # a gap of 1 fall in 20 episodes (8/20 - 7/20 rounds above 0.05) still meets the bar
    row = compare_with_teacher({"a": level(9.0, 8 / 20)}, {"a": level(10.0, 7 / 20)})["a"]
    assert row["fall_rate_gap"] > 0.05 and meets_bar(row, 0.9, 0.05)


def test_the_bar_takes_other_limits():
    row = {"distance_ratio": 0.8, "fall_rate_gap": 0.1}
    assert not meets_bar(row) and meets_bar(row, min_distance_ratio=0.8, max_fall_rate_gap=0.1)


def test_margins_are_the_smaller_term_and_agree_with_the_bar():
    comparison = {"falls": {"distance_ratio": 1.0, "fall_rate_gap": 0.25},
                  "distance": {"distance_ratio": 0.85, "fall_rate_gap": 0.0},
                  "clears": {"distance_ratio": 0.95, "fall_rate_gap": -0.5}}
    margins = bar_margins(comparison, 0.9, 0.05)
    assert margins == pytest.approx({"falls": -0.2, "distance": -0.05, "clears": 0.05})
    assert bar_margins(comparison) == margins  # the defaults are the bar
    for name, row in comparison.items():
        assert meets_bar(row) == (margins[name] >= 0), name
