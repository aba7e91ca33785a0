"""Obstacle avoidance on the self-motion manifold: track the target, push the links clear in the null space.

The classical redundancy resolution for avoidance (Liegeois 1977; Maciejewski and
Klein 1985): with the damped pseudo-inverse ``J^+ = J^T (J J^T + lambda^2 I)^-1``
of the tip Jacobian and the null-space projector ``N = I - J^+ J``::

    dq = J^+ e  -  alpha N grad H(q) / |N grad H(q)|

where ``e`` is the position error and ``H = sum max(0, c + margin - d)^2`` the
repulsive potential of :meth:`~planar_redundant.obstacles.Scene.gradient` (zero
once every pair is ``margin`` beyond the clearance). The first term keeps the
tip on its target, the second moves the joints along the self-motion manifold,
which leaves the tip where it is to first order, away from the obstacles. The
same update, with the path's increment added to ``e``, is the pseudo-inverse
method's avoidance term (:mod:`planar_redundant.planning.pinv`).
"""

from __future__ import annotations

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles import Scene
from planar_redundant.paths import ik

__all__ = ["MARGIN", "clear", "null_space_step"]

#: Distance beyond the clearance [m] to which the repulsive potential pushes.
MARGIN = 0.01
#: Null-space step length per update [rad or m].
STEP = 0.02


def null_space_step(
    robot: PlanarRobot, scene: Scene, q: np.ndarray, e: np.ndarray, damping: float = 1e-4, step: float = STEP
) -> np.ndarray:
    """``J^+ e - step N grad H / |N grad H|`` for a batch ``q`` (b, n_joints) and errors ``e`` (b, 2) [m]."""
    J = robot.jacobian_unchecked(q)  # (b, 2, nj)
    JJt = J @ np.swapaxes(J, 1, 2) + damping**2 * np.eye(2)
    Jp = np.swapaxes(J, 1, 2) @ np.linalg.inv(JJt)  # (b, nj, 2)
    dq = np.einsum("bij,bj->bi", Jp, e)
    H, g = scene.gradient(q, margin=MARGIN)
    Ng = g - np.einsum("bij,bjk,bk->bi", Jp, J, g)
    norm = np.linalg.norm(Ng, axis=1, keepdims=True)
    push = np.where((H[:, None] > 0) & (norm > 1e-12), -step * Ng / np.maximum(norm, 1e-300), 0.0)
    return dq + push


def clear(
    robot: PlanarRobot,
    scene: Scene,
    q: np.ndarray,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 400,
    tol: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Move each configuration along its self-motion manifold until it is clear, then back on target.

    Args:
        q: (b, n_joints) start configurations [rad or m]; targets: (b, 2) their via points [m].
        lower, upper: (n_joints,) joint limits.
        tol: Position error [m] at which the final Newton polish stops (0: until it no longer improves).

    Returns:
        ``(q, error, distance)``: (b, n_joints), (b,) position errors [m] and (b,) least signed
        distances [m]; a configuration is clear when ``distance >= scene.clearance``.
    """
    q = np.clip(np.array(q, dtype=float, copy=True), lower, upper)
    targets = np.asarray(targets, dtype=float)
    goal = scene.clearance + 0.5 * MARGIN  # beyond the clearance, so that the polish below keeps it
    for _ in range(iterations):
        d = scene.min_distance(q)
        active = d < goal
        if not active.any():
            break
        e = targets[active] - robot.fk_unchecked(q[active])
        dq = null_space_step(robot, scene, q[active], e)
        largest = np.max(np.abs(dq), axis=1, keepdims=True)
        dq *= np.minimum(1.0, ik.MAX_STEP / np.maximum(largest, 1e-300))
        q[active] = np.clip(q[active] + dq, lower, upper)
    q, err = ik.solve(robot, q, targets, lower, upper, tol=tol)
    return q, err, scene.min_distance(q)


def follow(
    robot: PlanarRobot,
    scene: Scene,
    q0: np.ndarray,
    waypoints: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`planar_redundant.paths.ik.follow` with the null-space avoidance term: the tip is driven through
    ``waypoints`` (k, 2) [m] while the links keep away from the obstacles; the last waypoint is
    solved to ``tol`` and the result moved clear (:func:`clear`).

    Returns:
        ``(q, error)`` at the last waypoint: (b, n_joints) and (b,) [m].
    """
    q = np.clip(np.array(q0, dtype=float, copy=True), lower, upper)
    for w in waypoints:
        for _ in range(2):
            e = w - robot.fk_unchecked(q)
            dq = null_space_step(robot, scene, q, e)
            largest = np.max(np.abs(dq), axis=1, keepdims=True)
            q = np.clip(q + dq * np.minimum(1.0, ik.MAX_STEP / np.maximum(largest, 1e-300)), lower, upper)
    target = np.broadcast_to(waypoints[-1], (q.shape[0], 2))
    q, _ = ik.solve(robot, q, target, lower, upper, tol=tol)
    q, err, _ = clear(robot, scene, q, target, lower, upper, iterations=100, tol=tol)
    return q, err


def transition_clearance(scene: Scene, a: np.ndarray, b: np.ndarray, samples: int = 9) -> np.ndarray:
    """(len(a), len(b)) least signed distance [m] along the straight joint-space moves from each ``a`` to each ``b``."""
    s = np.linspace(0.0, 1.0, samples)[:, None, None, None]
    path = a[None, :, None, :] + s * (b[None, None, :, :] - a[None, :, None, :])
    return scene.min_distance(path).min(axis=0)
