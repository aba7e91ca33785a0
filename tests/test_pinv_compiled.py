"""The compiled resolved-rate tracking (planar_redundant.kernels.pinv) against Pinocchio and the Python loop."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.planning import compiled as _compiled
from planar_redundant.planning import pinv

DATA = Path(__file__).parent / "data"

pytestmark = pytest.mark.skipif(not _compiled.enabled(), reason="numba not available")


def _robots() -> dict[str, pr.PlanarRobot]:
    return {
        "paper 3R": pr.PlanarRobot.default(),
        "prismatic (tests/data)": pr.PlanarRobot.from_urdf(DATA / "prismatic.urdf"),
        "flipped axes": pr.PlanarRobot.from_urdf(DATA / "flipped_axes.urdf"),
        "tilted base, xz plane": pr.PlanarRobot.from_urdf(DATA / "tilted_base.urdf"),
        "R-P-R-P with tip offset": pr.PlanarRobot.from_urdf(
            planar_chain_urdf([0.3, 0.2, 0.25, 0.1], joint_types=["revolute", "prismatic", "revolute", "prismatic"]),
            tip_offset=(0.05, 0.02, 0.0),
        ),
        "10R": pr.PlanarRobot.from_urdf(planar_chain_urdf([0.1] * 10)),
    }


ROBOTS = _robots()


@pytest.mark.parametrize("name", list(ROBOTS))
def test_the_kernels_tip_and_jacobian_are_pinocchios(name: str) -> None:
    """Tip and Jacobian at random configurations (inside the limits and beyond them) against Pinocchio's."""
    from planar_redundant.kernels import pinv as kernel

    robot = ROBOTS[name]
    signs, a_cos, a_sin, w0, d, _ = _compiled.kinematics(robot)
    rng = np.random.default_rng(7)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    for _ in range(50):
        q = rng.uniform(lo - 0.3, hi + 0.3)
        tip, J = kernel.jacobian(q, signs, a_cos, a_sin, w0, d)
        # Pinocchio's frame placement (not the package's own FK) and its frame Jacobian.
        np.testing.assert_allclose(tip, robot.fk_pinocchio(q), atol=1e-14)
        np.testing.assert_allclose(J, robot.jacobian(q), atol=1e-13)
        # and a finite difference of Pinocchio's placements, independent of both Jacobians
        h = 1e-6
        fd = np.stack([(robot.fk_pinocchio(q + h * e) - robot.fk_pinocchio(q - h * e)) / (2 * h) for e in np.eye(robot.n_joints)], axis=1)
        np.testing.assert_allclose(J, fd, atol=1e-7)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_compiled_tracking_gives_the_python_loops_joints(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same updates (count) and the same joints within round-off, on a path inside each arm's reach."""
    robot = ROBOTS[name]
    rng = np.random.default_rng(3)
    q0 = np.clip(rng.uniform(-0.6, 0.6, robot.n_joints), robot.lower, robot.upper)
    # A path the arm can follow: tips of a smooth joint motion from q0.
    s = np.linspace(0, 1, 40)[:, None]
    q_path = np.clip(q0 + 0.4 * np.sin(3 * s) * rng.uniform(-1, 1, robot.n_joints), robot.lower, robot.upper)
    targets = robot.fk(q_path)
    q_c, info_c = pinv.track(robot, targets, q0)
    monkeypatch.setattr(pinv, "_compiled_enabled", lambda: False)
    q_p, info_p = pinv.track(robot, targets, q0)
    assert info_c["nfev"] == info_p["nfev"]
    np.testing.assert_allclose(q_c, q_p, atol=1e-9)
    # The same errors at the via points by Pinocchio's FK (a slider may stop on its limit on the way);
    # the revolute arms reach every via point.
    e_c = np.linalg.norm(robot.fk_pinocchio(q_c) - targets, axis=1)
    np.testing.assert_allclose(e_c, np.linalg.norm(robot.fk_pinocchio(q_p) - targets, axis=1), atol=1e-9)
    if name in ("paper 3R", "10R", "flipped axes"):
        assert e_c.max() < 1e-12


def test_a_long_path_is_tracked_in_pieces_as_in_one(monkeypatch: pytest.MonkeyPatch) -> None:
    """Pieces of POINTS_PER_CALL via points continue where the last ended: the same joints as one call."""
    robot = pr.PlanarRobot.default()
    path = pr.paper.line_path(n=301)
    whole, _ = pinv.track(robot, path.points, pr.paper.Q_INIT)
    monkeypatch.setattr(pinv, "POINTS_PER_CALL", 7)
    pieces, _ = pinv.track(robot, path.points, pr.paper.Q_INIT)
    assert np.array_equal(whole, pieces)


def test_limits_are_kept_by_projection_as_in_python(monkeypatch: pytest.MonkeyPatch) -> None:
    """A target the limits forbid: both loops stop on the same limit (the projection), the joints within them."""
    urdf = planar_chain_urdf([0.4, 0.3, 0.3], limits=[(-0.2, 0.2), (-0.3, 0.3), (-0.3, 0.3)])
    robot = pr.PlanarRobot.from_urdf(urdf)
    targets = np.array([[0.2, 0.8], [-0.5, 0.5]])
    q_c, _ = pinv.track(robot, targets, np.zeros(3))
    monkeypatch.setattr(pinv, "_compiled_enabled", lambda: False)
    q_p, _ = pinv.track(robot, targets, np.zeros(3))
    assert np.all(q_c >= robot.lower) and np.all(q_c <= robot.upper)
    np.testing.assert_allclose(q_c, q_p, atol=1e-9)


@pytest.mark.parametrize("name", list(ROBOTS))
def test_compiled_inverse_kinematics_reaches_the_targets_as_the_numpy_loop_does(name: str) -> None:
    """ik.solve / ik.follow compiled against their numpy references (the same iteration): reachable targets
    are reached to 1e-12 m by both, the joints agree where the arm is not redundant enough to drift along its
    self-motion by rounding (to 1e-6 rad everywhere), and the limits hold; the tip is checked with Pinocchio."""
    from planar_redundant.paths import ik

    robot = ROBOTS[name]
    rng = np.random.default_rng(3)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    goal = rng.uniform(lo, hi, (40, robot.n_joints))
    # Starts near the goals (as the planner's uses are: a via point's neighbour, a branch followed).
    start = np.clip(goal + rng.normal(0.0, 0.05, goal.shape), robot.lower, robot.upper)
    targets = robot.fk_unchecked(goal)
    q, err = ik.solve(robot, start, targets, robot.lower, robot.upper)
    q_ref, err_ref = ik.solve_reference(robot, start, targets, robot.lower, robot.upper)
    reached = err_ref < 1e-12
    assert reached.mean() > 0.8
    assert np.all(err[reached] < 1e-12)
    assert np.all((q >= robot.lower - 1e-12) & (q <= robot.upper + 1e-12))
    np.testing.assert_allclose(q[reached], q_ref[reached], atol=1e-6)
    # The tips reached, by Pinocchio's frame placement (not the kinematics either loop iterates on).
    for k in np.flatnonzero(reached):
        np.testing.assert_allclose(robot.fk_pinocchio(q[k]), targets[k], atol=1e-11)
    # follow: through waypoints along a short tip segment from the first goals' tips
    w = targets[0] + np.linspace(0.0, 1.0, 6)[:, None] * (targets[1] - targets[0]) * 0.05
    qf, ef = ik.follow(robot, start[:8], w, robot.lower, robot.upper)
    qf_ref, ef_ref = ik.follow_reference(robot, start[:8], w, robot.lower, robot.upper)
    np.testing.assert_allclose(ef, ef_ref, atol=1e-12)
    same = ef_ref < 1e-12
    np.testing.assert_allclose(qf[same], qf_ref[same], atol=1e-6)


def test_compiled_inverse_kinematics_freezes_a_joint_on_its_limit_as_the_numpy_loop_does() -> None:
    """Tight limits that the Newton step pushes against: the active set (a blocked joint's column removed)."""
    from planar_redundant.paths import ik

    robot = ROBOTS["paper 3R"]
    lower, upper = np.array([-0.2, -0.2, -0.2]), np.array([0.2, 1.5, 0.2])
    rng = np.random.default_rng(5)
    start = rng.uniform(-0.2, 0.2, (60, 3))
    targets = robot.fk_unchecked(rng.uniform(-0.2, 0.2, (60, 3))) + 0.05  # partly out of the limited workspace
    q, err = ik.solve(robot, start, targets, lower, upper)
    q_ref, err_ref = ik.solve_reference(robot, start, targets, lower, upper)
    assert np.any(np.isclose(q, lower) | np.isclose(q, upper))  # the limits bind
    assert np.all((q >= lower) & (q <= upper))
    np.testing.assert_allclose(err, err_ref, atol=1e-12)
    np.testing.assert_allclose(q, q_ref, atol=1e-9)


def test_inverse_kinematics_falls_back_to_numpy_when_compiled_is_off(monkeypatch: pytest.MonkeyPatch) -> None:
    from planar_redundant.paths import ik

    robot = ROBOTS["paper 3R"]
    monkeypatch.setenv("PLANAR_REDUNDANT_COMPILED", "0")
    start = np.array([[0.1, 0.5, 0.3]])
    target = robot.fk_unchecked(np.array([[0.15, 0.45, 0.35]]))
    q, err = ik.solve(robot, start, target, robot.lower, robot.upper)
    q_ref, err_ref = ik.solve_reference(robot, start, target, robot.lower, robot.upper)
    assert np.array_equal(q, q_ref) and np.array_equal(err, err_ref)
