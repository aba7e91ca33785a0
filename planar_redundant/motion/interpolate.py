"""Joint motion between via points: a cubic spline in joint space over ``plan.times``.

A :class:`~planar_redundant.planning.result.Plan` gives the joints only at the via points.
Playback (:mod:`planar_redundant.viz`) and the joint-angle figures
(:mod:`planar_redundant.viz.plots`) need them in between, so each joint is
interpolated by a cubic spline ``q_j(t)`` through ``(t_i, q_ij)``.

Boundary condition: *clamped*, ``dq/dt = 0`` at the first and last via points.
The arm starts and ends at rest, as in the paper's rest-to-rest cubic of eq. (4);
between the via points the spline is C2 (continuous velocity and acceleration).
A natural spline (``q'' = 0`` at the ends) would leave the arm moving at the end
of the path. ``bc_type="natural"`` is accepted for comparison.

Periodic joints (continuous joints, and revolute joints whose limits span a full
turn, such as the paper's +-pi) may jump by 2 pi between via points when the
planner wraps them back into their limits. The arm's pose is the same, but a
spline through the jump would spin the link a full turn. Such joints are
unwrapped first (whole turns added so that no step exceeds pi), exactly like
``numpy.unwrap``.

The tip between via points follows the forward kinematics of the spline, not
the straight segments of the desired polyline: :func:`sample_plan` returns it,
and the viewer draws it as the traced path.

Layering: this module sits below the results. It reads a plan only through
:class:`PlannedMotion`, the few attributes it needs, which
:class:`~planar_redundant.planning.result.Plan` has; it imports no results module.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.interpolate import CubicSpline

from planar_redundant._validate import choice, real
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot

__all__ = [
    "BOUNDARY_CONDITIONS",
    "PlannedMotion",
    "SampledMotion",
    "check_plan_robot",
    "frame_times",
    "joint_spline",
    "periodic_joints",
    "sample_plan",
    "unwrap_periodic",
]

#: Spline end conditions accepted by :func:`joint_spline`.
BOUNDARY_CONDITIONS = ("clamped", "natural")


class PlannedMotion(Protocol):
    """What :func:`sample_plan` and :func:`check_plan_robot` read of a plan (a :class:`~planar_redundant.planning.result.Plan` has it all)."""

    @property
    def joint_names(self) -> Sequence[str]:
        """Order of the columns of ``q``."""
        ...

    @property
    def q(self) -> np.ndarray:
        """(n, n_joints) joints at the via points [rad or m]."""
        ...

    @property
    def times(self) -> np.ndarray:
        """(n,) arrival times at the via points [s]."""
        ...

    @property
    def duration(self) -> float:
        """Length of the motion [s]."""
        ...

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at times ``t`` [s], each (len(t), n_joints)."""
        ...


def periodic_joints(robot: PlanarRobot) -> np.ndarray:
    """Boolean (n_joints,) mask of rotations whose range is a full turn or more (continuous joints included)."""
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    return rotary & (robot.upper - robot.lower >= 2 * np.pi - 1e-9)


def unwrap_periodic(q: np.ndarray, periodic: np.ndarray | Sequence[bool]) -> np.ndarray:
    """Add whole turns to the periodic columns of ``q`` (n, n_joints) so no step between rows exceeds pi [rad]."""
    q = np.array(q, dtype=float, copy=True)
    mask = np.asarray(periodic, dtype=bool)
    if q.ndim != 2 or mask.shape != (q.shape[1],):
        raise OptionsError("periodic", mask.tolist(), f"one flag per column of q of shape {q.shape}")
    if mask.any():
        q[:, mask] = np.unwrap(q[:, mask], axis=0)
    return q


