"""Time-optimal retiming under joint velocity, acceleration and torque limits (TOPP-RA), verified along the motion.

The joint path ``q(s)`` of a :class:`~planar_redundant.motion.motion.Motion` is kept;
only its timing law ``s(t)`` changes, so the tip traces the same curve (the
deviation bound still holds) and passes every via point (at new times). The
timing comes from toppra (Pham and Pham, "A new approach to time-optimal path
parameterization based on reachability analysis", 2018), which maximises the
path velocity subject to linear constraints in ``(u, x) = (sdd, sd^2)``::

    |q'(s)| sqrt(x)                          <= v_max     (velocity)
    |q''(s) x + q'(s) u|                     <= a_max     (acceleration)
    |a(s) u + b(s) x + c(s)|                 <= tau_max   (torque: Pinocchio's RNEA, planar_redundant.model.dynamics)

with ``x`` linear in ``s`` between grid points (constant path acceleration):
exactly the timing law ``Motion`` represents.

All limits form one constraint (:class:`_PathConstraint`) in toppra's
interpolation scheme: grid interval ``i`` is constrained at both of its ends,
each evaluated on the interval's own cubic, so at a via point, where the
monotone cubic's ``q''`` (and the torque) jump, both one-sided values are held.
Between grid points the limits are not enforced by TOPP-RA, so every interval
is sampled (:class:`_GridRows`); where a limit is exceeded the interval's rows
are divided by the excess and toppra runs again (:data:`TIGHTENINGS` rounds),
which keeps the rest of the motion at its optimum. A last uniform time scaling
``t -> k t`` (velocities / k, accelerations / k^2, torques ``g + (tau - g) /
k^2``: gravity does not scale) covers what a dense check at 2 kHz still finds
(``k`` is 1 on the paper's paths). On :data:`GRID_SAMPLES` grid intervals the
duration is within 0.6 % of toppra's own constraints collocated on a 12,000-point
grid (which only hold the limits at its grid points: ``benchmarks/bench_dynamics.py``).

Pauses (knot intervals over which the joints do not move) keep their duration:
each moving stretch between pauses is retimed rest to rest.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.model.dynamics import path_coefficients
from planar_redundant.motion.motion import Motion

__all__ = ["InfeasibleLimitsError", "Limits", "retime_motion", "torque_limits"]


class InfeasibleLimitsError(PlanarRedundantError, ValueError):
    """Velocity or acceleration limits that no timing can meet (a joint that must move with a zero limit...).

    Attributes:
        joint: The joint concerned, or None.
    """

    def __init__(self, message: str, joint: str | None = None) -> None:
        self.joint = joint
        super().__init__(message)


class _JointPath:
    """The joint path of a motion on ``[s0, s1]`` as toppra's geometric path (duck-typed AbstractGeometricPath)."""

    def __init__(self, motion: Motion, s0: float, s1: float) -> None:
        self.motion, self.s0, self.s1 = motion, s0, s1

    def __call__(self, s: np.ndarray | float, order: int = 0) -> np.ndarray:
        scalar = np.ndim(s) == 0
        out = self.motion.path(np.atleast_1d(s), order)
        return out[0] if scalar else out

    @property
    def dof(self) -> int:
        return self.motion.n_joints

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.s0, self.s1])

    @property
    def waypoints(self) -> None:
        return None

    def eval(self, s: np.ndarray | float) -> np.ndarray:
        return self(s, 0)

    def evald(self, s: np.ndarray | float) -> np.ndarray:
        return self(s, 1)

    def evaldd(self, s: np.ndarray | float) -> np.ndarray:
        return self(s, 2)


def _limit_array(
    name: str, value: np.ndarray | Sequence[float] | float | None, n: int, joint_names: list[str]
) -> np.ndarray:
    if value is None:
        return np.full(n, np.inf)
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError):
        raise InfeasibleLimitsError(
            f"{name}={value!r}: expected one limit or one per joint ({n}: {joint_names}), positive"
        ) from None
    bad = np.flatnonzero(~(arr >= 0) | np.isnan(arr))
    if bad.size:
        k = int(bad[0])
        raise InfeasibleLimitsError(
            f"{name} limit of joint {joint_names[k]!r} is {float(arr[k])!r}: expected a number >= 0 (inf for none)",
            joint_names[k],
        )
    return arr


