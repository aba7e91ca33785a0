"""Compiled (numba) resolved-rate tracking: :func:`planar_redundant.planning.pinv.track` without obstacles.

The same iteration as the Python loop of :mod:`planar_redundant.planning.pinv` (damped least squares
on the closed-loop rate equation, ``substeps`` increments per segment, Newton at the via points,
joint limits by projection, each update capped at ``MAX_STEP``), on the forward kinematics of
:mod:`planar_redundant.kernels.fk`' module docstring and its analytic Jacobian::

    Phi_k = sum_{j<=k} s_j q_j
    p     = w_0 + sum_k (cos Phi_k a_cos_k + sin Phi_k a_sin_k) + sum_{k prismatic} q_k R(Phi_{k-1}) d_k
    dp/dq_j = s_j sum_{k>=j} g_k + [j prismatic] R(Phi_{j-1}) d_j,
    g_k   = -sin Phi_k a_cos_k + cos Phi_k a_sin_k + [k+1 prismatic] q_{k+1} R'(Phi_k) d_{k+1}

(``R(phi)`` the plane rotation, ``R' = dR/dphi``): one pass forward for the angles and one
backward for the suffix sums, O(n_joints) per Jacobian. Each update is a 2x2 solve (Cramer's
rule; the pseudo-inverse of the symmetric 2x2 matrix when it is singular, as ``lstsq`` would
give). The Jacobian is tested against Pinocchio's (``PlanarRobot.jacobian``) and the tracked
joints against the Python loop (tests/test_pinv_compiled.py).

Why: the Python loop costs about 0.1-0.3 ms per update (Pinocchio's Jacobian through its
checks, numpy's small-array calls); 100,000 via points take 11 updates each. Compiled, an
update costs about a microsecond, and the time stays linear in the via points.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["jacobian", "track"]

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _tip_and_jacobian(
    q: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    J: np.ndarray,
    phi: np.ndarray,
) -> tuple[float, float]:
    """The tip ``(x, y)`` [m] of ``q (n,)``, and its Jacobian written into ``J (2, n)``; ``phi (n,)`` scratch."""
    n = q.shape[0]
    x, y = w0[0], w0[1]
    angle = 0.0
    c_prev, s_prev = 1.0, 0.0  # cos, sin of Phi_{k-1} (Phi_{-1} = 0)
    for k in range(n):
        if d[k, 0] != 0.0 or d[k, 1] != 0.0:
            x += q[k] * (c_prev * d[k, 0] - s_prev * d[k, 1])
            y += q[k] * (s_prev * d[k, 0] + c_prev * d[k, 1])
        angle += signs[k] * q[k]
        phi[k] = angle
        c, s = math.cos(angle), math.sin(angle)
        x += c * a_cos[k, 0] + s * a_sin[k, 0]
        y += c * a_cos[k, 1] + s * a_sin[k, 1]
        c_prev, s_prev = c, s
    gx = gy = 0.0  # suffix sums of g_k
    for k in range(n - 1, -1, -1):
        c, s = math.cos(phi[k]), math.sin(phi[k])
        gx += -s * a_cos[k, 0] + c * a_sin[k, 0]
        gy += -s * a_cos[k, 1] + c * a_sin[k, 1]
        if k + 1 < n and (d[k + 1, 0] != 0.0 or d[k + 1, 1] != 0.0):
            # q_{k+1} R'(Phi_k) d_{k+1}: R' rotates by Phi_k + 90 degrees
            gx += q[k + 1] * (-s * d[k + 1, 0] - c * d[k + 1, 1])
            gy += q[k + 1] * (c * d[k + 1, 0] - s * d[k + 1, 1])
        J[0, k] = signs[k] * gx
        J[1, k] = signs[k] * gy
        if d[k, 0] != 0.0 or d[k, 1] != 0.0:
            cp, sp = (math.cos(phi[k - 1]), math.sin(phi[k - 1])) if k > 0 else (1.0, 0.0)
            J[0, k] += cp * d[k, 0] - sp * d[k, 1]
            J[1, k] += sp * d[k, 0] + cp * d[k, 1]
    return x, y


@_jit
def jacobian(
    q: np.ndarray, signs: np.ndarray, a_cos: np.ndarray, a_sin: np.ndarray, w0: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(tip (2,), J (2, n))`` of one configuration ``q (n,)``: for the tests against Pinocchio."""
    n = q.shape[0]
    J = np.zeros((2, n))
    x, y = _tip_and_jacobian(q, signs, a_cos, a_sin, w0, d, J, np.zeros(n))
    return np.array([x, y]), J


