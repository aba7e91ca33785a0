"""Closed-form peaks of a motion's joint path per knot interval (the piecewise-cubic Hermite of
:class:`~planar_redundant.Motion`): the largest |dq/ds| and |d^2q/ds^2| on each interval and where.

Used by the contract's check (:mod:`planar_redundant.planning.contract`) and the slow-down
(:mod:`planar_redundant.motion.slow_down`): at the identity timing law (a path-timed motion) ``s`` is ``t``.
"""

from __future__ import annotations

import numpy as np

from planar_redundant.motion.motion import Motion

__all__ = ["QUINTIC_SAMPLES", "interval_peaks"]

#: Samples per quintic knot interval of the closed-form peaks (then refined by a golden-section search).
QUINTIC_SAMPLES = 257


def interval_peaks(motion: Motion) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per knot interval of the joint path (in the path parameter, i.e. at the identity timing law):
    ``(qd_peak, qd_u, qdd_peak, qdd_u)``, each (m - 1, n_joints): the largest |dq/ds|, |d^2q/ds^2| on the
    interval and where (the fraction ``u`` of the interval), in closed form (module docstring)."""
    # On [s_k, s_k+1], h = s_k+1 - s_k, with M0 = h m_k, M1 = h m_k+1 and d = q_k - q_k+1, the Hermite
    # derivative (Motion.path, order 1) is qd(u) h = (6u^2 - 6u) d + (3u^2 - 4u + 1) M0 + (3u^2 - 2u) M1
    # = a u^2 + b u + c with a = 6d + 3M0 + 3M1, b = -6d - 4M0 - 2M1, c = M0.
    s, q, m = motion.knots, motion.q, motion.slopes
    h = np.diff(s)[:, None]
    d = q[:-1] - q[1:]
    m0, m1 = m[:-1] * h, m[1:] * h
    a, b, c = 6 * d + 3 * m0 + 3 * m1, -6 * d - 4 * m0 - 2 * m1, m0
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(a != 0, -b / (2 * a), 0.0)
    vertex = np.where((vertex > 0) & (vertex < 1), vertex, 0.0)
    candidates = np.stack([np.zeros_like(a), np.ones_like(a), vertex])  # (3, k, n)
    values = np.abs(a * candidates**2 + b * candidates + c) / h
    which = np.argmax(values, axis=0)
    qd_peak = np.take_along_axis(values, which[None], 0)[0]
    qd_u = np.take_along_axis(candidates, which[None], 0)[0]
    # qdd(u) h^2 = (12u - 6) d + (6u - 4) M0 + (6u - 2) M1: linear, extreme at u = 0 or 1 (one-sided at knots).
    acc = np.stack([np.abs(-6 * d - 4 * m0 - 2 * m1), np.abs(6 * d + 2 * m0 + 4 * m1)]) / h**2
    acc_which = np.argmax(acc, axis=0)
    qdd_peak, qdd_u = np.take_along_axis(acc, acc_which[None], 0)[0], acc_which.astype(float)
    quintic = np.flatnonzero(np.any(motion._excess != 0.0, axis=(1, 2)))
    for a in range(0, quintic.size, 1024):
        rows = quintic[a : a + 1024]
        for order, peak, where in ((1, qd_peak, qd_u), (2, qdd_peak, qdd_u)):
            peak[rows], where[rows] = _sampled_peaks(motion, rows, order)
    return qd_peak, qd_u, qdd_peak, qdd_u


def _sampled_peaks(motion: Motion, rows: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(len(rows), n_joints) the largest |d^order q / ds^order| on knot intervals ``rows`` and where (``u``)."""
    # On a quintic interval the joint path is a polynomial of degree 5 in u = (s - s_k) / h (the cubic
    # Hermite plus h^2 (e0 f0(u) + e1 f1(u)), planar_redundant.motion.hermite), so its order-th derivative
    # is one of degree 5 - order: its coefficients are solved from the path's own values at 6 - order
    # Chebyshev nodes (a well-conditioned Vandermonde system), and the search below runs on that
    # polynomial (Horner: a few array operations per step, not a path evaluation). The peak returned is
    # the path's own value where the search ends.
    degree = 5 - order
    nodes = 0.5 - 0.5 * np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))
    k0, h = motion.knots[rows], np.diff(motion.knots)[rows]
    at_nodes = motion.path((k0[:, None] + nodes[None, :] * h[:, None]).ravel(), order, np.repeat(rows, nodes.size))
    n = at_nodes.shape[1]
    vander = np.vander(nodes, degree + 1, increasing=True)  # (nodes, powers)
    coef = np.linalg.solve(vander, at_nodes.reshape(rows.size, nodes.size, n).transpose(1, 0, 2).reshape(nodes.size, -1))
    coef = coef.reshape(degree + 1, rows.size, n)  # coef[p]: the coefficient of u^p

    def poly(x: np.ndarray) -> np.ndarray:  # |p(x)|, x (rows, n) or (S,) -> (rows, S, n)
        x = x[None, :, None] if x.ndim == 1 else x
        c = coef if x.ndim == 2 else coef[:, :, None, :]
        out = c[degree]
        for p in range(degree - 1, -1, -1):
            out = out * x + c[p]
        return np.abs(out)

    u = np.linspace(0.0, 1.0, QUINTIC_SAMPLES)
    i = np.argmax(poly(u), axis=1)  # (rows, n)
    # Refined by golden-section search between the best sample's neighbours (|q^(order)| is smooth and
    # unimodal there at this density), each joint at its own u: the peak and where, to rounding.
    lo, hi = u[np.clip(i - 1, 0, u.size - 1)], u[np.clip(i + 1, 0, u.size - 1)]
    g = (np.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = poly(x1), poly(x2)
    for _ in range(48):
        left = f1 > f2
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
        x2n, x1n = np.where(left, x1, lo + g * (hi - lo)), np.where(left, hi - g * (hi - lo), x2)
        f2, f1 = np.where(left, f1, poly(x2n)), np.where(left, poly(x1n), f2)
        x1, x2 = x1n, x2n
    # The path's own values at the search's end and at the best sample (one evaluation), the larger kept.
    x = np.stack([0.5 * (lo + hi), u[i]])  # (2, rows, n)
    s = (k0[None, :, None] + x * h[None, :, None]).ravel()
    joint = np.broadcast_to(np.arange(n), x.shape).ravel()
    exact = np.abs(motion.path(s, order, np.broadcast_to(rows[None, :, None], x.shape).ravel())[np.arange(s.size), joint])
    exact = exact.reshape(x.shape)
    better = exact[0] > exact[1]
    return np.where(better, exact[0], exact[1]), np.where(better, x[0], x[1])