#: Grid intervals over a motion by default (toppra's cost is linear in them; the duration
#: converges like 1 / grid: 4000 intervals are within 0.6 % of toppra on a 12,000-point grid on the paper's paths).
GRID_SAMPLES = 4000
#: Largest path velocity squared (the timing law's ``x = sd^2``, sd dimensionless: s is the path's own time) and path
#: acceleration [1/s] when no limit bounds them: at most 1000 times faster than the path's own timing
#: (toppra's seidel solver returns NaN controllable sets for 1e8 and above).
X_BOUND = 1e6
#: The tighter bounds on ``x`` tried in turn when toppra loses the controllable set at :data:`X_BOUND` (sd <= 100, 10).
X_BOUND_RETRIES = (1e4, 1e2)
#: Fewest grid intervals per knot interval.
MIN_PER_KNOT = 4
#: Rounds of halving the grid intervals where the limits are exceeded between grid points,
#: then rounds of tightening the limits on the intervals still exceeding them (no halving: tightening alone
#: converges on the paper's paths in 1-3 rounds, and halving grows the grid).
HALVINGS = 0
TIGHTENINGS = 4


@dataclass(frozen=True, eq=False)
class Limits:
    """Joint limits of a retiming, each (n_joints,), inf where none; ``dynamics`` for torque limits.

    Attributes:
        velocity: [rad/s or m/s].
        acceleration: [rad/s^2 or m/s^2].
        torque: [N m or N]; all inf unless torque limits were asked for.
        dynamics: The arm's inverse dynamics (:class:`planar_redundant.model.dynamics._Dynamics`) when
            ``torque`` has a finite entry, else None.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    torque: np.ndarray
    dynamics: Any = None

    @property
    def n(self) -> int:
        return int(self.velocity.size)


def _rows(motion: Motion, lim: Limits, s: np.ndarray, interval: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(A, B, C)``, each (m, d): the limits at path points as rows ``|A u + B x + C| <= 1``, ``(u, x) = (sdd, sd^2)``.

    One row per finite limit, the limit dividing it: acceleration ``(q' u + q'' x) / a_max``,
    velocity ``q'^2 x / v_max^2`` (>= 0: ``|qd| <= v_max``), torque
    ``(a u + b x + c) / tau_max`` (:func:`planar_redundant.model.dynamics.path_coefficients`).
    ``interval`` (m,) names the knot interval whose cubic is evaluated (one-sided values at knots).
    """
    dq = motion.path(s, 1, interval)
    ddq = motion.path(s, 2, interval)
    fa, fv, ft = (np.isfinite(x) for x in (lim.acceleration, lim.velocity, lim.torque))
    A = [dq[:, fa] / lim.acceleration[fa], np.zeros((s.size, int(fv.sum())))]
    B = [ddq[:, fa] / lim.acceleration[fa], dq[:, fv] ** 2 / lim.velocity[fv] ** 2]
    C = [np.zeros((s.size, int(fa.sum()))), np.zeros((s.size, int(fv.sum())))]
    if ft.any():
        a, b, c = path_coefficients(lim.dynamics, motion.path(s, 0, interval), dq, ddq)
        A.append(a[:, ft] / lim.torque[ft])
        B.append(b[:, ft] / lim.torque[ft])
        C.append(c[:, ft] / lim.torque[ft])
    return np.hstack(A), np.hstack(B), np.hstack(C)


