"""The pattern search stage (eq. 13): every via point on target, from the GA's best.

E_e is a sum of per-via-point errors, so its minimisation separates into n
independent problems of n_joints variables, solved in one batched pattern
search. A revolute joint whose limits span a full turn (the paper's +-pi) is
searched without bounds and wrapped back into its limits afterwards: on the
circle, a bounded search can stall at +-pi, although one turn around the same
configuration reaches the target. Via points still off target after the search
are restarted from their neighbours' solutions and from seeded random
configurations, up to ``restarts`` rounds; a via point on (or within 0.1 % of)
the boundary of a revolute arm's reach is also restarted from the boundary
configuration aimed at it (every link along the target direction, or, on the
inner boundary, the longest link along it and the others against it): there
the solution is that singular configuration, which the coordinate polls
approach only slowly.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.optim import pattern_search
from planar_redundant.planning import compiled as _compiled
from planar_redundant.planning.fitness import OBSTACLE_WEIGHT
from planar_redundant.planning.result import Stage
from planar_redundant.planning.run import Run

__all__ = ["POINT_TOL", "gps_stage"]

#: Per-via-point error [m] below which the pattern search result counts as on target.
POINT_TOL = 1e-13


def _periodic(robot: PlanarRobot, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Joints searched without bounds by GPS: rotations whose range is a full turn or more."""
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    return rotary & (upper - lower >= 2 * np.pi - 1e-9)


