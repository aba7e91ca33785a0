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

from planar_redundant.motion.motion import Motion
from planar_redundant.motion.timing import (
    GRID_SAMPLES,
    InfeasibleLimitsError,
    _limit_array,
    retime_motion,
    torque_limits,
)
from planar_redundant.planning.result import Plan, Stage

__all__ = ["retime", "retime_stage"]


def retime_stage(
    motion: Motion,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    joint_names: list[str],
    before: float,
    torque: np.ndarray | None = None,
    robot: Any = None,
    samples: int = GRID_SAMPLES,
) -> tuple[Motion, Stage]:
    """:func:`retime_motion` and its ``"retime"`` stage record (``before``: the duration it replaces [s])."""
    start = time.perf_counter()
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
        robot: The arm the plan was made for; needed for torque limits.
        samples: Grid intervals of the timing over the motion (toppra's cost is linear in them,
            the duration's excess over the optimum roughly inverse: 0.3 % at 4000 on the paper's paths).

    Returns:
        A new plan: same ``q``, ``path``, ``inserted`` and ``deviation``; a new motion
        (``plan.duration``, arrival times ``plan.times``), a ``"retime"`` stage and the
        limits used in ``plan.limits`` (``retime_torque`` too with torque limits).

    Raises:
        InfeasibleLimitsError: A limit that cannot be met, named by joint.
        MissingInertiaError: Torque limits for an arm whose URDF has no ``<inertial>``.
    """
    if not isinstance(plan, Plan):
        raise InfeasibleLimitsError(f"plan of type {type(plan).__name__}: expected a planar_redundant.Plan")
    names = list(plan.joint_names)
    n = len(names)
    if velocity is None:
        velocity = np.asarray(plan.limits.get("velocity", [np.inf] * n), dtype=float)
    v = _limit_array("velocity", velocity, n, names)
    a = _limit_array("acceleration", acceleration, n, names)
    tau = torque_limits(torque, robot, names)
    # Retiming a retimed plan starts again from its joint path: only s(t) changes.
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InfeasibleLimitsError(f"samples={samples!r}: expected a number of grid intervals >= 1")
    motion, stage = retime_stage(
        plan.trajectory, v, a, names, before=plan.duration, torque=tau, robot=robot, samples=int(samples)
    )
    limits = {**plan.limits, "retime_velocity": v.tolist(), "retime_acceleration": a.tolist()}
    if np.any(np.isfinite(tau)):
        limits["retime_torque"] = tau.tolist()
    else:
        limits.pop("retime_torque", None)
    return replace(plan, motion=motion, stages=[*plan.stages, stage], limits=limits)
