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
into ``[lower, upper]``.

Because the pseudo-inverse is not integrable (Klein and Huang, 1983), a closed
Cartesian loop does not in general bring the joints back to where they
started: see the drift study.
"""

from __future__ import annotations

import time

import numpy as np

from planar_redundant.errors import OptionsError
from planar_redundant.robot import PlanarRobot

__all__ = ["track"]


def _dls_step(J: np.ndarray, dx: np.ndarray, damping: float) -> np.ndarray:
    # J^T (J J^T + l^2 I)^-1 dx : a 2x2 solve whatever the number of joints.
    JJt = J @ J.T + damping**2 * np.eye(J.shape[0])
    return J.T @ np.linalg.solve(JJt, dx)


def track(
    robot: PlanarRobot,
    targets: np.ndarray,
    q_init: np.ndarray,
    *,
    substeps: int = 10,
    damping: float = 1e-4,
    tolerance: float = 1e-14,
    max_newton: int = 50,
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

    Returns:
        ``(q, info)``: (n, n_joints) joints and a dict with ``nfev`` (Jacobian
        evaluations), ``nit`` and ``wall_time``.
    """
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise OptionsError("substeps", substeps, "an integer >= 1")
    if not np.isfinite(damping) or damping < 0:
        raise OptionsError("damping", damping, "a finite number >= 0 [m]")
    start = time.perf_counter()
    lower, upper = robot.lower, robot.upper
    q = np.clip(np.asarray(q_init, dtype=float), lower, upper)
    x_prev = robot.fk(q)
    out = np.empty((targets.shape[0], robot.n_joints))
    n_jac = 0
    for i, target in enumerate(targets):
        for s in range(1, substeps + 1):
            x_des = x_prev + (target - x_prev) * (s / substeps)
            dx_feed = (target - x_prev) / substeps
            e = x_des - robot.fk(q) - dx_feed  # error to the previous increment's goal
            q = np.clip(q + _dls_step(robot.jacobian(q), dx_feed + e, damping), lower, upper)
            n_jac += 1
        for _ in range(max_newton):
            e = target - robot.fk(q)
            if np.hypot(*e) <= tolerance:
                break
            # Undamped near the solution converges quadratically; keep a floor of
            # damping only where J J^T is close to singular.
            q = np.clip(q + _dls_step(robot.jacobian(q), e, damping * min(1.0, float(np.hypot(*e)) * 1e3)), lower, upper)
            n_jac += 1
        out[i] = q
        x_prev = target
    return out, {"nfev": n_jac, "nit": n_jac, "wall_time": time.perf_counter() - start}
