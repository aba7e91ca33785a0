"""``plan()``: joints at every via point of a path, by the paper's GA + pattern search or a baseline.

Methods
-------
``"analytic"``  closed form for 2R / 3R arms (eqs. 5-7) with the paper's cubic
                phi from 30 to 70 degrees (eq. 4), or ``phi=(start, end)``.
``"ga"``        the genetic algorithm on the weighted fitness F of eq. (8).
``"gps"``       GA, then generalized pattern search on the summed position
                error (eq. 13) from the GA's best: the paper's method.
``"pinv"``      damped pseudo-inverse resolved-rate tracking (Whitney), the
                classical baseline, see :mod:`planar_redundant.planning.pinv`.
``"gps+smooth"`` GA + GPS, then least joint motion on the self-motion
                manifold, see :mod:`planar_redundant.planning.smooth`.

Formulations of the GA stage
----------------------------
``"trajectory"``  one decision vector holding every via point's joints
                  (n * n_joints variables, 60 for the paper); F of eq. (8) over
                  the whole path.
``"sequential"``  one GA per via point, in order, on that point's share of F
                  (its error, its displacement from the previous via point's
                  solution, its tip and joint step uniformity); the shares sum
                  to the trajectory F. The previous solution (``q_init`` for the
                  first point) is one individual of each GA's first population. This is the default: at the paper's
                  budget it reaches a lower F (see ``pr.paper.reproduce``).

Where things are
----------------
:mod:`planar_redundant.planning.request` the options, their defaults and their checks
(:class:`~planar_redundant.planning.request.PlanRequest`); :mod:`planar_redundant.planning.stages`
the stages over one run state (GA, branch, smooth, the direct methods);
:mod:`planar_redundant.planning.gps` the pattern search stage; :mod:`planar_redundant.planning.finish`
the motion (deviation bound, retiming) and the plan. This module holds the
tables of methods and :func:`plan`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.deviation import DEFAULT_DEVIATION
from planar_redundant.optim import GAOptions, PatternSearchOptions
from planar_redundant.paths.path import Path
from planar_redundant.planning import roadmap_stage
from planar_redundant.planning.finish import finish, make_plan
from planar_redundant.planning.fitness import Weights
from planar_redundant.planning.gps import gps_stage
from planar_redundant.planning.request import (
    DEFAULT_GA_OPTIONS,
    DEFAULT_PHI,
    DEFAULT_PS_OPTIONS,
    DEFAULT_WEIGHTS,
    FORMULATIONS,
    METHODS,
    PlanRequest,
    ProgressFn,
    ps_limits,
    urdf_velocity_limits,
)
from planar_redundant.planning.result import Plan
from planar_redundant.planning.roadmap import RoadmapOptions
from planar_redundant.planning.roadmap_stage import global_stage
from planar_redundant.planning.stages import (
    Run,
    analytic_stage,
    branch_stage,
    clear_stage,
    ga_bounds,
    ga_stage,
    interrupted_stage,
    pinv_stage,
    smooth_stage,
)

__all__ = [
    "DEFAULT_DEVIATION",
    "DEFAULT_GA_OPTIONS",
    "DEFAULT_PS_OPTIONS",
    "FORMULATIONS",
    "METHODS",
    "PlanInterrupted",
    "plan",
    "ps_limits",
    "urdf_velocity_limits",
    "with_options",
]

#: The finite GA search box (benchmarks use it to give their peers the same box).
_ga_bounds = ga_bounds

StageFn = Callable[[Run], None]

#: Methods solved in one step, without the interrupt record.
_DIRECT: dict[str, StageFn] = {"analytic": analytic_stage, "pinv": pinv_stage}
#: Methods run as a chain of stages, each named by its function (``ga_stage`` -> ``"ga"``).
_PIPELINES: dict[str, tuple[StageFn, ...]] = {
    "ga": (ga_stage,),
    "gps": (ga_stage, gps_stage),
    "gps+smooth": (ga_stage, gps_stage, branch_stage, smooth_stage),
}
#: The same among obstacles: the global search over every via point's self-motion manifold
#: (:mod:`planar_redundant.planning.roadmap`) takes the GA's place (it finds exact, clear configurations and the
#: least-D_j chain of clear moves between them, or names why there is none); the pattern search
#: polishes its chain and ``gps+smooth`` lowers D_j with the clearance as a constraint.
_AMONG_OBSTACLES: dict[str, tuple[StageFn, ...]] = {
    "ga": (ga_stage,),
    "gps": (global_stage, gps_stage),
    "gps+smooth": (global_stage, gps_stage, roadmap_stage.smooth_stage),
}
#: The local pipelines among obstacles before the global search (kept for comparison: ``_LOCAL``).
_LOCAL: dict[str, tuple[StageFn, ...]] = {
    "gps": (ga_stage, gps_stage, clear_stage, branch_stage),
    "gps+smooth": (ga_stage, gps_stage, clear_stage, branch_stage, smooth_stage),
}
#: What the plan's message says about a method's result.
_NOTES = {"ga": "the GA alone does not track the path exactly; method='gps' refines it"}


class PlanInterrupted(KeyboardInterrupt):
    """Ctrl-C during a search; ``.plan`` holds the best plan found so far (``interrupted=True``)."""

    def __init__(self, plan: Plan) -> None:
        super().__init__("planning interrupted")
        self.plan = plan


def plan(
    robot: PlanarRobot,
    path: Path,
    method: str = "gps+smooth",
    *,
    formulation: str = "sequential",
    weights: Weights | Sequence[float] = DEFAULT_WEIGHTS,
    q_init: np.ndarray | Sequence[float] | None = None,
    seed: int | np.random.Generator | None = None,
    ga_options: GAOptions | None = None,
    ps_options: PatternSearchOptions | None = None,
    phi: tuple[float, float] | str | np.ndarray = DEFAULT_PHI,
    elbow: str = "up",
    tolerance: float = 1e-9,
    restarts: int = 3,
    cyclic: bool | None = None,
    deviation: float | str | None = "auto",
    velocity: float | Sequence[float] | None = None,
    acceleration: float | Sequence[float] | None = None,
    torque: float | Sequence[float] | str | None = None,
    jerk: float | Sequence[float] | None = None,
    obstacles: Sequence[Any] | None = None,
    clearance: float | None = None,
    link_radius: float | None = None,
    roadmap: RoadmapOptions | None = None,
    keep_timing: bool = False,
    progress: ProgressFn | None = None,
) -> Plan:
    """Plan the joints at every via point of ``path``.

    Args:
        robot: Any planar arm.
        path: Via points and times (plane coordinates [m], [s]).
        method: One of :data:`METHODS`. The default ``"gps+smooth"`` is GA + GPS, then the
            least-motion choice of solution branch over the whole path (no joint flips) and
            least joint motion with exact tracking; ``"gps"`` is the paper's method as it defines it.
        formulation: ``"sequential"`` (default) or ``"trajectory"``, for GA-based methods.
        weights: C1..C4 of eq. (8) (non-negative, sum 1); the paper's line weights by default.
        q_init: (n_joints,) configuration before the first via point; the
            robot's neutral configuration by default. Must respect the limits.
        seed: None (fresh entropy), an int >= 0 or a numpy Generator for the GA and restarts; one seed, one result.
        ga_options: GA options; :data:`DEFAULT_GA_OPTIONS` (Table 1) by default.
        ps_options: Pattern search options; :data:`DEFAULT_PS_OPTIONS` by default.
            Iteration and evaluation limits left None follow :func:`ps_limits`.
        phi: The analytic method's last-link angle [rad]: ``(start, end)`` of the
            paper's cubic (eq. 4), an (n,) array, or ``"radial"`` (pointing
            from the base to each via point, which keeps the wrist inside the
            reach of any path the arm can reach).
        elbow: ``"up"`` or ``"down"`` for the analytic method.
        tolerance: Largest per-via-point error [m] for ``plan.success``.
        restarts: Rounds of pattern search restarts for via points left off target.
        cyclic: For ``"gps+smooth"``: tie the joints at the ends of every loop of a
            cyclic path (no drift). None detects cyclic paths (a closed loop run
            several times); False never ties; True requires a cyclic path.
        deviation: Bound [m] on the tip's distance from the desired path (segment or arc) at every
            instant between via points: via points are inserted where needed (``Plan.inserted``),
            or UnreachableError when that cannot be done. ``"auto"`` (the default): 1 mm
            (MoveIt's default precision), best effort: where the bound cannot be kept (a stretch of
            the path outside the reach, a singularity) the plan keeps the via points as given there
            and its ``message`` says so. None keeps the via points as given (the paper's
            reproduction). Applied to plans that track every via point; ``Plan.deviation`` reports
            the deviation measured in every case.
        velocity: Joint velocity limits [rad/s or m/s] (one value or one per joint) for time-optimal
            retiming (see :func:`planar_redundant.retime`); None: the URDF's
            ``<limit velocity>`` when ``acceleration`` is given, else no retiming.
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2] for retiming; None for none.
        torque: Joint torque limits [N m; N for sliders] for retiming, one value, one per joint or
            ``"urdf"`` (the URDF's ``<limit effort>``); Pinocchio's inverse dynamics of the URDF's
            inertias with gravity along world -z (see :mod:`planar_redundant.model.dynamics`). None for none.
        jerk: Joint jerk limits [rad/s^3 or m/s^3], one value or one per joint: an acceleration-continuous
            motion (a C2 joint path, via points inserted for the deviation bound on it, and a smoothed timing
            law; see :mod:`planar_redundant.motion.jerk`), retimed under the other limits (the URDF's velocity
            limits when none is given). None: the C1 motion.
        obstacles: :class:`~planar_redundant.obstacles.Circle` / ``Polygon`` obstacles in plane
            coordinates (see :mod:`planar_redundant.obstacles`, also for URDF and coal geometry).
            Every link keeps ``clearance`` from every obstacle and from its non-adjacent links,
            at every via point and along the motion between them (via points are inserted where
            needed); ``Plan.min_clearance`` reports the closest approach. The GA penalises
            intrusion, the pattern search solves the penalised problem exactly, ``gps+smooth``
            keeps the clearance as a constraint and ``pinv`` adds a null-space avoidance term.
        clearance: Least distance [m] kept (0 when obstacles are given without it). A clearance
            alone checks self-collision only.
        link_radius: Radius [m] of a capsule around each link; None: the URDF's ``<collision>``
            geometry when it has some, else 0.
        roadmap: Resolution of the global search among obstacles (:class:`~planar_redundant.planning.roadmap.RoadmapOptions`:
            grid step of the redundancy, samples, largest joint step between via points); None: its defaults.
        keep_timing: Without ``velocity`` / ``acceleration``, the motion holds the URDF's velocity limits:
            where the path's timing would break them it is slowed there (a ``"slow-down"`` stage; the
            joint path is kept, so the tip traces the same curve). True keeps the path's times exactly;
            a motion that then breaks a limit is not a success.
        progress: Called with a dict (``stage``, ``generation``, ``best``, ``E_e``...) during searches.

    Returns:
        The :class:`~planar_redundant.planning.result.Plan`. Its ``success`` is the contract of
        :mod:`planar_redundant.planning.contract`, checked on the finished motion after the last stage: every
        via point within ``tolerance``, the tip within the deviation bound at every instant (a
        number or ``"auto"``), the joint position / velocity / acceleration limits held at every
        instant, the clearance kept. A plan that breaks one is returned with ``success=False``, its
        ``message`` and ``violations`` saying which, where (the user's via points, the time, the
        joint) and by how much. E_e, D_j, V_e, V_j and F (``plan.terms``) are over the user's via
        points; via points inserted by the planner are ``plan.inserted``.

    Raises:
        UnreachableError: Via points outside the arm's reach (before any search),
            or, for ``"analytic"``, outside the reach of the prescribed phi.
        OptionsError: Unknown method / formulation, bad weights, q_init...
        CollisionError: A via point inside an obstacle or within the clearance of one, an obstacle
            over the base, or no collision-free motion found (``.plan`` is the best plan, colliding).
        PlanInterrupted: Ctrl-C; its ``.plan`` is the best plan so far.
    """
    request = PlanRequest.from_arguments(
        robot,
        path,
        method,
        formulation=formulation,
        weights=weights,
        q_init=q_init,
        seed=seed,
        ga_options=ga_options,
        ps_options=ps_options,
        phi=phi,
        elbow=elbow,
        tolerance=tolerance,
        restarts=restarts,
        cyclic=cyclic,
        deviation=deviation,
        velocity=velocity,
        acceleration=acceleration,
        torque=torque,
        jerk=jerk,
        progress=progress,
        obstacles=obstacles,
        clearance=clearance,
        link_radius=link_radius,
        roadmap=roadmap,
        keep_timing=keep_timing,
    )
    run = Run.start(request)
    obstacles = request.scene is not None and not request.scene.empty
    stages = (_AMONG_OBSTACLES if obstacles else _PIPELINES).get(method, ())
    if method in _DIRECT:
        run.progress({"stage": method})  # one line per stage on a log (--progress): where a long run is
        _DIRECT[method](run)
        return finish(request, "", run.q, run.stages, None)
    try:
        for stage in stages:
            name = stage.__name__.removesuffix("_stage")
            run.begin(name)
            run.progress({"stage": name})
            stage(run)
    except KeyboardInterrupt:
        # Keep the stages done and the one that was running, with its counts and time up to now.
        done = run.stages + interrupted_stage(run)
        partial = make_plan(
            request.robot,
            request.path,
            method,
            formulation,
            np.asarray(run.q),
            run.fitness,
            done,
            request.seed_value,
            request.tolerance,
            interrupted=True,
        )
        raise PlanInterrupted(partial) from None
    return finish(request, formulation, run.q, run.stages, request.seed_value, _NOTES.get(method, ""))


def with_options(options: GAOptions, **changes: Any) -> GAOptions:
    """A copy of GA options with fields changed (validated again)."""
    try:
        return replace(options, **changes)
    except TypeError as exc:
        raise PlanarRedundantError(str(exc)) from None
