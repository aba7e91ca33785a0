"""Parent selection with fixed random inputs, checked by hand."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim import roulette_selection, stochastic_uniform_selection, tournament_selection

# Expectations of 5 individuals, summing to 4 parents. The wheel (cumulative sum / 4) is
# [0.375, 0.625, 0.8125, 0.9375, 1.0]: individual j owns [wheel[j-1], wheel[j]).
EXPECTATION = np.array([1.5, 1.0, 0.75, 0.5, 0.25])


def test_stochastic_uniform_picks_for_a_fixed_start() -> None:
    """Pointers 0.1, 0.35, 0.6, 0.85 land in segments 0, 0, 1, 3."""
    np.testing.assert_array_equal(stochastic_uniform_selection(EXPECTATION, 4, 0.1), [0, 0, 1, 3])


def test_stochastic_uniform_picks_for_another_start() -> None:
    """Pointers 0.2, 0.45, 0.7, 0.95 land in segments 0, 1, 2, 4."""
    np.testing.assert_array_equal(stochastic_uniform_selection(EXPECTATION, 4, 0.2), [0, 1, 2, 4])


def test_stochastic_uniform_on_a_segment_boundary_picks_the_next_one() -> None:
    """MATLAB's test is position < wheel(j): a pointer exactly at 0.375 belongs to individual 1."""
    np.testing.assert_array_equal(stochastic_uniform_selection(EXPECTATION, 4, 0.125), [0, 1, 2, 3])


def test_stochastic_uniform_gives_floor_or_ceil_of_the_expectation() -> None:
    rng = np.random.default_rng(3)
    expectation = rng.random(30)
    expectation *= 50 / expectation.sum()
    for start in rng.random(20) / 50:
        counts = np.bincount(stochastic_uniform_selection(expectation, 50, start), minlength=30)
        assert np.all(counts >= np.floor(expectation) - 1e-9)
        assert np.all(counts <= np.ceil(expectation) + 1e-9)


def test_stochastic_uniform_survives_round_off_at_the_end_of_the_wheel() -> None:
    """A wheel that sums to a hair below 1 must not return an index past the population."""
    expectation = np.full(3, 1.0 - 1e-15)
    picks = stochastic_uniform_selection(expectation, 3, 1.0 / 3.0 - 1e-17)
    assert picks.max() == 2


def test_roulette_spins_one_draw_per_parent() -> None:
    draws = np.array([0.0, 0.374, 0.375, 0.9, 0.99])
    np.testing.assert_array_equal(roulette_selection(EXPECTATION, 4, draws), [0, 0, 1, 3, 4])


def test_tournament_winner_has_the_largest_expectation() -> None:
    contestants = np.array([[4, 3, 1, 2], [2, 2, 2, 2], [4, 0, 4, 0], [3, 4, 3, 4]])
    np.testing.assert_array_equal(tournament_selection(EXPECTATION, contestants), [1, 2, 0, 3])


def test_tournament_ties_go_to_the_first_contestant() -> None:
    contestants = np.array([[3, 1, 0]])
    np.testing.assert_array_equal(tournament_selection(np.array([1.0, 1.0, 0.0, 1.0]), contestants), [3])
