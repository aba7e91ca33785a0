"""What a plan's ``success`` means, checked on the finished motion after the last stage.

A plan is a success when, on the motion the arm executes (``Plan.sample``):

1. every via point the user gave is reached within ``tolerance`` [m];
2. the tip stays within the deviation bound of the desired path (segment or arc of the user's
   path) at every instant, where a bound applies (a number, or ``"auto"``);
3. every joint stays inside its position limits, and below its velocity limit (the URDF's
   ``<limit velocity>``, or the ones given) and acceleration limit (the ones given) at every
   instant;
4. every link keeps the clearance from the obstacles and from its non-adjacent links;
5. with torque limits (``torque=``), every joint's torque (``pin.rnea`` along the motion) within its limit;
6. with jerk limits (``jerk=``), every joint's jerk ``d^3q/dt^3`` within its limit, sampled as the torques are,
   and on both sides of every timing grid point and knot arrival (where it jumps).

:func:`check` measures all four and returns the :class:`Violation` s; the planner
(:func:`planar_redundant.planning.finish.finish`) repairs what its stages can and reports the rest in
the plan's ``message``, via points numbered as the user gave them (0-based, as in every
message of the package).

How densely "every instant" is checked
--------------------------------------
Positions and velocities of a motion at its path's own times (the identity timing law) are
checked in closed form: on a knot interval the monotone cubic Hermite joint path has a
quadratic velocity ``qd(u) = (a u^2 + b u + c) / h`` and a linear acceleration, so the largest
|qd| is at an end or at the vertex ``u* = -b / 2a`` and the largest |qdd| at an end; a joint's
position stays between its two knot values (monotone interpolation). On the quintic intervals
(the rest-to-rest end intervals, every interval of a C2 path) the peaks are found on
:data:`planar_redundant.motion.peaks.QUINTIC_SAMPLES` points per interval refined by a golden-section search. A retimed motion
(``qd = q'(s) sd``, ``s(t)`` piecewise quadratic) is sampled on every timing grid interval at
:data:`PER_GRID_INTERVAL` instants plus :data:`RATE_LIMITS` per second, offset by half a sample
from the retimer's own 2 kHz verification. The deviation and the clearance are sampled at
:data:`RATE` per second and at least :data:`PER_SEGMENT` instants per knot interval (fewer, 8 at least,
on paths so long that these would exceed :data:`MAX_SEGMENT_SAMPLES`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.motion import Motion
from planar_redundant.motion.peaks import interval_peaks
from planar_redundant.paths.path import Path

__all__ = [
    "CLEARANCE_TOL",
    "PER_GRID_INTERVAL",
    "PER_SEGMENT",
    "RATE",
    "Violation",
    "check",
    "check_times",
    "clearance_profile",
    "min_clearance",
    "peak_rates",
    "rate_times",
    "user_numbering",
]

#: Samples per second of the deviation, clearance and retimed-limit checks [1/s].
RATE = 4000.0
#: Samples per second of a retimed motion's velocities and accelerations [1/s].
RATE_LIMITS = 10_000.0
#: Samples at least per knot interval (short inserted intervals get as many as long ones).
PER_SEGMENT = 96
#: Samples per timing grid interval of a retimed motion.
PER_GRID_INTERVAL = 32
#: Samples evaluated at a time (memory).
CHUNK = 1 << 17
#: Samples at most over all the knot intervals' own ones (a path of 100,000 via points gets fewer per interval,
#: 8 at least).
MAX_SEGMENT_SAMPLES = 2_000_000
#: Relative slack on the velocity and acceleration limits (rounding of the timing law).
RATE_SLACK = 1e-9
#: Slack [m] on the position limits, the deviation bound and the clearance (rounding).
LENGTH_SLACK = 1e-9


@dataclass(frozen=True)
class Violation:
    """One broken promise of a plan.

    Attributes:
        kind: ``"tracking"``, ``"deviation"``, ``"position"``, ``"velocity"``, ``"acceleration"``, ``"torque"``,
            ``"jerk"`` or ``"clearance"``.
        amount: The measured value [m, rad, rad/s, rad/s^2 or m/s...] at its worst.
        limit: What it should not exceed (the clearance: what it should not go below).
        time: When [s] along the motion (None for a via point).
        where: The user's via point (tracking), segment (deviation: its first via point), or joint name.
        message: One sentence naming all of the above.
    """

    kind: str
    amount: float
    limit: float
    time: float | None
    where: Any
    message: str

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the plan's JSON (``where``: an int, a joint name, or a [link, other] pair)."""
        where = list(self.where) if isinstance(self.where, tuple) else self.where
        return {"kind": self.kind, "amount": self.amount, "limit": self.limit, "time": self.time, "where": where,
                "message": self.message}


