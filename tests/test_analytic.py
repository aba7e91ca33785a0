"""Closed-form IK of 2R / 3R arms (eqs. 5-7): accuracy, elbows, limits, unreachable via points, refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planar_redundant.errors import OptionsError, UnreachableError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.paths import analytic
from planar_redundant.paths import path as paths

DATA_DIR = Path(__file__).resolve().parent / "data"
PHI_30_70 = (np.deg2rad(30.0), np.deg2rad(70.0))


def paper_line() -> paths.Path:
    return paths.line((0.8, 0.4), (0.1, 0.9), n=20, duration=5.0)


def paper_circle() -> paths.Path:
    return paths.circle(center=(-0.05, 0.76), radius=0.15, n=20, duration=5.0)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_paper_line_is_reached_exactly(paper_robot, elbow):
    """Line (0.8, 0.4) -> (0.1, 0.9), phi 30 -> 70 deg (cubic): tip error < 1e-12 m, phi held, within limits."""
    path = paper_line()
    phi = paths.cubic_rest_to_rest(*PHI_30_70, path.times)
    q = analytic.solve(paper_robot, path, phi, elbow=elbow)
    assert q.shape == (20, 3) and np.all(np.isfinite(q))
    assert np.max(np.linalg.norm(paper_robot.fk(q) - path.points, axis=1)) < 1e-12
    assert np.max(np.linalg.norm(paper_robot.fk_pinocchio(q) - path.points, axis=1)) < 1e-12
    np.testing.assert_allclose(paper_robot.orientation(q), phi, atol=1e-12)  # eq. (3)
    assert np.all(paper_robot.within_limits(q))
    # "up": the elbow on the counter-clockwise side of shoulder -> wrist, so theta2 <= 0.
    assert np.all(q[:, 1] <= 0) if elbow == "up" else np.all(q[:, 1] >= 0)


def test_elbows_are_mirror_images(paper_robot):
    """Both branches share the wrist; theta2 flips sign between them."""
    path = paper_line()
    phi = paths.cubic_rest_to_rest(*PHI_30_70, path.times)
    up, down = (analytic.solve(paper_robot, path, phi, elbow=e) for e in ("up", "down"))
    np.testing.assert_allclose(up[:, 1], -down[:, 1], atol=1e-12)
    assert np.all(np.abs(up[:, 1]) > 1e-3)


def test_paper_circle_with_phi_30_70_is_unreachable_by_name(paper_robot):
    """The paper's circle with phi 30 -> 70 deg puts the wrist beyond l1 + l2 = 0.7 m at some via points:
    UnreachableError names exactly those points (computed here independently), never NaN."""
    path = paper_circle()
    phi = paths.cubic_rest_to_rest(*PHI_30_70, path.times)
    wrist = path.points - 0.3 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    expected = tuple(int(i) for i in np.flatnonzero(np.linalg.norm(wrist, axis=1) > 0.7))
    assert expected  # the issue says it happens: check it does
    for elbow in ("up", "down"):
        with pytest.raises(UnreachableError, match=r"via point\(s\) put the wrist outside 0\.1000 m <= r <= 0\.7000 m") as info:
            analytic.solve(paper_robot, path, phi, elbow=elbow)
        assert info.value.indices == expected
        for i in expected[:8]:
            assert f"#{i} (wrist at {np.linalg.norm(wrist[i]):.4f} m)" in str(info.value)


def test_paper_circle_with_a_feasible_phi(paper_robot):
    """The same circle is solvable when phi keeps the wrist in reach (phi = 90 deg)."""
    path = paper_circle()
    q = analytic.solve(paper_robot, path, np.deg2rad(90.0))
    assert np.max(np.linalg.norm(paper_robot.fk(q) - path.points, axis=1)) < 1e-12


def test_two_link_closed_form_matches_the_textbook():
    """2R arm (0.6, 0.5): cos q2 = (r^2 - l1^2 - l2^2) / (2 l1 l2), q1 = atan2(y, x) - atan2(l2 s2, l1 + l2 c2)."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.6, 0.5]))
    rng = np.random.default_rng(3)
    radius, angle = rng.uniform(0.15, 1.05, 40), rng.uniform(-np.pi, np.pi, 40)
    points = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    c2 = (radius**2 - 0.6**2 - 0.5**2) / (2 * 0.6 * 0.5)
    for elbow, sign in (("up", -1.0), ("down", 1.0)):
        q2 = sign * np.arccos(c2)
        q1 = np.arctan2(points[:, 1], points[:, 0]) - np.arctan2(0.5 * np.sin(q2), 0.6 + 0.5 * np.cos(q2))
        q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
        q = analytic.solve_points(robot, points, elbow=elbow)
        np.testing.assert_allclose(q, np.stack([q1, q2], axis=1), atol=1e-12)
        assert np.max(np.linalg.norm(robot.fk(q) - points, axis=1)) < 1e-12


