"""How far the tip strays from the desired path between via points, and via points inserted to bound it.

The desired path between via points ``i`` and ``i + 1`` is the straight
segment (lines, point lists) or the arc (circles) of :class:`~planar_redundant.paths.path.Path`.
While the motion runs from the arrival at via point ``i`` to the arrival at
``i + 1``, its deviation is the distance from the tip to that segment's
geometry; the plan's deviation is the largest over a dense sampling.

Bounding it (``plan(..., deviation=d)``) follows MoveIt's Cartesian precision
check: wherever a segment's deviation exceeds ``d``, a via point is inserted at
the middle of the desired segment (half its length, half its time), solved
exactly by damped Newton from the motion's configuration at that time (so on
the same branch, with the least joint change), and the motion is rebuilt;
segments are halved until every one is within ``d`` at every sample of a
1 kHz sampling (and at least 64 samples per segment).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from planar_redundant.errors import UnreachableError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.motion import Motion
from planar_redundant.paths import ik
from planar_redundant.paths.path import Path

__all__ = ["DEFAULT_DEVIATION", "bound_deviation", "deviation_profile"]

#: Default bound on the tip's distance from the desired path between via points [m] (MoveIt's default precision).
DEFAULT_DEVIATION = 1e-3

#: Samples evaluated at once when the worst deviation of every segment is measured.
CHUNK = 1 << 16

#: Halvings at most per original segment (a segment split 2^16 times is not a motion worth executing).
MAX_ROUNDS = 16


def sample_times(motion: Motion, rate: float = 1000.0, per_segment: int = 64) -> np.ndarray:
    """Sample times [s]: ``rate`` per second, at least ``per_segment`` per knot interval, every knot arrival included."""
    arrival = motion.arrival_times
    u = np.linspace(0.0, 1.0, per_segment + 1)
    local = (arrival[:-1, None] + u[None, :] * np.diff(arrival)[:, None]).ravel()
    return np.unique(np.concatenate([motion.dense_times(rate), local]))


def _sample_blocks(motion: Motion, rate: float = 1000.0, per_segment: int = 64) -> Iterator[np.ndarray]:
    """:func:`sample_times` a block of knot intervals at a time (about :data:`CHUNK` samples each): together the
    same times, those on a block's last arrival in both blocks."""
    arrival = motion.arrival_times
    dense = motion.dense_times(rate)
    u = np.linspace(0.0, 1.0, per_segment + 1)
    m = arrival.size - 1
    step = max(1, CHUNK // (per_segment + 1))
    for a in range(0, m, step):
        b = min(a + step, m)
        local = (arrival[a:b, None] + u[None, :] * np.diff(arrival[a : b + 1])[:, None]).ravel()
        lo, hi = np.searchsorted(dense, arrival[a], side="left"), np.searchsorted(dense, arrival[b], side="right")
        yield np.unique(np.concatenate([dense[lo:hi], local]))


def deviation_profile(
    robot: PlanarRobot, motion: Motion, path: Path, times: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tip deviation along the motion.

    Args:
        robot: The arm.
        motion: The motion, one knot per via point of ``path``.
        path: The desired path.
        times: (m,) sample times [s]; :func:`sample_times` by default.

    Returns:
        ``(times, deviation, segment)``: (m,) [s], (m,) distances to the desired path [m], (m,) segment indices.
    """
    t = sample_times(motion) if times is None else np.asarray(times, dtype=float)
    q = motion.positions(t)
    tip = robot.fk_unchecked(q)
    arrival = motion.arrival_times
    segment = np.clip(np.searchsorted(arrival, t, side="right") - 1, 0, path.n - 2)
    return t, path.distance_to_segment(segment, tip), segment


def bound_deviation(
    robot: PlanarRobot,
    path: Path,
    q: np.ndarray,
    limit: float,
    periodic: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    strict: bool = True,
    smooth: bool = False,
    rest_acceleration: bool = True,
) -> tuple[Path, np.ndarray, np.ndarray, float, list[int]]:
    """Insert via points until the tip stays within ``limit`` [m] of ``path`` at every sample.

    Args:
        path: Desired path, n via points; ``q`` (n, n_joints) tracks them exactly.
        limit: Deviation bound [m], > 0.
        periodic: (n_joints,) joints unwrapped by the motion (continuous joints).
        lower, upper: (n_joints,) joint limits for the inserted configurations.

        strict: Raise when the bound cannot be kept; otherwise (best effort) give up
            on those segments of the user's path and bound the others.

    Returns:
        ``(path, q, inserted, deviation, missed)``: the path with the inserted via points, their joints,
        the boolean mask of inserted points, the largest deviation measured [m] and the
        user's segments (index of their first via point) where the bound is not kept.

    Raises:
        UnreachableError: (``strict``) A segment whose middle cannot be reached exactly, or
            that still deviates after :data:`MAX_ROUNDS` halvings.
    """
    q = np.array(q, dtype=float, copy=True)
    inserted = np.zeros(path.n, dtype=bool)
    original = np.arange(path.n - 1)  # the user's segment each current segment belongs to
    given_up: set[int] = set()
    for _ in range(MAX_ROUNDS + 1):
        motion, worst = _worst_per_segment(robot, path, q, periodic, smooth, rest_acceleration)
        bad = np.flatnonzero((worst > limit) & ~np.isin(original, list(given_up)))
        if bad.size == 0:
            missed = sorted({int(k) for k in original[worst > limit]})
            return path, q, inserted, float(worst.max()), missed
        mid_t = path.times[bad] + 0.5 * (path.times[bad + 1] - path.times[bad])
        guess = motion.positions(mid_t)
        targets = path.point_on_segment(bad, 0.5)
        q_mid, err = ik.solve(robot, guess, targets, lower, upper)
        if not strict and np.any(err > 1e-12):
            given_up.update(int(k) for k in original[bad[err > 1e-12]])
            keep = err <= 1e-12
            bad, q_mid = bad[keep], q_mid[keep]
            if bad.size == 0:
                continue
        if np.any(err > 1e-12) and strict:
            k = int(bad[np.argmax(err)])
            raise UnreachableError(
                f"the desired path between via points {int(original[k])} and {int(original[k]) + 1} passes {targets[np.argmax(err)].round(6).tolist()}, "
                f"which the arm cannot reach within its joint limits near the planned motion (off by {err.max():.3e} m): "
                "cannot keep the deviation bound there; add via points or remove deviation=",
                [int(original[k]), int(original[k]) + 1],
            )
        path, q, inserted, original = _insert_middles(path, q, inserted, original, bad, q_mid)
    if not strict:
        _, worst = _worst_per_segment(robot, path, q, periodic, smooth, rest_acceleration)
        return path, q, inserted, float(worst.max()), sorted({int(k) for k in original[worst > limit]})
    k = int(original[bad[0]])
    raise UnreachableError(
        f"the tip still leaves the path between via points {k} and {k + 1} by {worst.max():.3e} m > deviation={limit:g} m "
        f"after {MAX_ROUNDS} halvings (a singularity or a joint limit on the way?)",
        [k, k + 1],
    )


def _worst_per_segment(
    robot: PlanarRobot,
    path: Path,
    q: np.ndarray,
    periodic: np.ndarray,
    smooth: bool = False,
    rest_acceleration: bool = True,
) -> tuple[Motion, np.ndarray]:
    """The motion through ``q`` (the C2 scheme when ``smooth``) and its largest deviation [m] on each of the
    (n - 1) segments of ``path``."""
    motion = Motion.through(path.times, q, periodic, smooth=smooth, rest_acceleration=rest_acceleration)
    # deviation_profile's samples (sample_times), made and evaluated a block of knot intervals at a time:
    # each sample's deviation is computed alone, so the worst per segment is the same, in memory bounded
    # whatever the via points (100,000 via points make 6.5 million samples: 1.5 GB at once, and the
    # sorted union of their times alone 200 MB).
    arrival = motion.arrival_times
    worst = np.zeros(path.n - 1)
    for chunk in _sample_blocks(motion):
        tip = robot.fk_unchecked(motion.positions(chunk))
        segment = np.clip(np.searchsorted(arrival, chunk, side="right") - 1, 0, path.n - 2)
        np.maximum.at(worst, segment, path.distance_to_segment(segment, tip))
    return motion, worst


def _insert_middles(
    path: Path,
    q: np.ndarray,
    inserted: np.ndarray,
    original: np.ndarray,
    bad: np.ndarray,
    q_mid: np.ndarray,
) -> tuple[Path, np.ndarray, np.ndarray, np.ndarray]:
    """Via points at the middle of segments ``bad`` with joints ``q_mid``: the new path, joints, inserted mask and user's segments."""
    path, mask = path.with_inserted(bad, np.full(bad.size, 0.5))
    q_full = np.empty((path.n, q.shape[1]))
    q_full[~mask], q_full[mask] = q, q_mid
    inserted_full = np.empty(path.n, dtype=bool)
    inserted_full[~mask], inserted_full[mask] = inserted, True
    original_full = np.empty(path.n - 1, dtype=int)
    # Segment k of the old path becomes segments k' and k' + 1 when split.
    old_of_new = np.cumsum(~mask)[:-1] - 1
    original_full[:] = original[np.clip(old_of_new, 0, original.size - 1)]
    return path, q_full, inserted_full, original_full
