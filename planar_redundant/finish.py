"""Motion finishing: from the joints at the via points to the plan and its motion.

After the planning stages, :func:`finish` (1) holds the arm still through
pauses (a via point repeated), (2) when the joints track every via point,
bounds the tip's deviation from the desired path between via points by
inserting via points (:mod:`planar_redundant.deviation`), (3) builds the
:class:`~planar_redundant.motion.Motion` through the via points and (4)
retimes it under the joint limits asked for (:mod:`planar_redundant.timing`).
:func:`make_plan` measures a plan's errors and fitness terms (also for the
best-so-far plan of an interrupted run).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planar_redundant import avoid, ik
from planar_redundant.deviation import (
    DEFAULT_DEVIATION,
    _insert_middles,
    bound_deviation,
    deviation_profile,
    sample_times,
)
from planar_redundant.errors import CollisionError
from planar_redundant.fitness import Fitness
from planar_redundant.motion import Motion
from planar_redundant.paths import Path
from planar_redundant.request import PlanRequest
from planar_redundant.result import Plan, Stage
from planar_redundant.robot import PlanarRobot
from planar_redundant.timing import retime_stage

__all__ = ["finish", "make_plan"]


def make_plan(
    robot: PlanarRobot,
    path: Path,
    method: str,
    formulation: str,
    q: np.ndarray,
    fitness: Fitness,
    stages: list[Stage],
    seed: int | None,
    tolerance: float,
    interrupted: bool = False,
    note: str = "",
) -> Plan:
    """The plan of joints ``q`` (n, n_joints) for ``path``: success when every via point is within ``tolerance`` [m]."""
    # Positions through Pinocchio's model: the batched FK is tested against it to 1e-12.
    positions = robot.fk(q)
    terms = {k: float(v) for k, v in fitness.terms(q).items()}
    errors = np.linalg.norm(positions - path.points, axis=1)
    success = bool(np.all(np.isfinite(errors)) and errors.max() <= tolerance) and not interrupted
    message = note
    if not success and not interrupted:
        worst = int(np.argmax(errors))
        message = (note + "; " if note else "") + (
            f"via point #{worst} is {errors[worst]:.3e} m off target (tolerance {tolerance:.1e} m); "
            f"{int(np.sum(errors > tolerance))} of {len(errors)} via points off target"
        )
    elif interrupted:
        message = "interrupted: best plan found so far"
    return Plan(
        robot_name=robot.name,
        joint_names=list(robot.joint_names),
        method=method,
        path=path,
        q=q,
        positions=positions,
        q_init=fitness.q_init.copy(),
        terms=terms,
        weights=fitness.weights.as_tuple(),
        formulation=formulation,
        stages=stages,
        success=success,
        message=message,
        seed=seed,
        interrupted=interrupted,
        tolerance=tolerance,
    )


def _hold_pauses(path: Path, q: np.ndarray) -> np.ndarray:
    """A pause (a via point repeated, with its own time) holds the arm still: the
    same joints at both points, whatever a per-point solver found for the second."""
    q = np.array(q, dtype=float, copy=True)
    for i in np.flatnonzero(np.all(path.points[1:] == path.points[:-1], axis=1)):
        q[i + 1] = q[i]
    return q


def _deviation_step(
    req: PlanRequest,
    q: np.ndarray,
    continuous: np.ndarray,
    stages: list[Stage],
) -> tuple[Path, np.ndarray, np.ndarray | None, float, str]:
    """Via points inserted for the deviation bound: ``(path, q, inserted mask or None, deviation [m], note)``.

    ``deviation="auto"`` is best effort (the note names the segments where the bound is not kept);
    a number is strict (UnreachableError where it cannot be kept).
    """
    robot, deviation = req.robot, req.deviation
    start = time.perf_counter()
    strict = deviation != "auto"
    bound = DEFAULT_DEVIATION if deviation == "auto" else float(deviation)
    path, q, mask, measured, missed = bound_deviation(
        robot, req.path, q, bound, continuous, robot.lower, robot.upper, strict=strict
    )
    held = (
        f"deviation {measured:.3e} m <= {bound:g} m"
        if not missed
        else (f"deviation {measured:.3e} m: above {bound:g} m after via point(s) {missed[:10]} (best effort)")
    )
    stages.append(
        Stage(
            "deviation",
            nfev=int(mask.sum()),
            nit=int(mask.sum()),
            wall_time=time.perf_counter() - start,
            exit_reason=f"{int(mask.sum())} via point(s) inserted; {held}",
            info={"bound": bound, "inserted": int(mask.sum()), "strict": strict, "missed_segments": missed},
        )
    )
    note = ""
    if missed:
        note = (
            f"the tip leaves the desired path by up to {measured:.3e} m between via points {missed[0]} and {missed[0] + 1}"
            + (f" and {len(missed) - 1} more segment(s)" if len(missed) > 1 else "")
            + f" (deviation bound {bound:g} m not kept there)"
        )
    return path, q, (mask if mask.any() else None), measured, note


def _retime_step(
    motion: Motion, path: Path, limits: dict[str, Any], joint_names: list[str], stages: list[Stage], robot: Any = None
) -> Motion:
    """The time-optimal motion under ``limits['retime_velocity']`` / ``['retime_acceleration']`` (TOPP-RA)."""
    retimed, stage = retime_stage(
        motion,
        np.array(limits["retime_velocity"]),
        np.array(limits["retime_acceleration"]),
        joint_names,
        before=path.duration,
        torque=np.array(limits.get("retime_torque", [np.inf] * len(joint_names))),
        robot=robot,
    )
    stages.append(stage)
    return retimed


#: Rounds of via point insertion at most for the clearance between via points.
CLEARANCE_ROUNDS = 8
#: Slack [m] below the clearance that still counts as keeping it (rounding of the distances).
CLEARANCE_TOL = 1e-9


def clearance_profile(
    scene: Any, motion: Motion, times: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(times, distances, segment)``: (m,) sample times [s] (:func:`~planar_redundant.deviation.sample_times`
    by default), (m, n_pairs) signed distances [m] of every checked pair, (m,) the segment each sample is in."""
    t = sample_times(motion) if times is None else np.asarray(times, dtype=float)
    d = scene.distances(motion.positions(t))
    arrival = motion.arrival_times
    segment = np.clip(np.searchsorted(arrival, t, side="right") - 1, 0, max(arrival.size - 2, 0))
    return t, d, segment