def _intervals(motion: Motion, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knot intervals of the grid intervals ``[s_i, s_i+1]`` (K - 1,): the start's from the right = the end's from the left."""
    k = np.clip(np.searchsorted(motion.knots, s[:-1], side="right") - 1, 0, motion.knots.size - 2)
    return k, k


class _GridRows:
    """The rows of :func:`_rows` on one grid, computed once for all the rounds on that grid.

    ``start`` / ``end``: at each grid interval's two ends, on the interval's own cubic
    (one-sided at knots); ``inner``: at ``per + 1`` equally spaced path points per
    interval (the check between grid points, :meth:`excess`). ``xmax``: the velocity
    limits' bound on ``x = sd^2`` at the grid points.
    """

    def __init__(self, motion: Motion, lim: Limits, s: np.ndarray, per: int) -> None:
        self.s, self.per = s, per
        k, _ = _intervals(motion, s)
        # Every grid point from the right (the start of its interval) and, at the knots only, from the left:
        # elsewhere the cubic is the same on both sides, so an interval's end is the next one's start.
        right = _rows(motion, lim, s, np.append(k, k[-1]))
        at_knot = np.flatnonzero(np.isin(s[1:-1], motion.knots)) + 1
        self.start = tuple(r[:-1] for r in right)
        self.end = tuple(r[1:].copy() for r in right)
        if at_knot.size:
            left = _rows(motion, lim, s[at_knot], k[at_knot - 1])
            for end, values in zip(self.end, left, strict=True):
                end[at_knot - 1] = values
        f = np.linspace(0.0, 1.0, per + 1)[1:-1]  # the ends are start / end
        ds = np.diff(s)
        inner_s = (s[:-1, None] + f[None, :] * ds[:, None]).ravel()
        self.inner = _rows(motion, lim, inner_s, np.repeat(k, f.size))
        self.f = f
        dq = motion.path(s, 1)
        with np.errstate(divide="ignore"):
            self.xmax = np.min(np.where(np.isfinite(lim.velocity), lim.velocity**2 / dq**2, np.inf), axis=1)

    def excess(self, sd: np.ndarray) -> np.ndarray:
        """(K - 1,) the largest ``|A u + B x + C|`` (> 1: a limit exceeded) over each grid interval.

        With ``x = sd^2`` linear in ``s`` and ``u`` constant on each interval (the timing law).
        """
        x = sd**2
        u = np.diff(x) / (2.0 * np.diff(self.s))
        n = self.s.size - 1
        worst = np.zeros(n)
        if self.start[0].shape[1] == 0:
            return worst
        for (A, B, C), xs in (
            (self.start, x[:-1]),
            (self.end, x[1:]),
        ):
            worst = np.maximum(worst, np.abs(A * u[:, None] + B * xs[:, None] + C).max(axis=1))
        if self.f.size:
            xx = (x[:-1, None] + self.f[None, :] * np.diff(x)[:, None]).ravel()
            A, B, C = self.inner
            value = np.abs(A * np.repeat(u, self.f.size)[:, None] + B * xx[:, None] + C).max(axis=1)
            worst = np.maximum(worst, value.reshape(n, self.f.size).max(axis=1))
        return worst


class _PathConstraint:
    """Every limit as one toppra canonical linear constraint, exact at both ends of every grid interval.

    toppra's interpolation scheme constrains grid interval ``i`` at its start with
    ``(u_i, x_i)`` and at its end with ``(u_i, x_i + 2 ds u_i) = (u_i, x_i+1)``; here
    both ends are evaluated on interval ``i``'s own cubic (one-sided at knots, where
    ``q''`` and the torque jump), so that no point "just before each knot" is needed,
    and each row is divided by a weight ``w_i <= 1`` of its interval (local tightening
    where the limits are exceeded between grid points). Duck-typed for toppra's
    solver wrappers (``LinearConstraint``).
    """

    def __init__(self, rows: _GridRows, weights: np.ndarray, x_bound: float = X_BOUND) -> None:
        from toppra.constraint import ConstraintType, DiscretizationType  # imported by _timing_grid

        self.constraint_type = ConstraintType.CanonicalLinear
        self.discretization_type = DiscretizationType.Interpolation
        self.n_extra_vars = 0
        self.identical = True
        self.rows, self.weights = rows, weights
        self.x_bound = x_bound

    def get_constraint_type(self) -> Any:
        return self.constraint_type

    def get_discretization_type(self) -> Any:
        return self.discretization_type

    def get_no_extra_vars(self) -> int:
        return 0

    def compute_constraint_params(self, path: Any, gridpoints: np.ndarray, *args: Any, **kwargs: Any) -> tuple:
        s = self.rows.s
        w = self.weights[:, None]
        ar, br, cr = (x / w for x in self.rows.start)
        al, bl, cl = (x / w for x in self.rows.end)
        d = ar.shape[1]
        delta = np.diff(s)[:, None]
        a, b, c = (np.zeros((s.size, 2 * d)) for _ in range(3))
        a[:-1, :d], a[:-1, d:] = ar, al + 2.0 * delta * bl
        b[:-1, :d], b[:-1, d:] = br, bl
        c[:-1, :d], c[:-1, d:] = cr, cl
        # The last grid point has no interval after it: its own (left) values, twice.
        a[-1, :d] = a[-1, d:] = al[-1]
        b[-1, :d] = b[-1, d:] = bl[-1]
        c[-1, :d] = c[-1, d:] = cl[-1]
        eye = np.eye(2 * d)
        # Bounds on x = sd^2 at the grid points: the velocity limits (q' is continuous), and a large
        # finite one everywhere (toppra's seidel solver returns NaN controllable sets when x is unbounded);
        # likewise for u = sdd.
        xbound = np.stack([np.zeros(s.size), np.minimum(self.rows.xmax, self.x_bound)], axis=1)
        ubound = np.tile([-self.x_bound, self.x_bound], (s.size, 1))
        return a, b, c, np.vstack([eye, -eye]), np.ones(4 * d), ubound, xbound


def retime_motion(
    motion: Motion,
    velocity: np.ndarray | float | None,
    acceleration: np.ndarray | float | None,
    joint_names: list[str],
    *,
    torque: np.ndarray | float | None = None,
    robot: Any = None,
    samples: int = GRID_SAMPLES,
    verify_per_interval: int = 4,
) -> tuple[Motion, dict[str, float]]:
    """The fastest timing of ``motion``'s joint path under the limits, verified and corrected (module docstring).

    Args:
        motion: The motion to retime.
        velocity: Joint velocity limits [rad/s or m/s]: one value or (n_joints,); inf or None for none.
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2], likewise.
        joint_names: For messages.
        torque: Joint torque limits [N m, N for prismatic joints], likewise; needs ``robot``.
        robot: The :class:`~planar_redundant.model.robot.PlanarRobot` whose inertias and gravity give the torques.
        samples: Grid intervals over the motion (at least :data:`MIN_PER_KNOT` per knot interval).

    Returns:
        ``(motion, info)``: the retimed motion and ``duration``, ``scale`` (the
        correction factor k), ``velocity_ratio``, ``acceleration_ratio`` and
        ``torque_ratio`` (largest |qd| / v_max, |qdd| / a_max, |tau| / tau_max
        measured after correction), ``grid`` (grid points) and ``rounds``.

    Raises:
        InfeasibleLimitsError: A negative or NaN limit, a joint that must move
            with a zero limit, no finite limit at all, torques the arm cannot
            give (its weight alone), or toppra failing.
        MissingInertiaError: Torque limits for an arm without inertias.
    """
    n = motion.n_joints
    lim = _limits(velocity, acceleration, torque, robot, n, joint_names)
    _check_can_move(motion, lim, joint_names)
    s_all, sd_all, pause_mids, rounds = _timing_grid(motion, lim, samples, verify_per_interval)
    retimed = motion.retimed(s_all, sd_all)
    held = np.isin(s_all, pause_mids)
    scale, (rv, ra, rt) = _correction(retimed, lim, joint_names)
    if scale > 1.0:
        # Pauses keep their duration: their path velocity (the middle point; the ends are 0) is not scaled.
        retimed = motion.retimed(s_all, np.where(held, sd_all, sd_all / scale))
        rv, ra, rt = _ratios(retimed, lim)
    return retimed, {
        "duration": retimed.duration,
        "scale": float(scale),
        "velocity_ratio": rv,
        "acceleration_ratio": ra,
        "torque_ratio": rt,
        "grid": int(s_all.size),
        "rounds": int(rounds),
    }


def _limits(velocity: Any, acceleration: Any, torque: Any, robot: Any, n: int, joint_names: list[str]) -> Limits:
    vmax = _limit_array("velocity", velocity, n, joint_names)
    amax = _limit_array("acceleration", acceleration, n, joint_names)
    tmax = _limit_array("torque", torque, n, joint_names)
    dyn = None
    if np.any(np.isfinite(tmax)):
        from planar_redundant.model.dynamics import _Dynamics, require_inertias

        if robot is None:
            raise InfeasibleLimitsError(
                "torque limits need the arm's inertias: pass robot=<the PlanarRobot the plan was made for>"
            )
        if list(robot.joint_names) != list(joint_names):
            raise InfeasibleLimitsError(
                f"robot {robot.name!r} has joints {list(robot.joint_names)}; the motion has {joint_names}"
            )
        require_inertias(robot)
        dyn = _Dynamics(robot)
    return Limits(vmax, amax, tmax, dyn)


def _check_can_move(motion: Motion, lim: Limits, joint_names: list[str]) -> None:
    """InfeasibleLimitsError for a joint that moves with a zero limit, or when no finite limit bounds the timing."""
    moving = np.any(np.diff(motion.q, axis=0) != 0.0, axis=0)
    for limits, label in ((lim.velocity, "velocity"), (lim.acceleration, "acceleration"), (lim.torque, "torque")):
        blocked = np.flatnonzero(moving & (limits == 0))
        if blocked.size:
            k = int(blocked[0])
            raise InfeasibleLimitsError(
                f"joint {joint_names[k]!r} must move along the path but its {label} limit is 0", joint_names[k]
            )
    if not any(np.any(np.isfinite(x[moving])) for x in (lim.velocity, lim.acceleration, lim.torque)):
        raise InfeasibleLimitsError(
            "no finite velocity, acceleration or torque limit for any joint that moves: nothing bounds the timing"
        )
    if lim.dynamics is not None:
        _check_holds_against_gravity(motion, lim, joint_names)


#: Samples of the joint path for the static torques, over all its knot intervals (and at least 2 per interval):
#: a few thousand inverse dynamics, a few milliseconds.
GRAVITY_SAMPLES = 4000


def _check_holds_against_gravity(motion: Motion, lim: Limits, joint_names: list[str]) -> None:
    """InfeasibleLimitsError when a torque limit cannot even hold the arm still somewhere on its joint path.

    Gravity alone (the arm at rest: the static torque, independent of the timing) is the least a joint needs at
    each configuration of the path, however slowly it is run. Every joint over its limit is named with the
    largest static torque it needs along the whole path (the via points and between them) and where, so that
    one correction of the limits is enough (naming the first via point over the limit made the user raise it
    one via point at a time).
    """
    knots = motion.knots
    per = max(2, GRAVITY_SAMPLES // max(1, knots.size - 1))
    u = np.arange(per) / per
    s = np.concatenate([(knots[:-1, None] + u * np.diff(knots)[:, None]).ravel(), knots[-1:]])
    q = motion.path(s)
    g = np.abs(lim.dynamics.rnea(q, np.zeros_like(q), np.zeros_like(q)))
    worst = g.argmax(axis=0)  # per joint: the sample of the largest static torque
    peak = g[worst, np.arange(g.shape[1])]
    over = np.flatnonzero(peak > lim.torque)
    if over.size == 0:
        return
    parts = []
    for k in over:
        m = int(worst[k])
        i, at_knot = divmod(m, per)
        where = f"at via point {i}" if at_knot == 0 else f"between via points {i} and {i + 1}"
        parts.append(
            f"joint {joint_names[k]!r} needs up to {peak[k]:.4g} N m to hold the arm against gravity ({where}), "
            f"above its torque limit {lim.torque[k]:g}"
        )
    first = int(over[np.argmax(peak[over] / lim.torque[over])])  # the joint the most over its limit
    raise InfeasibleLimitsError(
        "; ".join(parts) + ": a torque limit must exceed the largest static torque along the path "
        "(plus what the motion needs to accelerate)",
        joint_names[first],
    )


def _timing_grid(
    motion: Motion, lim: Limits, samples: int, verify_per_interval: int
) -> tuple[np.ndarray, np.ndarray, list[float], int]:
    """``(s, sd, pause_mids, rounds)``: path parameter [s] and its rate over the whole motion, stretch by stretch.

    Pauses (knots with the same joints) are held for their own duration; the
    stretches in between are timed by toppra (:func:`_moving_stretch`).
    """
    from planar_redundant.motion._toppra import import_toppra

    # toppra's one import (without matplotlib) for everything below: _PathConstraint, _toppra. (No
    # toppra.setup_logging: it added a stderr handler per call; _toppra runs toppra with its logger quiet.)
    import_toppra()
    knots = motion.knots
    flat = np.all(np.diff(motion.q, axis=0) == 0.0, axis=1)  # pauses: the arm holds still
    per_knot = max(MIN_PER_KNOT, int(np.ceil(samples / max(1, knots.size - 1))))
    grid_s: list[np.ndarray] = []
    grid_sd: list[np.ndarray] = []
    pause_mids: list[float] = []
    rounds = 0
    i = 0
    m = knots.size
    while i < m - 1:
        j = i
        if flat[i]:
            while j < m - 1 and flat[j]:
                j += 1
            # Hold still for the pause's own duration: sd 0 -> v -> 0 over its two halves, 2 ds / v = duration.
            s0, s1 = knots[i], knots[j]
            v = 2.0  # 2 ds / v = ds = s1 - s0, the pause's duration in the identity law (knots are the original times)
            grid_s.append(np.array([s0, 0.5 * (s0 + s1), s1]))
            pause_mids.append(0.5 * (s0 + s1))
            grid_sd.append(np.array([0.0, v, 0.0]))
        else:
            while j < m - 1 and not flat[j]:
                j += 1
            gridpoints, sd_vec, r = _moving_stretch(motion, lim, i, j, per_knot, verify_per_interval)
            rounds = max(rounds, r)
            grid_s.append(gridpoints)
            grid_sd.append(sd_vec)
        i = j
    s_all = np.concatenate([g if k == 0 else g[1:] for k, g in enumerate(grid_s)])
    sd_all = np.concatenate([g if k == 0 else g[1:] for k, g in enumerate(grid_sd)])
    return s_all, sd_all, pause_mids, rounds


def _moving_stretch(
    motion: Motion, lim: Limits, i: int, j: int, per_knot: int, verify_per_interval: int
) -> tuple[np.ndarray, np.ndarray, int]:
    """``(gridpoints, sd, rounds)`` of toppra's timing of knots ``i .. j``, refined and tightened between grid points.

    After each solve the limits are sampled inside every grid interval
    (:meth:`_GridRows.excess`): intervals exceeding them are first halved
    (:data:`HALVINGS` rounds), then their rows divided by the excess found
    (:data:`TIGHTENINGS` rounds), so that what is left for the uniform correction
    is tiny and the timing stays time-optimal on the grid.
    """
    sub = motion.knots[i : j + 1]
    gridpoints = _grid_points(sub, per_knot)
    weights = np.ones(gridpoints.size - 1)
    path = _JointPath(motion, float(sub[0]), float(sub[-1]))
    best = None
    rows = _GridRows(motion, lim, gridpoints, verify_per_interval)
    x_bound = X_BOUND
    for round_ in range(HALVINGS + TIGHTENINGS + 1):
        if rows.s is not gridpoints:
            rows = _GridRows(motion, lim, gridpoints, verify_per_interval)
        try:
            sd_vec = _toppra(_PathConstraint(rows, weights, x_bound), path, gridpoints, i, j)
        except InfeasibleLimitsError:
            if x_bound > X_BOUND_RETRIES[-1]:
                # Where the path's own speed is unbounded (the quintic rest ends: q' and q'' vanish at the
                # end, so no limit bounds sd there) toppra's seidel solver can lose the controllable set
                # numerically at X_BOUND: the same grid again under a tighter bound on sd (on long paths
                # like the paper's, 1e6 never fails and the results stay those of 1e6).
                x_bound = next(b for b in X_BOUND_RETRIES if b < x_bound)
                continue
            if best is None:
                raise
            break  # a tightening made the stretch infeasible (gravity near a limit): keep the last timing
        best = (gridpoints, sd_vec, round_)
        excess = rows.excess(sd_vec)
        bad = np.flatnonzero(excess > 1.0 + 1e-9)
        if bad.size == 0 or round_ == HALVINGS + TIGHTENINGS:
            break
        if round_ < HALVINGS:
            mids = 0.5 * (gridpoints[bad] + gridpoints[bad + 1])
            gridpoints = np.sort(np.concatenate([gridpoints, mids]))
            weights = _split_weights(weights, bad)
        else:
            weights = weights.copy()
            weights[bad] /= excess[bad] * (1.0 + 1e-6)
    assert best is not None
    return np.asarray(best[0], dtype=float), best[1], best[2]


def _split_weights(weights: np.ndarray, bad: np.ndarray) -> np.ndarray:
    """The interval weights after halving the intervals ``bad``: each half keeps its parent's weight."""
    reps = np.ones(weights.size, dtype=int)
    reps[bad] = 2
    return np.repeat(weights, reps)


