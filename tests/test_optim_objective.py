"""Calling the batched objective: shape checks, NaN as +inf, read-only input."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.optim import ObjectiveError
from planar_redundant.optim.objective import evaluate


def test_values_come_back_as_floats_of_the_expected_shape() -> None:
    values = evaluate(lambda x: [1, 2, 3], np.zeros((3, 2)), (3,))
    assert values.dtype == float and values.shape == (3,)


def test_nan_counts_as_plus_inf_and_the_callers_array_is_untouched() -> None:
    mine = np.array([1.0, np.nan, -np.inf])
    values = evaluate(lambda x: mine, np.zeros((3, 2)), (3,))
    np.testing.assert_array_equal(values, [1.0, np.inf, -np.inf])
    assert np.isnan(mine[1])


@pytest.mark.parametrize(
    ("returned", "pattern"),
    [
        (np.zeros((3, 1)), r"objective returned shape \(3, 1\) for points of shape \(3, 2\): expected \(3,\)"),
        (np.zeros(4), r"shape \(4,\)"),
        (1.0, r"shape \(\)"),
        ("abc", r"objective returned str, which is not an array of real numbers"),
        (None, r"objective returned shape \(\)"),  # None reads as a NaN scalar
    ],
)
def test_wrong_outputs_raise_an_objective_error(returned: object, pattern: str) -> None:
    with pytest.raises(ObjectiveError, match=pattern) as info:
        evaluate(lambda x: returned, np.zeros((3, 2)), (3,))
    assert isinstance(info.value, PlanarRedundantError)
    assert info.value.expected == (3,)


def test_points_are_read_only_for_the_objective() -> None:
    def vandal(x: np.ndarray) -> np.ndarray:
        x[0, 0] = 99.0
        return np.zeros(x.shape[0])

    points = np.zeros((2, 2))
    with pytest.raises(ValueError, match="read-only"):
        evaluate(vandal, points, (2,))
    assert points[0, 0] == 0.0
