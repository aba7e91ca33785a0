"""Shape-preserving piecewise quintic Hermite joint paths: zero acceleration at rest, and a C2 scheme.

A :class:`~planar_redundant.motion.Motion`'s joint path is given on each knot interval
``[s_k, s_k+1]`` (``h = s_k+1 - s_k``, ``u = (s - s_k) / h``) by its values, slopes and
second derivatives at both ends. It is evaluated as the cubic Hermite through the values
and slopes plus two quintic corrections that change only the second derivatives::

    q(s) = cubic(u) + h^2 (e0 f0(u) + e1 f1(u)),   f0 = u^2 (1-u)^3 / 2,   f1 = u^3 (1-u)^2 / 2

``f0`` and ``f1`` have zero value and slope at both ends, ``f0'' = 1, 0`` and ``f1'' = 0, 1`` at
``u = 0, 1`` (derivatives in ``u``), so ``e0`` / ``e1`` are what the path's ``q''`` adds to the
cubic's own at the interval's ends. Where ``e = 0`` the interval *is* the cubic, bit for bit.

Two schemes (both monotone on every knot interval, so a joint never leaves the range of its two
knot values: a motion whose via points respect the joint limits respects them at every instant):

``rest_ends`` (the default motion, C1). Fritsch-Carlson slopes (PCHIP), cubic on every interval
but the first and the last, which are quintic with zero second derivative at both of their ends.
The arm starts and ends at rest *with zero acceleration*: the cubic's ``q''(0) = 6 (q1 - q0) / h^2
- 2 m1 / h`` is a step at t = 0 for a path-timed export (5.2 rad/s^2 on the paper's line). In
normalised form (``P(u) = (q - q0) / (q1 - q0)``, ``beta = m1 h / (q1 - q0)``) the first interval
is ``P'(u) = 30 u^2 (1-u)^2 + beta u^2 (-12 + 28 u - 15 u^2)``, non-negative on [0, 1] iff
``beta <= 2.5`` (the binding point is ``u -> 0``); PCHIP's slopes reach 3, so the slope at the
second knot is clamped to ``2.5 |delta|`` (which keeps the next cubic in Fritsch-Carlson's
``[0, 3]^2`` box). The last interval likewise.

``c2`` (asked for by ``jerk=``). One second derivative ``c_k`` per knot, shared by both of its
intervals: ``q, q', q''`` are continuous, so the acceleration is continuous along any C2 timing law.
The ends are *open* (the spline's slopes there): a path at rest in ``s`` (``q' = 0`` at its ends)
is a singular parametrisation that TOPP-RA crosses with a huge ``sd`` (jerks of 1e5 rad/s^3 on the
paper's line); the motion starts and ends at rest through its timing law instead (``sd = sdd = 0``
there, :mod:`planar_redundant.motion.jerk`).
- slopes and second derivatives: the not-a-knot C2 cubic spline's at the knots (accurate to O(h^3)
  and O(h^2) on smooth data, so that the third derivative stays that of the data as via points get
  denser, which the jerk needs; a straight line through 2 knots), then limited:
- slopes are zero where PCHIP's are (a local extremum or a flat step: the secants differ in sign)
  and where the spline's sign disagrees with a neighbouring secant, and clamped to
  ``|m_k| <= (15/7) min(|delta_k-1|, |delta_k|)``. With zero second derivatives the quintic's
  ``P'(u) = 30 u^2 (1-u)^2 + alpha A(u) + beta B(u)`` is linear in ``(alpha, beta)``; the set where
  it is >= 0 on [0, 1] is convex, and contains the square ``[0, 15/7]^2`` (its corners:
  ``(15/7, 15/7)`` binds at ``u = 1/2``: ``1.875 (1 - a) + a >= 0``).
- second derivatives are zero next to a flat step (a pause holds still) and where their sign would
  leave a zero-slope knot the wrong way (> 0 at a maximum). ``P'`` adds ``g0 f0'(u) + g1 f1'(u)``
  (``g = c h / delta``), again linear: each interval's largest scale ``lambda <= 1`` of its two ``g``
  that keeps ``P' >= 0.1 x`` its zero-curvature value (sampled on 64 points) scales the curvature at
  both of its knots (the smaller of two neighbours), repeated until every interval passes a check
  on 257 points; an interval that still fails gets zero curvature at its knots (always monotone:
  the square above).
"""

from __future__ import annotations

import numpy as np

__all__ = ["C2_BOX", "END_BOX", "c2_scheme", "cubic_curvatures", "quintic_basis", "rest_ends"]

#: Largest ``|m| / |delta|`` of a zero-curvature quintic interval with both slopes free (module docstring).
C2_BOX = 15.0 / 7.0
#: Largest ``|m| / |delta|`` at the inner end of a quintic end interval that starts at rest with zero curvature.
END_BOX = 2.5
#: Rounds of the curvature limiter (module docstring).
LIMIT_ROUNDS = 12
#: Intervals per chunk of the limiter (memory: chunk x joints x samples).
CHUNK = 2048


