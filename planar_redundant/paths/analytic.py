"""Closed-form inverse kinematics of 2R and 3R planar arms, eqs. (5)-(7).

For a revolute chain with joint centres ``c_1, c_2, (c_3)`` and tip ``p0`` at
``q = 0`` (see :mod:`planar_redundant.model.robot`), the link vectors at rest are
``v_1 = c_2 - c_1``, ``v_2 = c_3 - c_2``, ``v_3 = p0 - c_3`` with lengths ``l_k``
and directions ``alpha_k``. With absolute link angles
``psi_k = s_1 q_1 + ... + s_k q_k + alpha_k`` (``s_k`` the axis signs)::

    p = c_1 + l_1 e^{i psi_1} + l_2 e^{i psi_2} + l_3 e^{i psi_3}

For a 3R arm the redundancy is resolved by prescribing ``phi = psi_3``, the
direction of the last link (``theta1 + theta2 + theta3`` for the paper's arm,
eq. 3). The wrist ``w = p - c_1 - l_3 e^{i phi}`` is then a 2R problem (eqs. 5-6)::

    cos(psi_2 - psi_1) = (|w|^2 - l_1^2 - l_2^2) / (2 l_1 l_2)
    sin(psi_2 - psi_1) = -/+ sqrt(1 - cos^2)      elbow "up" / "down"
    psi_1 = atan2(w_y, w_x) - atan2(l_2 sin, l_1 + l_2 cos)

"up" puts the elbow on the counter-clockwise side of the line from the
shoulder to the wrist (``psi_2 - psi_1 <= 0``; the paper's ``Q_INIT`` is
elbow up). Each angle is finally shifted by a multiple of 2 pi into the joint's
limits when that is possible.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planar_redundant._validate import array
from planar_redundant.errors import OptionsError, UnreachableError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.paths.path import Path

__all__ = ["solve", "solve_points"]

_ELBOWS = ("up", "down")


def _wrap_into_limits(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, reference: np.ndarray | None = None
) -> np.ndarray:
    """Shift each angle by 2 pi k to lie in [lower, upper] (nearest to ``reference`` if given, else to 0)."""
    ref = np.zeros_like(q) if reference is None else reference
    q = ref + np.remainder(q - ref + np.pi, 2 * np.pi) - np.pi  # nearest to the reference
    below, above = q < lower, q > upper
    q = np.where(below, q + 2 * np.pi * np.ceil((lower - q) / (2 * np.pi)), q)
    q = np.where(above, q - 2 * np.pi * np.ceil((q - upper) / (2 * np.pi)), q)
    return q


def solve_points(
    robot: PlanarRobot, points: np.ndarray, phi: np.ndarray | float | None = None, elbow: str = "up"
) -> np.ndarray:
    """Joint angles that put the tip on each point, for a 2R or 3R planar arm.

    Args:
        robot: A planar arm with 2 or 3 revolute (or continuous) joints.
        points: (n, 2) plane targets [m].
        phi: For 3R arms, the last link's direction at each point, (n,) or a
            scalar [rad]; must be None for 2R arms (they are not redundant).
        elbow: ``"up"`` or ``"down"`` (see module docstring).

    Returns:
        (n, n_joints) joint angles [rad], inside the joint limits.

    Raises:
        OptionsError: The robot is not a 2R / 3R revolute chain, or a bad
            ``elbow``, ``points`` or ``phi``.
        UnreachableError: Some wrist positions are out of reach (names the via
            points), or a solution violates a joint limit.
    """
    _check_arm(robot, elbow)
    pts = array("points", points, (None, 2), expected="a finite (n, 2) array [m]")
    rest, lengths, alpha = _rest_links(robot)
    phi_arr = _last_link_angles(robot.n_joints, phi, pts.shape[0])
    w = pts - rest[0]
    if phi_arr is not None:
        w = w - lengths[2] * np.stack([np.cos(phi_arr), np.sin(phi_arr)], axis=1)
    psi1, rel = _two_link(w, lengths[0], lengths[1], elbow, redundant=phi_arr is not None)
    psi = [psi1, psi1 + rel]
    if phi_arr is not None:
        psi.append(phi_arr)  # eq. (7): the last link's direction is prescribed
    return _joint_angles(robot, np.stack(psi, axis=1), alpha, elbow)


def _check_arm(robot: object, elbow: object) -> None:
    """Refuse anything but a 2R / 3R revolute PlanarRobot and an elbow other than "up" / "down"."""
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    if not isinstance(elbow, str) or elbow not in _ELBOWS:
        raise OptionsError("elbow", elbow, "'up' or 'down'")
    if robot.n_joints not in (2, 3) or "prismatic" in robot.joint_types:
        # The arm may well be planar: it is the closed form that only exists for 2R / 3R.
        raise OptionsError(
            "robot",
            f"{robot.name} with joints {robot.joint_types}",
            "a planar chain of 2 or 3 revolute or continuous joints (eqs. 5-7)",
        )


def _rest_links(robot: PlanarRobot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At q = 0: joint positions and tip ``(n_joints + 1, 2)`` [m], link lengths ``l_k`` [m], directions ``alpha_k`` [rad]."""
    rest = robot.joint_positions(np.zeros(robot.n_joints))
    v = np.diff(rest, axis=0)
    lengths = np.hypot(v[:, 0], v[:, 1])
    alpha = np.arctan2(v[:, 1], v[:, 0])
    if np.any(lengths[:2] < 1e-12):
        raise OptionsError(
            "robot", f"{robot.name} with link lengths {np.round(lengths, 6).tolist()} [m]", "l1 > 0 and l2 > 0"
        )
    return rest, lengths, alpha


