"""Gaussian mutation: the spread at generation 1 and at max_generations."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.optim import GAOptions, ga, gaussian_mutation, gaussian_mutation_sigma

LOWER = np.array([-np.pi, -1.0])
UPPER = np.array([np.pi, 3.0])


def test_sigma_at_generation_one() -> None:
    """sigma_1 = Scale (1 - Shrink * 1 / G) (ub - lb) = 1 * (1 - 1/200) * (2 pi, 4)."""
    sigma = gaussian_mutation_sigma(1.0, 1.0, 1, 200, LOWER, UPPER)
    np.testing.assert_allclose(sigma, [0.995 * 2 * np.pi, 0.995 * 4.0])


def test_sigma_vanishes_at_the_last_generation_with_shrink_one() -> None:
    np.testing.assert_array_equal(gaussian_mutation_sigma(1.0, 1.0, 200, 200, LOWER, UPPER), [0.0, 0.0])


def test_sigma_with_scale_and_partial_shrink() -> None:
    """Scale 0.5, Shrink 0.5, k = G: 0.5 (1 - 0.5) = 0.25 of the range."""
    np.testing.assert_allclose(gaussian_mutation_sigma(0.5, 0.5, 10, 10, LOWER, UPPER), [0.25 * 2 * np.pi, 1.0])


def test_sigma_is_constant_without_shrink() -> None:
    np.testing.assert_allclose(gaussian_mutation_sigma(2.0, 0.0, 7, 10, LOWER, UPPER), [4 * np.pi, 8.0])


def test_mutants_are_parent_plus_sigma_times_noise() -> None:
    parents = np.array([[0.0, 1.0], [1.0, 2.0]])
    noise = np.array([[1.0, -2.0], [0.5, 0.0]])
    mutants = gaussian_mutation(parents, np.array([0.1, 1.0]), noise)
    np.testing.assert_allclose(mutants, [[0.1, -1.0], [1.05, 2.0]])


def _spread_of_mutants(generation_of_interest: int, max_generations: int) -> tuple[np.ndarray, np.ndarray]:
    """Run a mutation-only GA from a population piled on 0 and return two consecutive populations."""
    captured: dict[int, np.ndarray] = {}

    def keep(state) -> None:  # type: ignore[no-untyped-def]
        captured[state.generation] = state.population.copy()

    n, size = 3, 4000
    lower, upper = -1000.0 * np.ones(n), 1000.0 * np.ones(n)
    options = GAOptions(
        mutation_scale=1e-3,  # sigma <= 2 while the bounds are 1000 away: no reflection
        population_size=size,
        elite_count=0,
        crossover_fraction=0.0,
        max_generations=max_generations,
        max_stall_generations=max_generations,
    )
    ga(lambda x: np.zeros(x.shape[0]), lower, upper, options, seed=5, initial_population=np.zeros((size, n)), callback=keep)
    return captured.get(generation_of_interest - 1, np.zeros((size, n))), captured[generation_of_interest]


def test_ga_mutation_spread_at_generation_one() -> None:
    """All individuals start at 0, so generation 1 is sigma_1 N(0, 1), sigma_1 = 1e-3 (1 - 1/5) 2000 = 1.6."""
    _, population = _spread_of_mutants(1, 5)
    assert population.std(axis=0) == pytest.approx(np.full(3, 1.6), rel=0.05)
    assert np.abs(population.mean(axis=0)).max() < 0.1


def test_ga_mutation_spread_at_max_generations_is_zero() -> None:
    """With Shrink = 1 the last generation's mutants are copies of their parents."""
    before, last = _spread_of_mutants(5, 5)
    previous_rows = {row.tobytes() for row in before}
    assert all(row.tobytes() in previous_rows for row in last)
