"""Crossover operators with fixed random inputs."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim import arithmetic_crossover, heuristic_crossover, scattered_crossover

FIRST = np.array([[1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 0.0, 0.0]])
SECOND = np.array([[10.0, 20.0, 30.0, 40.0], [1.0, 1.0, 1.0, 1.0]])


def test_scattered_takes_each_gene_from_the_parent_the_coin_chose() -> None:
    take_first = np.array([[True, False, True, False], [False, False, False, True]])
    children = scattered_crossover(FIRST, SECOND, take_first)
    np.testing.assert_array_equal(children, [[1.0, 20.0, 3.0, 40.0], [1.0, 1.0, 1.0, 0.0]])


def test_scattered_with_uniform_draws_uses_matlabs_rand_above_half() -> None:
    draws = np.array([[0.9, 0.5, 0.51, 0.1], [0.2, 0.7, 0.0, 0.99]])
    children = scattered_crossover(FIRST, SECOND, draws > 0.5)
    np.testing.assert_array_equal(children, [[1.0, 20.0, 3.0, 40.0], [1.0, 0.0, 1.0, 0.0]])


def test_heuristic_steps_past_the_better_parent() -> None:
    """child = worse + 1.2 (better - worse): row 0 has the first parent better, row 1 the second."""
    children = heuristic_crossover(FIRST, SECOND, np.array([1.0, 5.0]), np.array([2.0, 3.0]), 1.2)
    np.testing.assert_allclose(children[0], SECOND[0] + 1.2 * (FIRST[0] - SECOND[0]))  # (-0.8, -1.6, ...)
    np.testing.assert_allclose(children[1], FIRST[1] + 1.2 * (SECOND[1] - FIRST[1]))  # (1.2, ...)
    np.testing.assert_allclose(children[1], [1.2, 1.2, 1.2, 1.2])


def test_heuristic_tie_uses_the_second_parent_as_better() -> None:
    """MATLAB tests score1 < score2: on a tie the second parent counts as the better one."""
    child = heuristic_crossover(FIRST[:1], SECOND[:1], np.array([1.0]), np.array([1.0]), 1.2)
    np.testing.assert_allclose(child[0], FIRST[0] + 1.2 * (SECOND[0] - FIRST[0]))


def test_arithmetic_is_a_convex_combination() -> None:
    children = arithmetic_crossover(FIRST, SECOND, np.array([[0.25], [1.0]]))
    np.testing.assert_allclose(children[0], 0.25 * FIRST[0] + 0.75 * SECOND[0])
    np.testing.assert_allclose(children[1], FIRST[1])
