"""Time-optimal retiming under joint velocity and acceleration limits (TOPP-RA), verified along the motion.

The joint path ``q(s)`` of a :class:`~planar_redundant.motion.Motion` is kept;
only its timing law ``s(t)`` changes, so the tip traces the same curve (the
deviation bound still holds) and passes every via point (at new times). The
timing comes from toppra (Pham and Pham, "A new approach to time-optimal path
parameterization based on reachability analysis", 2018), which maximises the
path velocity subject to::

    |q'(s) sd|                 <= v_max          (velocity)
    |q''(s) sd^2 + q'(s) sdd|  <= a_max          (acceleration)

at its grid points, with ``sd^2`` piecewise linear in ``s`` between them
(constant path acceleration): exactly the timing law ``Motion`` represents.

Between grid points the limits are not enforced by TOPP-RA (sampled at 1 kHz, a
20-point plan retimed on 100 grid points overshot a 5 rad/s^2 acceleration limit
by 37 %). Hence: (1) a grid of ``grid_per_knot`` intervals per knot interval,
plus a point just before every knot, where the monotone cubic's ``q''`` jumps
(so that both one-sided values are constrained); (2) verification on a dense
sampling (every grid interval at ``verify_per_interval`` points and 2 kHz);
(3) correction by uniform time scaling, ``t -> k t``, which divides
velocities by ``k`` and accelerations by ``k^2`` exactly:
``k = max(1, max |qd| / v_max, sqrt(max |qdd| / a_max))``. With the fine grid
``k`` is within a few per cent of 1, so the result stays close to time-optimal.

Pauses (knot intervals over which the joints do not move) keep their duration:
each moving stretch between pauses is retimed rest to rest.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.motion import Motion
from planar_redundant.result import Plan, Stage

__all__ = ["InfeasibleLimitsError", "retime", "retime_motion", "retime_stage"]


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


def _grid(knots: np.ndarray, per_knot: int) -> np.ndarray:
    """Grid points: ``per_knot`` equal intervals per knot interval, plus a point just before each interior knot."""
    h = np.diff(knots)
    u = np.arange(per_knot) / per_knot
    inner = (knots[:-1, None] + u[None, :] * h[:, None]).ravel()
    before = knots[1:-1] - 1e-4 * np.minimum(h[:-1], h[1:])  # 1e-6 made toppra's seidel solver fail (controllable sets)
    return np.unique(np.concatenate([inner, before, knots[-1:]]))


def _limit_array(name: str, value: np.ndarray | float | None, n: int, joint_names: list[str]) -> np.ndarray:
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


def retime_motion(
    motion: Motion,
    velocity: np.ndarray | float | None,
    acceleration: np.ndarray | float | None,
    joint_names: list[str],
    *,
    grid_per_knot: int = 8,
    verify_per_interval: int = 12,
) -> tuple[Motion, dict[str, float]]:
    """The fastest timing of ``motion``'s joint path under the limits, verified and corrected (module docstring).

    Args:
        motion: The motion to retime.
        velocity: Joint velocity limits [rad/s or m/s]: one value or (n_joints,); inf or None for none.
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2], likewise.
        joint_names: For messages.

    Returns:
        ``(motion, info)``: the retimed motion and ``duration``, ``scale`` (the
        correction factor k), ``velocity_ratio`` and ``acceleration_ratio``
        (largest |qd| / v_max and |qdd| / a_max measured after correction).

    Raises:
        InfeasibleLimitsError: A negative or NaN limit, a joint that must move
            with a zero limit, no finite limit at all, or toppra failing.
    """
    vmax = _limit_array("velocity", velocity, motion.n_joints, joint_names)
    amax = _limit_array("acceleration", acceleration, motion.n_joints, joint_names)
    _check_can_move(motion, vmax, amax, joint_names)
    s_all, sd_all, pause_mids = _timing_grid(motion, vmax, amax, grid_per_knot, verify_per_interval)
    retimed = motion.retimed(s_all, sd_all)
    rv, ra = _ratios(retimed, vmax, amax, verify_per_interval)
    scale = max(1.0, rv, float(np.sqrt(ra))) * (1.0 + 1e-9)
    if scale > 1.0 + 1e-9:
        # Pauses keep their duration: their path velocity (the middle point; the ends are 0) is not scaled.
        held = np.isin(s_all, pause_mids)
        retimed = motion.retimed(s_all, np.where(held, sd_all, sd_all / scale))
        rv, ra = _ratios(retimed, vmax, amax, verify_per_interval)
    return retimed, {
        "duration": retimed.duration,
        "scale": float(scale),
        "velocity_ratio": rv,
        "acceleration_ratio": ra,
    }


#: Rounds of halving the grid intervals where the limits are exceeded between grid points.
REFINEMENTS = 4


def _check_can_move(motion: Motion, vmax: np.ndarray, amax: np.ndarray, joint_names: list[str]) -> None:
    """InfeasibleLimitsError for a joint that moves with a zero limit, or when no finite limit bounds the timing."""
    moving = np.any(np.diff(motion.q, axis=0) != 0.0, axis=0)
    for limits, label in ((vmax, "velocity"), (amax, "acceleration")):
        blocked = np.flatnonzero(moving & (limits == 0))
        if blocked.size:
            k = int(blocked[0])
            raise InfeasibleLimitsError(
                f"joint {joint_names[k]!r} must move along the path but its {label} limit is 0", joint_names[k]
            )
    if not np.any(np.isfinite(vmax[moving])) and not np.any(np.isfinite(amax[moving])):
        raise InfeasibleLimitsError(
            "no finite velocity or acceleration limit for any joint that moves: nothing bounds the timing"
        )


def _timing_grid(
    motion: Motion,
    vmax: np.ndarray,
    amax: np.ndarray,
    grid_per_knot: int,
    verify_per_interval: int,
) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """``(s, sd, pause_mids)``: path parameter [s] and its rate over the whole motion, stretch by stretch.

    Pauses (knots with the same joints) are held for their own duration; the
    stretches in between are timed by toppra (:func:`_moving_stretch`).
    """
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("WARNING")
    big = 1e9  # toppra wants finite numbers; a limit this large never binds
    vlim = np.stack([-np.minimum(vmax, big), np.minimum(vmax, big)], axis=1)
    alim = np.stack([-np.minimum(amax, big), np.minimum(amax, big)], axis=1)
    constraints = [
        constraint.JointVelocityConstraint(vlim),
        constraint.JointAccelerationConstraint(alim, discretization_scheme=constraint.DiscretizationType.Interpolation),
    ]
    knots = motion.knots
    flat = np.all(np.diff(motion.q, axis=0) == 0.0, axis=1)  # pauses: the arm holds still
    grid_s: list[np.ndarray] = []
    grid_sd: list[np.ndarray] = []
    pause_mids: list[float] = []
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
            gridpoints, sd_vec = _moving_stretch(
                algo, constraints, motion, i, j, vmax, amax, grid_per_knot, verify_per_interval
            )
            grid_s.append(gridpoints)
            grid_sd.append(sd_vec)
        i = j
    s_all = np.concatenate([g if k == 0 else g[1:] for k, g in enumerate(grid_s)])
    sd_all = np.concatenate([g if k == 0 else g[1:] for k, g in enumerate(grid_sd)])
    return s_all, sd_all, pause_mids


def _moving_stretch(
    algo: Any,
    constraints: list[Any],
    motion: Motion,
    i: int,
    j: int,
    vmax: np.ndarray,
    amax: np.ndarray,
    grid_per_knot: int,
    verify_per_interval: int,
) -> tuple[np.ndarray, np.ndarray]:
    """``(gridpoints, sd)`` of toppra's timing of knots ``i .. j``, the grid refined where the limits are exceeded between grid points."""
    sub = motion.knots[i : j + 1]
    gridpoints = _grid(sub, grid_per_knot)
    path = _JointPath(motion, float(sub[0]), float(sub[-1]))
    for round_ in range(REFINEMENTS + 1):
        sd_vec = _toppra(algo, constraints, path, gridpoints, i, j)
        # Grid intervals where the limits are exceeded between grid points are halved, and toppra runs again.
        excess = _interval_ratios(motion, gridpoints, sd_vec, vmax, amax, verify_per_interval)
        bad = np.flatnonzero(excess > 1.0 + 1e-4)
        if bad.size == 0 or round_ == REFINEMENTS:
            break
        gridpoints = np.unique(np.concatenate([gridpoints, 0.5 * (gridpoints[bad] + gridpoints[bad + 1])]))
    return np.asarray(gridpoints, dtype=float), sd_vec


