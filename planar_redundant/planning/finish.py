"""Motion finishing: from the joints at the via points to the plan and its motion.

After the planning stages, :func:`finish` (1) holds the arm still through
pauses (a via point repeated), (2) when the joints track every via point,
bounds the tip's deviation from the desired path between via points by
inserting via points (:mod:`planar_redundant.motion.deviation`), (3) builds the
:class:`~planar_redundant.motion.motion.Motion` through the via points and (4)
retimes it under the joint limits asked for (:mod:`planar_redundant.motion.timing`).
:func:`make_plan` measures a plan's errors and fitness terms (also for the
best-so-far plan of an interrupted run).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planar_redundant.errors import CollisionError, UnreachableError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.deviation import (
    DEFAULT_DEVIATION,
    MAX_ROUNDS,
    _insert_middles,
    bound_deviation,
    deviation_profile,
)
from planar_redundant.motion.motion import Motion
from planar_redundant.motion.peaks import interval_peaks
from planar_redundant.motion.timing import InfeasibleLimitsError
from planar_redundant.paths import ik
from planar_redundant.paths.path import Path
from planar_redundant.planning import avoid, contract
from planar_redundant.planning.contract import CLEARANCE_TOL, clearance_profile, min_clearance, user_numbering
from planar_redundant.planning.fitness import Fitness
from planar_redundant.planning.request import PlanRequest
from planar_redundant.planning.result import Plan, Stage
from planar_redundant.planning.retime import held_exactly, retime_stage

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
    inserted: np.ndarray | None = None,
) -> Plan:
    """The plan of joints ``q`` (n, n_joints) for ``path``: success when every via point is within ``tolerance`` [m].

    ``fitness`` is over the user's via points (``inserted`` (n,) False), so that the terms of eq. (8)
    (E_e, D_j, V_e, V_j, F) are those of the path the user gave, whatever via points were inserted.
    """
    # Positions through Pinocchio's model: the batched FK is tested against it to 1e-12.
    positions = robot.fk(q)
    user = slice(None) if inserted is None else ~np.asarray(inserted, dtype=bool)
    terms = {k: float(v) for k, v in fitness.terms(q[user]).items()}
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


def _smooth(req: PlanRequest) -> bool:
    """The C2 joint path (``jerk=``: :mod:`planar_redundant.motion.jerk`) rather than the C1 one."""
    return "retime_jerk" in req.limits


def _through(req: PlanRequest, times: np.ndarray, q: np.ndarray, continuous: np.ndarray) -> Motion:
    """The joint path the plan's motion will have: C2 for ``jerk=``, else cubic with quintic end intervals (zero
    acceleration at rest at the path's own times; a retimed motion keeps the same path)."""
    return Motion.through(times, q, continuous, smooth=_smooth(req))


def _bound(req: PlanRequest) -> float | None:
    """The deviation bound [m] that applies, or None (``deviation=None``)."""
    if req.deviation is None:
        return None
    return DEFAULT_DEVIATION if req.deviation == "auto" else float(req.deviation)