@_jit
def _dls_update(J: np.ndarray, ex: float, ey: float, damping: float, max_step: float, dq: np.ndarray) -> None:
    """``dq = J^T (J J^T + damping^2 I)^-1 e``, scaled down to at most ``max_step`` per joint."""
    n = J.shape[1]
    a = b = c = 0.0  # J J^T = [[a, b], [b, c]]
    for k in range(n):
        a += J[0, k] * J[0, k]
        b += J[0, k] * J[1, k]
        c += J[1, k] * J[1, k]
    a += damping * damping
    c += damping * damping
    det = a * c - b * b
    if det != 0.0 and math.isfinite(det):
        ux = (c * ex - b * ey) / det
        uy = (a * ey - b * ex) / det
    else:
        # Singular: the least-squares solution (the pseudo-inverse of the symmetric matrix),
        # eigenvalues below eps * 2 * the largest dropped, as numpy's lstsq with rcond=None.
        tr = a + c
        root = math.sqrt(max((a - c) * (a - c) / 4.0 + b * b, 0.0))
        big = tr / 2.0 + root
        ux = uy = 0.0
        if big > 0.0:
            # the eigenvector of the largest eigenvalue
            if abs(b) > 0.0:
                vx, vy = big - c, b
            elif a >= c:
                vx, vy = 1.0, 0.0
            else:
                vx, vy = 0.0, 1.0
            norm = math.hypot(vx, vy)
            vx, vy = vx / norm, vy / norm
            small = tr / 2.0 - root
            cut = 2.220446049250313e-16 * 2.0 * big
            p = (vx * ex + vy * ey) / big
            ux, uy = p * vx, p * vy
            if small > cut:
                wx, wy = -vy, vx
                p2 = (wx * ex + wy * ey) / small
                ux += p2 * wx
                uy += p2 * wy
    largest = 0.0
    for k in range(n):
        dq[k] = J[0, k] * ux + J[1, k] * uy
        largest = max(largest, abs(dq[k]))
    if largest > max_step:
        scale = max_step / largest
        for k in range(n):
            dq[k] *= scale


