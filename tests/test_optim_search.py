"""Search step of pattern search: Latin hypercube design and the GA search."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim.search import ga_search, latin_hypercube, search_box


def test_latin_hypercube_puts_one_point_in_every_stratum() -> None:
    lower = np.array([[0.0, -1.0, 10.0], [5.0, 5.0, 5.0]])
    upper = np.array([[1.0, 1.0, 20.0], [6.0, 7.0, 5.0]])
    points = latin_hypercube(lower, upper, 8, np.random.default_rng(0))
    assert points.shape == (2, 8, 3)
    for problem in range(2):
        for j in range(3):
            width = upper[problem, j] - lower[problem, j]
            if width == 0:
                assert np.all(points[problem, :, j] == lower[problem, j])
                continue
            strata = np.floor((points[problem, :, j] - lower[problem, j]) / width * 8).astype(int)
            assert sorted(strata.tolist()) == list(range(8))


def test_search_box_uses_finite_bounds_and_the_mesh_elsewhere() -> None:
    x = np.array([[1.0, 2.0]])
    low, high = search_box(x, np.array([0.5]), np.array([[4.0, 1.0]]), np.array([[-3.0, -np.inf]]), np.array([[np.inf, 3.0]]))
    np.testing.assert_array_equal(low, [[-3.0, 1.5]])
    np.testing.assert_array_equal(high, [[3.0, 3.0]])


def test_ga_search_never_returns_worse_than_the_current_points() -> None:
    targets = np.array([[0.5, 0.5], [-0.5, 0.2], [0.9, -0.9]])
    calls: list[tuple[int, ...]] = []

    def evaluator(points: np.ndarray) -> np.ndarray:
        calls.append(points.shape)
        return np.linalg.norm(points - targets[:, None, :], axis=-1)

    x = targets.copy()  # already optimal: the search must keep them
    best_x, best_f, used = ga_search(evaluator, x, -np.ones((3, 2)), np.ones((3, 2)), 12, 4, np.random.default_rng(0))
    np.testing.assert_array_equal(best_f, 0.0)
    np.testing.assert_array_equal(best_x, targets)
    assert calls[0] == (3, 12, 2) and all(shape == (3, 11, 2) for shape in calls[1:])  # one elite per problem
    assert used == 12 + 4 * 11 and len(calls) == 5