def _deviation_step(
    req: PlanRequest,
    path: Path,
    q: np.ndarray,
    inserted: np.ndarray | None,
    continuous: np.ndarray,
    stages: list[Stage],
) -> tuple[Path, np.ndarray, np.ndarray | None]:
    """Via points inserted into ``path`` (the user's, or with via points inserted already) for the deviation
    bound: ``(path, q, inserted mask or None)``.

    ``deviation="auto"`` is best effort (segments where the bound cannot be kept are left as they are,
    and the final check reports them); a number is strict (UnreachableError where it cannot be kept).
    """
    robot = req.robot
    start = time.perf_counter()
    strict = req.deviation != "auto"
    bound = _bound(req)
    assert bound is not None
    before = np.zeros(path.n, dtype=bool) if inserted is None else np.asarray(inserted, dtype=bool)
    try:
        path, q, new, _, missed = bound_deviation(
            robot, path, q, bound, continuous, robot.lower, robot.upper, strict=strict, smooth=_smooth(req)
        )
    except UnreachableError as exc:
        # Its via points are numbered on the path it was given: renumber them on the user's.
        raise _renumbered(exc, before) from None
    mask = new.copy()
    mask[~new] = before
    users = user_numbering(before, before.size)
    missed_user = sorted({int(users[k]) for k in missed})
    stages.append(
        Stage(
            "deviation",
            nfev=int(new.sum()),
            nit=int(new.sum()),
            wall_time=time.perf_counter() - start,
            exit_reason=f"{int(new.sum())} via point(s) inserted for the {bound:g} m deviation bound"
            + (f"; not kept after via point(s) {missed_user[:10]} (best effort)" if missed_user else ""),
            info={"bound": bound, "inserted": int(new.sum()), "strict": strict, "missed_segments": missed_user},
        )
    )
    return path, q, (mask if mask.any() else None)


def _deviation_among_obstacles(
    req: PlanRequest,
    path: Path,
    q: np.ndarray,
    inserted: np.ndarray | None,
    continuous: np.ndarray,
    stages: list[Stage],
) -> tuple[Path, np.ndarray, np.ndarray | None]:
    """:func:`_deviation_step` among obstacles: the middles of the segments that leave the bound are solved
    clear (:func:`_clear_middles`: Newton from the motion there, or the arm followed with avoidance along the
    desired segment from either end), so that the clearance step does not move them onto another branch
    (which swings the links, and the tip off the path, between them); halved at most ``SPLITS`` times per user's segment."""
    robot, scene = req.robot, req.scene
    bound = _bound(req)
    assert bound is not None and scene is not None
    start = time.perf_counter()
    mask = np.zeros(path.n, dtype=bool) if inserted is None else np.asarray(inserted, dtype=bool).copy()
    users = user_numbering(mask, mask.size)
    # The shortest interval worth splitting: SPLITS halvings of the user's segment it lies in. A segment
    # whose ends lie on different branches of the self-motion keeps its joint jump however short it is.
    user_h = np.diff(req.path.times)
    original = users[:-1].copy()
    added = 0
    for _ in range(MAX_ROUNDS):
        motion = _through(req, path.times, q, continuous)
        _, dev, segment = deviation_profile(robot, motion, path)
        worst = np.zeros(path.n - 1)
        np.maximum.at(worst, segment, dev)
        splittable = np.diff(path.times) > user_h[original] * 2.0**-SPLITS
        bad = np.flatnonzero((worst > bound) & splittable)
        if bad.size == 0:
            break
        # Newton from the motion's configuration there (the middle closest to both neighbours); where that
        # collides, a clear middle (which may lie on another branch, and need halving again).
        mid_t = path.times[bad] + 0.5 * (path.times[bad + 1] - path.times[bad])
        targets = path.point_on_segment(bad, 0.5)
        q_mid, err = ik.solve(robot, motion.positions(mid_t), targets, robot.lower, robot.upper)
        ok = (err <= 1e-12) & (scene.min_distance(q_mid) >= scene.clearance)
        if not ok.all():
            q_clear, clear_ok = _clear_middles(robot, scene, path, q, motion, bad[~ok])
            q_mid[~ok], ok[~ok] = q_clear, clear_ok
        if not ok.any():
            break
        path, q, mask, original = _insert_middles(path, q, mask, original, bad[ok], q_mid[ok])
        added += int(ok.sum())
    stages.append(
        Stage(
            "deviation",
            nfev=added,
            nit=added,
            wall_time=time.perf_counter() - start,
            exit_reason=f"{added} via point(s) inserted for the {bound:g} m deviation bound (solved clear)",
            info={"bound": bound, "inserted": added, "strict": req.deviation != "auto"},
        )
    )
    return path, q, (mask if mask.any() else None)