def joint_spline(
    times: np.ndarray | Sequence[float],
    q: np.ndarray,
    *,
    periodic: np.ndarray | Sequence[bool] | None = None,
    bc_type: str = "clamped",
) -> CubicSpline:
    """Cubic spline through the joints at the via points.

    Args:
        times: (n,) strictly increasing via point times [s], n >= 2.
        q: (n, n_joints) joints at the via points [rad or m].
        periodic: (n_joints,) joints to unwrap first (see the module docstring); none by default.
        bc_type: ``"clamped"`` (zero joint velocity at both ends) or ``"natural"``.

    Returns:
        A :class:`scipy.interpolate.CubicSpline`; ``spline(t)`` is (..., n_joints) [rad or m].

    Raises:
        OptionsError: Shapes that do not match, non-increasing times, unknown ``bc_type``.
    """
    choice("bc_type", bc_type, BOUNDARY_CONDITIONS)
    t = np.asarray(times, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1 or t.size < 2 or q.ndim != 2 or q.shape[0] != t.size:
        raise OptionsError("q", f"array of shape {q.shape}", f"(n, n_joints) with n = len(times) = {t.size} >= 2")
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise OptionsError("times", t.tolist(), "finite, strictly increasing times [s]")
    if periodic is not None:
        q = unwrap_periodic(q, periodic)
    return CubicSpline(t, q, axis=0, bc_type=bc_type)


def frame_times(start: float, end: float, fps: float) -> np.ndarray:
    """Frame times ``start, start + 1/fps, ...`` and ``end`` itself as the last frame, (m,) [s]."""
    fps = real("fps", fps, low=0.0, low_open=True, finite=True, expected="a frame rate > 0 [1/s]")
    count = int(np.floor((end - start) * fps + 1e-9))
    t = start + np.arange(count + 1) / fps
    # Land exactly on the last via point, so the final frame is the plan's last configuration.
    if np.isclose(t[-1], end, rtol=0.0, atol=1e-9):
        t[-1] = end
        return t
    return np.append(t, end)


@dataclass(frozen=True)
class SampledMotion:
    """Joints and tip at a fixed frame rate along a plan.

    Attributes:
        times: (m,) frame times [s], from the first to the last via point.
        q: (m, n_joints) interpolated joints [rad or m] (periodic joints unwrapped).
        tip: (m, 2) tip positions in plane coordinates [m]: the traced path.
        fps: Frame rate [1/s].
        bc_type: The spline's boundary condition.
    """

    times: np.ndarray
    q: np.ndarray
    tip: np.ndarray
    fps: float
    bc_type: str

    @property
    def duration(self) -> float:
        """Length of the motion [s]."""
        return float(self.times[-1] - self.times[0])


def sample_plan(robot: PlanarRobot, plan: PlannedMotion, fps: float = 30.0, bc_type: str = "clamped") -> SampledMotion:
    """Sample the plan's motion (:meth:`Plan.sample`) at ``fps`` frames per second.

    ``bc_type="clamped"`` (the default) is the executed motion: the monotone cubic of
    :mod:`planar_redundant.motion.motion`, at rest at both ends, inside the joint limits.
    ``"natural"`` samples the C2 natural spline of :func:`joint_spline` instead, for comparison.

    Args:
        robot: The arm the plan was made for (its joint names must match).
        plan: The plan (any :class:`PlannedMotion`).
        fps: Frames per second [1/s].
        bc_type: Spline boundary condition, see :func:`joint_spline`.

    Raises:
        OptionsError: The plan's joints are not the robot's, or a bad ``fps`` / ``bc_type``.
    """
    check_plan_robot(robot, plan)
    t = frame_times(0.0, plan.duration, fps)
    if bc_type == "clamped":
        # The motion the arm executes (Plan.sample): playback and figures show exactly it.
        q = plan.sample(t)[0]
    else:  # the natural spline, kept for comparison only
        q = joint_spline(plan.times, plan.q, periodic=periodic_joints(robot), bc_type=bc_type)(t)
    return SampledMotion(times=t, q=q, tip=robot.fk(q), fps=float(fps), bc_type=bc_type)


def check_plan_robot(robot: PlanarRobot, plan: PlannedMotion) -> None:
    """Raise :class:`OptionsError` unless ``plan`` was made for ``robot``'s joints."""
    if list(plan.joint_names) != list(robot.joint_names):
        raise OptionsError(
            "plan", f"plan for joints {plan.joint_names}", f"a plan for the robot's joints {robot.joint_names}"
        )
