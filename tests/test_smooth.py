"""gps+smooth: least joint motion with every via point on target; no drift on cyclic paths."""

from __future__ import annotations

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.planning.smooth import loop_ties, minimise_displacement, project_onto_targets


@pytest.mark.slow
@pytest.mark.parametrize("name", ["line", "circle"])
def test_smooth_keeps_exact_tracking_and_lowers_joint_motion(robot: pr.PlanarRobot, name: str) -> None:
    """E_e <= 1e-12 m and D_j no larger than GA+GPS's nor the analytic reference's."""
    path = pr.paper.line_path() if name == "line" else pr.paper.circle_path()
    weights = pr.paper.weights_for(path)
    common = {"weights": weights, "q_init": pr.paper.Q_INIT, "seed": 0, "deviation": None}
    smooth = pr.plan(robot, path, "gps+smooth", **common)
    gps = pr.plan(robot, path, "gps", **common)
    # On the circle the paper's cubic phi is out of reach: the radial phi is the analytic reference.
    analytic = pr.plan(robot, path, "analytic", phi=pr.paper.PHI if name == "line" else "radial", **common)
    assert smooth.total_error <= 1e-12
    assert smooth.terms["D_j"] <= gps.terms["D_j"]
    assert smooth.terms["D_j"] <= analytic.terms["D_j"]
    assert [s.method for s in smooth.stages] == ["ga", "gps", "branch", "smooth"]


def test_minimise_displacement_is_a_constrained_minimum(robot: pr.PlanarRobot) -> None:
    """First-order optimality: the gradient of D_j lies in the span of the constraint Jacobians."""
    path = pr.paper.line_path(n=8)
    q0 = pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT, deviation=None).q
    Q, info = minimise_displacement(robot, q0 + 0.05, path.points, pr.paper.Q_INIT)
    assert info["violation"] < 1e-14
    steps = np.diff(Q, axis=0, prepend=pr.paper.Q_INIT[None])
    grad = 2 * steps
    grad[:-1] -= 2 * steps[1:]
    for i in range(8):
        J = robot.jacobian(Q[i])  # Pinocchio's
        lam, *_ = np.linalg.lstsq(J.T, grad[i], rcond=None)
        assert np.linalg.norm(J.T @ lam - grad[i]) < 1e-7


def test_project_onto_targets_is_exact(robot: pr.PlanarRobot) -> None:
    path = pr.paper.circle_path()
    q = pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT, deviation=None).q + 0.01
    out = project_onto_targets(robot, q, path.points)
    assert np.max(np.linalg.norm(robot.fk_pinocchio(out) - path.points, axis=1)) < 1e-14


def test_loop_ties_find_the_loops_of_a_cyclic_path() -> None:
    assert loop_ties(pr.paper.circle_path(loops=3).points) == [(0, 19), (19, 38), (38, 57)]
    assert loop_ties(pr.paper.circle_path().points) == [(0, 19)]
    assert loop_ties(pr.paper.line_path().points) == []
    open_circle = pr.paths.circle((0.0, 0.6), 0.1, n=10, closed=False)
    assert loop_ties(open_circle.points) == []


def test_cyclic_plan_returns_to_its_start_every_loop(robot: pr.PlanarRobot) -> None:
    from planar_redundant.optim import GAOptions

    path = pr.paper.circle_path(n=10, loops=3)
    p = pr.plan(robot, path, "gps+smooth", weights=pr.paper.CIRCLE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0,
                ga_options=GAOptions(population_size=40, elite_count=2, max_generations=30), deviation=None)
    assert p.total_error <= 1e-12
    assert np.array_equal(p.q[0], p.q[9]) and np.array_equal(p.q[9], p.q[18]) and np.array_equal(p.q[18], p.q[27])
    with pytest.raises(pr.OptionsError, match="cyclic"):
        pr.plan(robot, pr.paper.line_path(), "gps+smooth", cyclic=True, seed=0,
                ga_options=GAOptions(population_size=20, elite_count=1, max_generations=5))