def _toppra(algo: Any, constraints: list[Any], path: _JointPath, gridpoints: np.ndarray, i: int, j: int) -> np.ndarray:
    """toppra's path velocities (K,) at ``gridpoints``, rest to rest, or InfeasibleLimitsError."""
    instance = algo.TOPPRA(
        constraints, path, gridpoints=gridpoints, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )
    sd_vec = None
    try:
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


def _ratios(motion: Motion, vmax: np.ndarray, amax: np.ndarray, per_interval: int) -> tuple[float, float]:
    """Largest |qd| / v_max and |qdd| / a_max over a dense sampling (0 where a limit is infinite).

    The path acceleration jumps at every grid point, so ``qdd`` has two one-sided values there:
    each interval is sampled from its start to just before its end (its left limit), else the
    left limits are never seen (an offset sampling found the line's retimed motion 2.9 % over).
    """
    u = np.append(np.arange(per_interval) / per_interval, 1.0 - 1e-6)
    t = np.concatenate(
        [(motion.grid_t[:-1, None] + u * np.diff(motion.grid_t)[:, None]).ravel(), motion.dense_times(2000.0)]
    )
    _, qd, qdd = motion.sample(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        rv = np.where(np.isfinite(vmax), np.abs(qd) / vmax, 0.0)
        ra = np.where(np.isfinite(amax), np.abs(qdd) / amax, 0.0)
    return float(np.nan_to_num(rv, nan=0.0).max()), float(np.nan_to_num(ra, nan=0.0).max())


def retime_stage(
    motion: Motion, velocity: np.ndarray, acceleration: np.ndarray, joint_names: list[str], before: float
) -> tuple[Motion, Stage]:
    """:func:`retime_motion` and its ``"retime"`` stage record (``before``: the duration it replaces [s])."""
    start = time.perf_counter()
    retimed, info = retime_motion(motion, velocity, acceleration, joint_names)
    stage = Stage(
        "retime",
        nfev=0,
        nit=1,
        wall_time=time.perf_counter() - start,
        exit_reason=f"time-optimal under the limits: {before:g} s -> {retimed.duration:.6g} s",
        info=info,
    )
    return retimed, stage


def retime(
    plan: Plan,
    velocity: np.ndarray | Sequence[float] | float | None = None,
    acceleration: np.ndarray | Sequence[float] | float | None = None,
) -> Plan:
    """The plan over the same geometric path, as fast as the joint limits allow (see the module docstring).

    Args:
        plan: A plan (its via points and joints are kept).
        velocity: Joint velocity limits [rad/s or m/s], one value or one per joint;
            None: the URDF's ``<limit velocity>`` recorded in the plan (none where the URDF gives none).
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2]; None for none.

    Returns:
        A new plan: same ``q``, ``path``, ``inserted`` and ``deviation``; a new motion
        (``plan.duration``, arrival times ``plan.times``), a ``"retime"`` stage and the
        limits used in ``plan.limits``.

    Raises:
        InfeasibleLimitsError: A limit that cannot be met, named by joint.
    """
    if not isinstance(plan, Plan):
        raise InfeasibleLimitsError(f"plan of type {type(plan).__name__}: expected a planar_redundant.Plan")
    names = list(plan.joint_names)
    n = len(names)
    if velocity is None:
        velocity = np.asarray(plan.limits.get("velocity", [np.inf] * n), dtype=float)
    v = _limit_array("velocity", velocity, n, names)
    a = _limit_array("acceleration", acceleration, n, names)
    # Retiming a retimed plan starts again from its joint path: only s(t) changes.
    motion, stage = retime_stage(plan.trajectory, v, a, names, before=plan.duration)
    limits = {**plan.limits, "retime_velocity": v.tolist(), "retime_acceleration": a.tolist()}
    return replace(plan, motion=motion, stages=[*plan.stages, stage], limits=limits)
