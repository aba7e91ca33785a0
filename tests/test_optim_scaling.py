"""Fitness scaling against hand-computed expectations."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.optim import proportional_scaling, rank_scaling

SCORES = np.array([3.0, 1.0, 4.0, 1.5, 9.0])  # ranks 3, 1, 4, 2, 5


def test_rank_scaling_of_a_population_of_five() -> None:
    """e(rank r) = 8 r^-1/2 / (1 + 2^-1/2 + 3^-1/2 + 4^-1/2 + 5^-1/2), with 8 parents.

    The sum of 1/sqrt(r) for r = 1..5 is 3.2316706459; by rank the expectations
    are 2.4754997884, 1.7504426872, 1.4292304692, 1.2377498942, 1.1070771610.
    """
    expected = np.array([1.4292304692035884, 2.4754997883861205, 1.2377498941930603, 1.7504426871936891, 1.107077161023542])
    np.testing.assert_allclose(rank_scaling(SCORES, 8), expected, rtol=1e-12)
    assert rank_scaling(SCORES, 8).sum() == pytest.approx(8.0)


def test_rank_scaling_uses_only_the_order() -> None:
    """Monotone transforms of the scores, and +inf for infeasible points, change nothing but the ranks."""
    np.testing.assert_array_equal(rank_scaling(SCORES, 8), rank_scaling(np.exp(SCORES), 8))
    with_inf = np.array([3.0, 1.0, np.inf, 1.5, np.inf])
    expectation = rank_scaling(with_inf, 8)
    assert np.all(np.isfinite(expectation))
    assert expectation[2] > expectation[4]  # ties keep index order: index 2 ranks 4th, index 4 5th


def test_rank_scaling_accepts_a_precomputed_order() -> None:
    order = np.argsort(SCORES, kind="stable")
    np.testing.assert_array_equal(rank_scaling(SCORES, 8, order), rank_scaling(SCORES, 8))


def test_proportional_scaling_mirrors_about_the_mean_and_shifts() -> None:
    """Mean 3.7: 2 * 3.7 - s = (4.4, 6.4, 3.4, 5.9, -1.6), shifted by 1.6 to (6, 8, 5, 7.5, 0), sum 26.5."""
    expected = 8.0 * np.array([6.0, 8.0, 5.0, 7.5, 0.0]) / 26.5
    np.testing.assert_allclose(proportional_scaling(SCORES, 8), expected, rtol=1e-12, atol=1e-12)


def test_proportional_scaling_without_shift() -> None:
    scores = np.array([1.0, 2.0, 3.0])  # mirrored: 3, 2, 1 (all >= 0, no shift)
    np.testing.assert_allclose(proportional_scaling(scores, 6), [3.0, 2.0, 1.0])


def test_proportional_scaling_of_degenerate_populations() -> None:
    """Infinite scores get 0; a flat or all-infinite population is uniform (MATLAB would give NaN)."""
    # Finite scores 1 and 3: mean 2, mirrored 3 and 1, so 4 parents split 3 : 1.
    np.testing.assert_allclose(proportional_scaling(np.array([1.0, np.inf, 3.0]), 4), [3.0, 0.0, 1.0])
    np.testing.assert_allclose(proportional_scaling(np.full(4, 2.0), 4), np.ones(4))
    np.testing.assert_allclose(proportional_scaling(np.full(4, np.inf), 4), np.ones(4))
