"""Poll pieces: positive bases, ScaleMesh, move-to-front order, MATLAB's acceptance and counting."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim import mesh_scale, poll_directions
from planar_redundant.optim.poll import accept_first_or_best, move_to_front


def test_2n_basis_is_plus_then_minus_unit_vectors() -> None:
    np.testing.assert_array_equal(poll_directions(2, "2N"), [[1, 0], [0, 1], [-1, 0], [0, -1]])


def test_n_plus_1_basis_is_unit_vectors_and_minus_ones() -> None:
    np.testing.assert_array_equal(poll_directions(3, "N+1"), [[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, -1, -1]])


def test_scale_mesh_of_bounds_plus_minus_pi_is_four() -> None:
    """2^round((log2 pi + log2 pi) / 2) = 2^round(1.65) = 4."""
    scale = mesh_scale(np.zeros((1, 2)), np.full((1, 2), -np.pi), np.full((1, 2), np.pi))
    np.testing.assert_array_equal(scale, [[4.0, 4.0]])


def test_scale_mesh_of_asymmetric_and_zero_bounds() -> None:
    """[0.5, 8]: 2^round((-1 + 3) / 2) = 2; [0, 8]: the zero bound is left out, 8; [0, 0]: 1."""
    lower = np.array([[0.5, 0.0, 0.0]])
    upper = np.array([[8.0, 8.0, 0.0]])
    np.testing.assert_array_equal(mesh_scale(np.zeros((1, 3)), lower, upper), [[2.0, 8.0, 1.0]])


def test_scale_mesh_unbounded_uses_x0() -> None:
    """|x0| = 3, 0.1, 20 give 2^2, 2^-3, 2^4; one |x0_i| < eps makes them all 1."""
    inf = np.full((2, 3), np.inf)
    x0 = np.array([[3.0, 0.1, -20.0], [3.0, 0.0, -20.0]])
    np.testing.assert_array_equal(mesh_scale(x0, -inf, inf), [[4.0, 0.125, 16.0], [1.0, 1.0, 1.0]])


def test_scale_mesh_mixed_bounded_and_free_coordinates() -> None:
    lower = np.array([[-np.pi, -np.inf], [-np.pi, 0.0]])
    upper = np.array([[np.pi, np.inf], [np.pi, np.inf]])
    x0 = np.array([[0.0, 3.0], [0.0, 0.0]])
    np.testing.assert_array_equal(mesh_scale(x0, lower, upper), [[4.0, 4.0], [4.0, 1.0]])


def test_move_to_front_keeps_the_others_in_order() -> None:
    order = np.array([[0, 1, 2, 3], [3, 2, 1, 0], [0, 1, 2, 3]])
    move_to_front(order, np.array([0, 1]), np.array([2, 3]))
    np.testing.assert_array_equal(order, [[2, 0, 1, 3], [0, 3, 2, 1], [0, 1, 2, 3]])


VALUES = np.array([[5.0, 3.0, 1.0, 4.0], [9.0, 9.0, 9.0, 9.0], [6.0, 2.0, 0.0, 7.0]])
CURRENT = np.array([4.0, 4.0, 4.0])
ALL = np.ones((3, 4), dtype=bool)
BUDGET = np.full(3, 100)


def test_opportunistic_accepts_the_first_improvement_and_charges_up_to_it() -> None:
    success, position, charged = accept_first_or_best(VALUES, ALL, CURRENT, BUDGET, complete=False)
    np.testing.assert_array_equal(success, [True, False, True])
    np.testing.assert_array_equal(position[success], [1, 1])
    np.testing.assert_array_equal(charged, [2, 4, 2])


def test_complete_poll_accepts_the_best_and_charges_all() -> None:
    success, position, charged = accept_first_or_best(VALUES, ALL, CURRENT, BUDGET, complete=True)
    np.testing.assert_array_equal(success, [True, False, True])
    np.testing.assert_array_equal(position[success], [2, 2])
    np.testing.assert_array_equal(charged, [4, 4, 4])


def test_dropped_points_are_neither_charged_nor_accepted() -> None:
    candidate = np.array([[True, False, False, True], [True, True, True, True], [False, False, False, False]])
    success, _, charged = accept_first_or_best(VALUES, candidate, CURRENT, BUDGET, complete=False)
    np.testing.assert_array_equal(success, [False, False, False])
    np.testing.assert_array_equal(charged, [2, 4, 0])


def test_budget_cuts_the_poll_in_polling_order() -> None:
    """With 2 evaluations left, problem 0 sees only (5, 3): 3 improves; problem 2 only (6, 2)."""
    budget = np.array([2, 2, 1])
    success, position, charged = accept_first_or_best(VALUES, ALL, CURRENT, budget, complete=True)
    np.testing.assert_array_equal(success, [True, False, False])
    np.testing.assert_array_equal(position[0], 1)
    np.testing.assert_array_equal(charged, [2, 2, 1])


def test_equal_value_is_not_an_improvement() -> None:
    success, _, _ = accept_first_or_best(np.array([[4.0, 4.0]]), np.ones((1, 2), bool), np.array([4.0]), np.array([9]), False)
    assert not success[0]
