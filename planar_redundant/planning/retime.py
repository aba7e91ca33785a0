"""Retiming a plan: :func:`retime` (``pr.retime``), the plan-level wrapper of the timing law.

The timing law itself works on a :class:`~planar_redundant.Motion` and knows no planner
(:func:`planar_redundant.motion.timing.retime_motion`); this module checks the limits against the plan's
joints, keeps the plan's via points and records the ``"retime"`` stage and the limits used.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError
from planar_redundant.motion.motion import Motion
from planar_redundant.motion.timing import (
    GRID_SAMPLES,
    InfeasibleLimitsError,
    _limit_array,
    retime_motion,
    torque_limits,
)
from planar_redundant.planning import contract
from planar_redundant.planning.result import Plan, Stage

__all__ = ["held_exactly", "retime", "retime_stage"]


def retime_stage(
    motion: Motion,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    joint_names: list[str],
    before: float,
    torque: np.ndarray | None = None,
    robot: Any = None,
    samples: int = GRID_SAMPLES,
    jerk: np.ndarray | None = None,
) -> tuple[Motion, Stage]:
    """:func:`retime_motion` and its ``"retime"`` stage record (``before``: the duration it replaces [s]);
    with ``jerk`` (n_joints,) limits, the acceleration-continuous motion of :mod:`planar_redundant.motion.jerk`."""
    start = time.perf_counter()
    if jerk is not None:
        from planar_redundant.motion.jerk import retime_jerk_limited

        result, info = retime_jerk_limited(motion, velocity, acceleration, joint_names, torque, robot, samples, jerk)
        stage = Stage(
            "retime",
            nfev=0,
            nit=1,
            wall_time=time.perf_counter() - start,
            exit_reason=f"acceleration-continuous under the limits and jerk {info['jerk']}: {before:g} s -> "
            f"{result.duration:.6g} s (timing law smoothed over {info['window']:.4g} s, slowed x{info['scale']:.4g})",
            info=info,
        )
        return result, stage
    retimed, info = retime_motion(
        motion, velocity, acceleration, joint_names, torque=torque, robot=robot, samples=samples
    )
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
    torque: np.ndarray | Sequence[float] | float | str | None = None,
    *,
    robot: Any = None,
    samples: int = GRID_SAMPLES,
    jerk: np.ndarray | Sequence[float] | float | None = None,
) -> Plan:
    """The plan over the same geometric path, as fast as the joint limits allow (see the module docstring).

    Args:
        plan: A plan (its via points and joints are kept).
        velocity: Joint velocity limits [rad/s or m/s], one value or one per joint;
            None: the URDF's ``<limit velocity>`` recorded in the plan (none where the URDF gives none).
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2]; None for none.
        torque: Joint torque limits [N m; N for prismatic joints], one value or one per joint,
            or ``"urdf"`` for the URDF's ``<limit effort>``; None for none. The torques are
            Pinocchio's inverse dynamics of ``robot`` with gravity along world -z (an arm in a
            vertical plane carries its weight; see :mod:`planar_redundant.model.dynamics`).
        robot: The arm the plan was made for (its joints are checked against the plan's); needed for torque
            limits and for ``jerk``.
        samples: Grid intervals of the timing over the motion (toppra's cost is linear in them,
            the duration's excess over the optimum roughly inverse: 0.3 % at 4000 on the paper's paths).
        jerk: Joint jerk limits [rad/s^3 or m/s^3], one value or one per joint: the motion becomes
            acceleration-continuous (:mod:`planar_redundant.motion.jerk`): the C2 joint path through the same via
            points, and TOPP-RA's timing smoothed and slowed until the jerk holds. The C2 path differs from
            the C1 one between via points, so ``robot`` is needed: the deviation and, among obstacles, the
            clearance are measured again on the new path (``plan.deviation``, ``plan.min_clearance``; a
            ``deviation`` or ``clearance`` violation, ``success`` False, beyond the plan's bound or below its
            clearance); plan with ``pr.plan(..., jerk=)`` for via points inserted for them on the C2 path.

    Returns:
        A new plan: same ``q``, ``path``, ``inserted`` and ``deviation``; a new motion
        (``plan.duration``, arrival times ``plan.times``), a ``"retime"`` stage and the
        limits used in ``plan.limits`` (``retime_torque`` too with torque limits).

    Raises:
        InfeasibleLimitsError: A limit that cannot be met, named by joint.
        MissingInertiaError: Torque limits for an arm whose URDF has no ``<inertial>``.
        OptionsError: ``robot`` is not the plan's arm, or is missing where ``jerk`` needs it.
    """
    if not isinstance(plan, Plan):
        raise InfeasibleLimitsError(f"plan of type {type(plan).__name__}: expected a planar_redundant.Plan")
    names = list(plan.joint_names)
    if robot is not None:
        plan.check_arm(robot)
    n = len(names)
    urdf = np.asarray(plan.limits.get("velocity", [np.inf] * n), dtype=float)
    v = _limit_array("velocity", urdf if velocity is None else velocity, n, names)
    if velocity is not None:
        from planar_redundant.planning.request import warn_above_urdf

        warn_above_urdf(names, urdf, v, stacklevel=3)
    a = _limit_array("acceleration", acceleration, n, names)
    tau = torque_limits(torque, robot, names)
    jmax = None
    if jerk is not None:
        from planar_redundant.motion.jerk import jerk_limits

        jmax = jerk_limits(jerk, names)
        if robot is None:
            # The C2 path of jerk= leaves the C1 one between via points: what the plan promised of the path (its
            # deviation bound, its clearance) can only be measured again on the arm.
            raise OptionsError(
                "robot", None, "the plan's arm with jerk=: the acceleration-continuous joint path differs from the "
                "plan's between via points, and its deviation and clearance are measured again on the arm"
            )
    # Retiming a retimed plan starts again from its joint path: only s(t) changes.
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InfeasibleLimitsError(f"samples={samples!r}: expected a number of grid intervals >= 1")
    motion, stage = retime_stage(
        plan.trajectory, v, a, names, before=plan.duration, torque=tau, robot=robot, samples=int(samples), jerk=jmax
    )
    if motion.grid_sdd is None:
        # Held on the final check's own sampling, as pr.plan(..., velocity=, acceleration=) holds it, so that
        # planning with the limits and retiming a plan give the same motion.
        motion = held_exactly(motion, {"velocity": v, "acceleration": a}, [stage])
    limits = {**plan.limits, "retime_velocity": v.tolist(), "retime_acceleration": a.tolist()}
    if np.any(np.isfinite(tau)):
        limits["retime_torque"] = tau.tolist()
    else:
        limits.pop("retime_torque", None)
    if jmax is not None:
        limits["retime_jerk"] = jmax.tolist()
    else:
        limits.pop("retime_jerk", None)
    out = replace(plan, motion=motion, stages=[*plan.stages, stage], limits=limits)
    if robot is not None and not np.array_equal(plan.trajectory.curvatures, motion.curvatures):
        # The joint path changed (the C2 path of jerk=): the deviation and the clearance measured again.
        _recheck_clearance(out, robot, plan)
        _recheck_deviation(out, robot)
    return out


def held_exactly(motion: Motion, limits: dict[str, Any], stages: list[Stage]) -> Motion:
    """``motion`` slowed by the last rounding TOPP-RA's grid leaves, measured by the final check's sampling
    (:func:`planar_redundant.planning.contract.peak_rates`), not the retimer's.

    With acceleration limits: uniformly (``t -> k t`` divides velocities by ``k`` and accelerations by ``k^2``
    exactly). With velocity limits only: on the grid intervals over them only, by scaling ``sd`` at their two
    grid points (``sd`` on an interval is ``sqrt`` of the linear interpolation of ``sd^2``, so the interval's
    velocities are divided by ``k`` exactly and its neighbours' can only decrease), so that the rest keeps its
    timing.
    """
    from planar_redundant.motion.timing import _interval_ratios

    v = np.asarray(limits["velocity"], dtype=float)
    a = np.asarray(limits["acceleration"], dtype=float)
    local = not np.any(np.isfinite(a))
    for _ in range(6):
        qd, _, qdd, _ = contract.peak_rates(motion)
        with np.errstate(divide="ignore", invalid="ignore"):
            rv = float(np.max(np.where(np.isfinite(v), qd / v, 0.0), initial=0.0))
            ra = float(np.max(np.where(np.isfinite(a), qdd / a, 0.0), initial=0.0))
        k = max(rv, np.sqrt(ra))
        if k <= 1.0 or k > 1.1:  # held, or a real violation (reported by the check), not a rounding
            return motion
        if local:
            sd = motion.grid_sd.copy()
            over = _interval_ratios(motion, motion.grid_s, sd, v, a, 2 * contract.PER_GRID_INTERVAL)
            for j in np.flatnonzero(over > 1.0 - 1e-6):
                factor = max(float(over[j]), k if over[j] > 1.0 else 1.0) * (1.0 + 1e-6)
                sd[j : j + 2] = np.minimum(sd[j : j + 2], motion.grid_sd[j : j + 2] / factor)
            motion = motion.retimed(motion.grid_s, sd)
        else:
            motion = motion.retimed(motion.grid_s, motion.grid_sd / (k * (1.0 + 1e-9)))
        if stages:
            stages[-1].info["final_scale"] = stages[-1].info.get("final_scale", 1.0) * k
        if not local:
            # t -> k t divides every sampled velocity by k and acceleration by k^2 exactly: held, no
            # need to measure again (the check measures the plan independently anyway).
            return motion
    return motion


#: How far [m] the arm given to retime may measure the plan's closest approach from the recorded one.
GEOMETRY_TOL = 1e-4


def _recheck_clearance(plan: Plan, robot: Any, planned: Plan | None = None) -> None:
    """Measure ``plan``'s closest approach again on its (new, C2) joint path, in place, when it was planned with a
    clearance: ``plan.min_clearance`` and, below the clearance, a ``clearance`` violation (``success`` False)."""
    if plan.clearance is None:
        return
    from planar_redundant.obstacles import Scene

    scene = Scene(robot, list(plan.obstacles), plan.clearance, plan.link_radius)
    if planned is not None and planned.min_clearance is not None and planned.motion is not None:
        # The arm's collision geometry is the plan's when it measures the plan's own motion as the planner did: the
        # same distances to sampling (a plan retimed since is sampled at other path points, the joint path the same;
        # 0.1 mm), where other capsules (an arm loaded without its <collision> elements) differ by their radii.
        again = contract.min_clearance(scene, planned.motion, planned.inserted).distance
        if abs(again - planned.min_clearance.distance) > GEOMETRY_TOL:
            raise OptionsError(
                "robot", getattr(robot, "name", robot),
                f"the arm of the plan with the collision geometry it was planned with (its closest approach "
                f"measures {again:.6g} m with this arm's capsules, {planned.min_clearance.distance:.6g} m when planned)",
            )
    plan.min_clearance = contact = contract.min_clearance(scene, plan.motion, plan.inserted)
    if contact.distance >= plan.clearance - contract.CLEARANCE_TOL:
        return
    message = (
        f"{contact.link} comes within {contact.distance:.4g} m of {contact.other} at t = {contact.time:.4g} s "
        f"(clearance {plan.clearance:g} m) on the C2 joint path of jerk=: plan with pr.plan(..., jerk=) to "
        "insert via points for it"
    )
    _broken(plan, contract.Violation("clearance", contact.distance, float(plan.clearance), contact.time,
                                     (contact.link, contact.other), message))


def _recheck_deviation(plan: Plan, robot: Any) -> None:
    """Measure ``plan``'s deviation again on its (new, C2) joint path, in place: ``plan.deviation`` and, beyond the
    bound it was planned for (its ``deviation`` stage), a ``deviation`` violation (``success`` False)."""
    from planar_redundant.motion.deviation import deviation_profile

    dev = float(deviation_profile(robot, plan.trajectory, plan.path)[1].max()) if plan.path.n > 1 else 0.0
    plan.deviation = dev
    bound = next((s.info.get("bound") for s in plan.stages if s.method == "deviation"), None)
    if bound is not None and dev > float(bound) + 1e-9:
        message = (
            f"the tip leaves the desired path by {dev:.3e} m > deviation bound {float(bound):g} m on the C2 joint path "
            "of jerk=: plan with pr.plan(..., jerk=) to insert via points for it"
        )
        _broken(plan, contract.Violation("deviation", dev, float(bound), None, None, message))


def _broken(plan: Plan, violation: contract.Violation) -> None:
    """``plan`` (in place) no longer a success: ``violation`` added to its violations and its message."""
    plan.success = False
    plan.message = "; ".join(x for x in (plan.message, violation.message) if x)
    plan.violations = [*(plan.violations or []), violation.to_dict()]