def user_numbering(inserted: np.ndarray | None, n: int) -> np.ndarray:
    """(n,) for each via point of the planned path, the index of the user's via point at or before it."""
    if inserted is None:
        return np.arange(n)
    return np.cumsum(~np.asarray(inserted, dtype=bool)) - 1


def _identity_timing(motion: Motion) -> bool:
    return motion.grid_s.size == 2 and bool(np.all(motion.grid_sd == 1.0))


def peak_rates(motion: Motion) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(qd_peak, qd_time, qdd_peak, qdd_time)``: (n_joints,) largest |qd|, |qdd| along ``motion`` and when [s].

    Closed form per knot interval for the identity timing law, dense sampling otherwise (module docstring).
    """
    if _identity_timing(motion):
        return _peaks_in_closed_form(motion)
    t = rate_times(motion)
    _, qd, qdd = motion.sample(t)
    iv, ia = np.argmax(np.abs(qd), axis=0), np.argmax(np.abs(qdd), axis=0)
    cols = np.arange(motion.n_joints)
    return np.abs(qd[iv, cols]), t[iv], np.abs(qdd[ia, cols]), t[ia]


def rate_times(motion: Motion) -> np.ndarray:
    """Sample times [s] of a retimed motion's velocity, acceleration and torque checks: :data:`PER_GRID_INTERVAL`
    per timing grid interval (offset by half a sample), :data:`RATE_LIMITS` per second (fewer on hours-long
    motions), every grid point and every knot's arrival."""
    u = (np.arange(PER_GRID_INTERVAL) + 0.5) / PER_GRID_INTERVAL
    grid = (motion.grid_t[:-1, None] + u * np.diff(motion.grid_t)[:, None]).ravel()
    step = 1.0 / min(RATE_LIMITS, MAX_SEGMENT_SAMPLES / max(motion.duration, 1e-300))
    dense = np.arange(0.5 * step, motion.duration, step)
    return np.unique(np.concatenate([grid, dense, motion.grid_t, motion.arrival_times]))


def _peaks_in_closed_form(motion: Motion) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    qd_k, qd_u, qdd_k, qdd_u = interval_peaks(motion)
    h = np.diff(motion.knots)
    t0 = motion.knots[:-1] - motion.knots[0]  # identity law: t = s - s_0
    cols = np.arange(motion.n_joints)
    kv, ka = np.argmax(qd_k, axis=0), np.argmax(qdd_k, axis=0)
    return (
        qd_k[kv, cols],
        t0[kv] + qd_u[kv, cols] * h[kv],
        qdd_k[ka, cols],
        t0[ka] + qdd_u[ka, cols] * h[ka],
    )


