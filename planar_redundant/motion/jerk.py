"""Jerk-limited, acceleration-continuous timing (``jerk=``): a C2 joint path and a C2 timing law.

The joint acceleration ``qdd = q''(s) sd^2 + q'(s) sdd`` is continuous when the joint path is
C2 in ``s`` (:func:`planar_redundant.motion.Motion.through` with ``smooth=True``: shape-preserving
quintic Hermite, so the joint limits and the tip's deviation between via points are those of a
monotone path through the same via points) *and* the path acceleration ``sdd(t)`` is continuous.
TOPP-RA's time-optimal law (:mod:`planar_redundant.motion.timing`) is bang-bang: ``sdd`` jumps at its
grid points. It is smoothed by a moving average over a window ``w`` [s]::

    s_w(t) = (1 / w) int_{t-w}^{t} s(tau) dtau,   s(tau) = s_0 before the start, s_end after the end

so ``sd_w(t) = (s(t) - s(t-w)) / w``, ``sdd_w(t) = (sd(t) - sd(t-w)) / w`` and the path jerk
``sddd_w(t) = (sdd(t) - sdd(t-w)) / w``: the box filter turns the piecewise constant ``sdd`` into a
continuous piecewise linear one (breakpoints at the grid times and ``w`` after them), ``sd_w >= 0``
(an average of ``sd >= 0``), and the motion lasts ``T + w``. Because TOPP-RA's law starts and ends
at ``sd = 0``, ``sdd_w`` starts and ends at 0, so the joint acceleration ``q'' sd^2 + q' sdd`` is 0 at
both ends (the C2 path is open there, ``q' != 0``: the rest comes from the law). The joint jerk::

    qddd = q'''(s) sd^3 + 3 q''(s) sd sdd + q'(s) sddd

is then bounded; it falls with ``w`` (the last term like ``1 / w``). The window is chosen by a
search (powers of two of the duration, then a golden section in ``log w``) for the shortest
``(T + w) k(w)``, where ``k >= 1`` is the uniform time scaling ``t -> k t`` (velocities ``/ k``,
accelerations ``/ k^2``, jerks ``/ k^3`` exactly; torques ``g + (tau - g) / k^2``) that brings every
sampled velocity, acceleration, torque and jerk within its limit. The smoothing and the scaling
are exact, so the limits hold on the sampled motion to :data:`JERK_MARGIN`; the optimality is not
that of a jerk-limited TOPP (the scaling is uniform, so a jerk peak at one via point slows the
whole motion).

The C2 joint path is open at its ends (``q' != 0``, :mod:`planar_redundant.motion.hermite`): the
rest-to-rest ends come from the law (``sd = sdd = 0``). With ``jerk=`` alone (no velocity,
acceleration or torque limit anywhere) the path's own peak joint velocities are the velocity limits
of the TOPP-RA law that is smoothed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.motion.motion import Motion

__all__ = ["JERK_MARGIN", "InvalidJerkError", "jerk_limits", "jerk_times", "peak_jerk", "smooth_law", "time_jerk_limited"]

#: Relative margin kept below the jerk limits at this module's samples (between samples the jerk can exceed them
#: by a little: it is smooth between grid points and knots).
JERK_MARGIN = 1e-3
#: Samples per timing grid interval (besides one-sided values at every grid point and knot) of the checks.
PER_INTERVAL = 8
#: Golden-section steps of the window search.
SEARCH_STEPS = 8


class InvalidJerkError(PlanarRedundantError, ValueError):
    """A jerk limit that is not a positive number (or one per joint).

    Attributes:
        value: The value given.
    """

    def __init__(self, message: str, value: Any = None) -> None:
        self.value = value
        super().__init__(message)


def jerk_limits(jerk: Any, joint_names: Sequence[str]) -> np.ndarray:
    """(n_joints,) jerk limits [rad/s^3 or m/s^3] from one value or one per joint (> 0; inf for none)."""
    n = len(joint_names)
    try:
        arr = np.asarray(jerk, dtype=float)
        if arr.ndim > 1 or (arr.ndim == 1 and arr.size != n):
            raise ValueError
        arr = np.broadcast_to(arr, (n,)).copy()
    except (TypeError, ValueError):
        raise InvalidJerkError(
            f"jerk={jerk!r}: expected one jerk limit or one per joint ({n}: {list(joint_names)}) [rad/s^3 or m/s^3], > 0",
            jerk,
        ) from None
    bad = np.flatnonzero(~(arr > 0))
    if bad.size:
        k = int(bad[0])
        raise InvalidJerkError(
            f"jerk limit of joint {joint_names[k]!r} is {float(arr[k])!r}: expected a number > 0 [rad/s^3 or m/s^3] "
            "(inf for none)",
            jerk,
        )
    return arr


def _integral(motion: Motion, t: np.ndarray) -> np.ndarray:
    """``int_0^t s(tau) dtau`` of ``motion``'s piecewise quadratic law, extended by ``s_0`` before 0 and ``s_end`` after."""
    gt, gs, gsd = motion.grid_t, motion.grid_s, motion.grid_sd
    dt = np.diff(gt)
    a = np.diff(gsd) / dt  # constant path acceleration per interval (sd linear in t)
    pieces = gs[:-1] * dt + gsd[:-1] * dt**2 / 2 + a * dt**3 / 6
    cum = np.concatenate([[0.0], np.cumsum(pieces)])
    tc = np.clip(t, 0.0, gt[-1])
    j = np.clip(np.searchsorted(gt, tc, side="right") - 1, 0, gt.size - 2)
    tau = tc - gt[j]
    inside = cum[j] + gs[j] * tau + gsd[j] * tau**2 / 2 + a[j] * tau**3 / 6
    return np.where(t < 0, gs[0] * t, np.where(t > gt[-1], cum[-1] + gs[-1] * (t - gt[-1]), inside))


