"""The state of one planning run, shared by the stages (:mod:`~planar_redundant.planning.stages`) and their
compiled versions (:mod:`~planar_redundant.planning.compiled`): current joints, stage records, the stage
running, and the GA's search box. Below both, so that neither imports the other for it."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.planning.fitness import Fitness
from planar_redundant.planning.result import Stage

if TYPE_CHECKING:
    from planar_redundant.planning.request import PlanRequest

__all__ = ["Run", "Running", "ga_bounds", "interrupted_stage", "sequential_ga_record"]


def ga_bounds(robot: PlanarRobot, q_init: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Finite search box per joint: URDF limits; one turn around q_init for continuous
    joints; for unlimited sliders, q_init +- (arm length + distance to the farthest target)."""
    lower, upper = robot.lower.copy(), robot.upper.copy()
    continuous = robot.continuous
    lower[continuous] = q_init[continuous] - np.pi
    upper[continuous] = q_init[continuous] + np.pi
    span = float(robot.link_lengths().sum() + np.linalg.norm(targets - robot.base, axis=1).max())
    lower = np.where(np.isfinite(lower), lower, q_init - span)
    upper = np.where(np.isfinite(upper), upper, q_init + span)
    return lower, upper


@dataclass
class Running:
    """The stage in progress, for the record of an interrupted plan: its start and counts so far."""

    method: str
    index: int
    start: float = field(default_factory=time.perf_counter)
    nfev: int = 0
    nit: int = 0
    info: dict[str, Any] = field(default_factory=dict)
    #: ``() -> (nfev, nit)`` read from the arrays a compiled search updates in place, so that an
    #: interrupt between a kernel's return and the stage's next :meth:`Run.count` still finds the
    #: counts of every generation bred (None: the last :meth:`Run.count` is up to date).
    live: Callable[[], tuple[int, int]] | None = None


@dataclass
class Run:
    """The mutable state of one planning run: current joints, the stage records, the stage running.

    Attributes:
        q: (n, n_joints) current joints [rad or m]: the best plan so far.
        lower, upper: (n_joints,) the GA's finite search box (:func:`ga_bounds`).
    """

    request: PlanRequest
    fitness: Fitness
    rng: np.random.Generator
    q: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    stages: list[Stage] = field(default_factory=list)
    running: Running | None = None

    @classmethod
    def start(cls, request: PlanRequest) -> Run:
        """The state before the first stage: every via point at ``q_init``."""
        robot, path, q0 = request.robot, request.path, request.q_init
        lower, upper = ga_bounds(robot, q0, path.points)
        return cls(
            request,
            Fitness(robot, path.points, q0, request.weights, request.scene),
            request.rng(),
            np.tile(q0, (path.n, 1)),
            lower,
            upper,
        )

    def begin(self, method: str) -> None:
        """Mark ``method`` as the stage running (recorded as interrupted if Ctrl-C comes before it appends its record)."""
        self.running = Running(method, len(self.stages))

    def count(self, nfev: int, nit: int, **info: Any) -> None:
        """The running stage's counts so far."""
        if self.running is not None:
            self.running.nfev, self.running.nit = int(nfev), int(nit)
            self.running.info.update(info)

    def watch(self, live: Callable[[], tuple[int, int]]) -> None:
        """Read the running stage's counts from ``live()`` when it is interrupted (see :attr:`Running.live`)."""
        if self.running is not None:
            self.running.live = live

    def progress(self, event: dict[str, Any]) -> None:
        if self.request.progress is not None:
            self.request.progress(event)


def interrupted_stage(run: Run) -> list[Stage]:
    """``[Stage(..., exit_reason="interrupted ...")]`` for a stage cut short, ``[]`` if none was running."""
    running = run.running
    if running is None or len(run.stages) > running.index:  # finished and recorded
        return []
    wall = time.perf_counter() - running.start
    if running.live is not None:
        nfev, nit = running.live()
        running.nfev, running.nit = max(running.nfev, int(nfev)), max(running.nit, int(nit))
    done = running.info.get("points_done")
    where = f" after {done} of {running.info['points']} via points" if done is not None else ""
    return [
        Stage(
            running.method,
            nfev=running.nfev,
            nit=running.nit,
            wall_time=wall,
            exit_reason=f"interrupted{where}",
            info={**running.info, "interrupted": True},
        )
    ]


def sequential_ga_record(
    nfev: int, nit: int, wall_time: float, exits: list[int], best: list[float], n_joints: int, **info: Any
) -> Stage:
    """The sequential GA's stage record: one GA per via point, their exit flags and best shares."""
    return Stage(
        "ga",
        nfev=nfev,
        nit=nit,
        wall_time=wall_time,
        exit_reason=f"one GA per via point ({len(exits)}); exit flags {sorted(set(exits))}",
        history={"point_best": np.array(best)},
        info={"formulation": "sequential", "exit_flags": exits, "n_variables": n_joints, **info},
    )