def _renumbered(exc: UnreachableError, inserted: np.ndarray) -> UnreachableError:
    """``exc`` with its via point indices (on a path with inserted via points) on the user's numbering."""
    if not inserted.any():
        return exc
    users = user_numbering(inserted, inserted.size)
    idx = [int(users[min(int(i), users.size - 1)]) for i in getattr(exc, "indices", [])]
    message = str(exc)
    for old, new in sorted(zip(getattr(exc, "indices", []), idx, strict=False), reverse=True):
        message = message.replace(f"via points {old} and {int(old) + 1}", f"via points {new} and {new + 1}")
    return UnreachableError(message, idx)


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
        jerk=None if "retime_jerk" not in limits else np.array(limits["retime_jerk"]),
    )
    stages.append(stage)
    return retimed


#: Rounds of via point insertion at most for the clearance between via points.
CLEARANCE_ROUNDS = 8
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
    (:func:`planar_redundant.planning.avoid.clear`); repeated for at most :data:`CLEARANCE_ROUNDS` rounds.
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
        motion = _through(req, path.times, q, continuous)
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

    Each candidate is moved clear along its self-motion manifold (:func:`planar_redundant.planning.avoid.clear`):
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
        users = user_numbering(plan.inserted, plan.q.shape[0])
        mine = np.zeros(users.size, dtype=bool) if plan.inserted is None else np.asarray(plan.inserted, dtype=bool)
        # The user's numbering: an inserted via point is named by the user's segment it lies on.
        labels = [f"#{users[i]}" if not mine[i] else f"(inserted between #{users[i]} and #{users[i] + 1})" for i in colliding]
        shown = ", ".join(labels[:10]) + (" ..." if colliding.size > 10 else "")
        message = (
            f"no collision-free configuration found at via point(s) {shown}: {link} {what} {other} "
            f"({d[k, pair]:.4g} m, clearance {scene.clearance:g} m) with method {plan.method!r}; "
            "the passage may be too narrow for the arm: lower clearance=, move the obstacle or the path"
        )
        return CollisionError(message, sorted({int(users[i]) for i in colliding}), other, plan)
    seg = int(contact.segment)  # on the user's numbering already (min_clearance)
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


#: Halvings at most of a user's segment among obstacles (deviation middles solved clear).
SPLITS = 8

#: Rounds at most of (deviation, clearance) insertions: clearance insertions can take the tip off the
#: path and deviation insertions (solved without the obstacles) can collide, so both run until both hold.
GEOMETRY_ROUNDS = 4


def _geometry(
    req: PlanRequest, q: np.ndarray, continuous: np.ndarray, stages: list[Stage]
) -> tuple[Path, np.ndarray, np.ndarray | None]:
    """Via points inserted for the deviation bound and the clearance, repeated until both hold on the
    motion through them (or :data:`GEOMETRY_ROUNDS`; the final check reports what is left)."""
    robot, scene = req.robot, req.scene if req.scene is not None and not req.scene.empty else None
    bound = _bound(req)
    path, inserted = req.path, None
    first = len(stages)
    for _ in range(GEOMETRY_ROUNDS):
        if bound is not None and scene is not None:
            path, q, inserted = _deviation_among_obstacles(req, path, q, inserted, continuous, stages)
        elif bound is not None:
            path, q, inserted = _deviation_step(req, path, q, inserted, continuous, stages)
        if scene is None:
            break  # bound_deviation halves segments until the bound holds: nothing else can break it
        path, q, inserted = _clearance_step(req, path, q, inserted, continuous, stages)
        if bound is None:
            break
        motion = _through(req, path.times, q, continuous)
        if float(deviation_profile(robot, motion, path)[1].max()) <= bound:
            break
    stages[first:] = _merged(stages[first:])
    return path, q, inserted