def min_clearance(scene: Any, motion: Motion) -> Any:
    """The closest approach along ``motion``: a :class:`~planar_redundant.obstacles.Contact` with its time and segment."""
    from planar_redundant.obstacles import Contact

    t, d, segment = clearance_profile(scene, motion)
    if d.shape[1] == 0:
        return Contact(float("inf"), "", "", False, None, None)
    flat = int(np.argmin(d))
    k, pair = divmod(flat, d.shape[1])
    link, other = scene.pair_names[pair]
    return Contact(float(d[k, pair]), link, other, pair >= scene.n_obstacle_pairs, float(t[k]), int(segment[k]))


def _clearance_step(
    req: PlanRequest,
    path: Path,
    q: np.ndarray,
    inserted: np.ndarray | None,
    continuous: np.ndarray,
    stages: list[Stage],
) -> tuple[Path, np.ndarray, np.ndarray | None]:
    """Via points inserted where the motion between two clear via points comes closer than the clearance.

    As for the deviation bound: the middle of the desired segment, solved by damped Newton from
    the motion's configuration there, then moved clear along its self-motion manifold
    (:func:`planar_redundant.avoid.clear`); repeated for at most :data:`CLEARANCE_ROUNDS` rounds.
    """
    scene, robot = req.scene, req.robot
    start = time.perf_counter()
    mask = np.zeros(path.n, dtype=bool) if inserted is None else inserted.copy()
    original = np.arange(path.n - 1)
    # Via points inserted for the deviation bound (solved without the obstacles) are moved clear first.
    q = np.array(q, dtype=float, copy=True)
    # Rounds: a via point fixed in one round is a clear neighbour to approach from in the next.
    for _ in range(path.n):
        colliding = np.flatnonzero(scene.min_distance(q) < scene.clearance - CLEARANCE_TOL)
        if colliding.size == 0:
            break
        q_new, ok = _clear_via_points(robot, scene, path, q, colliding)
        if not ok.any():
            break
        q[colliding[ok]] = q_new[ok]
    added = 0
    for _ in range(CLEARANCE_ROUNDS):
        motion = Motion.through(path.times, q, continuous)
        _, d, segment = clearance_profile(scene, motion)
        worst = np.full(path.n - 1, np.inf)
        np.minimum.at(worst, segment, d.min(axis=1))
        bad = np.flatnonzero(worst < scene.clearance - CLEARANCE_TOL)
        # Only segments whose both ends are clear: a colliding via point is not fixed by inserting.
        ends = scene.min_distance(q) >= scene.clearance - CLEARANCE_TOL
        bad = bad[ends[bad] & ends[bad + 1]]
        if bad.size == 0:
            break
        q_mid, ok = _clear_middles(robot, scene, path, q, motion, bad)
        if not ok.any():
            break
        bad, q_mid = bad[ok], q_mid[ok]
        path, q, mask, original = _insert_middles(path, q, mask, original, bad, q_mid)
        added += int(bad.size)
    stages.append(
        Stage(
            "clearance",
            nfev=added,
            nit=added,
            wall_time=time.perf_counter() - start,
            exit_reason=f"{added} via point(s) inserted to keep {scene.clearance:g} m between via points",
            info={"inserted": added, "clearance": scene.clearance},
        )
    )
    return path, q, (mask if mask.any() else None)