def _grid_points(knots: np.ndarray, per_knot: int) -> np.ndarray:
    """``per_knot`` equal intervals per knot interval (the knots are grid points)."""
    h = np.diff(knots)
    u = np.arange(per_knot) / per_knot
    inner = (knots[:-1, None] + u[None, :] * h[:, None]).ravel()
    return np.unique(np.concatenate([inner, knots[-1:]]))


def _toppra(constraint: Any, path: _JointPath, gridpoints: np.ndarray, i: int, j: int) -> np.ndarray:
    """toppra's path velocities (K,) at ``gridpoints``, rest to rest, or InfeasibleLimitsError."""
    import toppra.algorithm as algo  # imported by _timing_grid

    from planar_redundant.motion._toppra import quiet_toppra

    instance = algo.TOPPRA(
        [constraint], path, gridpoints=gridpoints, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )
    sd_vec = None
    try:
        # toppra's warnings of a lost controllable set are expected (the caller retries under a tighter bound);
        # a failure that matters is our InfeasibleLimitsError below.
        with quiet_toppra():
            instance.compute_parameterization(0.0, 0.0)
        data = instance.problem_data
        if data.return_code == algo.ParameterizationReturnCode.Ok:
            sd_vec = np.asarray(data.sd_vec, dtype=float).reshape(-1)
    except Exception as exc:  # toppra raises bare exceptions on degenerate input
        raise InfeasibleLimitsError(f"toppra could not time the path between via points {i} and {j}: {exc}") from None
    if sd_vec is None:
        raise InfeasibleLimitsError(
            f"toppra found no timing for the path between via points {i} and {j} ({data.return_code})"
        )
    sd_vec = np.maximum(sd_vec, 0.0)
    sd_vec[0] = sd_vec[-1] = 0.0
    if np.any((sd_vec[:-1] == 0) & (sd_vec[1:] == 0)):
        raise InfeasibleLimitsError(
            f"the limits stop the motion between via points {i} and {j} (zero path velocity over a grid interval)"
        )
    return sd_vec


