"""Holding the URDF's velocity limits by default: the path's timing, slowed only where it must be.

A path's times are the user's timing; the motion through the planned via points at those times
may still ask a joint for more than its ``<limit velocity>`` (a via point inserted to keep the
clearance swings a link round an obstacle in a few milliseconds). The default plan then keeps
the joint path ``q(s)`` (so the tip traces the same curve: deviation and clearance are
unchanged) and retimes ``s(t)`` with TOPP-RA (as :func:`planar_redundant.motion.timing.retime_motion`
does, from and to the path's own speed rather than rest) under three constraints:

* the joint velocity limits ``|q'(s) sd| <= v``;
* never faster than the path's own timing, ``sd <= 1``: the joint path gets one more
  coordinate, ``s`` itself (a cubic Hermite with unit slopes reproduces it exactly), whose
  velocity ``sd`` is limited to 1;
* accelerations no harsher than the path's own timing asks where it keeps the limits:
  ``a_j`` = the largest ``|qdd_j|`` of the path-timed motion over the knot intervals whose
  velocities hold (none is given by a URDF). Where every interval breaks a limit, the
  accelerations are left free.

Away from the intervals that break a limit TOPP-RA's fastest timing is the path's own
(``sd = 1`` is feasible there), so the motion keeps the user's times up to the slowed stretch
and is late by the time it added after it.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from planar_redundant.motion.motion import Motion
from planar_redundant.motion.peaks import interval_peaks

__all__ = ["slow_down"]


def slow_down(
    motion: Motion, velocity: np.ndarray, joint_names: list[str], *, free_acceleration: bool = False
) -> tuple[Motion, dict[str, Any]]:
    """The path-timed ``motion`` slowed where it breaks ``velocity`` (n_joints,) [rad/s or m/s] (module docstring).

    ``free_acceleration``: no acceleration limits (when TOPP-RA finds the ones above infeasible).

    Returns:
        ``(motion, info)``: the slowed motion (the same joint path) and ``before`` / ``duration`` [s],
        ``intervals`` (the knot intervals that broke a limit), ``acceleration`` (the limits used).
    """
    v = np.asarray(velocity, dtype=float)
    peaks, _, qdd_k, _ = interval_peaks(motion)  # in s, which is t for a path-timed motion
    over = np.any(np.isfinite(v) & (peaks > v), axis=1)
    fine = ~over
    a = np.where(fine.any(), np.max(np.where(fine[:, None], qdd_k, 0.0), axis=0), np.inf)
    a = np.where((a > 0) & (not free_acceleration), a, np.inf)  # a joint that does not accelerate where it holds: free
    # The extra coordinate s: value = the knot's parameter, slope 1 (Hermite reproduces a line exactly).
    augmented = Motion(
        motion.knots,
        np.column_stack([motion.q, motion.knots]),
        np.column_stack([motion.slopes, np.ones(motion.knots.size)]),
        motion.grid_s,
        motion.grid_t,
        motion.grid_sd,
        curvatures=np.concatenate([motion.curvatures, np.zeros((motion.knots.size - 1, 2, 1))], axis=2),
    )
    # toppra logs its numerical failures as warnings; the caller handles the exception they end in.
    logging.disable(logging.WARNING)
    try:
        grid_s, grid_sd = _toppra_capped(augmented, np.append(v, 1.0), np.append(a, np.inf), joint_names)
    finally:
        logging.disable(logging.NOTSET)
    retimed = augmented.retimed(grid_s, grid_sd)
    slowed = Motion(
        motion.knots, motion.q, motion.slopes, retimed.grid_s, retimed.grid_t, retimed.grid_sd, motion.curvatures
    )
    return slowed, {
        "before": motion.duration,
        "duration": slowed.duration,
        "intervals": np.flatnonzero(over).tolist(),
        "acceleration": a.tolist(),
    }


def _toppra_capped(
    augmented: Motion, vmax: np.ndarray, amax: np.ndarray, joint_names: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """TOPP-RA's ``(grid_s, sd)`` for the augmented joint path, starting and ending at the path's own speed
    (``sd = 1``: the joints are at rest there anyway, ``q'(s) = 0`` at both ends), the grid halved where the
    limits are exceeded between grid points (as :func:`planar_redundant.motion.timing.retime_motion` does)."""
    from planar_redundant.motion._toppra import import_toppra, quiet_toppra

    import_toppra()
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    from planar_redundant.motion.timing import REFINEMENTS, InfeasibleLimitsError, _grid, _interval_ratios, _JointPath

    big = 1e9  # toppra wants finite numbers; a limit this large never binds
    constraints = [
        constraint.JointVelocityConstraint(np.stack([-np.minimum(vmax, big), np.minimum(vmax, big)], axis=1)),
        constraint.JointAccelerationConstraint(
            np.stack([-np.minimum(amax, big), np.minimum(amax, big)], axis=1),
            discretization_scheme=constraint.DiscretizationType.Interpolation,
        ),
    ]
    knots = augmented.knots
    path = _JointPath(augmented, float(knots[0]), float(knots[-1]))
    gridpoints = _grid(knots, 8)
    for round_ in range(REFINEMENTS + 1):
        instance = algo.TOPPRA(
            constraints, path, gridpoints=gridpoints, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
        )
        try:
            with quiet_toppra():  # its warnings of a lost controllable set: a failure is our own error below
                instance.compute_parameterization(1.0, 1.0)
            data = instance.problem_data
            ok = data.return_code == algo.ParameterizationReturnCode.Ok
        except Exception as exc:  # toppra raises bare exceptions on degenerate input
            raise InfeasibleLimitsError(f"toppra could not slow the motion down: {exc}") from None
        if not ok:
            raise InfeasibleLimitsError(f"toppra found no slowed timing ({data.return_code})")
        sd = np.clip(np.asarray(data.sd_vec, dtype=float).reshape(-1), 0.0, 1.0)
        if np.any((sd[:-1] == 0) & (sd[1:] == 0)):
            raise InfeasibleLimitsError("the slowed timing stops the motion (zero path velocity over a grid interval)")
        excess = _interval_ratios(augmented, gridpoints, sd, vmax, amax, 12)
        bad = np.flatnonzero(excess > 1.0 + 1e-4)
        if bad.size == 0 or round_ == REFINEMENTS:
            return np.asarray(gridpoints, dtype=float), sd
        gridpoints = np.unique(np.concatenate([gridpoints, 0.5 * (gridpoints[bad] + gridpoints[bad + 1])]))
    raise AssertionError("unreachable")
