"""Batched inverse kinematics near a given configuration: damped Newton and path following.

Both are local: they find the solution *continuing* the configuration they
start from (the same elbow branch, the least joint change), which is what
inserting a via point between two planned ones and following a branch along a
path need. Each update is the damped least-squares step of :mod:`pinv`::

    dq = J^T (J J^T + lambda^2 I)^-1 e,     e = target - fk(q)

capped at ``MAX_STEP`` per joint and clipped into the joint limits, for a
batch of configurations at once (Jacobians from the batched kinematics, tested
against Pinocchio's).

:func:`solve` and :func:`follow` run compiled (:mod:`planar_redundant.kernels.pinv`: the same iteration row
by row, on the analytic Jacobian of the compiled kinematics) unless ``PLANAR_REDUNDANT_COMPILED=0`` or numba
is missing; :func:`solve_reference` and :func:`follow_reference` are the numpy loops, the reference the
compiled ones are tested against (tests/test_pinv_compiled.py). Rows are independent in both: a row that
makes no progress stays where it is (the numpy loop would retry the identical step).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot

__all__ = ["follow", "follow_reference", "solve", "solve_reference"]

#: Largest change of any joint in one update [rad or m], as in pinv.
MAX_STEP = 0.25


def _step(
    robot: PlanarRobot, q: np.ndarray, e: np.ndarray, damping: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    J = robot.jacobian_unchecked(q)  # (b, 2, nj)
    dq = _dls(J, e, damping)
    # Active set: a joint on a limit that the step pushes further out is frozen
    # (its Jacobian column removed) and the step recomputed with the others.
    blocked = ((q <= lower + 1e-12) & (dq < 0)) | ((q >= upper - 1e-12) & (dq > 0))
    if blocked.any():
        dq = np.where(blocked, 0.0, _dls(np.where(blocked[:, None, :], 0.0, J), e, damping))
    return dq


def _dls(J: np.ndarray, e: np.ndarray, damping: np.ndarray) -> np.ndarray:
    JJt = J @ np.swapaxes(J, 1, 2) + (damping**2)[:, None, None] * np.eye(2)
    # Least squares where an undamped J J^T is singular (a stretched arm at its reach).
    try:
        y = np.linalg.solve(JJt, e[..., None])[..., 0]
    except np.linalg.LinAlgError:
        y = np.einsum("bij,bj->bi", np.linalg.pinv(JJt), e)
    dq = np.einsum("bji,bj->bi", J, y)
    largest = np.max(np.abs(dq), axis=1, keepdims=True)
    return dq * np.minimum(1.0, MAX_STEP / np.maximum(largest, 1e-300))


def _kernel() -> Any:
    """:mod:`planar_redundant.kernels.pinv`, or None when the compiled path is off (or numba missing)."""
    from planar_redundant.optim import ga_compiled

    if not ga_compiled.enabled():
        return None
    from planar_redundant.kernels import fk, pinv

    fk.warm_up()  # after installing: compiled with the others, announced (planar_redundant.kernels.fk)
    return pinv


def _rows(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Writeable C-ordered float copies: the one array type the kernels are compiled (and cached) for."""
    from planar_redundant.optim.ga_compiled import c_array

    return c_array(np.atleast_2d(q)), c_array(lower), c_array(upper)


def solve(
    robot: PlanarRobot,
    q0: np.ndarray,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 60,
    tol: float = 1e-14,
    damping: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """Damped Newton from ``q0`` (b, n_joints) to ``targets`` (b, 2) [m], inside ``[lower, upper]``.

    Returns:
        ``(q, error)``: (b, n_joints) joints and (b,) remaining position errors [m].
    """
    kernel = _kernel()
    if kernel is None:
        return solve_reference(robot, q0, targets, lower, upper, iterations, tol, damping)
    q, lo, hi = _rows(q0, lower, upper)
    signs, a_cos, a_sin, w0, d, _ = robot.kernel_constants()
    t = np.array(np.broadcast_to(targets, (q.shape[0], 2)), dtype=float, order="C")
    return kernel.solve(q, t, lo, hi, signs, a_cos, a_sin, w0, d, int(iterations), float(tol), float(damping), MAX_STEP)


def solve_reference(
    robot: PlanarRobot,
    q0: np.ndarray,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 60,
    tol: float = 1e-14,
    damping: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`solve` as a numpy loop over the whole batch: the reference the compiled kernel is tested against."""
    q = np.clip(np.array(q0, dtype=float, copy=True), lower, upper)
    targets = np.asarray(targets, dtype=float)
    e = targets - robot.fk_unchecked(q)
    err = np.hypot(e[:, 0], e[:, 1])
    for _ in range(iterations):
        active = err > tol
        if not active.any():
            break
        # Damping fades near the solution (quadratic convergence), stays where far.
        lam = damping * np.minimum(1.0, err[active] * 1e3)
        trial = np.clip(q[active] + _step(robot, q[active], e[active], lam, lower, upper), lower, upper)
        e_trial = targets[active] - robot.fk_unchecked(trial)
        err_trial = np.hypot(e_trial[:, 0], e_trial[:, 1])
        better = err_trial < err[active]
        if not better.any():
            break
        idx = np.flatnonzero(active)[better]
        q[idx], e[idx], err[idx] = trial[better], e_trial[better], err_trial[better]
    return q, err


def follow(
    robot: PlanarRobot,
    q0: np.ndarray,
    waypoints: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 1e-14,
) -> tuple[np.ndarray, np.ndarray]:
    """Drive each configuration of ``q0`` (b, n_joints) through the tip positions ``waypoints`` (k, 2) [m] in order.

    Two Newton updates per intermediate waypoint keep the arm on its branch
    (resolved-rate tracking); the last waypoint is solved to ``tol``.

    Returns:
        ``(q, error)`` at the last waypoint: (b, n_joints) and (b,) [m].
    """
    kernel = _kernel()
    if kernel is None:
        return follow_reference(robot, q0, waypoints, lower, upper, tol)
    q, lo, hi = _rows(q0, lower, upper)
    signs, a_cos, a_sin, w0, d, _ = robot.kernel_constants()
    w = np.array(np.reshape(waypoints, (-1, 2)), dtype=float, order="C")
    return kernel.follow(q, w, lo, hi, signs, a_cos, a_sin, w0, d, float(tol), 1e-4, MAX_STEP)


def follow_reference(
    robot: PlanarRobot,
    q0: np.ndarray,
    waypoints: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 1e-14,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`follow` on the numpy :func:`solve_reference`: the reference the compiled kernel is tested against."""
    q = np.clip(np.array(q0, dtype=float, copy=True), lower, upper)
    b = q.shape[0]
    for w in waypoints[:-1]:
        q, _ = solve_reference(robot, q, np.broadcast_to(w, (b, 2)), lower, upper, iterations=2, tol=1e-9)
    return solve_reference(robot, q, np.broadcast_to(waypoints[-1], (b, 2)), lower, upper, tol=tol)