def _merged(rounds: list[Stage]) -> list[Stage]:
    """One record per kind of insertion (``deviation``, ``clearance``) over the rounds, in first-run order."""
    out: dict[str, Stage] = {}
    for stage in rounds:
        if stage.method not in out:
            out[stage.method] = Stage(stage.method, info={**stage.info, "rounds": 0, "inserted": 0})
        merged = out[stage.method]
        merged.nfev += stage.nfev
        merged.nit += stage.nit
        merged.wall_time += stage.wall_time
        merged.info["rounds"] += 1
        merged.info["inserted"] += int(stage.info.get("inserted", 0))
        if "missed_segments" in stage.info:
            merged.info["missed_segments"] = stage.info["missed_segments"]
        merged.exit_reason = stage.exit_reason
    for merged in out.values():
        if merged.info["rounds"] > 1:
            what = merged.exit_reason.split(" via point(s) inserted", 1)[-1]
            merged.exit_reason = f"{merged.info['inserted']} via point(s) inserted{what} ({merged.info['rounds']} rounds)"
    return list(out.values())


def _contract_limits(req: PlanRequest) -> dict[str, Any]:
    """The limits the motion must hold: positions, the velocities given or else the URDF's, the accelerations given."""
    n = req.robot.n_joints
    limits = req.limits
    return {
        "lower": limits["lower"],
        "upper": limits["upper"],
        "velocity": limits.get("retime_velocity", limits["velocity"]),
        "acceleration": limits.get("retime_acceleration", [np.inf] * n),
        "torque": limits.get("retime_torque", [np.inf] * n),
        "jerk": limits.get("retime_jerk", [np.inf] * n),
    }


#: The most a motion is slowed down uniformly (when TOPP-RA cannot slow it where needed).
MAX_UNIFORM_SLOW_DOWN = 10.0


def _timing(
    req: PlanRequest, motion: Motion, path: Path, inserted: np.ndarray | None, stages: list[Stage]
) -> Motion:
    """Retimed when limits were given; else, by default, slowed where the path's timing breaks the URDF's
    velocity limits (:mod:`planar_redundant.motion.slow_down`); else the path's timing."""
    robot = req.robot
    if "retime_velocity" in req.limits:
        return _retime_step(motion, path, req.limits, list(robot.joint_names), stages, robot)
    v = np.asarray(req.limits["velocity"], dtype=float)
    if not req.slow_down or not np.any(np.isfinite(v)):
        return motion
    peak = contract.peak_rates(motion)[0]
    if not np.any(np.isfinite(v) & (peak > v)):
        return motion
    from planar_redundant.motion.slow_down import slow_down

    start = time.perf_counter()
    try:
        try:
            slowed, info = slow_down(motion, v, list(robot.joint_names))
        except InfeasibleLimitsError:
            slowed, info = slow_down(motion, v, list(robot.joint_names), free_acceleration=True)
    except InfeasibleLimitsError as exc:
        # toppra's numerics (an uncontrollable instance on a badly conditioned stretch): slow the whole
        # motion down uniformly instead, t -> k t, which divides every velocity by k exactly.
        k = float(np.max(np.where(np.isfinite(v), peak / v, 0.0))) * (1.0 + 1e-9)
        info = {"before": motion.duration, "scale": k, "uniform": str(exc)}
        info["intervals"] = np.flatnonzero(np.any(interval_peaks(motion)[0] > v, axis=1)).tolist()
        if k > MAX_UNIFORM_SLOW_DOWN:
            # A joint jump over a tiny interval (a plan that failed otherwise already): slowing the whole
            # motion k times would not make it executable. Keep the timing; the final check reports it.
            info["duration"] = motion.duration
            stages.append(
                Stage(
                    "slow-down",
                    nit=1,
                    wall_time=time.perf_counter() - start,
                    exit_reason=f"could not slow the motion down to the URDF velocity limits ({exc}); "
                    f"a uniform slow-down would take {k:.3g} times as long",
                    info=info,
                )
            )
            return motion
        slowed = motion.retimed(motion.grid_s, motion.grid_sd / k)
        info["duration"] = slowed.duration
    users = user_numbering(inserted, path.n)
    intervals = sorted({int(users[k]) for k in info["intervals"]})
    stages.append(
        Stage(
            "slow-down",
            nfev=0,
            nit=1,
            wall_time=time.perf_counter() - start,
            exit_reason=(
                f"the path's timing breaks the URDF velocity limits between via points "
                f"{', '.join(f'{k}-{k + 1}' for k in intervals[:6])}{' ...' if len(intervals) > 6 else ''}: "
                f"slowed there, {info['before']:g} s -> {info['duration']:.6g} s"
            ),
            info={**info, "intervals": intervals},
        )
    )
    return slowed