def check_times(motion: Motion) -> np.ndarray:
    """Sample times [s] of the deviation and clearance checks: :data:`RATE` per second, offset by half a
    sample, at least :data:`PER_SEGMENT` per knot interval, and every knot's arrival."""
    arrival = motion.arrival_times
    per = int(np.clip(MAX_SEGMENT_SAMPLES // max(arrival.size - 1, 1), 8, PER_SEGMENT))
    u = (np.arange(per) + 0.5) / per
    local = (arrival[:-1, None] + u[None, :] * np.diff(arrival)[:, None]).ravel()
    step = 1.0 / min(RATE, MAX_SEGMENT_SAMPLES / max(motion.duration, 1e-300))  # hours-long motions: fewer
    return np.unique(np.concatenate([np.arange(0.5 * step, motion.duration, step), local, arrival]))


def check(
    robot: PlanarRobot,
    user_path: Path,
    q: np.ndarray,
    inserted: np.ndarray | None,
    motion: Motion,
    tolerance: float,
    bound: float | None,
    limits: dict[str, Any],
    scene: Any = None,
    measured: dict[str, float] | None = None,
) -> list[Violation]:
    """Every broken promise of the finished motion (module docstring), worst first within each kind.

    Args:
        robot: The arm.
        user_path: The via points and times the user gave.
        q: (m, n_joints) the planned joints at every via point, inserted ones included.
        inserted: (m,) True at inserted via points, or None.
        motion: The motion the arm executes (one knot per row of ``q``).
        tolerance: Largest error [m] at a user's via point.
        bound: The deviation bound [m], or None where none applies.
        limits: ``lower``, ``upper`` [rad or m]; ``velocity`` / ``acceleration`` (n_joints,) limits
            [rad/s, rad/s^2 or m/s, m/s^2], inf where none.
        scene: The obstacle scene (:class:`~planar_redundant.obstacles.Scene`) or None.
        measured: Filled with what was measured whether or not it is bounded: ``deviation`` [m], the largest
            distance of the tip from the user's desired path.
    """
    measured = {} if measured is None else measured
    out: list[Violation] = []
    names = list(robot.joint_names)
    user = np.ones(q.shape[0], dtype=bool) if inserted is None else ~np.asarray(inserted, dtype=bool)
    _tracking_violation(robot, user_path, q[user], tolerance, out)
    t = check_times(motion)
    arrival_user = motion.arrival_times[user]
    lower, upper = np.asarray(limits["lower"], dtype=float), np.asarray(limits["upper"], dtype=float)
    segment = np.clip(np.searchsorted(arrival_user, t, side="right") - 1, 0, max(user_path.n - 2, 0))
    check_scene = bool(scene is not None and not scene.empty and scene.n_pairs)
    dev, position_hits, clear_min = _sampled(robot, user_path, motion, t, segment, lower, upper, scene if check_scene else None)
    measured["deviation"] = float(dev.max()) if dev.size else 0.0
    if bound is not None and user_path.n > 1:
        _deviation_violation(dev, t, segment, bound, out)
    for when, j, side, value in position_hits:
        limit = float((lower if side == "lower" else upper)[j])
        out.append(
            Violation(
                "position",
                value,
                limit,
                when,
                names[j],
                f"joint {names[j]} reaches {value:.6g} at t = {when:.4g} s, beyond its {side} limit {limit:.6g}",
            )
        )
    _rate_violations(robot, motion, limits, names, out)
    torque = np.asarray(limits.get("torque", np.full(len(names), np.inf)), dtype=float)
    if np.any(np.isfinite(torque)):
        _torque_violation(robot, motion, torque, names, out)
    jerk = np.asarray(limits.get("jerk", np.full(len(names), np.inf)), dtype=float)
    if np.any(np.isfinite(jerk)):
        _jerk_violation(robot, motion, jerk, names, out)
    if check_scene and clear_min[0] < scene.clearance - LENGTH_SLACK:
        _clearance_violation(scene, clear_min, t, segment, out)
    return out


def _tracking_violation(
    robot: PlanarRobot, user_path: Path, q_user: np.ndarray, tolerance: float, out: list[Violation]
) -> None:
    """The worst of the user's via points off target by more than ``tolerance`` [m], appended to ``out``."""
    errors = np.linalg.norm(robot.fk_unchecked(q_user) - user_path.points, axis=1)
    off = np.flatnonzero(~(errors <= tolerance))
    if off.size:
        k = int(off[np.argmax(np.nan_to_num(errors[off], nan=np.inf))])
        out.append(
            Violation(
                "tracking",
                float(errors[k]),
                tolerance,
                None,
                k,
                f"via point {k} is {errors[k]:.3e} m off target (tolerance {tolerance:.1e} m); "
                f"{off.size} of {user_path.n} via points off target",
            )
        )


def _sampled(
    robot: PlanarRobot,
    user_path: Path,
    motion: Motion,
    t: np.ndarray,
    segment: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    scene: Any,
) -> tuple[np.ndarray, list[tuple[float, int, str, float]], tuple[float, int, int]]:
    """What the samples ``t`` (m,) [s] of the motion show, in chunks (a path of 100,000 via points checks in
    bounded memory): ``(deviation (m,) [m], position hits, closest approach)``. A position hit is
    ``(time, joint, side, value)``, the first sample beyond each side's limit; the closest approach
    ``(distance [m], sample, pair)`` over ``scene``'s pairs (``(inf, -1, -1)`` without a scene)."""
    dev = np.zeros(t.size)
    position_hits: list[tuple[float, int, str, float]] = []
    clear_min = (np.inf, -1, -1)
    for a in range(0, t.size, CHUNK):
        b = min(a + CHUNK, t.size)
        qs = motion.positions(t[a:b])
        if user_path.n > 1:
            dev[a:b] = user_path.distance_to_segment(segment[a:b], robot.fk_unchecked(qs))
        for side, bad in (("lower", qs < lower - LENGTH_SLACK), ("upper", qs > upper + LENGTH_SLACK)):
            if bad.any() and not any(hit[2] == side for hit in position_hits):
                k, j = np.argwhere(bad)[0]
                position_hits.append((float(t[a + k]), int(j), side, float(qs[k, j])))
        if scene is not None:
            d = scene.distances(qs)
            flat = int(np.argmin(d))
            k, pair = divmod(flat, d.shape[1])
            if d[k, pair] < clear_min[0]:
                clear_min = (float(d[k, pair]), a + k, pair)
    return dev, position_hits, clear_min


def _deviation_violation(
    dev: np.ndarray, t: np.ndarray, segment: np.ndarray, bound: float, out: list[Violation]
) -> None:
    """The largest sampled deviation ``dev`` [m] beyond ``bound`` [m], with how many segments exceed it."""
    k = int(np.argmax(dev))
    if dev[k] > bound + LENGTH_SLACK:
        seg = int(segment[k])
        count = np.unique(segment[dev > bound + LENGTH_SLACK]).size
        out.append(
            Violation(
                "deviation",
                float(dev[k]),
                bound,
                float(t[k]),
                seg,
                f"the tip leaves the desired path by {dev[k]:.3e} m > deviation bound {bound:g} m between via "
                f"points {seg} and {seg + 1} (t = {t[k]:.4g} s)"
                + (f", and on {count - 1} more segment(s)" if count > 1 else ""),
            )
        )


def _rate_violations(
    robot: PlanarRobot, motion: Motion, limits: dict[str, Any], names: list[str], out: list[Violation]
) -> None:
    """The joint furthest over its velocity limit and over its acceleration limit (:func:`peak_rates`)."""
    qd_peak, qd_time, qdd_peak, qdd_time = peak_rates(motion)
    for kind, peak, when, unit in (
        ("velocity", qd_peak, qd_time, "/s"),
        ("acceleration", qdd_peak, qdd_time, "/s^2"),
    ):
        lim = np.asarray(limits.get(kind, np.full(len(names), np.inf)), dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(np.isfinite(lim), peak / lim, 0.0)
        j = int(np.argmax(ratio))
        if ratio[j] > 1.0 + RATE_SLACK:
            over = np.flatnonzero(ratio > 1.0 + RATE_SLACK)
            base = "rad" if robot.joint_types[j] != "prismatic" else "m"
            out.append(
                Violation(
                    kind,
                    float(peak[j]),
                    float(lim[j]),
                    float(when[j]),
                    names[j],
                    f"joint {names[j]} reaches {peak[j]:.4g} {base}{unit} at t = {when[j]:.4g} s, above its {kind} "
                    f"limit {lim[j]:.4g} {base}{unit}" + (f" ({over.size} joints over their limits)" if over.size > 1 else ""),
                )
            )


def _clearance_violation(
    scene: Any, clear_min: tuple[float, int, int], t: np.ndarray, segment: np.ndarray, out: list[Violation]
) -> None:
    """The closest approach ``clear_min`` (distance [m], sample, pair) below the scene's clearance."""
    distance, k, pair = clear_min
    link, other = scene.pair_names[pair]
    seg = int(segment[k])
    out.append(
        Violation(
            "clearance",
            distance,
            float(scene.clearance),
            float(t[k]),
            (link, other),
            f"collides: {link} "
            + (f"penetrates {other} by {-distance:.4g} m" if distance < 0 else f"comes within {distance:.4g} m of {other}")
            + f" at t = {t[k]:.4g} s (between via points {seg} and {seg + 1}), below the clearance {scene.clearance:g} m",
        )
    )


def jerk_times(motion: Motion) -> np.ndarray:
    """Sample times [s] of the jerk check: :func:`rate_times` and both sides of every grid point and knot arrival."""
    t = rate_times(motion)
    eps = 1e-9 * max(motion.duration, 1e-300)
    edges = np.concatenate([motion.grid_t, motion.arrival_times])
    return np.unique(np.concatenate([t, np.clip(edges - eps, 0.0, motion.duration)]))


def _jerk_violation(
    robot: PlanarRobot, motion: Motion, jerk: np.ndarray, names: list[str], out: list[Violation]
) -> None:
    """The jerk ``d^3q/dt^3`` of ``motion`` against ``jerk`` (n_joints,) [rad/s^3 or m/s^3] at :func:`jerk_times`."""
    worst, when, joint = _worst_ratio(jerk_times(motion), lambda t: np.abs(motion.jerk(t)), jerk)
    if worst > 1.0 + RATE_SLACK:
        base = "rad" if robot.joint_types[joint] != "prismatic" else "m"
        out.append(
            Violation(
                "jerk",
                worst * float(jerk[joint]),
                float(jerk[joint]),
                when,
                names[joint],
                f"joint {names[joint]} reaches a jerk of {worst * jerk[joint]:.4g} {base}/s^3 at t = {when:.4g} s, above "
                f"its jerk limit {jerk[joint]:.4g} {base}/s^3",
            )
        )


def _worst_ratio(
    t: np.ndarray, magnitude: Callable[[np.ndarray], np.ndarray], limit: np.ndarray
) -> tuple[float, float, int]:
    """``(ratio, time [s], joint)``: the largest ``magnitude(t) / limit`` over the samples ``t`` (m,), evaluated in
    chunks (``magnitude``: (k,) times -> (k, n_joints) values; joints without a finite limit count 0)."""
    worst, when, joint = 0.0, 0.0, 0
    for a in range(0, t.size, CHUNK):
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(np.isfinite(limit), magnitude(t[a : a + CHUNK]) / limit, 0.0)
        k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        if ratio[k, j] > worst:
            worst, when, joint = float(ratio[k, j]), float(t[a + k]), int(j)
    return worst, when, joint


def _torque_violation(
    robot: PlanarRobot, motion: Motion, torque: np.ndarray, names: list[str], out: list[Violation]
) -> None:
    """The torques of ``motion`` (``pin.rnea``, :func:`planar_redundant.model.dynamics.motion_torques`) against ``torque``
    (n_joints,) [N m or N], sampled as the velocities of a retimed motion are (:func:`peak_rates`)."""
    from planar_redundant.model.dynamics import motion_torques

    worst, when, joint = _worst_ratio(rate_times(motion), lambda t: np.abs(motion_torques(robot, motion, t)), torque)
    if worst > 1.0 + RATE_SLACK:
        out.append(
            Violation(
                "torque",
                worst * float(torque[joint]),
                float(torque[joint]),
                when,
                names[joint],
                f"joint {names[joint]} needs {worst * torque[joint]:.4g} N m at t = {when:.4g} s, above its torque "
                f"limit {torque[joint]:.4g} N m",
            )
        )


#: Slack [m] below the clearance that still counts as keeping it (rounding of the distances).
CLEARANCE_TOL = 1e-9


def clearance_profile(
    scene: Any, motion: Motion, times: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(times, distances, segment)``: (m,) sample times [s] (:func:`~planar_redundant.planning.contract.check_times`,
    the final check's, by default), (m, n_pairs) signed distances [m] of every checked pair, (m,) the segment
    each sample is in."""
    t = check_times(motion) if times is None else np.asarray(times, dtype=float)
    d = scene.distances(motion.positions(t))
    arrival = motion.arrival_times
    segment = np.clip(np.searchsorted(arrival, t, side="right") - 1, 0, max(arrival.size - 2, 0))
    return t, d, segment


def min_clearance(scene: Any, motion: Motion, inserted: np.ndarray | None = None) -> Any:
    """The closest approach along ``motion``: a :class:`~planar_redundant.obstacles.Contact` with its time and
    segment (numbered on the user's via points when ``inserted`` (m,) marks the planner's)."""
    from planar_redundant.obstacles import Contact

    t, d, segment = clearance_profile(scene, motion)
    if inserted is not None:
        segment = user_numbering(inserted, motion.knots.size)[segment]
    if d.shape[1] == 0:
        return Contact(float("inf"), "", "", False, None, None)
    flat = int(np.argmin(d))
    k, pair = divmod(flat, d.shape[1])
    link, other = scene.pair_names[pair]
    return Contact(float(d[k, pair]), link, other, pair >= scene.n_obstacle_pairs, float(t[k]), int(segment[k]))