def _check_times(motion: Motion) -> np.ndarray:
    """Times at which a timing is checked: every grid point, grid interval middle and the instant just before the
    interval's end, and 2 kHz. The path acceleration jumps at every grid point, so ``qdd`` has two one-sided
    values there: the left limits are seen only just before the end (an offset sampling found a motion whose
    right-hand values held 2.9 % over its limit at the left limits)."""
    u = np.array([0.0, 0.5, 1.0 - 1e-6])
    return np.concatenate(
        [(motion.grid_t[:-1, None] + u * np.diff(motion.grid_t)[:, None]).ravel(), motion.dense_times(2000.0)]
    )


def _sampled(motion: Motion, lim: Limits) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """``(qd, qdd, tau, q)`` at :func:`_check_times` (tau None without torque limits)."""
    q, qd, qdd = motion.sample(_check_times(motion))
    if lim.dynamics is None:
        return qd, qdd, None, q
    return qd, qdd, lim.dynamics.rnea(q, qd, qdd), q


def _correction(motion: Motion, lim: Limits, joint_names: list[str]) -> tuple[float, tuple[float, float, float]]:
    """The uniform time scale ``k >= 1`` (``t -> k t``) that brings every sampled value within its limit.

    Velocities scale by ``1 / k``, accelerations by ``1 / k^2`` and torques as
    ``g + (tau - g) / k^2`` (gravity ``g`` does not scale), so for a torque above
    its limit ``T``: ``k^2 >= (tau - g) / (T - g)`` (and symmetrically below ``-T``).
    Returns ``(k, ratios)``, ratios as :func:`_ratios` of ``motion`` (before scaling), from the same samples.
    """
    samples = _sampled(motion, lim)
    qd, qdd, tau, q = samples
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = [
            np.nan_to_num(np.where(np.isfinite(lim.velocity), np.abs(qd) / lim.velocity, 0.0), nan=0.0).max() ** 2,
            np.nan_to_num(np.where(np.isfinite(lim.acceleration), np.abs(qdd) / lim.acceleration, 0.0), nan=0.0).max(),
        ]
        T = np.where(np.isfinite(lim.torque), lim.torque, np.inf)
        over = np.flatnonzero(np.any(np.abs(tau) > T, axis=1)) if tau is not None else np.array([], dtype=int)
        if tau is not None and over.size:
            # Gravity only where a torque exceeds its limit.
            tau = tau[over]
            g = lim.dynamics.rnea(q[over], np.zeros_like(q[over]), np.zeros_like(q[over]))
            room_up, room_down = T - g, T + g
            if np.any(room_up <= 0) or np.any(room_down <= 0):
                # Rare: _check_holds_against_gravity sampled the path already; here between its samples.
                # The joint the most over its limit, with its largest static torque among these samples.
                ratio = np.where((room_up <= 0) | (room_down <= 0), np.abs(g) / T, 0.0)
                jk = int(np.argmax(ratio)) % ratio.shape[1]
                raise InfeasibleLimitsError(
                    f"joint {joint_names[jk]!r} needs up to {np.abs(g[:, jk]).max():.4g} N m to hold the arm against "
                    f"gravity along the path, above its torque limit {lim.torque[jk]:g}",
                    joint_names[jk],
                )
            dyn = tau - g
            need = np.where(tau > T, dyn / room_up, np.where(tau < -T, -dyn / room_down, 0.0))
            k2.append(float(np.nan_to_num(need, nan=0.0).max()))
    # A margin of 1e-5 below each limit at the samples (a motion 1e-5 slower at most): between the samples the
    # values can exceed the sampled ones by a few 1e-6 (an offset sampling at 10x the density found 1.7e-6).
    k = float(np.sqrt(max(1.0, *(x * (1.0 + SAMPLING_MARGIN) for x in k2))))
    return (k * (1.0 + 1e-9) if k > 1.0 else 1.0), _ratios(motion, lim, samples)


