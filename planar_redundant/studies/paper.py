"""The paper's set-up (Ata & Myo) and its reproduction table.

Presets: the straight line from (0.8, 0.4) to (0.1, 0.9) and the circle of
radius 0.15 m about (-0.05, 0.76), 20 via points over 5 s each; the weights of
eq. (8) for each; the start configuration (60, -30, -30) degrees; the GA
options of Table 1 (:data:`planar_redundant.planning.request.DEFAULT_GA_OPTIONS`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.paths.path import Path, circle, line
from planar_redundant.planning.fitness import Weights
from planar_redundant.planning.request import DEFAULT_GA_OPTIONS, DEFAULT_PHI, DEFAULT_WEIGHTS, FORMULATIONS, METHODS
from planar_redundant.planning.result import Plan

__all__ = [
    "CIRCLE_WEIGHTS",
    "GA_OPTIONS",
    "LINE_WEIGHTS",
    "PHI",
    "Q_INIT",
    "ReproductionTable",
    "circle_path",
    "line_path",
    "reproduce",
    "weights_for",
]

#: Eq. (8) weights C1..C4 for the line and for the circle.
LINE_WEIGHTS = DEFAULT_WEIGHTS  # the planner's default (planar_redundant.planning.request)
CIRCLE_WEIGHTS = Weights(0.7, 0.1, 0.1, 0.1)
#: theta_1 = 60, theta_2 = -30, theta_3 = -30 degrees, in radians.
Q_INIT = np.deg2rad([60.0, -30.0, -30.0])
Q_INIT.setflags(write=False)
#: The analytic reference's phi: cubic rest-to-rest from 30 to 70 degrees, eq. (4).
PHI = DEFAULT_PHI
#: Table 1.
GA_OPTIONS = DEFAULT_GA_OPTIONS


def line_path(n: int = 20, duration: float = 5.0) -> Path:
    """The paper's straight line: (0.8, 0.4) -> (0.1, 0.9) [m]."""
    return line((0.8, 0.4), (0.1, 0.9), n=n, duration=duration, name="line")


def circle_path(n: int = 20, duration: float = 5.0, loops: int = 1) -> Path:
    """The paper's circle: centre (-0.05, 0.76), radius 0.15 m, closed, counter-clockwise from angle 0."""
    return circle((-0.05, 0.76), 0.15, n=n, duration=duration, loops=loops, name="circle")


def weights_for(path: Path) -> Weights:
    """The paper's weights for a path named ``"circle"`` or anything else (the line's)."""
    if not isinstance(path, Path):
        raise OptionsError("path", type(path).__name__, "a planar_redundant.Path")
    return CIRCLE_WEIGHTS if path.name.startswith("circle") else LINE_WEIGHTS


@dataclass
class ReproductionTable:
    """Rows of (path, method, formulation) with their plans and measured numbers."""

    rows: list[dict] = field(default_factory=list)
    plans: dict[tuple[str, str, str], Plan] = field(default_factory=dict)

    def plan(self, path: str, method: str, formulation: str = "") -> Plan:
        """The plan of one row; OptionsError naming the rows that have one when there is none."""
        try:
            return self.plans[(path, method, formulation)]
        except (KeyError, TypeError):
            raise OptionsError(
                "(path, method, formulation)", (path, method, formulation), f"one of {sorted(self.plans)}"
            ) from None

    def to_markdown(self) -> str:
        head = "| path | method | formulation | E_e [m] | max error [m] | D_j [rad^2] | V_j [rad^2] | F | time [ms] | note |"
        lines = [head, "|" + "---|" * 10]
        for r in self.rows:
            if r.get("error"):
                # The message without its list of offending via points, which is given compactly instead.
                note = r["error"].split(": #")[0]
                if r.get("indices"):
                    note += f" (via points {', '.join(str(i) for i in r['indices'])})"
                lines.append(
                    f"| {r['path']} | {r['method']} | {r['formulation'] or '-'} | - | - | - | - | - | - | {note} |"
                )
                continue
            lines.append(
                f"| {r['path']} | {r['method']} | {r['formulation'] or '-'} | {r['E_e']:.2e} | {r['max_error']:.2e} | {r['D_j']:.4f} | "
                f"{r['V_j']:.4f} | {r['F']:.4e} | {r['time_ms']:.1f} | {r.get('note', '')} |"
            )
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.to_markdown()


DEFAULT_RUNS: tuple[tuple[str, str], ...] = (
    ("analytic", ""),
    ("analytic", "radial"),
    ("pinv", ""),
    ("ga", "sequential"),
    ("ga", "trajectory"),
    ("gps", "sequential"),
    ("gps", "trajectory"),
    ("gps+smooth", "sequential"),
)