def _last_link_angles(n_joints: int, phi: object, n_points: int) -> np.ndarray | None:
    """``phi`` as ``(n_points,)`` [rad] for a 3R arm; None for a 2R arm (which refuses a ``phi``)."""
    if n_joints == 2:
        if phi is not None:
            raise OptionsError("phi", phi, "None for a 2R arm (it is not redundant)")
        return None
    if phi is None:
        raise OptionsError("phi", None, "the end-effector angle (n,) [rad] for a 3R arm")
    try:
        phi_arr = np.broadcast_to(np.asarray(phi, dtype=float), (n_points,))
    except (TypeError, ValueError):  # wrong length or not numbers
        phi_arr = None
    if phi_arr is None or not np.all(np.isfinite(phi_arr)):
        raise OptionsError("phi", phi, f"a finite scalar or ({n_points},) array [rad]")
    return phi_arr


def _two_link(w: np.ndarray, l1: float, l2: float, elbow: str, *, redundant: bool) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (5)-(6) for the 2R problem of reaching ``w (n, 2)`` [m]: ``(psi_1, psi_2 - psi_1)``, (n,) each [rad].

    ``redundant`` (a 3R arm's wrist) only words the error for points out of reach.
    """
    r2 = np.sum(w**2, axis=1)
    cos2 = (r2 - l1**2 - l2**2) / (2 * l1 * l2)
    # Points exactly on the boundary give |cos2| = 1 + rounding: accept a few ulps.
    bad = np.flatnonzero(np.abs(cos2) > 1 + 1e-12)
    if bad.size:
        r = np.sqrt(r2)
        where = "wrist" if redundant else "tip"
        detail = ", ".join(f"#{i} ({where} at {r[i]:.4f} m)" for i in bad[:8])
        raise UnreachableError(
            f"{bad.size} via point(s) put the {where} outside {abs(l1 - l2):.4f} m <= r <= {l1 + l2:.4f} m"
            + (" with the prescribed phi" if redundant else "")
            + f": {detail}",
            bad,
        )
    cos2 = np.clip(cos2, -1.0, 1.0)
    sign = -1.0 if elbow == "up" else 1.0
    sin2 = sign * np.sqrt(1.0 - cos2**2)
    rel = np.arctan2(sin2, cos2)  # psi_2 - psi_1, eq. (5)
    psi1 = np.arctan2(w[:, 1], w[:, 0]) - np.arctan2(l2 * sin2, l1 + l2 * cos2)  # eq. (6)
    return psi1, rel


def _joint_angles(robot: PlanarRobot, psi: np.ndarray, alpha: np.ndarray, elbow: str) -> np.ndarray:
    """Joint angles ``(n, n_joints)`` [rad] from absolute link angles ``psi`` (same shape), shifted into the limits."""
    # psi_k = sum_{j<=k} s_j q_j + alpha_k  ->  s_k q_k = (psi_k - alpha_k) - (psi_{k-1} - alpha_{k-1})
    rotation = psi - alpha
    step = np.diff(np.concatenate([np.zeros((psi.shape[0], 1)), rotation], axis=1), axis=1)
    q_near = np.remainder(step * robot.axis_signs + np.pi, 2 * np.pi) - np.pi  # in [-pi, pi)
    q = _wrap_into_limits(q_near, robot.lower, robot.upper)
    outside = np.flatnonzero(~robot.within_limits(q))
    if outside.size:
        # No 2 pi shift brings the angle inside: report it in [-pi, pi).
        i = outside[0]
        k = int(np.argmax((q[i] < robot.lower - 1e-12) | (q[i] > robot.upper + 1e-12)))
        shown = str(outside[:10].tolist()) + (" ..." if outside.size > 10 else "")
        raise UnreachableError(
            f"the closed-form solution ({elbow} elbow) violates the joint limits at {outside.size} via point(s) {shown}: "
            f"at #{i}, {robot.joint_names[k]}={q_near[i, k]:.4f} (mod 2 pi) outside [{robot.lower[k]:.4f}, {robot.upper[k]:.4f}]",
            outside,
        )
    return q


def solve(
    robot: PlanarRobot, path: Path, phi: np.ndarray | Sequence[float] | float | None = None, elbow: str = "up"
) -> np.ndarray:
    """Closed-form joint angles at every via point of ``path``: :func:`solve_points` on ``path.points``.

    Args:
        robot: 2R or 3R planar arm.
        path: The via points.
        phi: (n,) last-link directions [rad] for a 3R arm, e.g.
            ``paths.cubic_rest_to_rest(np.deg2rad(30), np.deg2rad(70), path.times)``.
        elbow: ``"up"`` or ``"down"``.

    Returns:
        (n, n_joints) joint angles [rad].
    """
    if not isinstance(path, Path):
        raise OptionsError("path", type(path).__name__, "a planar_redundant.paths.Path")
    return solve_points(robot, path.points, phi, elbow)