#: Relative margin kept below the limits at the retimer's own samples.
SAMPLING_MARGIN = 1e-5


def _ratios(motion: Motion, lim: Limits, samples: tuple | None = None) -> tuple[float, float, float]:
    """Largest |qd| / v_max, |qdd| / a_max and |tau| / tau_max over a dense sampling (0 where a limit is infinite)."""
    qd, qdd, tau, _ = _sampled(motion, lim) if samples is None else samples
    with np.errstate(divide="ignore", invalid="ignore"):
        rv = np.where(np.isfinite(lim.velocity), np.abs(qd) / lim.velocity, 0.0)
        ra = np.where(np.isfinite(lim.acceleration), np.abs(qdd) / lim.acceleration, 0.0)
        rt = 0.0 if tau is None else np.where(np.isfinite(lim.torque), np.abs(tau) / lim.torque, 0.0)
    return tuple(float(np.nan_to_num(np.asarray(r), nan=0.0).max()) for r in (rv, ra, rt))  # type: ignore[return-value]


def torque_limits(torque: Any, robot: Any, joint_names: list[str]) -> np.ndarray:
    """(n_joints,) torque limits [N m or N] of ``torque``: a value, one per joint, ``"urdf"`` (``<limit effort>``) or None (none)."""
    n = len(joint_names)
    if isinstance(torque, str):
        if torque != "urdf":
            raise InfeasibleLimitsError(f"torque={torque!r}: expected a limit, one per joint, 'urdf' or None")
        if robot is None:
            raise InfeasibleLimitsError(
                "torque='urdf' needs the arm: pass robot=<the PlanarRobot the plan was made for>"
            )
        from planar_redundant.model.dynamics import urdf_effort_limits

        limits = urdf_effort_limits(robot)
        if not np.any(np.isfinite(limits)):
            raise InfeasibleLimitsError(f"torque='urdf': the URDF of robot {robot.name!r} gives no <limit effort> (or 0)")
        return limits
    return _limit_array("torque", torque, n, joint_names)


