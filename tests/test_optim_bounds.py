"""Bound validation and the reflect-then-clip repair used by the GA."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planar_redundant.errors import OptionsError
from planar_redundant.optim import reflect_into_bounds
from planar_redundant.optim.bounds import as_box


def test_reflection_mirrors_at_the_crossed_bound() -> None:
    lower, upper = np.array([-1.0, -1.0, 0.0, 0.0]), np.array([1.0, 1.0, 3.0, 3.0])
    points = np.array([[1.25, -1.5, 10.0, -10.0]])
    # 1.25 -> 0.75; -1.5 -> -0.5; 10 -> (3 - 7 = -4) -> 4 -> 2; -10 -> 10 -> ... -> 2
    np.testing.assert_allclose(reflect_into_bounds(points, lower, upper), [[0.75, -0.5, 2.0, 2.0]])


def test_reflection_leaves_inside_points_bit_identical() -> None:
    lower, upper = -np.pi * np.ones(3), np.pi * np.ones(3)
    points = np.array([[0.1, -3.0, 3.1], [4.0, 0.3, -0.7]])
    repaired = reflect_into_bounds(points, lower, upper)
    assert repaired[0].tobytes() == points[0].tobytes()
    assert repaired[1, 1:].tobytes() == points[1, 1:].tobytes()
    inside = points[:1]
    assert reflect_into_bounds(inside, lower, upper) is inside  # nothing outside: no copy


def test_zero_width_coordinate_is_pinned() -> None:
    repaired = reflect_into_bounds(np.array([[5.0, 2.0]]), np.array([1.0, 0.0]), np.array([1.0, 3.0]))
    np.testing.assert_array_equal(repaired, [[1.0, 2.0]])


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=6),
    st.floats(-100.0, 100.0),
    st.floats(0.0, 50.0),
)
def test_reflection_always_lands_inside(values: list[float], low: float, width: float) -> None:
    points = np.array([values])
    lower, upper = np.full(points.shape[1], low), np.full(points.shape[1], low + width)
    repaired = reflect_into_bounds(points, lower, upper)
    assert np.all(repaired >= lower) and np.all(repaired <= upper)


def test_box_broadcasts_and_defaults_to_unbounded() -> None:
    low, high = as_box([0.0, 1.0], None, (3, 2), require_finite=False)
    assert low.shape == high.shape == (3, 2)
    assert np.all(np.isposinf(high))


@pytest.mark.parametrize(
    ("lower", "upper", "pattern"),
    [
        ([0.0, 0.0, 0.0], [1.0, 1.0], r"lower=\[0\., 0\., 0\.\]: expected shape \(2,\), got shape \(3,\)"),
        ([0.0, 0.0], [[1.0, 1.0]], r"upper=.*got shape \(1, 2\)"),
        ([0.0, np.nan], [1.0, 1.0], r"lower=.*expected no NaN"),
        ([0.0, 2.0], [1.0, 1.0], r"lower <= upper everywhere \(at index \(1,\): 2 > 1\)"),
        (["a", 0.0], [1.0, 1.0], r"lower=.*expected an array of real numbers"),
    ],
)
def test_box_errors_name_the_problem(lower: object, upper: object, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        as_box(lower, upper, (2,), require_finite=False)


def test_ga_bounds_must_be_finite() -> None:
    with pytest.raises(OptionsError, match=r"upper=.*expected finite entries"):
        as_box([0.0], [np.inf], (1,), require_finite=True)
    with pytest.raises(OptionsError, match=r"lower=None: expected finite bounds"):
        as_box(None, [1.0], (1,), require_finite=True)