def finish(
    req: PlanRequest, formulation: str, q: np.ndarray, stages: list[Stage], seed: int | None, note: str = ""
) -> Plan:
    """The plan with its motion, and whether it keeps its promises (:mod:`planar_redundant.planning.contract`).

    Via points are inserted for the deviation bound and the clearance (repeated until both hold),
    the motion is retimed under the limits given or slowed where it breaks the URDF's velocity limits,
    then the finished motion is checked: a plan that breaks any promise is not a success and its
    ``message`` says which, where and by how much.
    """
    robot = req.robot
    if req.progress is not None:
        req.progress({"stage": "motion"})  # insertions, timing and the final check
    continuous = robot.continuous
    # Continuous joints stored as the motion executes them (Motion.through unwraps them the same way): plan.q,
    # its D_j and an exported trajectory agree, with no whole-turn jumps between via points.
    q = robot.unwrap(_hold_pauses(req.path, q))
    errors = np.linalg.norm(robot.fk_unchecked(q) - req.path.points, axis=1)
    exact = bool(np.all(np.isfinite(errors)) and errors.max() <= req.tolerance)
    scene = req.scene if req.scene is not None and not req.scene.empty else None
    path, inserted = req.path, None
    if exact and (_bound(req) is not None or scene is not None):
        path, q, inserted = _geometry(req, q, continuous, stages)
    motion = _timing(req, _through(req, path.times, q, continuous), path, inserted, stages)
    if motion.grid_s.size > 2 and motion.grid_sdd is None:  # retimed or slowed: held exactly on the final check's own sampling
        motion = held_exactly(motion, _contract_limits(req), stages)
    fitness = Fitness(robot, req.path.points, req.q_init, req.weights, req.scene)
    result = make_plan(
        robot, path, req.method, formulation, q, fitness, stages, seed, req.tolerance, note=note, inserted=inserted
    )
    result.motion, result.inserted, result.limits = motion, inserted, req.limits
    if req.cyclic and any(s.info.get("loop_ties_held") is False for s in stages):
        # cyclic=True asks for no drift: a smoothing that could not tie the loops' ends breaks that promise.
        drift = "cyclic=True: the loops' ends are not tied (the smoothing could not hold the ties)"
        result.success = False
        result.message = "; ".join(x for x in (result.message, drift) if x)
    measured: dict[str, float] = {}
    violations = contract.check(
        robot, req.path, q, inserted, motion, req.tolerance, _bound(req), _contract_limits(req), scene, measured
    )
    result.deviation = measured["deviation"]  # from the user's desired path, on the check's sampling
    if violations:
        result.success = False
        said = [] if not note else [note]
        result.message = "; ".join(said + [v.message for v in violations])
    result.violations = [v.to_dict() for v in violations]
    if req.scene is not None:
        result.obstacles, result.clearance, result.link_radius = (
            req.scene.obstacles,
            req.scene.clearance,
            req.link_radius,
        )
        result.min_clearance = contact = min_clearance(req.scene, motion, inserted)
        if contact.distance < req.scene.clearance - CLEARANCE_TOL or any(v.kind == "clearance" for v in violations):
            result.success = False
            raise _collision_error(req.scene, result, contact)
    return result
