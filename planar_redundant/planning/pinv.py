"""Resolved-rate tracking with the Jacobian pseudo-inverse (Whitney, 1969): the classical baseline.

Between via points ``t_{i-1}`` and ``t_i`` the tip is driven along the straight
segment in ``substeps`` equal increments; each increment solves the
closed-loop (CLIK) rate equation with damped least squares::

    dq = J^T (J J^T + lambda^2 I)^-1 (dx + e),     e = x_desired - fk(q)

which is Whitney's minimum-norm joint rate when ``lambda = 0`` and stays
bounded near singularities for ``lambda > 0``. At each via point a few
Gauss-Newton iterations of the same update (with ``dx = 0``) remove the
remaining error. The Jacobian is Pinocchio's (:meth:`PlanarRobot.jacobian`).
Joint limits are enforced by projection: after each update, ``q`` is clipped
into ``[lower, upper]``. Each update is also scaled down, if needed, so that no
joint moves by more than ``MAX_STEP`` (0.25 rad or m): near a singularity
(the paper's arm stretched at ``q = 0``, its neutral configuration) the damped
step along the nearly lost direction is about ``e / sigma_min``, and without a
cap it throws the joints against their limits. Away from singularities the
updates are far smaller, so the cap changes nothing there.

Because the pseudo-inverse is not integrable (Klein and Huang, 1983), a closed
Cartesian loop does not in general bring the joints back to where they
started: see the drift study.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot

__all__ = ["MAX_STEP", "track"]

#: Largest change of any joint in one update [rad or m] (see the module docstring).
MAX_STEP = 0.25


def _dls_step(J: np.ndarray, dx: np.ndarray, damping: float) -> np.ndarray:
    # J^T (J J^T + l^2 I)^-1 dx : a 2x2 solve whatever the number of joints
    # (least squares when, undamped at a singularity, J J^T is singular).
    JJt = J @ J.T + damping**2 * np.eye(J.shape[0])
    try:
        dq = J.T @ np.linalg.solve(JJt, dx)
    except np.linalg.LinAlgError:
        dq = J.T @ np.linalg.lstsq(JJt, dx, rcond=None)[0]
    largest = float(np.max(np.abs(dq)))
    return dq * (MAX_STEP / largest) if largest > MAX_STEP else dq


def _step(robot: PlanarRobot, scene: Any, q: np.ndarray, dx: np.ndarray, damping: float) -> np.ndarray:
    """The damped rate step, plus the null-space avoidance term when there are obstacles."""
    if scene is None or scene.empty:
        return _dls_step(robot.jacobian(q), dx, damping)
    from planar_redundant.planning.avoid import null_space_step

    dq = null_space_step(robot, scene, q[None], dx[None], damping)[0]
    largest = float(np.max(np.abs(dq)))
    return dq * (MAX_STEP / largest) if largest > MAX_STEP else dq


def track(
    robot: PlanarRobot,
    targets: np.ndarray,
    q_init: np.ndarray,
    *,
    substeps: int = 10,
    damping: float = 1e-4,
    tolerance: float = 1e-14,
    max_newton: int = 50,
    scene: Any = None,
) -> tuple[np.ndarray, dict[str, object]]:
    """Track ``targets`` from ``q_init`` with damped pseudo-inverse resolved rates.

    Args:
        robot: The arm.
        targets: (n, 2) via points [m].
        q_init: (n_joints,) start configuration; the segment to the first via
            point starts at ``fk(q_init)``.
        substeps: Rate-control increments per segment (>= 1).
        damping: Damped-least-squares factor lambda [m] (>= 0).
        tolerance: Per-via-point position error [m] at which Newton stops.
        max_newton: Newton iterations at most per via point.
        scene: Obstacles (a :class:`~planar_redundant.obstacles.Scene`): each update adds the
            null-space avoidance term of :func:`planar_redundant.planning.avoid.null_space_step`
            (Maciejewski and Klein), which moves the links away from the obstacles without
            moving the tip to first order; Newton at the via points keeps it while a link is
            inside the clearance.

    Returns:
        ``(q, info)``: (n, n_joints) joints and a dict with ``nfev`` (Jacobian
        evaluations), ``nit`` and ``wall_time``.

    Raises:
        OptionsError: A bad robot, ``targets`` not a finite (n, 2) array,
            ``q_init`` not finite (n_joints,) values, or an option out of range.
    """
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    substeps, max_newton = check.integer("substeps", substeps, 1), check.integer("max_newton", max_newton, 0)
    damping, tolerance = (
        check.real(label, number, low=0, finite=True, unit="m")
        for label, number in (("damping", damping), ("tolerance", tolerance))
    )
    targets = check.array("targets", targets, (None, 2), expected="a finite (n, 2) array of via points [m]")
    q_start = check.array(
        "q_init",
        q_init,
        (robot.n_joints,),
        expected=f"finite ({robot.n_joints},) joint values for {robot.joint_names} [rad or m]",
    )
    start = time.perf_counter()
    lower, upper = robot.lower, robot.upper
    q = np.clip(q_start, lower, upper)
    x_prev = robot.fk(q)
    if (scene is None or scene.empty) and _compiled_enabled():
        return _track_compiled(robot, targets, q, x_prev, substeps, damping, tolerance, max_newton, start)
    out = np.empty((targets.shape[0], robot.n_joints))
    n_jac = 0
    for i, target in enumerate(targets):
        steps = substeps
        if scene is not None and not scene.empty:
            # Among obstacles the links must be steered around them while the tip moves: at most
            # 5 mm of tip motion per increment, so that the avoidance term keeps up.
            steps = max(substeps, int(np.ceil(np.linalg.norm(target - x_prev) / 0.005)))
        for s in range(1, steps + 1):
            x_des = x_prev + (target - x_prev) * (s / steps)
            dx_feed = (target - x_prev) / steps
            e = x_des - robot.fk(q) - dx_feed  # error to the previous increment's goal
            q = np.clip(q + _step(robot, scene, q, dx_feed + e, damping), lower, upper)
            n_jac += 1
            for _ in range(
                20 if scene is not None else 0
            ):  # extra null-space pushes while a link is inside the clearance
                if scene.min_distance(q) >= scene.clearance:
                    break
                q = np.clip(q + _step(robot, scene, q, x_des - robot.fk(q), damping), lower, upper)
                n_jac += 1
        for _ in range(max_newton):
            e = target - robot.fk(q)
            if scene is not None and scene.min_distance(q) < scene.clearance:
                q = np.clip(q + _step(robot, scene, q, e, damping), lower, upper)
                n_jac += 1
                continue
            if np.hypot(*e) <= tolerance:
                break
            # Undamped near the solution converges quadratically; keep a floor of
            # damping only where J J^T is close to singular.
            q = np.clip(
                q + _dls_step(robot.jacobian(q), e, damping * min(1.0, float(np.hypot(*e)) * 1e3)), lower, upper
            )
            n_jac += 1
        out[i] = q
        x_prev = target
    return out, {"nfev": n_jac, "nit": n_jac, "wall_time": time.perf_counter() - start}


#: Via points per call of the compiled loop: Python handles a signal (Ctrl-C) between calls.
POINTS_PER_CALL = 4096


def _compiled_enabled() -> bool:
    from planar_redundant.planning import compiled as _compiled

    return _compiled.enabled()


def _track_compiled(
    robot: PlanarRobot,
    targets: np.ndarray,
    q: np.ndarray,
    x_prev: np.ndarray,
    substeps: int,
    damping: float,
    tolerance: float,
    max_newton: int,
    start: float,
) -> tuple[np.ndarray, dict[str, object]]:
    """:func:`track` without obstacles, compiled (planar_redundant.kernels.pinv): the same iteration."""
    from planar_redundant.kernels import pinv as kernel
    from planar_redundant.planning import compiled as _compiled

    signs, a_cos, a_sin, w0, d, _ = _compiled.kinematics(robot)
    lower, upper = np.ascontiguousarray(robot.lower, dtype=float), np.ascontiguousarray(robot.upper, dtype=float)
    out = np.empty((targets.shape[0], robot.n_joints))
    q, x_prev = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(x_prev, dtype=float)
    n_jac = 0
    for first in range(0, targets.shape[0], POINTS_PER_CALL):
        piece = np.ascontiguousarray(targets[first : first + POINTS_PER_CALL], dtype=float)
        joints, updates = kernel.track(
            piece, q, x_prev, lower, upper, signs, a_cos, a_sin, w0, d,
            substeps, damping, tolerance, max_newton, MAX_STEP,
        )  # fmt: skip
        out[first : first + piece.shape[0]] = joints
        q, x_prev = joints[-1].copy(), piece[-1].copy()
        n_jac += int(updates)
    return out, {"nfev": n_jac, "nit": n_jac, "wall_time": time.perf_counter() - start}
