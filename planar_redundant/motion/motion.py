"""The motion the arm executes: a joint-space path ``q(s)`` and a timing law ``s(t)``.

A plan fixes the joints at its via points; :class:`Motion` says what happens in
between and how fast. It is the one source of truth for playback, figures,
export and every check of limits and deviation (``Plan.sample``).

Joint path
----------
Each joint is a piecewise cubic Hermite polynomial in the path parameter ``s``
through the knots ``(s_k, q_k)`` with slopes ``m_k = dq/ds``. On the knot
interval ``[s_k, s_k+1]``, ``h = s_k+1 - s_k``, ``u = (s - s_k) / h``::

    q(s) = h00(u) q_k + h10(u) h m_k + h01(u) q_k+1 + h11(u) h m_k+1
    h00 = 2u^3 - 3u^2 + 1   h10 = u^3 - 2u^2 + u   h01 = -2u^3 + 3u^2   h11 = u^3 - u^2

The slopes are Fritsch and Carlson's monotone ones (SciPy's PCHIP) with zero
slope at both ends (the arm starts and ends at rest). Monotone cubic Hermite
interpolation never overshoots its data: on every knot interval each joint
stays between its two knot values, so a motion whose via points respect the
joint limits respects them at every instant, not only at the via points (a C2
cubic spline overshoots; its playback of a 20-point plan left a +-149 degree
wrist limit in 14 of 151 frames). Where a joint does not change over an
interval (a pause: a repeated via point), both slopes are zero and the joint
is constant there: the arm holds still. The price is C1 instead of C2: the
acceleration is bounded but may jump at knots.

The first and last knot intervals are quintic instead, with zero ``q''`` at both of
their ends (:mod:`planar_redundant.motion.hermite`): the arm starts and ends at rest with zero
acceleration, also at the path's own times (a cubic's ``q''(0)`` is a step at t = 0).
``Motion.through(..., smooth=True)`` builds the C2 scheme instead (one ``q''`` per knot,
shared by both of its intervals, still monotone on every interval): with a C2 timing law
the acceleration is continuous along the whole motion (``jerk=``, :mod:`planar_redundant.motion.jerk`).
In general each interval stores ``q''`` at both of its ends (``curvatures``) and is the
cubic Hermite plus two quintic corrections (exactly the cubic where they are zero).

Continuous joints (no limits) are unwrapped before interpolation (whole turns
added so that no step exceeds pi), so that a wrap from +pi to -pi does not spin
the link a full turn. Revolute joints with limits are not: their limits are
physical stops, and the motion stays inside them.

Timing law
----------
``s(t)`` is piecewise quadratic on a grid ``(s_j, t_j, sd_j)`` with constant
path acceleration on each interval, as TOPP-RA's solution is (``sd^2`` linear
in ``s``)::

    sdd_j = (sd_j+1^2 - sd_j^2) / (2 (s_j+1 - s_j)),   t_j+1 - t_j = 2 (s_j+1 - s_j) / (sd_j + sd_j+1)
    s(t) = s_j + sd_j tau + sdd_j tau^2 / 2,   tau = t - t_j

The identity law (``s = t``: grid ``[s_0, s_end]`` with ``sd = 1``) is the
motion at the path's own times.

A C2 law (``grid_sdd`` given, :mod:`planar_redundant.motion.jerk`) has the path acceleration
linear in time on each grid interval instead (constant path jerk ``r_j``), continuous
across grid points::

    r_j = (sdd_j+1 - sdd_j) / (t_j+1 - t_j),   s(t) = s_j + sd_j tau + sdd_j tau^2 / 2 + r_j tau^3 / 6

Then, by the chain rule::

    qd = q'(s) sd,    qdd = q''(s) sd^2 + q'(s) sdd,    qddd = q'''(s) sd^3 + 3 q''(s) sd sdd + q'(s) sddd
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planar_redundant._validate import real
from planar_redundant.errors import OptionsError
from planar_redundant.motion.hermite import c2_scheme, cubic_curvatures, quintic_basis, rest_ends

__all__ = ["Motion", "monotone_slopes"]


def monotone_slopes(s: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes dq/ds at the knots, zero at both ends (rest to rest).

    Args:
        s: (m,) strictly increasing knots.
        q: (m, n_joints) values at the knots.

    Returns:
        (m, n_joints) slopes; zero wherever the data has a local extremum or a flat step.
    """
    s = np.asarray(s, dtype=float)
    q = np.asarray(q, dtype=float)
    slopes = np.zeros_like(q)
    if s.size == 2:
        return slopes
    # Fritsch and Carlson (1980) with Brodlie's weights, as SciPy's PchipInterpolator:
    # secants delta_k = (q_k+1 - q_k) / h_k; at an interior knot the slope is 0 where the
    # secants on either side differ in sign (or one is 0: a local extremum or a flat step),
    # else the weighted harmonic mean 1 / m_k = (w1 / delta_k-1 + w2 / delta_k) / (w1 + w2),
    # w1 = 2 h_k + h_k-1, w2 = h_k + 2 h_k-1, which keeps every interval monotone.
    h = np.diff(s)[:, None]
    delta = np.diff(q, axis=0) / h
    left, right = delta[:-1], delta[1:]
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same_sign = (left * right) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / left + w2 / right)
    slopes[1:-1] = np.where(same_sign, harmonic, 0.0)
    slopes[0] = 0.0
    slopes[-1] = 0.0
    # Flat steps give exactly zero slopes at both ends (a pause holds still);
    # PCHIP does that already, this removes the last rounding.
    flat = np.diff(q, axis=0) == 0.0
    slopes[:-1][flat] = 0.0
    slopes[1:][flat] = 0.0
    return slopes