def _extended(motion: Motion, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(s, sd)`` of the law at ``t``, ``(s_0, 0)`` before the start and ``(s_end, 0)`` after the end."""
    s, sd, _ = motion.parameter(t)
    out = (t < 0) | (t > motion.duration)
    return s, np.where(out, 0.0, sd)


def smooth_law(motion: Motion, window: float) -> Motion:
    """``motion`` with its (piecewise quadratic, rest-to-rest) timing law box-filtered over ``window`` [s] (module docstring)."""
    if motion.grid_sdd is not None:
        raise ValueError("smooth_law: the motion has a C2 law already")
    w = float(window)
    gt = motion.grid_t
    T = motion.duration
    b = np.unique(np.concatenate([gt, gt + w]))
    # Breakpoints closer than rounding would make empty grid intervals: merge them.
    keep = np.concatenate([[True], np.diff(b) > 1e-12 * max(T + w, 1.0)])
    b = b[keep]
    b[-1] = T + w
    s_w = (_integral(motion, b) - _integral(motion, b - w)) / w
    s1, sd1 = _extended(motion, b)
    s0, sd0 = _extended(motion, b - w)
    sd_w = (s1 - s0) / w
    # sdd of the quadratic law: sd(t) is linear on each interval; its one-sided slopes at a breakpoint differ only
    # where a grid point of the original law falls; the filtered sdd = (sd(t) - sd(t - w)) / w is continuous.
    sdd_w = (sd1 - sd0) / w
    s_w[0], sd_w[0], sdd_w[0] = motion.knots[0], 0.0, 0.0
    s_w[-1], sd_w[-1], sdd_w[-1] = motion.knots[-1], 0.0, 0.0
    s_w = np.maximum.accumulate(np.clip(s_w, motion.knots[0], motion.knots[-1]))
    # s_w is strictly increasing (sd_w > 0 inside); a rounding tie between two close breakpoints is dropped.
    strict = np.concatenate([[True], (np.diff(s_w) > 0) & (s_w[1:] < motion.knots[-1])])
    strict[-1] = True
    return motion.with_law(s_w[strict], b[strict], np.maximum(sd_w[strict], 0.0), sdd_w[strict])


def jerk_times(motion: Motion, per: int = PER_INTERVAL) -> np.ndarray:
    """Sample times [s] of the jerk checks: ``per`` per timing grid interval, both sides of every grid point and knot."""
    gt = motion.grid_t
    dt = np.diff(gt)
    u = (np.arange(per) + 0.5) / per
    inner = (gt[:-1, None] + u * dt[:, None]).ravel()
    left = gt[1:] - 1e-9 * dt
    arrival = motion.arrival_times
    eps = 1e-9 * max(motion.duration, 1e-300)
    return np.unique(np.concatenate([inner, gt, left, arrival, np.clip(arrival - eps, 0.0, None)]))


def peak_jerk(motion: Motion, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(peak, when)``: (n_joints,) the largest |qddd| [rad/s^3 or m/s^3] at :func:`jerk_times` (or ``t``) and when [s]."""
    t = jerk_times(motion) if t is None else np.asarray(t, dtype=float)
    peak, when = np.zeros(motion.n_joints), np.zeros(motion.n_joints)
    for a in range(0, t.size, 1 << 16):
        j = np.abs(motion.jerk(t[a : a + (1 << 16)]))
        k = np.argmax(j, axis=0)
        v = j[k, np.arange(motion.n_joints)]
        better = v > peak
        peak[better], when[better] = v[better], t[a + k[better]]
    return peak, when


def scaled(motion: Motion, k: float) -> Motion:
    """``motion`` slowed uniformly, ``t -> k t`` (velocities ``/ k``, accelerations ``/ k^2``, jerks ``/ k^3``)."""
    if k == 1.0:
        return motion
    if motion.grid_sdd is None:
        return motion.retimed(motion.grid_s, motion.grid_sd / k)
    return motion.with_law(motion.grid_s, motion.grid_t * k, motion.grid_sd / k, motion.grid_sdd / k**2)


def _scale_needed(motion: Motion, lim: Any, jerk: np.ndarray, joint_names: list[str], per: int) -> tuple[float, dict]:
    """The uniform scale ``k >= 1`` for every limit, and the ratios before scaling."""
    from planar_redundant.motion.timing import _correction

    finite = np.isfinite(lim.velocity) | np.isfinite(lim.acceleration) | np.isfinite(lim.torque)
    k_rates, ratios = _correction(motion, lim, joint_names) if finite.any() else (1.0, (0.0, 0.0, 0.0))
    peak, _ = peak_jerk(motion, jerk_times(motion, per))
    with np.errstate(divide="ignore", invalid="ignore"):
        rj = float(np.nan_to_num(np.where(np.isfinite(jerk), peak / jerk, 0.0), nan=0.0).max())
    k_jerk = float(np.cbrt(rj * (1.0 + JERK_MARGIN))) if rj > 0 else 0.0
    return max(1.0, k_rates, k_jerk), {"velocity_ratio": ratios[0], "acceleration_ratio": ratios[1],
                                        "torque_ratio": ratios[2], "jerk_ratio": rj}


def _quick_scale(motion: Motion, lim: Any, jerk: np.ndarray) -> float:
    """:func:`_scale_needed` on fewer samples (2 per grid interval) and without torques: the window search's cost."""
    t = jerk_times(motion, 2)
    s, sd, sdd, sddd = motion._law(t)
    d1, d2, d3 = (motion.path(s, k) for k in (1, 2, 3))
    qd = d1 * sd[:, None]
    qdd = d2 * (sd**2)[:, None] + d1 * sdd[:, None]
    qddd = d3 * (sd**3)[:, None] + 3.0 * d2 * (sd * sdd)[:, None] + d1 * sddd[:, None]
    k = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        for values, limit, power in ((qd, lim.velocity, 1.0), (qdd, lim.acceleration, 2.0), (qddd, jerk, 3.0)):
            r = np.nan_to_num(np.where(np.isfinite(limit), np.abs(values) / limit, 0.0), nan=0.0).max()
            k = max(k, float(r) ** (1.0 / power))
    return k


def time_jerk_limited(
    motion: Motion, lim: Any, jerk: np.ndarray, joint_names: list[str]
) -> tuple[Motion, dict[str, Any]]:
    """The C2-law motion under ``lim`` (:class:`planar_redundant.timing.Limits`) and ``jerk`` (n_joints,) (module docstring).

    ``motion`` is the time-optimal motion on the C2 joint path (or the path-timed one for ``jerk=`` alone).

    Returns:
        ``(motion, info)``: ``window`` [s], ``scale`` ``k``, ``duration`` [s], ``peak_jerk`` (n_joints,),
        and the ratios of the result to its limits.
    """
    if motion.grid_sdd is not None:
        # A C2 law already (a jerk-limited plan retimed under a new jerk limit alone): only scaled.
        candidates = {0.0: motion}
    else:
        T = motion.duration
        candidates = {}
        costs_of: dict[float, float] = {}

        def cost(w: float) -> float:
            if w not in costs_of:
                candidates[w] = smooth_law(motion, w)
                costs_of[w] = candidates[w].duration * _quick_scale(candidates[w], lim, jerk)
            return costs_of[w]

        grid = [T * 2.0**-i for i in range(-2, 11)]
        costs = [cost(w) for w in grid]
        i = int(np.argmin(costs))
        lo, hi = np.log(grid[min(i + 1, len(grid) - 1)]), np.log(grid[max(i - 1, 0)])
        g = (np.sqrt(5.0) - 1.0) / 2.0
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        fa, fb = cost(float(np.exp(a))), cost(float(np.exp(b)))
        for _ in range(SEARCH_STEPS):
            if fa < fb:
                hi, b, fb = b, a, fa
                a = hi - g * (hi - lo)
                fa = cost(float(np.exp(a)))
            else:
                lo, a, fa = a, b, fb
                b = lo + g * (hi - lo)
                fb = cost(float(np.exp(b)))
        best = min(costs_of, key=lambda w: costs_of[w])
        candidates = {best: candidates[best]}
    window, smoothed = next(iter(candidates.items()))
    k, before = _scale_needed(smoothed, lim, jerk, joint_names, PER_INTERVAL)
    result = scaled(smoothed, k * (1.0 + 1e-9) if k > 1.0 else 1.0)
    peak, _ = peak_jerk(result)
    info = {
        "window": float(window),
        "scale": float(k),
        "duration": result.duration,
        "peak_jerk": peak.tolist(),
        "jerk_ratio_before_scaling": before["jerk_ratio"],
    }
    return result, info


def retime_jerk_limited(
    motion: Motion,
    velocity: Any,
    acceleration: Any,
    joint_names: list[str],
    torque: Any,
    robot: Any,
    samples: int,
    jerk: Any,
) -> tuple[Motion, dict[str, Any]]:
    """A jerk-limited retiming of ``motion``: ``(motion, info)`` (module docstring); ``info["window"]`` and
    ``info["scale"]`` are the timing law's smoothing window [s] and uniform slow-down.

    ``motion``'s joint path is replaced by the C2 one through the same knots unless it is C2 already.
    """
    from planar_redundant.motion.timing import _limits, _ratios, retime_motion

    jmax = jerk_limits(jerk, joint_names)
    if not motion.smooth:
        motion = Motion.through(motion.knots, motion.q, smooth=True)
    lim = _limits(velocity, acceleration, torque, robot, motion.n_joints, joint_names)
    moving = np.any(np.diff(motion.q, axis=0) != 0.0, axis=0)
    info: dict[str, Any] = {}
    if motion.grid_sdd is None:
        if not any(np.any(np.isfinite(x[moving])) for x in (lim.velocity, lim.acceleration, lim.torque)):
            # jerk= alone: the path's own peak joint velocities bound the timing (the C2 path is open at its
            # ends, so the rest-to-rest ends come from a TOPP-RA law, sd = 0 there).
            s = np.linspace(motion.knots[0], motion.knots[-1], 64 * motion.knots.size)
            velocity = np.where(moving, np.abs(motion.path(s, 1)).max(axis=0), np.inf)
            lim = _limits(velocity, acceleration, torque, robot, motion.n_joints, joint_names)
            info["velocity_from_path"] = velocity.tolist()
        motion, optimal = retime_motion(
            motion, velocity, acceleration, joint_names, torque=torque, robot=robot, samples=samples
        )
        info.update(time_optimal_duration=optimal["duration"], grid=optimal["grid"], rounds=optimal["rounds"])
    result, jinfo = time_jerk_limited(motion, lim, jmax, joint_names)
    rv, ra, rt = _ratios(result, lim)
    info.update(jinfo, velocity_ratio=rv, acceleration_ratio=ra, torque_ratio=rt, jerk=jmax.tolist())
    info["jerk_ratio"] = float(np.max(np.where(np.isfinite(jmax), np.asarray(jinfo["peak_jerk"]) / jmax, 0.0)))
    return result, info
