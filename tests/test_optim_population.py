"""Uniform creation and migration between subpopulations."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim import migrate, uniform_creation
from planar_redundant.optim.population import migration_count


def test_uniform_creation_maps_unit_draws_onto_the_box() -> None:
    draws = np.array([[0.0, 0.5], [0.25, 0.999]])
    points = uniform_creation(np.array([-1.0, 2.0]), np.array([1.0, 4.0]), draws)
    np.testing.assert_allclose(points, [[-1.0, 3.0], [-0.5, 3.998]])


def test_migration_count_is_min_of_rounded_shares() -> None:
    assert migration_count(0.2, 100, 100) == 20
    assert migration_count(0.2, 12, 30) == 2  # round(2.4) = 2 < round(6) = 6
    assert migration_count(0.25, 10, 10) == 3  # round(2.5) = 3, half away from zero


def _three_subpopulations() -> tuple[np.ndarray, np.ndarray]:
    # Each row is labelled by its score, so that migrants can be followed.
    scores = np.array([4.0, 2.0, 7.0, 5.0, 1.0, 9.0])
    return scores[:, None].copy(), scores.copy()


def test_forward_migration_best_of_each_over_worst_of_the_next() -> None:
    """A = (4, 2), B = (7, 5), C = (1, 9); one migrant each, in the order A->B, B->C, C->A.

    A->B: 2 replaces 7, B = (2, 5); B->C: 2 replaces 9, C = (1, 2); C->A: 1 replaces 4, A = (1, 2).
    """
    population, scores = _three_subpopulations()
    migrate(population, scores, (2, 2, 2), 0.5, "forward")
    np.testing.assert_array_equal(scores, [1.0, 2.0, 2.0, 5.0, 1.0, 2.0])
    np.testing.assert_array_equal(population[:, 0], scores)


def test_migration_in_both_directions() -> None:
    """As forward, but each source also sends to its predecessor right after its successor.

    A: ->B (2 over 7) B = (2, 5), ->C (2 over 9) C = (1, 2); B: ->C (2 over 2) C = (1, 2),
    ->A (2 over 4) A = (2, 2); C: ->A (1 over the last 2) A = (2, 1), ->B (1 over 5) B = (2, 1).
    """
    population, scores = _three_subpopulations()
    migrate(population, scores, (2, 2, 2), 0.5, "both")
    np.testing.assert_array_equal(scores, [2.0, 1.0, 2.0, 1.0, 1.0, 2.0])
    np.testing.assert_array_equal(population[:, 0], scores)


def test_one_population_or_zero_fraction_does_not_migrate() -> None:
    population, scores = _three_subpopulations()
    migrate(population, scores, (6,), 0.5, "forward")
    migrate(population, scores, (2, 2, 2), 0.0, "both")
    np.testing.assert_array_equal(scores, [4.0, 2.0, 7.0, 5.0, 1.0, 9.0])
