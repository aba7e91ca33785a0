"""Joint drift on cyclic tasks (Klein and Huang, 1983).

A closed Cartesian path tracked several times in a row should bring the arm
back to the same joint configuration at the end of every loop: otherwise the
joints wander further with every cycle. The pseudo-inverse is not integrable,
so resolved-rate tracking generally drifts. This module tracks the paper's
circle ``loops`` times with several methods and measures, for each loop ``k``,

    drift_k = || wrap(q[end of loop k] - q[start of loop k]) ||_2   [rad]

where ``wrap`` maps revolute differences to (-pi, pi] (a whole turn is the same
configuration) and leaves prismatic ones alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from planar_redundant._validate import integer
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.planning.planner import plan
from planar_redundant.planning.result import Plan
from planar_redundant.studies.paper import CIRCLE_WEIGHTS, Q_INIT, circle_path

__all__ = ["DriftStudy", "loop_drift", "study"]


def loop_drift(robot: PlanarRobot, q: np.ndarray, points_per_loop: int, loops: int) -> np.ndarray:
    """Drift of each loop, (loops,) [rad], for joints ``q`` of shape (loops * (points_per_loop - 1) + 1, n_joints).

    ``points_per_loop`` counts the repeated first point of a closed loop.

    Raises:
        OptionsError: ``points_per_loop < 2``, ``loops < 1``, or ``q`` not of that shape.
    """
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    integer("points_per_loop", points_per_loop, 2)
    integer("loops", loops, 1)
    arcs = points_per_loop - 1
    rows = loops * arcs + 1
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError("q", q, f"a ({rows}, {robot.n_joints}) array of joints [rad or m]") from None
    if q.shape != (rows, robot.n_joints):
        raise OptionsError(
            "q",
            f"array of shape {q.shape}",
            f"shape ({rows}, {robot.n_joints}): loops * (points_per_loop - 1) + 1 via points",
        )
    starts = q[0 : loops * arcs : arcs]
    ends = q[arcs : loops * arcs + 1 : arcs]
    diff = ends - starts
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    diff = np.where(rotary, np.remainder(diff + np.pi, 2 * np.pi) - np.pi, diff)
    return np.linalg.norm(diff, axis=1)


@dataclass
class DriftStudy:
    """Result of :func:`study`: per method, the plan and the drift of each loop."""

    loops: int
    points_per_loop: int
    plans: dict[str, Plan] = field(default_factory=dict)
    drift: dict[str, np.ndarray] = field(default_factory=dict)

    def to_markdown(self) -> str:
        head = (
            "| method | "
            + " | ".join(f"loop {k + 1} drift [rad]" for k in range(self.loops))
            + " | E_e [m] | D_j [rad^2] |"
        )
        rows = [head, "|" + "---|" * (self.loops + 3)]
        for method, d in self.drift.items():
            p = self.plans[method]
            rows.append(
                f"| {method} | "
                + " | ".join(f"{v:.3e}" for v in d)
                + f" | {p.total_error:.2e} | {p.terms['D_j']:.4f} |"
            )
        return "\n".join(rows)

    def plot(self):  # -> matplotlib.figure.Figure
        """Drift per loop (log axis) and the first joint over the loops, per method."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 4), layout="constrained")
        ax1, ax2 = fig.subplots(1, 2)
        for method, d in self.drift.items():
            ax1.semilogy(np.arange(1, self.loops + 1), np.maximum(d, 1e-17), "o-", label=method)
            p = self.plans[method]
            ax2.plot(p.times, np.rad2deg(p.q[:, 0]), label=method)
        ax1.set_xlabel("loop")
        ax1.set_ylabel("|q(end) - q(start)| [rad] (floored at 1e-17)")
        ax1.set_xticks(range(1, self.loops + 1))
        ax1.set_title("joint drift per loop")
        ax1.legend()
        arcs = self.points_per_loop - 1
        for k in range(1, self.loops):
            ax2.axvline(next(iter(self.plans.values())).times[k * arcs], color="0.8", lw=0.8)
        ax2.set_xlabel("time [s]")
        ax2.set_ylabel("joint 1 [deg]")
        ax2.set_title("joint 1 over the loops")
        ax2.legend()
        return fig


def study(
    robot: PlanarRobot | None = None,
    methods: Sequence[str] = ("pinv", "gps", "gps+smooth"),
    loops: int = 3,
    points_per_loop: int = 20,
    seed: int = 0,
    duration_per_loop: float = 5.0,
) -> DriftStudy:
    """Track the paper's circle ``loops`` times with each method and measure the drift.

    Args:
        robot: The arm (the paper's by default).
        methods: Planner methods to compare.
        loops: Times round the circle.
        points_per_loop: Via points per loop, the repeated start included.
        seed: Seed of the GA-based methods.
        duration_per_loop: Seconds per loop.
    """
    robot = PlanarRobot.default() if robot is None else robot
    path = circle_path(n=points_per_loop, duration=duration_per_loop * loops, loops=loops)
    result = DriftStudy(loops, points_per_loop)
    for method in methods:
        # The via points as the paper gives them (the drift is measured at the ends of each loop).
        p = plan(robot, path, method, weights=CIRCLE_WEIGHTS, q_init=Q_INIT, seed=seed, deviation=None)
        result.plans[method] = p
        result.drift[method] = loop_drift(robot, p.q, points_per_loop, loops)
    return result
