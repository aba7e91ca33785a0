"""A global choice of solution branch: the least-motion chain over several exact solutions per via point.

A per-via-point solver (the paper's GA + GPS) picks, at every via point, *an*
exact configuration; consecutive ones may lie on different branches (elbow up
at one point, elbow down at the next), and the arm then flips between them. A
local refinement (``smooth``) cannot undo a flip: it stays on the branches it
is given. This module chooses the branches globally, by dynamic programming
(a Viterbi pass) over a small set of exact candidates per via point::

    cost_i(c) = min_p  cost_i-1(p) + |c - p|^2          (cost_-1 = 0 at q_init)

The candidates at via point ``i`` are the per-point solution given, and every
surviving candidate of via point ``i - 1`` *followed* to via point ``i`` along
the desired path (resolved-rate tracking, :func:`planar_redundant.paths.ik.follow`),
which continues its branch. The first via point is also reached by following
the straight line from the tip at ``q_init``. Only exact candidates (error
<= 1e-12 m) count; near-duplicates are merged; the ``beam`` cheapest survive.
One of the chains followed from ``q_init`` is the pseudo-inverse's, so the
chosen chain moves the joints no more than that one whenever it survives the
beam, and never jumps between branches when a continuous chain exists.
Steps of continuous joints are measured modulo a full turn.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.paths import ik
from planar_redundant.paths.path import Path

__all__ = ["least_motion_chain"]

#: Exact: the planner's per-via-point tolerance for a candidate.
EXACT = 1e-12


def _steps(a: np.ndarray, b: np.ndarray, continuous: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) squared joint distances, continuous joints modulo 2 pi."""
    d = b[None, :, :] - a[:, None, :]
    d = np.where(continuous, np.remainder(d + np.pi, 2 * np.pi) - np.pi, d)
    return np.sum(d * d, axis=-1)


def least_motion_chain(
    robot: PlanarRobot,
    path: Path,
    q_init: np.ndarray,
    q_points: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    beam: int = 6,
    substeps: int = 8,
    admissible: Callable[[np.ndarray], np.ndarray] | None = None,
    scene: Any = None,
) -> tuple[np.ndarray, dict[str, int]]:
    """The chain of exact configurations with the least summed squared joint step (see the module docstring).

    Args:
        robot: The arm.
        path: The desired path (n via points).
        q_init: (n_joints,) configuration before the first via point.
        q_points: (n, n_joints) exact per-via-point solutions (e.g. GA + GPS).
        lower, upper: (n_joints,) joint limits.
        beam: Candidates kept per via point.
        substeps: Intermediate tip positions at most when following a candidate to the next via point.
        admissible: ``(m, n_joints) -> (m,)`` bool, the candidates allowed (e.g. clear of obstacles);
            ``q_points[i]`` is kept when none is.
        scene: Obstacles (a :class:`~planar_redundant.obstacles.Scene`): candidates are followed
            with the null-space avoidance term (:func:`planar_redundant.planning.avoid.follow`), and a step
            whose straight joint-space move comes closer than the clearance costs 1e6 per metre
            short, so that the chain keeps clear between via points wherever a clear chain exists.

    Returns:
        ``(q, info)``: (n, n_joints) joints (continuous joints unwrapped from
        ``q_init``) and counts (``candidates``: evaluated, ``switched``: via
        points whose configuration differs from ``q_points``).
    """
    continuous = robot.continuous
    n = path.n
    # Intermediate tip positions per segment: up to ``substeps``, one per 2 % of the arm's
    # reach covered (dense via points need none in between: 2000 points on the paper's line
    # are 0.4 mm apart).
    reach = max(float(robot.reach()[1]), 1e-9)
    first = np.linalg.norm(path.points[0] - robot.fk_unchecked(q_init))
    lengths = np.concatenate([[first], np.linalg.norm(np.diff(path.points, axis=0), axis=1)])
    counts = np.clip(np.ceil(lengths / (0.02 * reach)).astype(int), 1, substeps)
    layers: list[np.ndarray] = []
    parents: list[np.ndarray] = []
    prev = q_init[None, :]
    cost = np.zeros(1)
    evaluated = 0
    for i in range(n):
        u = np.linspace(0.0, 1.0, int(counts[i]) + 1)[1:]
        cands, found = _candidates(robot, path, i, q_init, prev, q_points[i], lower, upper, u, scene)
        evaluated += found
        if admissible is not None:
            ok = np.asarray(admissible(cands), dtype=bool)
            ok[0] |= not ok.any()  # the per-point solution stays when nothing is admissible
            cands = cands[ok]
        total = cost[:, None] + _steps(prev, cands, continuous)
        if scene is not None:
            from planar_redundant.planning.avoid import transition_clearance

            total += 1e6 * np.maximum(scene.clearance - transition_clearance(scene, prev, cands), 0.0)
        parent = np.argmin(total, axis=0)
        c_cost = total[parent, np.arange(cands.shape[0])]
        order = np.argsort(c_cost, kind="stable")[:beam]
        layers.append(cands[order])
        parents.append(parent[order])
        prev, cost = cands[order], c_cost[order]
    # Back-track the cheapest chain.
    chain = np.empty((n, robot.n_joints))
    k = int(np.argmin(cost))
    for i in range(n - 1, -1, -1):
        chain[i] = layers[i][k]
        k = int(parents[i][k])
    if continuous.any():
        full = np.vstack([q_init[None], chain])
        full[:, continuous] = np.unwrap(full[:, continuous], axis=0)
        chain = full[1:]
    switched = int(np.sum(np.max(np.abs(chain - q_points), axis=1) > 1e-9))
    return chain, {"candidates": evaluated, "switched": switched}


def _candidates(
    robot: PlanarRobot,
    path: Path,
    i: int,
    q_init: np.ndarray,
    prev: np.ndarray,
    q_point: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    u: np.ndarray,
    scene: Any = None,
) -> tuple[np.ndarray, int]:
    """``(cands, found)``: (m, n_joints) exact candidates at via point ``i`` (``q_point`` first, then ``prev``
    followed along the path, near-duplicates merged) and how many were found before merging.

    Args:
        prev: (k, n_joints) the surviving candidates of via point ``i - 1`` (``q_init`` for the first).
        u: Fractions (0, 1] of the segment at which the tip is followed.
    """
    if i == 0:
        start = robot.fk_unchecked(q_init)
        waypoints = start + u[:, None] * (path.points[0] - start)
    else:
        waypoints = path.point_on_segment(np.full(u.size, i - 1), u)
    if scene is None:
        followed, err = ik.follow(robot, prev, waypoints, lower, upper)
    else:
        from planar_redundant.planning.avoid import follow

        followed, err = follow(robot, scene, prev, waypoints, lower, upper)
    cands = np.concatenate([q_point[None], followed[err <= EXACT]])
    found = cands.shape[0]
    # Merge near-duplicates (same configuration reached twice), keeping the first.
    keep = [0]
    for k in range(1, cands.shape[0]):
        if np.min(np.max(np.abs(cands[keep] - cands[k]), axis=1)) > 1e-9:
            keep.append(k)
    return cands[keep], found
