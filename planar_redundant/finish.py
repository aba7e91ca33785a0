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

from planar_redundant.deviation import DEFAULT_DEVIATION, bound_deviation, deviation_profile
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
    motion: Motion, path: Path, limits: dict[str, Any], joint_names: list[str], stages: list[Stage]
) -> Motion:
    """The time-optimal motion under ``limits['retime_velocity']`` / ``['retime_acceleration']`` (TOPP-RA)."""
    retimed, stage = retime_stage(
        motion,
        np.array(limits["retime_velocity"]),
        np.array(limits["retime_acceleration"]),
        joint_names,
        before=path.duration,
    )
    stages.append(stage)
    return retimed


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
    motion = Motion.through(path.times, q, continuous)
    if measured is None:
        measured = float(deviation_profile(robot, motion, path)[1].max())
    if "retime_velocity" in req.limits:
        motion = _retime_step(motion, path, req.limits, list(robot.joint_names), stages)
    fitness = Fitness(robot, path.points, req.q_init, req.weights)
    result = make_plan(robot, path, req.method, formulation, q, fitness, stages, seed, req.tolerance, note=note)
    result.motion, result.inserted, result.deviation, result.limits = motion, inserted, measured, req.limits
    return result