# -- kept for planar_redundant.motion.slow_down and retime.held_exactly (grid halving with toppra's own constraints) --
#: Rounds of halving the grid intervals where the limits are exceeded between grid points (slow_down's loop).
REFINEMENTS = 4


def _grid(knots: np.ndarray, per_knot: int) -> np.ndarray:
    """Grid points: ``per_knot`` equal intervals per knot interval, plus a point just before each interior knot."""
    h = np.diff(knots)
    u = np.arange(per_knot) / per_knot
    inner = (knots[:-1, None] + u[None, :] * h[:, None]).ravel()
    before = knots[1:-1] - 1e-4 * np.minimum(h[:-1], h[1:])  # 1e-6 made toppra's seidel solver fail (controllable sets)
    return np.unique(np.concatenate([inner, before, knots[-1:]]))


def _interval_ratios(
    motion: Motion, s: np.ndarray, sd: np.ndarray, vmax: np.ndarray, amax: np.ndarray, per: int
) -> np.ndarray:
    """(K - 1,) largest of |qd| / v_max and |qdd| / a_max over each grid interval, sampled at ``per`` + 1 instants."""
    ds = np.diff(s)
    sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)
    dt = 2.0 * ds / (sd[:-1] + sd[1:])
    tau = np.linspace(0.0, 1.0, per + 1)[None, :] * dt[:, None]  # (K-1, per+1)
    ss = (s[:-1, None] + sd[:-1, None] * tau + 0.5 * sdd[:, None] * tau**2).clip(s[:-1, None], s[1:, None])
    v = (sd[:-1, None] + sdd[:, None] * tau).ravel()
    dq, ddq = motion.path(ss.ravel(), 1), motion.path(ss.ravel(), 2)
    qd = np.abs(dq * v[:, None])
    qdd = np.abs(ddq * (v**2)[:, None] + dq * np.repeat(sdd, per + 1)[:, None])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.maximum(np.where(np.isfinite(vmax), qd / vmax, 0.0), np.where(np.isfinite(amax), qdd / amax, 0.0))
    return np.nan_to_num(r, nan=0.0).max(axis=1).reshape(-1, per + 1).max(axis=1)