@_jit
def _clip_add(q: np.ndarray, dq: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    for k in range(q.shape[0]):
        q[k] = min(max(q[k] + dq[k], lower[k]), upper[k])


@_jit
def track(
    targets: np.ndarray,
    q_start: np.ndarray,
    x_start: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    substeps: int,
    damping: float,
    tolerance: float,
    max_newton: int,
    max_step: float,
) -> tuple[np.ndarray, int]:
    """``(q (m, n), updates)``: the joints at each of ``targets (m, 2)`` [m], from ``q_start (n,)``
    (within the limits) and the segment start ``x_start (2,)`` [m] (the tip of ``q_start``, or the
    previous via point when a long path is tracked in pieces)."""
    n = q_start.shape[0]
    q = q_start.copy()
    J = np.zeros((2, n))
    phi = np.zeros(n)
    dq = np.zeros(n)
    out = np.empty((targets.shape[0], n))
    px, py = x_start[0], x_start[1]
    updates = 0
    for i in range(targets.shape[0]):
        tx, ty = targets[i, 0], targets[i, 1]
        fx, fy = (tx - px) / substeps, (ty - py) / substeps  # the feed-forward increment
        for s in range(1, substeps + 1):
            frac = s / substeps
            desx, desy = px + (tx - px) * frac, py + (ty - py) * frac
            x, y = _tip_and_jacobian(q, signs, a_cos, a_sin, w0, d, J, phi)
            ex, ey = desx - x - fx, desy - y - fy  # error to the previous increment's goal
            _dls_update(J, fx + ex, fy + ey, damping, max_step, dq)
            _clip_add(q, dq, lower, upper)
            updates += 1
        for _ in range(max_newton):
            x, y = _tip_and_jacobian(q, signs, a_cos, a_sin, w0, d, J, phi)
            ex, ey = tx - x, ty - y
            err = math.hypot(ex, ey)
            if err <= tolerance:
                break
            # Undamped near the solution (quadratic convergence); damped where J J^T is near singular.
            _dls_update(J, ex, ey, damping * min(1.0, err * 1e3), max_step, dq)
            _clip_add(q, dq, lower, upper)
            updates += 1
        for k in range(n):
            out[i, k] = q[k]
        px, py = tx, ty
    return out, updates


# -- inverse kinematics near a configuration (planar_redundant.paths.ik, compiled) ----------------
@_jit
def _solve_row(
    q: np.ndarray,
    tx: float,
    ty: float,
    lower: np.ndarray,
    upper: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    iterations: int,
    tol: float,
    damping: float,
    max_step: float,
    work: np.ndarray,
) -> float:
    """Damped Newton of one configuration ``q (n,)`` (clipped into the limits, updated in place) to the tip
    target ``(tx, ty)`` [m]: :func:`planar_redundant.paths.ik.solve_reference`'s iteration for one row.
    Returns the remaining position error [m]. ``work (7, n)`` is scratch."""
    n = q.shape[0]
    J, Jt, phi, dq, trial = work[0:2], work[2:4], work[4], work[5], work[6]
    for k in range(n):
        q[k] = min(max(q[k], lower[k]), upper[k])
    x, y = _tip_and_jacobian(q, signs, a_cos, a_sin, w0, d, J, phi)
    ex, ey = tx - x, ty - y
    err = math.hypot(ex, ey)
    for _ in range(iterations):
        if err <= tol:
            break
        # Damping fades near the solution (quadratic convergence), stays where far.
        lam = damping * min(1.0, err * 1e3)
        _dls_update(J, ex, ey, lam, max_step, dq)
        # Active set: a joint on a limit that the step pushes further out is frozen (its Jacobian
        # column removed, so its step is 0) and the step recomputed with the others.
        blocked = False
        for k in range(n):
            frozen = (q[k] <= lower[k] + 1e-12 and dq[k] < 0.0) or (q[k] >= upper[k] - 1e-12 and dq[k] > 0.0)
            Jt[0, k] = 0.0 if frozen else J[0, k]
            Jt[1, k] = 0.0 if frozen else J[1, k]
            blocked = blocked or frozen
        if blocked:
            _dls_update(Jt, ex, ey, lam, max_step, dq)
        for k in range(n):
            trial[k] = min(max(q[k] + dq[k], lower[k]), upper[k])
        x, y = _tip_and_jacobian(trial, signs, a_cos, a_sin, w0, d, Jt, phi)
        tex, tey = tx - x, ty - y
        terr = math.hypot(tex, tey)
        if not terr < err:  # no progress: this row stays (the numpy loop would retry the same step)
            break
        for k in range(n):
            q[k] = trial[k]
            J[0, k], J[1, k] = Jt[0, k], Jt[1, k]
        ex, ey, err = tex, tey, terr
    return err


@_jit
def solve(
    q0: np.ndarray,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    iterations: int,
    tol: float,
    damping: float,
    max_step: float,
) -> tuple[np.ndarray, np.ndarray]:
    """``(q (b, n), error (b,))``: each row of ``q0 (b, n)`` driven to its target of ``targets (b, 2)`` [m]."""
    b, n = q0.shape
    q = q0.copy()
    err = np.empty(b)
    work = np.zeros((7, n))
    for r in range(b):
        err[r] = _solve_row(q[r], targets[r, 0], targets[r, 1], lower, upper, signs, a_cos, a_sin, w0, d,
                            iterations, tol, damping, max_step, work)  # fmt: skip
    return q, err


@_jit
def follow(
    q0: np.ndarray,
    waypoints: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    tol: float,
    damping: float,
    max_step: float,
) -> tuple[np.ndarray, np.ndarray]:
    """``(q (b, n), error (b,))``: each row of ``q0 (b, n)`` driven through ``waypoints (k, 2)`` [m] in order, two
    Newton updates per intermediate waypoint (to 1e-9 m) and the last solved to ``tol`` (60 updates at most)."""
    b, n = q0.shape
    q = q0.copy()
    err = np.empty(b)
    work = np.zeros((7, n))
    last = waypoints.shape[0] - 1
    for r in range(b):
        row = q[r]
        for w in range(last):
            _solve_row(row, waypoints[w, 0], waypoints[w, 1], lower, upper, signs, a_cos, a_sin, w0, d,
                       2, 1e-9, damping, max_step, work)  # fmt: skip
        err[r] = _solve_row(row, waypoints[last, 0], waypoints[last, 1], lower, upper, signs, a_cos, a_sin, w0, d,
                            60, tol, damping, max_step, work)  # fmt: skip
    return q, err
