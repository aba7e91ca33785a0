"""PlanarRobot: batched FK against Pinocchio, Jacobians, plane detection, reach, loading and errors."""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import shutil
import site
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from _helpers import rpy_matrix

from planar_redundant.errors import (
    InvalidPathError,
    NotPlanarError,
    OptionsError,
    PlanarRedundantError,
    UnreachableError,
    URDFError,
)
from planar_redundant.model.robot import PlanarRobot, default_urdf_path
from planar_redundant.model.urdf import planar_chain_urdf

DATA_DIR = Path(__file__).resolve().parent / "data"
PAPER_URDF = Path(__file__).resolve().parent.parent / "urdf" / "planar_3r.urdf"
X, Y, Z = np.eye(3)
FK_TOL = 1e-12  # [m]


def plane_by_rule(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rule of robot.py's docstring, written again: drop the axis of a's largest
    component, keep the other two world axes in x, y, z order, Gram-Schmidt them."""
    a = a / np.linalg.norm(a)
    keep = [i for i in range(3) if i != int(np.argmax(np.abs(a)))]
    e1 = np.eye(3)[keep[0]] - a[keep[0]] * a
    e1 /= np.linalg.norm(e1)
    e2 = np.eye(3)[keep[1]] - (np.eye(3)[keep[1]] @ a) * a
    e2 -= (e2 @ e1) * e1
    e2 /= np.linalg.norm(e2)
    return e1, e2, np.cross(e1, e2)


TILTED_AXIS = rpy_matrix(0.3, -0.5, 0.7) @ Z  # tilted_base.urdf: mount rpy, then joints about local Z


@dataclass(frozen=True)
class Case:
    """A test URDF and what the plane rule says about it."""

    id: str
    path: Path
    tip: str | None
    joint_types: tuple[str, ...]
    e1: np.ndarray
    e2: np.ndarray
    normal: np.ndarray
    axis_signs: tuple[float, ...]

    def load(self) -> PlanarRobot:
        return PlanarRobot.from_urdf(self.path, tip=self.tip)


R3 = ("revolute",) * 3
CASES = [
    Case("xy_paper", PAPER_URDF, None, R3, X, Y, Z, (1, 1, 1)),
    Case("xz_axes_world_y", DATA_DIR / "planar_xz.urdf", None, R3, X, Z, -Y, (-1, -1, -1)),
    Case("yz_axes_world_x", DATA_DIR / "planar_yz.urdf", None, ("revolute",) * 2, Y, Z, X, (1, 1)),
    Case("tilted_base", DATA_DIR / "tilted_base.urdf", None, R3, *plane_by_rule(TILTED_AXIS), (1, 1, 1)),
    Case("continuous", DATA_DIR / "continuous.urdf", None, ("continuous", "revolute", "continuous"), X, Y, Z, (1, 1, 1)),
    Case("prismatic_rpr", DATA_DIR / "prismatic.urdf", None, ("revolute", "prismatic", "revolute"), X, Y, Z, (1, 0, 1)),
    Case("prismatic_gantry", DATA_DIR / "gantry.urdf", None, ("prismatic", "prismatic"), X, Y, Z, (0, 0)),
    Case("flipped_axes", DATA_DIR / "flipped_axes.urdf", None, R3, X, Y, Z, (1, -1, -1)),
    Case("fixed_middle", DATA_DIR / "fixed_middle.urdf", None, R3, X, Y, Z, (1, 1, -1)),
    Case("branch_a", DATA_DIR / "branching.urdf", "tip_a", ("revolute",) * 2, X, Y, Z, (1, 1)),
]
CASE_IDS = [c.id for c in CASES]


@pytest.fixture(scope="module", params=CASES, ids=CASE_IDS)
def case(request: pytest.FixtureRequest) -> tuple[Case, PlanarRobot]:
    return request.param, request.param.load()


# -- forward kinematics --------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(), (5,), (3, 4)], ids=["single", "batch", "batch2d"])
def test_fk_matches_pinocchio_frame_placement(case, random_q, shape):
    """robot.fk (numpy, batched) equals Pinocchio's frame placement of the tip to 1e-12 m."""
    _, robot = case
    q = random_q(robot, shape, seed=len(shape))
    p = robot.fk(q)
    assert p.shape == (*shape, 2)
    assert np.max(np.abs(p - robot.fk_pinocchio(q)), initial=0.0) < FK_TOL


def test_fk_large_batch_matches_pinocchio(case, random_q):
    """A (100, 20) batch, the optimizers' size, agrees with Pinocchio everywhere."""
    _, robot = case
    q = random_q(robot, (100, 20), seed=7)
    assert np.max(np.abs(robot.fk(q) - robot.fk_pinocchio(q))) < FK_TOL
    np.testing.assert_array_equal(robot.fk_unchecked(q), robot.fk(q))


def test_to_world_of_fk_is_pinocchio_world_tip(case, random_q):
    """to_world(fk(q)) is the tip's world position from Pinocchio (offset along the normal included)."""
    _, robot = case
    q = random_q(robot, (32,), seed=3)
    world = np.array([robot.fk_world_pinocchio(qi) for qi in q])
    assert np.max(np.abs(robot.to_world(robot.fk(q)) - world)) < FK_TOL
    # The tip never leaves its plane: constant coordinate along the normal.
    assert np.max(np.abs(world @ robot.normal - robot.offset)) < FK_TOL


def test_to_world_to_plane_round_trip(case):
    """to_plane(to_world(p)) == p for any batch of plane points; to_world lands on the tip's plane."""
    _, robot = case
    p = np.random.default_rng(11).normal(size=(4, 6, 2))
    x = robot.to_world(p)
    assert x.shape == (4, 6, 3)
    np.testing.assert_allclose(robot.to_plane(x), p, atol=1e-14)
    np.testing.assert_allclose(x @ robot.normal, robot.offset, atol=1e-14)


def test_joint_positions_end_at_fk(case, random_q):
    """joint_positions(q)[..., -1, :] is the tip and [..., 0, :] the fixed base."""
    _, robot = case
    q = random_q(robot, (10,), seed=5)
    pts = robot.joint_positions(q)
    assert pts.shape == (10, robot.n_joints + 1, 2)
    np.testing.assert_allclose(pts[:, -1], robot.fk(q), atol=1e-14)
    np.testing.assert_allclose(pts[:, 0], np.broadcast_to(robot.base, (10, 2)), atol=1e-14)


def test_fk_paper_closed_form_equations_1_2(paper_robot, random_q):
    """The paper's eqs. (1)-(2): x = l1 c1 + l2 c12 + l3 c123, y likewise with sines; eq. (3) phi = sum."""
    q = random_q(paper_robot, (200,), seed=12)
    t1, t12, t123 = np.cumsum(q, axis=-1).T
    x = 0.4 * np.cos(t1) + 0.3 * np.cos(t12) + 0.3 * np.cos(t123)
    y = 0.4 * np.sin(t1) + 0.3 * np.sin(t12) + 0.3 * np.sin(t123)
    assert np.max(np.abs(paper_robot.fk(q) - np.stack([x, y], axis=-1))) < FK_TOL
    np.testing.assert_allclose(paper_robot.orientation(q), t123, atol=1e-14)


def test_continuous_joints_take_one_angle_and_wrap(random_q):
    """Continuous joints (Pinocchio nq = 2) take one angle in q; q and q + 2 pi give one tip."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "continuous.urdf")
    assert robot.n_joints == 3 and robot.model.nq == 5 and robot.model.nv == 3
    np.testing.assert_array_equal(robot.lower, [-np.inf, -2.5, -np.inf])
    np.testing.assert_array_equal(robot.upper, [np.inf, 2.5, np.inf])
    q = random_q(robot, (20,), seed=2)
    qp = robot.pin_configuration(q[0])
    np.testing.assert_allclose(qp[[0, 1]], [np.cos(q[0, 0]), np.sin(q[0, 0])])
    shifted = q + np.array([2 * np.pi, 0.0, -4 * np.pi])
    np.testing.assert_allclose(robot.fk(shifted), robot.fk(q), atol=1e-12)


def test_prismatic_joint_slides_along_its_rotated_axis(random_q):
    """In the R-P-R arm the slider moves the tip by dq along link 1's direction (rotated by q1)."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "prismatic.urdf")
    q = random_q(robot, (15,), seed=4)
    moved = q.copy()
    moved[:, 1] += 0.1
    angle = 0.3 + q[:, 0]  # joint_1 origin rpy yaw 0.3, then joint_1 itself
    step = 0.1 * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    np.testing.assert_allclose(robot.fk(moved) - robot.fk(q), step, atol=1e-14)


def test_axes_given_as_non_unit_vectors_are_normalised():
    """flipped_axes.urdf gives joint_3's axis as (0, 0, -2): it still turns by exactly q3."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "flipped_axes.urdf")
    p = robot.fk([0.0, 0.0, 0.5])
    np.testing.assert_allclose(p, [0.7 + 0.3 * np.cos(-0.5), 0.3 * np.sin(-0.5)], atol=1e-15)


def test_fixed_joints_in_the_middle_keep_their_offsets():
    """fixed_middle.urdf at q = 0 by hand: mount (0.2, 0.05) then yaw 0.4, flange flips Z, tip 0.07 above."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "fixed_middle.urdf")
    c, s = math.cos(0.4), math.sin(0.4)
    joint_2 = np.array([0.05 + 0.2 + 0.15 * c, -0.03 + 0.05 + 0.15 * s])
    flange = joint_2 + 0.3 * np.array([c, s])
    # The flange's frame is turned by pi about its x: its y (and so the rest) is mirrored.
    joint_3 = flange + 0.05 * np.array([c, s]) - 0.01 * np.array([-s, c])
    tip = joint_3 + 0.25 * np.array([c, s])
    np.testing.assert_allclose(robot.joint_positions([0.0, 0.0, 0.0]), [[0.05, -0.03], joint_2, joint_3, tip], atol=1e-15)
    # z: 0.1 (joint_1) + 0.1 (mount) - 0.05 (joint_2) + 0.02 (flange) - 0.07 (tip, in the flipped frame)
    assert robot.offset == pytest.approx(0.10, abs=1e-15)


# -- Jacobians -----------------------------------------------------------------------------
def test_jacobian_matches_central_differences(case, random_q):
    """Pinocchio's planar Jacobian equals central finite differences of fk (h = 1e-6)."""
    _, robot = case
    h = 1e-6
    for q in random_q(robot, (8,), seed=9):
        J = robot.jacobian(q)
        assert J.shape == (2, robot.n_joints)
        dq = h * np.eye(robot.n_joints)
        fd = ((robot.fk(q + dq) - robot.fk(q - dq)) / (2 * h)).T
        np.testing.assert_allclose(J, fd, atol=1e-8)


def test_jacobian_batch_matches_jacobian(case, random_q):
    """The vectorised jacobian_batch equals Pinocchio's jacobian configuration by configuration."""
    _, robot = case
    q = random_q(robot, (3, 4), seed=10)
    Jb = robot.jacobian_batch(q)
    assert Jb.shape == (3, 4, 2, robot.n_joints)
    for index in np.ndindex(3, 4):
        np.testing.assert_allclose(Jb[index], robot.jacobian(q[index]), atol=1e-13)


# -- plane detection -----------------------------------------------------------------------
def test_plane_detection_follows_the_documented_rule(case):
    """normal, e1, e2 per robot.py's rule; right-handed orthonormal; revolute signs against the normal."""
    spec, robot = case
    assert tuple(robot.joint_types) == spec.joint_types
    np.testing.assert_allclose(robot.e1, spec.e1, atol=1e-12)
    np.testing.assert_allclose(robot.e2, spec.e2, atol=1e-12)
    np.testing.assert_allclose(robot.normal, spec.normal, atol=1e-12)
    basis = np.stack([robot.e1, robot.e2, robot.normal])
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(basis) == pytest.approx(1.0)
    np.testing.assert_array_equal(robot.axis_signs, spec.axis_signs)


def test_tilted_base_normal_is_the_tilted_axis():
    """With a base at rpy (0.3, -0.5, 0.7) the normal is the rotated joint axis itself (up to sign)."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "tilted_base.urdf")
    assert abs(robot.normal @ TILTED_AXIS) == pytest.approx(1.0, abs=1e-14)
    assert not np.any(np.isclose(np.abs(robot.normal), 1.0))  # aligned with no world axis


def test_single_slider_moves_in_world_xy():
    """A lone slider spans a line: the tie between normals Y and Z goes to Z (world x, y)."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.5], joint_types=["prismatic"]))
    np.testing.assert_allclose(np.stack([robot.e1, robot.e2, robot.normal]), np.eye(3), atol=1e-15)
    np.testing.assert_allclose(robot.jacobian([0.2]), [[1.0], [0.0]], atol=1e-15)


# -- tips and trees ------------------------------------------------------------------------
def test_branching_tree_without_tip_names_the_leaves():
    with pytest.raises(URDFError, match=r"2 leaf links \['tip_a', 'tip_b'\].*choose the tip with tip="):
        PlanarRobot.from_urdf(DATA_DIR / "branching.urdf")


def test_branching_tree_with_tip_locks_the_other_branch(random_q):
    """tip='tip_a' keeps joint_1 and joint_a; joint_b (the other branch) no longer matters."""
    robot = PlanarRobot.from_urdf(DATA_DIR / "branching.urdf", tip="tip_a")
    assert robot.joint_names == ["joint_1", "joint_a"]
    full = pin.buildModelFromUrdf(str(DATA_DIR / "branching.urdf"))
    data = full.createData()
    tip_id = full.getFrameId("tip_a")
    q = random_q(robot, (20,), seed=6)
    rng = np.random.default_rng(1)
    for qi in q:
        qf = pin.neutral(full)
        qf[full.joints[full.getJointId("joint_1")].idx_q] = qi[0]
        qf[full.joints[full.getJointId("joint_a")].idx_q] = qi[1]
        qf[full.joints[full.getJointId("joint_b")].idx_q] = rng.uniform(-1, 1)
        pin.framesForwardKinematics(full, data, qf)
        assert np.max(np.abs(robot.to_world(robot.fk(qi)) - data.oMf[tip_id].translation)) < FK_TOL


def test_branch_that_is_not_planar_is_refused():
    with pytest.raises(NotPlanarError, match=r"joint 'joint_b' with world axis \[1\., 0\., 0\.\]"):
        PlanarRobot.from_urdf(DATA_DIR / "branching.urdf", tip="tip_b")


def test_tip_may_be_an_intermediate_link():
    """tip='link_2' keeps joints 1-2; link_2's frame is joint_2's own origin, which joint_2 does not move."""
    robot = PlanarRobot.from_urdf(PAPER_URDF, tip="link_2")
    assert robot.joint_names == ["joint_1", "joint_2"]
    np.testing.assert_allclose(robot.fk([0.5, 1.0]), [0.4 * np.cos(0.5), 0.4 * np.sin(0.5)], atol=1e-15)
    np.testing.assert_allclose(robot.jacobian([0.5, 1.0])[:, 1], 0.0, atol=1e-15)
    assert robot.reach() == pytest.approx((0.4, 0.4))


def test_from_model_equals_from_urdf(random_q):
    """Wrapping Pinocchio's own model gives the same robot (tip found from the frame tree)."""
    from_model = PlanarRobot.from_model(pin.buildModelFromUrdf(str(PAPER_URDF)))
    from_urdf = PlanarRobot.default()
    assert from_model.tip == "tool0" and from_model.joint_names == from_urdf.joint_names
    q = random_q(from_urdf, (30,), seed=8)
    np.testing.assert_allclose(from_model.fk(q), from_urdf.fk(q), atol=1e-15)
    with pytest.raises(URDFError, match=r"leaf links \['tip_a', 'tip_b'\]"):
        PlanarRobot.from_model(pin.buildModelFromUrdf(str(DATA_DIR / "branching.urdf")))


# -- limits, neutral -----------------------------------------------------------------------
def test_limits_neutral_and_within_limits(paper_robot):
    np.testing.assert_allclose(paper_robot.lower, -np.pi)
    np.testing.assert_allclose(paper_robot.upper, np.pi)
    np.testing.assert_array_equal(paper_robot.neutral(), np.zeros(3))
    np.testing.assert_array_equal(paper_robot.within_limits([[0, 0, 0], [0, 3.2, 0], [np.pi, -np.pi, 0]]), [True, False, True])


def test_neutral_moves_into_limits_that_exclude_zero():
    urdf = planar_chain_urdf([0.3, 0.3], joint_types=["revolute", "prismatic"], limits=[(0.5, 1.5), (0.1, 0.2)])
    robot = PlanarRobot.from_urdf(urdf)
    np.testing.assert_allclose(robot.neutral(), [1.0, 0.15])


def test_empty_urdf_limit_range_means_unlimited():
    """lower == upper (URDF's default 0, 0) on a moving joint is taken as no limits, not as locked."""
    urdf = planar_chain_urdf([0.3, 0.3], limits=[(0.0, 0.0), (-1.0, 1.0)])
    robot = PlanarRobot.from_urdf(urdf)
    np.testing.assert_array_equal(robot.lower, [-np.inf, -1.0])
    np.testing.assert_array_equal(robot.upper, [np.inf, 1.0])


# -- reach ---------------------------------------------------------------------------------
def test_reach_of_the_paper_arm(paper_robot):
    inner, outer = paper_robot.reach()
    assert inner == 0.0 and outer == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(paper_robot.link_lengths(), [0.4, 0.3, 0.3], atol=1e-15)


def test_reach_with_one_long_link_has_a_hole(random_q):
    """Links 1.0 / 0.3 / 0.2: annulus 0.5 <= r <= 1.5, both bounds attained, samples inside."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([1.0, 0.3, 0.2]))
    inner, outer = robot.reach()
    assert inner == pytest.approx(0.5, abs=1e-15) and outer == pytest.approx(1.5, abs=1e-15)
    r = np.linalg.norm(robot.fk(random_q(robot, (2000,), seed=1)) - robot.base, axis=-1)
    assert np.all((r >= inner - 1e-12) & (r <= outer + 1e-12))
    assert np.linalg.norm(robot.fk([0.3, np.pi, 0.0])) == pytest.approx(inner, abs=1e-15)
    assert np.linalg.norm(robot.fk([0.3, 0.0, 0.0])) == pytest.approx(outer, abs=1e-15)


def test_check_reachable_names_indices_and_distances(paper_robot):
    points = np.array([[0.5, 0.5], [1.2, 0.0], [0.0, 0.3], [0.0, -2.0]])
    with pytest.raises(UnreachableError, match=r"2 via point\(s\) outside .*#1 at r=1\.2000 m, #3 at r=2\.0000 m") as info:
        paper_robot.check_reachable(points)
    assert info.value.indices == (1, 3)
    long_link = PlanarRobot.from_urdf(planar_chain_urdf([1.0, 0.3, 0.2]))
    with pytest.raises(UnreachableError, match=r"0\.5000 m <= r <= 1\.5000 m.*#0 at r=0\.4000 m"):
        long_link.check_reachable([[0.0, 0.4], [1.0, 0.0]])


def test_check_reachable_accepts_points_on_the_boundary(paper_robot):
    angles = np.linspace(0, 2 * np.pi, 37)
    paper_robot.check_reachable(np.stack([np.cos(angles), np.sin(angles)], axis=1))
    paper_robot.check_reachable(paper_robot.fk(np.array([[0.7, 0.0, 0.0], [-2.0, 0.0, 0.0]])))
    PlanarRobot.from_urdf(planar_chain_urdf([1.0, 0.3, 0.2])).check_reachable([[0.5, 0.0], [0.0, -1.5]])


def test_check_reachable_refuses_malformed_points(paper_robot):
    with pytest.raises(InvalidPathError, match=r"points of shape \(2,\): expected an \(n, 2\) array"):
        paper_robot.check_reachable([0.1, 0.2])
    with pytest.raises(InvalidPathError, match=r"via points \[1\] contain NaN or inf"):
        paper_robot.check_reachable([[0.1, 0.2], [np.nan, 0.0]])


# -- example-robot-data --------------------------------------------------------------------
def test_example_robot_data_names_used_here_exist():
    from example_robot_data.robots_loader import ROBOTS

    assert {"double_pendulum", "double_pendulum_continuous", "ur5", "panda"} <= set(ROBOTS)


def test_example_robot_data_double_pendulum_moves_in_yz(random_q):
    """Its joints turn about X: plane (Y, Z), normal +X; FK agrees with Pinocchio."""
    robot = PlanarRobot.from_example_robot_data("double_pendulum")
    assert robot.joint_types == ["revolute", "revolute"]
    np.testing.assert_allclose(np.stack([robot.e1, robot.e2, robot.normal]), [Y, Z, X], atol=1e-15)
    # Its URDF gives lower = upper = 0 (no limits written): taken as unlimited.
    assert np.all(np.isinf(robot.lower)) and np.all(np.isinf(robot.upper))
    q = random_q(robot, (50,), seed=13)
    assert np.max(np.abs(robot.fk(q) - robot.fk_pinocchio(q))) < FK_TOL


def test_example_robot_data_double_pendulum_continuous(random_q):
    """Continuous joints: one angle per joint in q, two coordinates each in Pinocchio."""
    robot = PlanarRobot.from_example_robot_data("double_pendulum_continuous")
    assert robot.n_joints == 2 and robot.model.nq == 4
    assert robot.joint_types == ["continuous", "continuous"]
    np.testing.assert_allclose(robot.normal, X, atol=1e-15)
    q = random_q(robot, (50,), seed=14)
    assert robot.fk(q).shape == (50, 2)
    assert np.max(np.abs(robot.fk(q) - robot.fk_pinocchio(q))) < FK_TOL


@pytest.mark.parametrize(
    ("name", "tip", "joint"),
    [
        ("ur5", None, "shoulder_lift_joint"),
        ("ur5", "tool0", "shoulder_lift_joint"),
        ("panda", None, "panda_joint2"),
        ("panda", "panda_hand_tcp", "panda_joint2"),
    ],
    ids=["ur5", "ur5-tool0", "panda", "panda-tcp"],
)
def test_example_robot_data_arms_are_not_planar(name, tip, joint):
    """UR5 and Panda are refused as not planar, with or without a tip (no choice of tip would help)."""
    with pytest.raises(NotPlanarError, match=rf"joint '{joint}' with world axis \[0\., 1\., 0\.\]: revolute axes must all be parallel"):
        PlanarRobot.from_example_robot_data(name, tip=tip)


def test_example_robot_data_unknown_name():
    with pytest.raises(OptionsError, match=r"name='no_such_robot': expected one of example-robot-data's robots"):
        PlanarRobot.from_example_robot_data("no_such_robot")


# -- error paths ---------------------------------------------------------------------------
def _chain(joint_xml: str) -> str:
    return f'<robot name="r"><link name="a"/><link name="b"/>{joint_xml}</robot>'


@pytest.mark.parametrize(
    ("source", "match"),
    [
        (DATA_DIR / "missing.urdf", r"missing\.urdf: URDF file not found"),
        (DATA_DIR / "malformed.urdf", r"malformed\.urdf: malformed XML \(mismatched tag"),
        ('<robot name="r"><link name="a"></robot>', r"malformed XML"),
        (DATA_DIR / "no_movable_joint.urdf", r"no movable joint: a planar arm needs at least one revolute"),
        ('<robot name="r"><link name="a"/></robot>', r"no movable joint"),
        (
            _chain('<joint name="fly" type="floating"><parent link="a"/><child link="b"/></joint>'),
            r"joint 'fly' has type 'floating'; a planar arm supports revolute, continuous, prismatic and fixed",
        ),
        (
            _chain('<joint name="slide" type="planar"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>'),
            r"joint 'slide' has type 'planar'",
        ),
    ],
    ids=["missing-file", "malformed-file", "malformed-string", "only-fixed", "no-joint", "floating", "planar"],
)
def test_urdf_errors(source, match):
    with pytest.raises(URDFError, match=match):
        PlanarRobot.from_urdf(source)


def test_unknown_tip_lists_the_frames():
    with pytest.raises(URDFError, match=r"tip frame 'gripper' is not in the model; frames are \['base_link', .*'tool0'\]"):
        PlanarRobot.from_urdf(PAPER_URDF, tip="gripper")


@pytest.mark.parametrize("tip", ["base_link", "universe"])
def test_tip_fixed_to_the_base_is_refused(tip):
    with pytest.raises(URDFError, match=rf"tip frame '{tip}' is fixed to the base"):
        PlanarRobot.from_urdf(PAPER_URDF, tip=tip)


def test_not_planar_names_the_joint_and_its_axis():
    with pytest.raises(NotPlanarError, match=r"joint 'joint_2' with world axis \[0\., 1\., 0\.\]: revolute axes must all be parallel") as info:
        PlanarRobot.from_urdf(DATA_DIR / "not_planar.urdf")
    assert info.value.joint == "joint_2"
    np.testing.assert_allclose(info.value.axis, Y)


def test_slider_along_the_normal_is_not_planar():
    urdf = planar_chain_urdf([0.3, 0.3], joint_types=["revolute", "prismatic"]).replace(
        '<axis xyz="1.0 0.0 0.0" />', '<axis xyz="0 0 1" />'
    )
    with pytest.raises(NotPlanarError, match=r"joint 'joint_2' with world axis \[0\., 0\., 1\.\]: prismatic axes must be perpendicular"):
        PlanarRobot.from_urdf(urdf)


@pytest.mark.parametrize("root", [pin.JointModelFreeFlyer(), pin.JointModelPlanar()], ids=["free-flyer", "planar"])
def test_from_model_refuses_unsupported_joints(root):
    model = pin.buildModelFromUrdf(str(PAPER_URDF), root)
    with pytest.raises(URDFError, match=r"joint 'root_joint' is a JointModel(FreeFlyer|Planar); supported: revolute, continuous, prismatic"):
        PlanarRobot.from_model(model)


@pytest.mark.parametrize(
    ("q", "match"),
    [
        (np.zeros(2), r"q='array of shape \(2,\)': expected shape \(\.\.\., 3\)"),
        (np.zeros((4, 5)), r"q='array of shape \(4, 5\)': expected shape \(\.\.\., 3\)"),
        (0.0, r"q='array of shape \(\)'"),
        ([0.0, np.nan, 0.0], r"q='array with nan at index \(1,\)': expected finite joint values"),
        ([[0.0, 0.0, 0.0], [0.0, 0.0, np.inf]], r"q='array with inf at index \(1, 2\)'"),
        (["a", "b", "c"], r"q=\['a', 'b', 'c'\]: expected real joint values"),
    ],
    ids=["short", "wide-batch", "scalar", "nan", "inf", "strings"],
)
@pytest.mark.parametrize("method", ["fk", "jacobian", "jacobian_batch", "joint_positions", "orientation", "within_limits", "fk_pinocchio"])
def test_bad_q_is_refused(paper_robot, method, q, match):
    with pytest.raises(OptionsError, match=match):
        getattr(paper_robot, method)(q)


def test_jacobian_wants_one_configuration(paper_robot):
    with pytest.raises(OptionsError, match=r"expected one configuration of shape \(3,\); use jacobian_batch"):
        paper_robot.jacobian(np.zeros((2, 3)))


def test_plane_world_conversions_check_shapes(paper_robot):
    with pytest.raises(OptionsError, match=r"p='array of shape \(3,\)': expected shape \(\.\.\., 2\)"):
        paper_robot.to_world([1.0, 2.0, 3.0])
    with pytest.raises(OptionsError, match=r"x='array of shape \(2,\)': expected shape \(\.\.\., 3\)"):
        paper_robot.to_plane([1.0, 2.0])


def test_errors_share_one_root():
    for error in (URDFError, NotPlanarError, UnreachableError, InvalidPathError, OptionsError):
        assert issubclass(error, PlanarRedundantError) and issubclass(error, ValueError)


def test_repr_names_joints_tip_and_plane(paper_robot):
    text = repr(paper_robot)
    assert "planar_3r" in text and "tool0" in text and "joint_3 (revolute" in text and "reach 0..1 m" in text


# -- installed wheel -----------------------------------------------------------------------
def _backend_is_installed() -> bool:
    """setuptools >= 68 with bdist_wheel (built in from 70.1, else the wheel package) in this venv."""
    try:
        version = tuple(int(v) for v in importlib.metadata.version("setuptools").split(".")[:2])
    except importlib.metadata.PackageNotFoundError:
        return False
    if version >= (70, 1):
        return True
    try:
        importlib.metadata.version("wheel")
    except importlib.metadata.PackageNotFoundError:
        return False
    return version >= (68, 0)


@pytest.mark.slow
def test_default_robot_loads_from_an_installed_wheel(tmp_path):
    """Build a wheel from a copy of the sources, install it with --target and load the paper arm
    in a fresh interpreter whose path holds that directory and the venv, not the checkout."""
    root = Path(__file__).resolve().parent.parent
    src = tmp_path / "src"
    src.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    for item in ("pyproject.toml", "README.md", "planar_redundant", "urdf"):
        if (root / item).is_dir():
            shutil.copytree(root / item, src / item, ignore=ignore)
        elif (root / item).exists():
            shutil.copy2(root / item, src / item)
    # With the build backend in the venv, build offline as the brief says; a fresh venv only
    # has pip's bundled setuptools, so let pip fetch the backend in an isolated build then.
    isolation = ["--no-build-isolation"] if _backend_is_installed() else []
    wheels = tmp_path / "wheels"
    build = [sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", *isolation, "-w", str(wheels), "-q"]
    subprocess.run(build, check=True, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    (wheel,) = wheels.glob("planar_redundant-*.whl")
    target = tmp_path / "target"
    install = [sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "--target", str(target), str(wheel), "-q"]
    subprocess.run(install, check=True, capture_output=True, text=True, timeout=300, cwd=tmp_path)

    code = (
        "import json, planar_redundant as pr\n"
        "from planar_redundant.model.robot import default_urdf_path\n"
        "robot = pr.PlanarRobot.default()\n"
        "print(json.dumps({'module': pr.__file__, 'urdf': str(default_urdf_path()), "
        "'joints': robot.joint_names, 'tip': robot.tip, 'fk': robot.fk([0.0, 0.0, 0.0]).tolist()}))\n"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PYTHONPATH"] = os.pathsep.join([str(target), *site.getsitepackages()])
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    done = subprocess.run([sys.executable, "-s", "-c", code], env=env, cwd=run_dir, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert Path(result["module"]).resolve().is_relative_to(target.resolve())
    assert Path(result["urdf"]).resolve().is_relative_to(target.resolve())
    assert result["joints"] == ["joint_1", "joint_2", "joint_3"] and result["tip"] == "tool0"
    np.testing.assert_allclose(result["fk"], [1.0, 0.0], atol=1e-15)


def test_default_urdf_path_in_the_checkout():
    assert default_urdf_path().resolve() == PAPER_URDF.resolve()
