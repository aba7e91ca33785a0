"""Eq. (8) terms against hand-computed values, and the sequential shares summing to F."""

from __future__ import annotations

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.planning.fitness import Fitness, Weights, check_weights


def test_terms_by_hand_on_the_paper_arm(robot: pr.PlanarRobot) -> None:
    """Two via points, q_init = 0: every term computed by hand from eqs. (9)-(12)."""
    q_init = np.zeros(3)
    Q = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, -0.25]])
    # Tip at Q[0] is (1, 0); at Q[1]: 0.7 (cos .5, sin .5) + 0.3 (cos .25, sin .25).
    p1 = np.array([0.7 * np.cos(0.5) + 0.3 * np.cos(0.25), 0.7 * np.sin(0.5) + 0.3 * np.sin(0.25)])
    targets = np.array([[1.0, 0.1], [0.6, 0.5]])
    f = Fitness(robot, targets, q_init, Weights(0.4, 0.1, 0.3, 0.2))
    t = f.terms(Q)
    E_e = 0.1 + np.linalg.norm(p1 - targets[1])
    D_j = 0.0 + (0.5**2 + 0.25**2)
    V_e = (np.linalg.norm(p1 - [1.0, 0.0]) - np.linalg.norm(targets[1] - targets[0])) ** 2
    V_j = (0.75 - 0.0) ** 2  # a_1 = 0, a_2 = 0.5 + 0.25
    assert t["E_e"] == pytest.approx(E_e, abs=1e-15)
    assert t["D_j"] == pytest.approx(D_j, abs=1e-15)
    assert t["V_e"] == pytest.approx(V_e, abs=1e-15)
    assert t["V_j"] == pytest.approx(V_j, abs=1e-15)
    assert t["F"] == pytest.approx(0.4 * E_e + 0.1 * D_j + 0.3 * V_e + 0.2 * V_j, abs=1e-15)


def test_sequential_shares_sum_to_the_trajectory_fitness(robot: pr.PlanarRobot) -> None:
    """Summing each via point's share (sequential formulation) gives F of the whole trajectory."""
    rng = np.random.default_rng(3)
    path = pr.paper.line_path(n=7)
    f = Fitness(robot, path.points, pr.paper.Q_INIT, pr.paper.LINE_WEIGHTS)
    Q = rng.uniform(-np.pi, np.pi, (7, 3))
    total, q_prev, p_prev, a_prev = 0.0, f.q_init, None, None
    for i in range(7):
        total += float(f.point(i, q_prev, p_prev, a_prev)(Q[i][None])[0])
        p_prev, a_prev, q_prev = robot.fk(Q[i]), float(np.abs(Q[i] - q_prev).sum()), Q[i]
    assert total == pytest.approx(float(f.terms(Q)["F"]), rel=1e-13)
    # The flat trajectory call agrees with the structured one, batched.
    X = rng.uniform(-3, 3, (5, 21))
    assert np.allclose(f.trajectory(X), f.terms(X.reshape(5, 7, 3))["F"], rtol=1e-14)


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        ((0.5, 0.5, 0.5, -0.5), "non-negative"),
        ((0.4, 0.1, 0.3, 0.3), r"C1 \+ C2 \+ C3 \+ C4 = 1"),
        ((0.4, 0.1, np.nan, 0.2), "finite"),
        ((0.5, 0.5), "four numbers"),
        ("abcd", "four numbers"),
    ],
    ids=["negative", "sum", "nan", "three", "text"],
)
def test_weights_are_validated(weights: object, match: str) -> None:
    with pytest.raises(pr.OptionsError, match=match):
        check_weights(weights)  # type: ignore[arg-type]


@pytest.mark.parametrize("weights", [(True, False, False, False), ("0.4", "0.1", "0.3", "0.2"), [np.bool_(True), 0, 0, 0]])
def test_check_weights_takes_numbers_only_as_weights_does(weights: object) -> None:
    """Booleans and numeric text are refused by check_weights as by Weights itself (they used to pass through float())."""
    with pytest.raises(pr.OptionsError, match=r"weights=.*: expected four numbers \(C1, C2, C3, C4\)"):
        check_weights(weights)  # type: ignore[arg-type]
    assert check_weights(np.array([0.4, 0.1, 0.3, 0.2])).as_tuple() == (0.4, 0.1, 0.3, 0.2)  # NumPy numbers are numbers


def test_paper_presets() -> None:
    assert pr.paper.LINE_WEIGHTS.as_tuple() == (0.4, 0.1, 0.3, 0.2)
    assert pr.paper.CIRCLE_WEIGHTS.as_tuple() == (0.7, 0.1, 0.1, 0.1)
    assert np.allclose(np.rad2deg(pr.paper.Q_INIT), [60, -30, -30])
    assert pr.paper.GA_OPTIONS.population_size == 100
    assert pr.paper.GA_OPTIONS.max_generations == 200
    assert pr.paper.GA_OPTIONS.elite_count == 2