def test_stretched_arm_on_the_boundary_gives_no_nan(paper_robot):
    """A point exactly at full reach (wrist at l1 + l2) is solved, not NaN."""
    q = analytic.solve_points(paper_robot, np.array([[1.0, 0.0], [0.0, 1.0]]), phi=np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(q, [[0.0, 0.0, 0.0], [np.pi / 2, 0.0, 0.0]], atol=1e-7)
    two = PlanarRobot.from_urdf(planar_chain_urdf([0.6, 0.5]))
    np.testing.assert_allclose(analytic.solve_points(two, [[1.1, 0.0]]), [[0.0, 0.0]], atol=1e-7)


@pytest.mark.parametrize("name", ["flipped_axes", "fixed_middle", "tilted_base", "continuous", "planar_xz", "planar_yz"])
def test_closed_form_recovers_configurations_of_general_arms(name, random_q):
    """On arms with flipped axes, fixed offsets, tilted bases, continuous joints, other planes:
    from p = fk(q) and the last link's direction, one elbow gives back q (mod 2 pi), every branch hits p."""
    robot = PlanarRobot.from_urdf(DATA_DIR / f"{name}.urdf")
    rng = np.random.default_rng(5)
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    q = rng.uniform(0.9 * lower, 0.9 * upper, (25, robot.n_joints))
    points = robot.fk(q)
    phi = None
    if robot.n_joints == 3:
        last = np.diff(robot.joint_positions(q)[:, -2:], axis=1)[:, 0]
        phi = np.arctan2(last[:, 1], last[:, 0])
    matched = np.zeros(len(q), dtype=bool)
    for elbow in ("up", "down"):
        for i in range(len(q)):
            try:
                qi = analytic.solve_points(robot, points[i : i + 1], None if phi is None else phi[i : i + 1], elbow=elbow)[0]
            except UnreachableError as exc:
                assert "violates the joint limits" in str(exc)
                continue
            assert np.linalg.norm(robot.fk(qi) - points[i]) < 1e-12
            assert robot.within_limits(qi)
            matched[i] |= np.allclose(np.angle(np.exp(1j * (qi - q[i]))), 0.0, atol=1e-9)
    assert matched.all()


def test_joint_limits_that_forbid_a_branch(paper_robot):
    """theta2 limited to [0, pi]: elbow up (theta2 < 0) is refused naming the via points and the joint."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], limits=[(-np.pi, np.pi), (0.0, np.pi), (-np.pi, np.pi)]))
    path = paper_line()
    phi = paths.cubic_rest_to_rest(*PHI_30_70, path.times)
    limits_message = r"\(up elbow\) violates the joint limits at 20 via point\(s\) \[0, 1, .*\] \.\.\.: at #0, "
    limits_message += r"joint_2=-1\.1212 \(mod 2 pi\) outside \[0\.0000, 3\.1416\]"
    with pytest.raises(UnreachableError, match=limits_message) as info:
        analytic.solve(robot, path, phi, elbow="up")
    assert info.value.indices == tuple(range(20))
    q = analytic.solve(robot, path, phi, elbow="down")
    assert np.all(robot.within_limits(q))


def test_two_link_point_out_of_reach():
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.6, 0.5]))
    with pytest.raises(UnreachableError, match=r"1 via point\(s\) put the tip outside 0\.1000 m <= r <= 1\.1000 m: #1 \(tip at 1\.2000 m\)") as info:
        analytic.solve_points(robot, [[0.5, 0.5], [1.2, 0.0]])
    assert info.value.indices == (1,)


# -- refusals ------------------------------------------------------------------------------
def test_four_link_arm_gets_a_clear_error():
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.3, 0.2, 0.2]))
    with pytest.raises(OptionsError, match=r"robot=.*\['revolute', 'revolute', 'revolute', 'revolute'\].*expected a planar chain of 2 or 3 revolute"):
        analytic.solve(robot, paper_line(), 0.5)


def test_prismatic_arm_gets_a_clear_error():
    robot = PlanarRobot.from_urdf(DATA_DIR / "prismatic.urdf")
    with pytest.raises(OptionsError, match=r"robot=.*'prismatic'.*expected a planar chain of 2 or 3 revolute"):
        analytic.solve(robot, paper_line(), 0.5)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"phi": None}, r"phi=None: expected the end-effector angle"),
        ({"phi": np.zeros(19)}, r"expected a finite scalar or \(20,\) array"),
        ({"phi": np.full(20, np.nan)}, r"expected a finite scalar or \(20,\) array"),
        ({"phi": 0.5, "elbow": "left"}, r"elbow='left': expected 'up' or 'down'"),
    ],
    ids=["phi-missing", "phi-wrong-length", "phi-nan", "bad-elbow"],
)
def test_bad_arguments_for_a_three_link_arm(paper_robot, kwargs, match):
    with pytest.raises(OptionsError, match=match):
        analytic.solve(paper_robot, paper_line(), **kwargs)


def test_two_link_arm_refuses_phi():
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.6, 0.5]))
    with pytest.raises(OptionsError, match=r"expected None for a 2R arm \(it is not redundant\)"):
        analytic.solve(robot, paper_line(), 0.5)


def test_bad_points_and_path(paper_robot):
    with pytest.raises(OptionsError, match=r"points='array of shape \(3,\)': expected a finite \(n, 2\) array"):
        analytic.solve_points(paper_robot, [0.1, 0.2, 0.3], 0.5)
    with pytest.raises(OptionsError, match=r"points=\[\[nan, 0\.2\]\]: expected a finite"):
        analytic.solve_points(paper_robot, [[np.nan, 0.2]], 0.5)
    with pytest.raises(OptionsError, match=r"path='ndarray': expected a planar_redundant\.paths\.Path"):
        analytic.solve(paper_robot, np.zeros((3, 2)), 0.5)