def _clear_middles(
    robot: PlanarRobot, scene: Any, path: Path, q: np.ndarray, motion: Motion, bad: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Clear configurations at the middle of segments ``bad``: ``(q_mid, ok)``, (k, n_joints) and (k,) bool.

    Candidates (see :func:`_clear_between`): Newton from the motion's configuration there, and the
    arm followed with avoidance along the desired segment from either end.
    """
    mid_t = path.times[bad] + 0.5 * (path.times[bad + 1] - path.times[bad])
    targets = path.point_on_segment(bad, 0.5)
    guess = ik.solve(robot, motion.positions(mid_t), targets, robot.lower, robot.upper)[0]
    lefts = [(int(i), int(i), 0.0, 0.5) for i in bad]
    rights = [(int(i) + 1, int(i), 1.0, 0.5) for i in bad]
    return _clear_between(robot, scene, path, q, targets, guess, lefts, rights)


def _clear_via_points(
    robot: PlanarRobot, scene: Any, path: Path, q: np.ndarray, idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Clear configurations for the colliding via points ``idx``: ``(q_new, ok)``: moved clear from where
    they are, or reached with avoidance from a clear neighbour along the desired path."""
    clear = scene.min_distance(q) >= scene.clearance
    lefts = [(int(k) - 1, int(k) - 1, 0.0, 1.0) if k > 0 and clear[k - 1] else None for k in idx]
    rights = [(int(k) + 1, int(k), 1.0, 0.0) if k < path.n - 1 and clear[k + 1] else None for k in idx]
    return _clear_between(robot, scene, path, q, path.points[idx], q[idx], lefts, rights)


def _clear_between(
    robot: PlanarRobot,
    scene: Any,
    path: Path,
    q: np.ndarray,
    targets: np.ndarray,
    guess: np.ndarray,
    lefts: list[tuple[int, int, float, float] | None],
    rights: list[tuple[int, int, float, float] | None],
) -> tuple[np.ndarray, np.ndarray]:
    """The best clear configuration on each target among up to three candidates.

    Each candidate is moved clear along its self-motion manifold (:func:`planar_redundant.avoid.clear`):
    ``guess`` itself, and the configurations of the neighbours ``lefts[k]`` / ``rights[k]``
    (``(via point, segment, u_from, u_to)``) followed with the avoidance term along the desired
    segment from ``u_from`` to ``u_to`` (which keeps that neighbour's branch). The winner is the
    candidate whose straight joint-space moves to its neighbours keep the most clearance.

    Returns:
        ``(q_new, ok)``: (k, n_joints) and (k,) whether a clear candidate on target was found.
    """
    b = targets.shape[0]
    starts = [guess]
    for side in (lefts, rights):
        followed = guess.copy()
        for k, spec in enumerate(side):
            if spec is None:
                continue
            j, seg, u0, u1 = spec
            u = u0 + (u1 - u0) * np.linspace(0.0, 1.0, 9)[1:]
            waypoints = path.point_on_segment(np.full(u.size, seg), u)
            followed[k] = avoid.follow(robot, scene, q[j][None], waypoints, robot.lower, robot.upper)[0][0]
        starts.append(followed)
    s = np.linspace(0.0, 1.0, 17)[:, None, None]
    best, score = guess.copy(), np.full(b, -np.inf)
    for start in starts:
        cand, err, dist = avoid.clear(robot, scene, start, targets, robot.lower, robot.upper)
        value = np.where((err <= 1e-12) & (dist >= scene.clearance), dist, -np.inf)
        for side in (lefts, rights):
            # Clearance along the straight joint-space move to the neighbour (the motion is close to it).
            idx = np.array([spec[0] if spec is not None else -1 for spec in side])
            has = idx >= 0
            if has.any():
                other = q[np.where(has, idx, 0)]
                along = scene.min_distance(other[None] + s * (cand - other)[None]).min(axis=0)
                value = np.where(has, np.minimum(value, along), value)
        better = value > score
        best[better], score[better] = cand[better], value[better]
    return best, np.isfinite(score)


def _collision_error(scene: Any, plan: Plan, contact: Any) -> CollisionError:
    """The error naming where the best plan collides: via points, or the stretch of motion, and the obstacle."""
    d = scene.distances(plan.q)
    colliding = np.flatnonzero(d.min(axis=1) < scene.clearance - CLEARANCE_TOL)
    what = "touches" if contact.self_collision else "comes within"
    if colliding.size:
        k = int(colliding[0])
        pair = int(np.argmin(d[k]))
        link, other = scene.pair_names[pair]
        shown = ", ".join(f"#{i}" for i in colliding[:10]) + (" ..." if colliding.size > 10 else "")
        message = (
            f"no collision-free configuration found at via point(s) {shown}: {link} {what} {other} "
            f"({d[k, pair]:.4g} m, clearance {scene.clearance:g} m) with method {plan.method!r}; "
            "the passage may be too narrow for the arm: lower clearance=, move the obstacle or the path"
        )
        return CollisionError(message, colliding, other, plan)
    seg = contact.segment
    message = (
        f"the motion between via points {seg} and {seg + 1} collides: {contact.link} {what} {contact.other} "
        f"({contact.distance:.4g} m at t = {contact.time:.4g} s, clearance {scene.clearance:g} m) with method "
        f"{plan.method!r}, although both via points are clear; add via points there or lower clearance="
    )
    if np.max(plan.errors) > plan.tolerance:
        message = (
            f"the plan does not track its via points (via point #{int(np.argmax(plan.errors))} is "
            f"{np.max(plan.errors):.3e} m off), so no via points were inserted to clear it, and "
        ) + message[4:]
    return CollisionError(message, [seg, seg + 1], contact.other, plan)


def finish(
    req: PlanRequest, formulation: str, q: np.ndarray, stages: list[Stage], seed: int | None, note: str = ""
) -> Plan:
    """The plan with its motion: via points inserted for the deviation bound, then retimed when limits were given."""
    robot, path = req.robot, req.path
    continuous = np.array([t == "continuous" for t in robot.joint_types])
    q = _hold_pauses(path, q)
    errors = np.linalg.norm(robot.fk_unchecked(q) - path.points, axis=1)
    exact = bool(np.all(np.isfinite(errors)) and errors.max() <= req.tolerance)
    inserted, measured = None, None
    if req.deviation is not None and exact:
        path, q, inserted, measured, missed_note = _deviation_step(req, q, continuous, stages)
        if missed_note:
            note = (note + "; " if note else "") + missed_note
    scene = req.scene if req.scene is not None and not req.scene.empty else None
    if scene is not None and exact:
        path, q, inserted = _clearance_step(req, path, q, inserted, continuous, stages)
        measured = None
    motion = Motion.through(path.times, q, continuous)
    if measured is None:
        measured = float(deviation_profile(robot, motion, path)[1].max())
    if "retime_velocity" in req.limits:
        motion = _retime_step(motion, path, req.limits, list(robot.joint_names), stages, robot)
    fitness = Fitness(robot, path.points, req.q_init, req.weights, req.scene)
    result = make_plan(robot, path, req.method, formulation, q, fitness, stages, seed, req.tolerance, note=note)
    result.motion, result.inserted, result.deviation, result.limits = motion, inserted, measured, req.limits
    if req.scene is not None:
        result.obstacles, result.clearance, result.link_radius = (
            req.scene.obstacles,
            req.scene.clearance,
            req.link_radius,
        )
        result.min_clearance = contact = min_clearance(req.scene, motion)
        if contact.distance < req.scene.clearance - CLEARANCE_TOL:
            result.success = False
            result.message = (result.message + "; " if result.message else "") + f"collides: {contact.describe()}"
            raise _collision_error(req.scene, result, contact)
    return result