def _wrap(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """Shift periodic joints by whole turns into [lower, upper] (unchanged if already inside)."""
    turns = np.where(
        q < lower, np.ceil((lower - q) / (2 * np.pi)), np.where(q > upper, -np.ceil((q - upper) / (2 * np.pi)), 0.0)
    )
    return np.where(periodic, q + turns * 2 * np.pi, q)


SearchFn = Callable[[np.ndarray, np.ndarray | None], Any]


def _numpy_search(run: Run, ps_lower: np.ndarray, ps_upper: np.ndarray) -> SearchFn:
    """``search(X0, idx)``: the batched pattern search of :mod:`planar_redundant.optim` on the per-via-point
    errors, of every via point (``idx`` None) or of the via points ``idx`` (one start each, the restarts)."""
    robot, fitness, options = run.request.robot, run.fitness, run.request.ps_options

    def search(X0: np.ndarray, idx: np.ndarray | None) -> Any:
        if idx is None:
            return pattern_search(fitness.point_errors, X0, ps_lower, ps_upper, options=options)

        def errors_for(X: np.ndarray) -> np.ndarray:
            P = robot.fk_unchecked(X)
            err = np.sqrt(np.sum((P - fitness.targets[idx][:, None, :]) ** 2, axis=-1))
            if fitness.scene is not None:  # the same exact penalty as Fitness.point_errors
                err = err + OBSTACLE_WEIGHT * fitness.scene.intrusion(X)
            return err

        return pattern_search(errors_for, X0, ps_lower, ps_upper, options=options)

    return search


def gps_stage(run: Run) -> None:
    """Pattern search on the per-via-point errors from ``run.q``, then restarts for the via points left off target.

    The search runs on compiled kernels where :func:`planar_redundant.planning.compiled.gps_supported` allows
    (the same searches); the restarts and the record are the same either way.
    """
    robot, fitness = run.request.robot, run.fitness
    lower, upper = run.lower, run.upper
    start = time.perf_counter()
    periodic = _periodic(robot, lower, upper)
    # Continuous and unlimited joints: the URDF gives no bounds, so neither does the search.
    ps_lower = np.where(periodic, -np.inf, robot.lower)
    ps_upper = np.where(periodic, np.inf, robot.upper)
    compiled = _compiled.gps_supported(run)
    search = (_compiled.gps_search if compiled else _numpy_search)(run, ps_lower, ps_upper)
    res = search(run.q, None)
    q = _wrap(np.asarray(res.x), lower, upper, periodic)
    err = np.asarray(res.fun, dtype=float)
    nfev, nit = int(np.sum(res.nfev)), int(np.max(res.nit))
    boundary = _boundary_configurations(robot, fitness.targets, lower, upper, periodic)
    rounds = 0
    while rounds < run.request.restarts:
        off = np.flatnonzero(err > POINT_TOL)
        if off.size == 0:
            break
        rounds += 1
        X0, idx = _restart_points(run.rng, q, err, off, lower, upper, boundary)
        r2 = search(X0, idx)
        nfev += int(np.sum(r2.nfev))
        x2 = _wrap(np.asarray(r2.x), lower, upper, periodic)
        f2 = np.asarray(r2.fun, dtype=float)
        for k, i in enumerate(idx):
            if f2[k] < err[i]:
                q[i], err[i] = x2[k], f2[k]
    run.q = q
    run.progress({"stage": "gps", "E_e": float(err.sum()), "iterations": nit})
    run.stages.append(
        Stage(
            "gps",
            nfev=nfev,
            nit=nit,
            wall_time=time.perf_counter() - start,
            exit_reason=str(res.message) + (f"; {rounds} restart round(s)" if rounds else ""),
            history={k: np.asarray(v) for k, v in getattr(res, "history", {}).items()},
            info={
                "exit_flags": np.asarray(res.exit_flag).tolist(),
                "restart_rounds": rounds,
                "periodic_joints": [robot.joint_names[k] for k in np.flatnonzero(periodic)],
                **({"compiled": True} if compiled else {}),
            },
        )
    )


def _restart_points(
    rng: np.random.Generator,
    q: np.ndarray,
    err: np.ndarray,
    off: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    boundary: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """``(X0, owners)``: candidate starts (m, n_joints) and the via point each is for (m,).

    For each off-target via point: its neighbours' solution (the arm moves little
    between via points), one random configuration in the GA's box, and its
    boundary configuration where it has one. The random draws are in via point order.
    """
    n = q.shape[0]
    starts, owners = [], []
    for i in off:
        neighbours = [q[j] for j in (i - 1, i + 1) if 0 <= j < n and err[j] <= POINT_TOL] or [q[i]]
        starts += [neighbours[0], rng.uniform(lower, upper)]
        owners += [i, i]
        if boundary is not None and np.isfinite(boundary[i]).all():
            starts.append(boundary[i])
            owners.append(i)
    return np.array(starts), np.array(owners)


def _boundary_configurations(
    robot: PlanarRobot,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    periodic: np.ndarray,
    rel_tol: float = 1e-3,
) -> np.ndarray | None:
    """For a revolute arm, the boundary configuration aimed at each via point near the edge of the reach (NaN rows elsewhere).

    With link vectors ``v_k`` at rest (directions ``alpha_k``) the tip is
    ``c_1 + sum_k |v_k| exp(i psi_k)``, ``psi_k = Phi_k + alpha_k``, ``Phi_k = sum_{j<=k} s_j q_j``.
    On the outer boundary every ``psi_k`` is the target direction ``theta``; on
    the inner one the longest link has ``psi = theta`` and the others ``theta + pi``.
    Then ``s_k q_k = Phi_k - Phi_{k-1}``. None for arms with prismatic joints.
    """
    if "prismatic" in robot.joint_types:
        return None
    rest = robot.joint_positions(np.zeros(robot.n_joints))
    v = np.diff(rest, axis=0)
    lengths, alpha = np.hypot(v[:, 0], v[:, 1]), np.arctan2(v[:, 1], v[:, 0])
    inner, outer = robot.reach()
    d = targets - robot.base
    r, theta = np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0])
    against = np.where(np.arange(robot.n_joints) == int(np.argmax(lengths)), 0.0, np.pi)
    psi = np.where((outer - r <= rel_tol * outer)[:, None], theta[:, None], np.nan)
    if inner > 0:
        psi = np.where((r - inner <= rel_tol * outer)[:, None], theta[:, None] + against, psi)
    phi = psi - alpha
    q = np.diff(phi, axis=1, prepend=0.0) * robot.axis_signs
    q = np.remainder(q + np.pi, 2 * np.pi) - np.pi
    return np.where(np.isnan(q), np.nan, _wrap(np.nan_to_num(q), lower, upper, periodic))