def reproduce(
    seed: int = 0,
    robot: PlanarRobot | None = None,
    runs: Sequence[tuple[str, str]] = DEFAULT_RUNS,
    paths: Sequence[Path] | None = None,
    progress=None,
) -> ReproductionTable:
    """Plan the paper's line and circle with every method and formulation.

    Args:
        seed: Seed of every GA run (one seed, one table).
        robot: The arm; the shipped ``planar_3r`` by default.
        runs: (method, formulation) pairs.
        paths: The paths; the paper's line and circle by default.
        progress: Passed to :func:`planar_redundant.plan`.

    Returns:
        The table; ``print(table)`` shows it in Markdown.

    Raises:
        OptionsError: A bad seed, robot, paths or progress, or a run that is not a (method, formulation) pair of
            :data:`~planar_redundant.planning.planner.METHODS` and ``""``, ``"radial"`` or
            :data:`~planar_redundant.planning.planner.FORMULATIONS` (checked before any planning).
    """
    runs = _check_reproduce(seed, robot, runs, paths, progress)
    from planar_redundant.planning.planner import PlanInterrupted  # the planner imports this module's constants

    robot = PlanarRobot.default() if robot is None else robot
    paths = [line_path(), circle_path()] if paths is None else list(paths)
    table = ReproductionTable()
    _warm_up(robot, runs, seed)
    for path in paths:
        for method, formulation in runs:
            try:
                _run_row(table, robot, path, method, formulation, seed, progress)
            except PlanInterrupted as stop:
                stop.table = table  # the runs finished before Ctrl-C, for the caller to keep
                raise
    return table


def _warm_up(robot: PlanarRobot, runs: Sequence[tuple[str, str]], seed: int) -> None:
    """Plan a 3-point line once per run, untimed, so that no row's time counts a one-time cost: compiling
    (first use after install, about 2 minutes) or loading the numba kernels, importing scipy / toppra."""
    from planar_redundant.planning.planner import plan

    short = line_path(n=3)
    for method, formulation in dict.fromkeys((m, f) for m, f in runs):
        form = formulation if formulation in ("sequential", "trajectory") else "sequential"
        phi = "radial" if formulation == "radial" else PHI
        try:
            plan(robot, short, method, formulation=form, weights=LINE_WEIGHTS, q_init=Q_INIT, seed=seed, phi=phi,
                 deviation=None)
        except PlanarRedundantError:
            pass  # the row itself will report it


def _check_reproduce(
    seed: object, robot: object, runs: object, paths: object, progress: object
) -> list[tuple[str, str]]:
    """:func:`reproduce`'s arguments checked before any planning; the runs as a list."""
    check.integer(
        "seed", seed, 0, error=lambda name, value, _: OptionsError(name, value, "an integer >= 0 (one seed, one table)")
    )
    if robot is not None and not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot or None (the paper's arm)")
    if paths is not None and (isinstance(paths, Path) or not all(isinstance(p, Path) for p in paths)):  # type: ignore[attr-defined]
        raise OptionsError("paths", paths, "a sequence of planar_redundant.Path")
    if progress is not None and not callable(progress):
        raise OptionsError("progress", type(progress).__name__, "a callable or None")
    runs = list(runs)  # type: ignore[call-overload]
    for run in runs:
        ok = (
            isinstance(run, (tuple, list))
            and len(run) == 2
            and run[0] in METHODS
            and run[1] in ("", "radial", *FORMULATIONS)
        )
        if not ok:
            raise OptionsError(
                "runs",
                run,
                f"(method, formulation) pairs, method in {list(METHODS)}, formulation in {['', 'radial', *FORMULATIONS]}",
            )
    return runs


def _run_row(
    table: ReproductionTable, robot: PlanarRobot, path: Path, method: str, formulation: str, seed: int, progress
) -> None:
    """Plan one (path, method, formulation) and add its row (and plan) to ``table``; a refusal becomes the row's error."""
    from planar_redundant.planning.planner import plan

    row = {"path": path.name, "method": method, "formulation": formulation}
    start = time.perf_counter()
    # For "analytic", the formulation slot names the phi profile: "" is the
    # paper's cubic 30 -> 70 deg, "radial" points the last link away from the base.
    phi = "radial" if formulation == "radial" else PHI
    form = formulation if formulation in ("sequential", "trajectory") else "sequential"
    try:
        p = plan(
            robot,
            path,
            method,
            formulation=form,
            weights=weights_for(path),
            q_init=Q_INIT,
            seed=seed,
            phi=phi,
            progress=progress,
            deviation=None,
        )  # the paper's 20 via points
    except PlanarRedundantError as exc:
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["indices"] = list(getattr(exc, "indices", ()))
        table.rows.append(row)
        return
    if method in ("analytic", "pinv"):
        p.formulation = formulation
    elapsed = time.perf_counter() - start
    row.update(p.terms)
    row.update(
        max_error=float(p.errors.max()),
        time_ms=elapsed * 1e3,
        success=p.success,
        note="" if p.success else "above tolerance",
    )
    table.rows.append(row)
    table.plans[(path.name, method, formulation)] = p