def cubic_curvatures(knots: np.ndarray, q: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """(m-1, 2, n_joints) the cubic Hermite's own ``d^2q/ds^2`` at the start and end of each knot interval."""
    h = np.diff(knots)[:, None]
    d = q[:-1] - q[1:]
    m0, m1 = slopes[:-1] * h, slopes[1:] * h
    start = (-6.0 * d - 4.0 * m0 - 2.0 * m1) / h**2
    end = (6.0 * d + 2.0 * m0 + 4.0 * m1) / h**2
    return np.stack([start, end], axis=1)


def quintic_basis(u: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """``(f0, f1)`` or their ``order``-th derivative (0..3) in ``u``: the second-derivative corrections."""
    if order == 0:
        u2 = u * u
        return 0.5 * u2 * (1 - u) ** 3, 0.5 * u2 * u * (1 - u) ** 2
    if order == 1:
        return 0.5 * u * (1 - u) ** 2 * (2 - 5 * u), 0.5 * u * u * (1 - u) * (3 - 5 * u)
    if order == 2:
        return 1 - 9 * u + 18 * u**2 - 10 * u**3, 3 * u - 12 * u**2 + 10 * u**3
    if order == 3:
        return -9 + 36 * u - 30 * u**2, 3 - 24 * u + 30 * u**2
    raise ValueError(order)


def _clamp(slopes: np.ndarray, bound: np.ndarray) -> np.ndarray:
    return np.sign(slopes) * np.minimum(np.abs(slopes), bound)


def rest_ends(knots: np.ndarray, q: np.ndarray, slopes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(slopes, curvatures)`` of the default scheme: cubic inside, zero-curvature quintic end intervals."""
    slopes = np.array(slopes, dtype=float, copy=True)
    delta = np.abs(np.diff(q, axis=0) / np.diff(knots)[:, None])
    if knots.size > 2:
        # The second knot is the inner end of the first interval (and of the last when m = 3).
        slopes[1] = _clamp(slopes[1], END_BOX * (delta[0] if knots.size > 3 else np.minimum(delta[0], delta[1])))
        slopes[-2] = _clamp(slopes[-2], END_BOX * delta[-1])
    curvatures = cubic_curvatures(knots, q, slopes)
    curvatures[0] = 0.0
    curvatures[-1] = 0.0
    return slopes, curvatures


def _scale_limits(h: np.ndarray, delta: np.ndarray, m: np.ndarray, c: np.ndarray, samples: int, margin: float) -> np.ndarray:
    """(m-1, n) each interval's largest scale in [0, 1] of its two curvatures keeping ``P' >= margin x`` the
    zero-curvature ``P'`` on ``samples`` points (1 on flat intervals, whose curvatures are zero)."""
    u = np.linspace(0.0, 1.0, samples + 2)[1:-1]
    H0 = 30 * u**2 * (1 - u) ** 2
    A = 1 - 18 * u**2 + 32 * u**3 - 15 * u**4
    B = -12 * u**2 + 28 * u**3 - 15 * u**4
    F0, F1 = quintic_basis(u, 1)
    out = np.ones_like(delta)
    for a in range(0, delta.shape[0], CHUNK):
        b = min(a + CHUNK, delta.shape[0])
        d = delta[a:b]
        moving = d != 0
        safe = np.where(moving, d, 1.0)
        alpha, beta = m[a:b] / safe, m[a + 1 : b + 1] / safe
        g0, g1 = c[a:b] * h[a:b] / safe, c[a + 1 : b + 1] * h[a:b] / safe
        base = H0 + alpha[..., None] * A + beta[..., None] * B  # (k, n, samples), >= 0 in the slope box
        G = g0[..., None] * F0 + g1[..., None] * F1
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(G < 0, (1.0 - margin) * base / -G, np.inf)
        lam = np.clip(ratio.min(axis=-1), 0.0, 1.0)
        out[a:b] = np.where(moving, lam, 1.0)
    return out


def c2_scheme(knots: np.ndarray, q: np.ndarray, slopes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(slopes, curvatures)`` of the C2 scheme (module docstring); ``slopes`` (m, n) are PCHIP's, whose zeros
    (local extrema, flat steps) are kept. The ends are open: the rest-to-rest ends come from the timing law."""
    from scipy.interpolate import CubicSpline

    h = np.diff(knots)[:, None]
    delta = np.diff(q, axis=0) / h
    pchip = np.asarray(slopes, dtype=float)
    spline = CubicSpline(knots, q, axis=0, bc_type="not-a-knot")
    m, c = spline(knots, 1), spline(knots, 2)
    left = np.vstack([delta[:1], delta])  # the secant on each side of each knot (the ends: their one secant)
    right = np.vstack([delta, delta[-1:]])
    agrees = (np.sign(m) == np.sign(left)) & (np.sign(m) == np.sign(right))
    if knots.size > 2:
        agrees[1:-1] &= pchip[1:-1] != 0
    slopes = _clamp(np.where(agrees, m, 0.0), C2_BOX * np.minimum(np.abs(left), np.abs(right)))
    # At a knot with zero slope the curvature must bend towards both neighbours (<= 0 at a maximum).
    wrong = (slopes == 0) & ((left * c > 0) | (right * c < 0))
    c[wrong] = 0.0
    flat = delta == 0.0
    c[:-1][flat] = 0.0
    c[1:][flat] = 0.0
    for round_ in range(LIMIT_ROUNDS + knots.size):
        strict = _scale_limits(h, delta, slopes, c, 257, 0.0)
        if np.all(strict >= 1.0):
            break
        if round_ >= LIMIT_ROUNDS:  # zero curvature where it still fails (ends when all are zero: the square)
            bad = strict < 1.0
            c[:-1][bad] = 0.0
            c[1:][bad] = 0.0
            continue
        lam = _scale_limits(h, delta, slopes, c, 64, 0.1)
        knot = np.ones_like(c)
        knot[:-1] = np.minimum(knot[:-1], lam)
        knot[1:] = np.minimum(knot[1:], lam)
        c = c * knot
    return slopes, np.stack([c[:-1], c[1:]], axis=1)