@dataclass(frozen=True, eq=False)
class Motion:
    """Joint path ``q(s)`` (piecewise Hermite) and timing law ``s(t)`` (piecewise constant or linear path acceleration).

    Attributes:
        knots: (m,) strictly increasing path parameter at the knots (the original via point times [s]).
        q: (m, n_joints) joints at the knots [rad or m].
        slopes: (m, n_joints) dq/ds at the knots.
        grid_s: (K,) path parameter at the timing grid points, from ``knots[0]`` to ``knots[-1]``.
        grid_t: (K,) times at the grid points [s], from 0.
        grid_sd: (K,) path velocity ds/dt at the grid points (>= 0).
        curvatures: (m-1, 2, n_joints) d^2q/ds^2 at the start and end of each knot interval; None (the
            default): the cubic Hermite's own (a cubic on every interval).
        grid_sdd: (K,) path acceleration at the grid points of a C2 timing law (linear in t on each grid
            interval); None (the default): constant on each interval, from ``grid_s`` and ``grid_sd``.
    """

    knots: np.ndarray
    q: np.ndarray
    slopes: np.ndarray
    grid_s: np.ndarray
    grid_t: np.ndarray
    grid_sd: np.ndarray
    curvatures: np.ndarray | None = None
    grid_sdd: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("knots", "q", "slopes", "grid_s", "grid_t", "grid_sd"):
            arr = np.array(getattr(self, name), dtype=float, copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        cubic = None
        if self.q.ndim == 2 and self.slopes.shape == self.q.shape and self.knots.shape == (self.q.shape[0],):
            cubic = cubic_curvatures(self.knots, self.q, self.slopes)
        curv = cubic if self.curvatures is None else np.array(self.curvatures, dtype=float, copy=True)
        if cubic is None or curv is None or curv.shape != cubic.shape:
            raise OptionsError(
                "curvatures", None if curv is None else curv.shape, "(m - 1, 2, n_joints) for (m, n_joints) joints"
            )
        if not np.all(np.isfinite(curv)):
            raise OptionsError("curvatures", "non-finite values", "finite second derivatives")
        # What each interval adds to its cubic's q'' at its ends (zero on cubic intervals): Motion.path.
        excess = curv - cubic
        excess[curv == cubic] = 0.0
        for name, arr in (("curvatures", curv), ("_excess", excess)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if self.grid_sdd is not None:
            sdd = np.array(self.grid_sdd, dtype=float, copy=True)
            if sdd.shape != self.grid_s.shape or not np.all(np.isfinite(sdd)):
                raise OptionsError("grid_sdd", sdd.shape, f"{self.grid_s.shape} finite path accelerations")
            sdd.setflags(write=False)
            object.__setattr__(self, "grid_sdd", sdd)
        m = self.knots.size
        if self.knots.ndim != 1 or m < 2 or np.any(np.diff(self.knots) <= 0):
            raise OptionsError("knots", self.knots.tolist(), "(m,) strictly increasing values, m >= 2")
        if self.q.ndim != 2 or self.q.shape[0] != m or self.slopes.shape != self.q.shape:
            raise OptionsError(
                "q", f"arrays of shapes {self.q.shape}, {self.slopes.shape}", f"({m}, n_joints) joints and slopes"
            )
        k = self.grid_s.size
        if self.grid_s.shape != (k,) or self.grid_t.shape != (k,) or self.grid_sd.shape != (k,) or k < 2:
            raise OptionsError(
                "grid", (self.grid_s.shape, self.grid_t.shape, self.grid_sd.shape), "three (K,) arrays, K >= 2"
            )
        if self.grid_s[0] != self.knots[0] or self.grid_s[-1] != self.knots[-1] or np.any(np.diff(self.grid_s) <= 0):
            raise OptionsError(
                "grid_s", self.grid_s.tolist(), f"strictly increasing from {self.knots[0]} to {self.knots[-1]}"
            )
        if self.grid_t[0] != 0.0 or np.any(np.diff(self.grid_t) <= 0) or np.any(self.grid_sd < 0):
            raise OptionsError(
                "grid_t", self.grid_t.tolist(), "strictly increasing times from 0 and path velocities >= 0"
            )
        if not all(
            np.all(np.isfinite(getattr(self, n))) for n in ("knots", "q", "slopes", "grid_s", "grid_t", "grid_sd")
        ):
            raise OptionsError("motion", "non-finite values", "finite knots, joints, slopes and timing")

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def through(
        cls,
        times: np.ndarray,
        q: np.ndarray,
        periodic: np.ndarray | None = None,
        *,
        smooth: bool = False,
        rest_acceleration: bool = True,
    ) -> Motion:
        """The monotone path through ``q`` (m, n_joints) at ``times`` (m,) [s], timed by the identity law.

        ``periodic`` (n_joints,) marks joints to unwrap first (continuous joints). ``smooth``: the C2
        scheme (continuous ``q''``) instead of the cubic with quintic end intervals (module docstring).
        ``rest_acceleration=False``: cubic end intervals too (a retimed motion starts and ends with zero
        acceleration through its law anyway, ``sd = 0``; the quintic ends' ``q' ~ (s - s_0)^2`` is a
        singular parametrisation that toppra's own solver fails on, ours caps ``sd``: timing.X_BOUND).
        """
        t = np.asarray(times, dtype=float)
        q = np.array(q, dtype=float, copy=True)
        if periodic is not None and np.any(periodic):
            mask = np.asarray(periodic, dtype=bool)
            q[:, mask] = np.unwrap(q[:, mask], axis=0)
        scheme = c2_scheme if smooth else rest_ends
        slopes, curvatures = scheme(t, q, monotone_slopes(t, q))
        if not smooth and not rest_acceleration:
            # The same slopes (so Motion.cubic() of the default motion is this one), cubic end intervals.
            curvatures = None
        return cls(
            t, q, slopes, np.array([t[0], t[-1]]), np.array([0.0, t[-1] - t[0]]), np.ones(2), curvatures=curvatures
        )

    def cubic(self) -> Motion:
        """The same knots, slopes and timing law with the cubic Hermite on every interval (``curvatures=None``)."""
        if not np.any(self._excess):
            return self
        return Motion(self.knots, self.q, self.slopes, self.grid_s, self.grid_t, self.grid_sd)

    @property
    def smooth(self) -> bool:
        """True when ``q''`` is continuous across every knot (the C2 scheme, ``through(..., smooth=True)``)."""
        return bool(np.array_equal(self.curvatures[1:, 0], self.curvatures[:-1, 1]))

    def retimed(self, grid_s: np.ndarray, grid_sd: np.ndarray) -> Motion:
        """The same joint path with the timing law given by path velocities ``grid_sd`` at ``grid_s``."""
        s = np.asarray(grid_s, dtype=float)
        sd = np.asarray(grid_sd, dtype=float)
        dt = 2.0 * np.diff(s) / (sd[:-1] + sd[1:])
        return Motion(
            self.knots, self.q, self.slopes, s, np.concatenate([[0.0], np.cumsum(dt)]), sd, curvatures=self.curvatures
        )

    def with_law(self, grid_s: np.ndarray, grid_t: np.ndarray, grid_sd: np.ndarray, grid_sdd: np.ndarray) -> Motion:
        """The same joint path with a C2 timing law (module docstring)."""
        return Motion(self.knots, self.q, self.slopes, grid_s, grid_t, grid_sd, self.curvatures, grid_sdd)

    # -- evaluation --------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Time of the end of the motion [s]."""
        return float(self.grid_t[-1])

    @property
    def n_joints(self) -> int:
        return int(self.q.shape[1])

    def parameter(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, sd, sdd)`` at times ``t`` (m,) [s], clipped into [0, duration]."""
        return self._law(t)[:3]

    def _law(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(s, sd, sdd, sddd)`` at times ``t`` (m,) [s], clipped into [0, duration] (right-hand values at grid points)."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.duration)
        j = np.clip(np.searchsorted(self.grid_t, t, side="right") - 1, 0, self.grid_t.size - 2)
        if self.grid_sdd is not None:
            return self._c2_law(t, j)
        ds = np.diff(self.grid_s)
        sdd_all = (self.grid_sd[1:] ** 2 - self.grid_sd[:-1] ** 2) / (2.0 * ds)
        tau = t - self.grid_t[j]
        sd0, sdd = self.grid_sd[j], sdd_all[j]
        s = self.grid_s[j] + sd0 * tau + 0.5 * sdd * tau**2
        # Land exactly on the grid point at its time (rounding of the quadratic).
        at_end = t >= self.grid_t[j + 1]
        s = np.where(at_end, self.grid_s[j + 1], np.minimum(s, self.grid_s[j + 1]))
        return s, sd0 + sdd * tau, sdd, np.zeros_like(s)

    def _c2_law(self, t: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        assert self.grid_sdd is not None
        a0, a1 = self.grid_sdd[j], self.grid_sdd[j + 1]
        r = (a1 - a0) / (self.grid_t[j + 1] - self.grid_t[j])
        tau = t - self.grid_t[j]
        sd0 = self.grid_sd[j]
        s = self.grid_s[j] + tau * (sd0 + tau * (0.5 * a0 + tau * r / 6.0))
        s = np.where(t >= self.grid_t[j + 1], self.grid_s[j + 1], np.clip(s, self.grid_s[j], self.grid_s[j + 1]))
        sd = np.maximum(sd0 + tau * (a0 + 0.5 * r * tau), 0.0)
        return s, sd, a0 + r * tau, r

    def path(self, s: np.ndarray, order: int = 0, interval: np.ndarray | None = None) -> np.ndarray:
        """Joint path or its ``order``-th derivative in ``s`` (0 to 3) at ``s`` (m,): (m, n_joints).

        ``interval`` (m,) gives the knot interval whose cubic to evaluate (for one-sided
        values at a knot, where ``q''`` jumps); by default the one containing ``s``
        (at a knot: the one starting there).
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if interval is None:
            k = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, self.knots.size - 2)
        else:
            k = np.asarray(interval, dtype=int)
        h = (self.knots[k + 1] - self.knots[k])[:, None]
        u = ((s - self.knots[k])[:, None] / h).clip(0.0, 1.0)
        if order not in (0, 1, 2, 3):
            raise OptionsError("order", order, "0, 1, 2 or 3")
        cubic = self._cubic(k, h, u, order)
        # The quintic corrections (planar_redundant.motion.hermite): h^2 (e0 f0(u) + e1 f1(u)) in s, zero on cubic
        # intervals; d^n/ds^n = h^(2-n) (e0 f0^(n) + e1 f1^(n)).
        e0, e1 = self._excess[k, 0], self._excess[k, 1]
        f0, f1 = quintic_basis(u, order)
        return cubic + (e0 * f0 + e1 * f1) * h ** (2 - order)

    def _cubic(self, k: np.ndarray, h: np.ndarray, u: np.ndarray, order: int) -> np.ndarray:
        q0, q1 = self.q[k], self.q[k + 1]
        m0, m1 = self.slopes[k] * h, self.slopes[k + 1] * h
        if order == 0:
            # h00 = 1 - h01: written as q0 + h01 (q1 - q0) so that a flat interval (q0 = q1,
            # zero slopes) gives q0 exactly at every instant; u = 1 gives q1 exactly.
            u2, u3 = u * u, u * u * u
            q = q0 + (3 * u2 - 2 * u3) * (q1 - q0) + (u3 - 2 * u2 + u) * m0 + (u3 - u2) * m1
            return np.where(u == 1.0, q1, q)
        if order == 1:
            u2 = u * u
            return ((6 * u2 - 6 * u) * (q0 - q1) + (3 * u2 - 4 * u + 1) * m0 + (3 * u2 - 2 * u) * m1) / h
        if order == 2:
            return ((12 * u - 6) * (q0 - q1) + (6 * u - 4) * m0 + (6 * u - 2) * m1) / h**2
        return (12 * (q0 - q1) + 6 * m0 + 6 * m1) / h**3 + 0.0 * u

    def positions(self, t: np.ndarray | float) -> np.ndarray:
        """``q`` at times ``t``: (len(t), n_joints) [rad or m]; :meth:`sample`'s first array, without the derivatives."""
        return self.path(self.parameter(t)[0])

    def sample(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at times ``t``: three (len(t), n_joints) arrays [rad, rad/s, rad/s^2 or m, m/s, m/s^2]."""
        s, sd, sdd = self.parameter(t)
        q = self.path(s)
        dq, ddq = self.path(s, 1), self.path(s, 2)
        return q, dq * sd[:, None], ddq * (sd**2)[:, None] + dq * sdd[:, None]

    def jerk(self, t: np.ndarray | float) -> np.ndarray:
        """``d^3q/dt^3`` at times ``t``: (len(t), n_joints) [rad/s^3 or m/s^3] (right-hand values where it jumps)."""
        s, sd, sdd, sddd = self._law(t)
        d1, d2, d3 = (self.path(s, k) for k in (1, 2, 3))
        return d3 * (sd**3)[:, None] + 3.0 * d2 * (sd * sdd)[:, None] + d1 * sddd[:, None]

    def time_at(self, s: np.ndarray) -> np.ndarray:
        """Times [s] at which the motion passes the path parameters ``s`` (m,) (the inverse of :meth:`parameter`)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        j = np.clip(np.searchsorted(self.grid_s, s, side="right") - 1, 0, self.grid_s.size - 2)
        if self.grid_sdd is not None:
            return self._c2_time_at(s, j)
        ds = s - self.grid_s[j]
        sd0, sd1 = self.grid_sd[j], self.grid_sd[j + 1]
        width = self.grid_s[j + 1] - self.grid_s[j]
        sd_here = np.sqrt(np.maximum(sd0**2 + (sd1**2 - sd0**2) * ds / width, 0.0))
        # tau = 2 ds / (sd0 + sd(s)): exact for constant path acceleration, and finite when sd0 = 0.
        denom = sd0 + sd_here
        tau = np.where(ds > 0, 2.0 * ds / np.where(denom > 0, denom, 1.0), 0.0)
        t = self.grid_t[j] + tau
        exact = np.isin(s, self.grid_s)
        return np.where(exact, self.grid_t[np.clip(np.searchsorted(self.grid_s, s), 0, self.grid_s.size - 1)], t)

    def _c2_time_at(self, s: np.ndarray, j: np.ndarray) -> np.ndarray:
        """The C2 law's inverse: bisection on each grid interval's cubic ``s(tau)`` (non-decreasing: ``sd >= 0``)."""
        lo, hi = np.zeros_like(s), self.grid_t[j + 1] - self.grid_t[j]
        base = self.grid_t[j]
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            below = self._c2_law(base + mid, j)[0] < s
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        t = base + hi
        exact = np.isin(s, self.grid_s)
        return np.where(exact, self.grid_t[np.clip(np.searchsorted(self.grid_s, s), 0, self.grid_s.size - 1)], t)

    @property
    def arrival_times(self) -> np.ndarray:
        """(m,) times at which the knots are reached [s]."""
        return self.time_at(self.knots)

    def dense_times(self, rate: float = 1000.0) -> np.ndarray:
        """Times at ``rate`` samples per second plus every knot's arrival time, sorted, (m,) [s]."""
        rate = real("rate", rate, low=0.0, low_open=True, finite=True, expected="a sampling rate > 0 [1/s]")
        count = max(2, int(np.ceil(self.duration * rate)) + 1)
        return np.unique(np.concatenate([np.linspace(0.0, self.duration, count), self.arrival_times]))

    # -- JSON --------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        out = {name: getattr(self, name).tolist() for name in ("knots", "q", "slopes", "grid_s", "grid_t", "grid_sd")}
        out["curvatures"] = self.curvatures.tolist()
        if self.grid_sdd is not None:
            out["grid_sdd"] = self.grid_sdd.tolist()
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Motion:
        """The motion of :meth:`to_dict`; files written before ``curvatures`` existed are cubic on every interval."""
        extra = {k: np.asarray(d[k], dtype=float) for k in ("curvatures", "grid_sdd") if d.get(k) is not None}
        return cls(
            *(np.asarray(d[name], dtype=float) for name in ("knots", "q", "slopes", "grid_s", "grid_t", "grid_sd")),
            **extra,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Motion):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]
