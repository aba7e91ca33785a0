"""``plan()``: joints at every via point of a path, by the paper's GA + pattern search or a baseline.

Methods
-------
``"analytic"``  closed form for 2R / 3R arms (eqs. 5-7) with the paper's cubic
                phi from 30 to 70 degrees (eq. 4), or ``phi=(start, end)``.
``"ga"``        the genetic algorithm on the weighted fitness F of eq. (8).
``"gps"``       GA, then generalized pattern search on the summed position
                error (eq. 13) from the GA's best: the paper's method.
``"pinv"``      damped pseudo-inverse resolved-rate tracking (Whitney), the
                classical baseline, see :mod:`planar_redundant.pinv`.
``"gps+smooth"`` GA + GPS, then least joint motion on the self-motion
                manifold, see :mod:`planar_redundant.smooth`.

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

Pattern search stage
--------------------
E_e is a sum of per-via-point errors, so its minimisation separates into n
independent problems of n_joints variables, solved in one batched pattern
search. A revolute joint whose limits span a full turn (the paper's +-pi) is
searched without bounds and wrapped back into its limits afterwards: on the
circle, a bounded search can stall at +-pi, although one turn around the same
configuration reaches the target. Via points still off target after the search
are restarted from their neighbours' solutions and from seeded random
configurations, up to ``restarts`` rounds; a via point on (or within 0.1 % of)
the boundary of a revolute arm's reach is also restarted from the boundary
configuration aimed at it (every link along the target direction, or, on the
inner boundary, the longest link along it and the others against it): there
the solution is that singular configuration, which the coordinate polls
approach only slowly.
"""

from __future__ import annotations

import numbers
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from planar_redundant import analytic
from planar_redundant.branches import least_motion_chain
from planar_redundant.deviation import DEFAULT_DEVIATION, bound_deviation, deviation_profile
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.fitness import Fitness, Weights, check_weights
from planar_redundant.motion import Motion
from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search
from planar_redundant.optim._rng import as_generator
from planar_redundant.paths import Path, cubic_rest_to_rest
from planar_redundant.pinv import track
from planar_redundant.result import Plan, Stage
from planar_redundant.retime import retime_motion
from planar_redundant.robot import PlanarRobot

__all__ = ["DEFAULT_DEVIATION", "DEFAULT_GA_OPTIONS", "DEFAULT_PS_OPTIONS", "FORMULATIONS", "METHODS", "PlanInterrupted", "plan", "ps_limits"]

METHODS = ("analytic", "ga", "gps", "pinv", "gps+smooth")
FORMULATIONS = ("sequential", "trajectory")

#: Table 1 of the paper. "Crossover rate 1.2" cannot be MATLAB's CrossoverFraction
#: (it must lie in [0, 1]); we keep MATLAB's default fraction 0.8 with the
#: scattered crossover the table names. Migration (forward, 0.2, every 20) is
#: kept although, with a single population of 100, MATLAB's migration does nothing.
DEFAULT_GA_OPTIONS = GAOptions(
    population_size=100,
    elite_count=2,
    crossover_fraction=0.8,
    max_generations=200,
    scaling="rank",
    selection="stochastic_uniform",
    crossover="scattered",
    mutation_scale=1.0,
    mutation_shrink=1.0,
    migration_direction="forward",
    migration_fraction=0.2,
    migration_interval=20,
)

#: The paper's poll settings (complete poll, consecutive order, complete search)
#: with tolerances tightened from MATLAB's 1e-6 to near machine precision, since
#: the goal is "zero" tracking error. The iteration and evaluation limits are left
#: to :func:`ps_limits` (MATLAB's 100 n iterations stop a 10-joint arm's search
#: near 1e-10 m).
DEFAULT_PS_OPTIONS = PatternSearchOptions(
    poll_method="2N",
    complete_poll=True,
    polling_order="consecutive",
    complete_search=True,
    initial_mesh_size=1.0,
    scale_mesh=False,
    mesh_tolerance=1e-15,
    step_tolerance=1e-16,
    function_tolerance=1e-18,
    max_iterations=None,
    max_function_evaluations=None,
)


def ps_limits(options: PatternSearchOptions, n_joints: int) -> PatternSearchOptions:
    """The planner's limits for the per-via-point searches where ``options`` leaves them None.

    Coordinate search on a position error converges linearly, more slowly with
    more joints: ``max_iterations = max(2000, 1000 n)`` and
    ``max_function_evaluations = 4 n max_iterations`` (room for every 2N poll).
    """
    iterations = options.max_iterations if options.max_iterations is not None else max(2000, 1000 * n_joints)
    evaluations = options.max_function_evaluations if options.max_function_evaluations is not None else 4 * n_joints * iterations
    return replace(options, max_iterations=iterations, max_function_evaluations=evaluations)

#: The paper's phi for the analytic reference: cubic from 30 to 70 degrees [rad].
PAPER_PHI = (float(np.deg2rad(30.0)), float(np.deg2rad(70.0)))

#: Per-via-point error [m] below which the pattern search result counts as on target.
POINT_TOL = 1e-13


class PlanInterrupted(KeyboardInterrupt):
    """Ctrl-C during a search; ``.plan`` holds the best plan found so far (``interrupted=True``)."""

    def __init__(self, plan: Plan) -> None:
        super().__init__("planning interrupted")
        self.plan = plan


ProgressFn = Callable[[dict[str, Any]], None]


def _ga_bounds(robot: PlanarRobot, q_init: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Finite search box per joint: URDF limits; one turn around q_init for continuous
    joints; for unlimited sliders, q_init +- (arm length + distance to the farthest target)."""
    lower, upper = robot.lower.copy(), robot.upper.copy()
    continuous = np.array([t == "continuous" for t in robot.joint_types])
    lower[continuous] = q_init[continuous] - np.pi
    upper[continuous] = q_init[continuous] + np.pi
    span = float(robot.link_lengths().sum() + np.linalg.norm(targets - robot.base, axis=1).max())
    lower = np.where(np.isfinite(lower), lower, q_init - span)
    upper = np.where(np.isfinite(upper), upper, q_init + span)
    return lower, upper


def _periodic(robot: PlanarRobot, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Joints searched without bounds by GPS: rotations whose range is a full turn or more."""
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    return rotary & (upper - lower >= 2 * np.pi - 1e-9)


def _wrap(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """Shift periodic joints by whole turns into [lower, upper] (unchanged if already inside)."""
    turns = np.where(q < lower, np.ceil((lower - q) / (2 * np.pi)), np.where(q > upper, -np.ceil((q - upper) / (2 * np.pi)), 0.0))
    return np.where(periodic, q + turns * 2 * np.pi, q)


def _check_q_init(robot: PlanarRobot, q_init: Any) -> np.ndarray:
    if q_init is None:
        return robot.neutral()
    try:
        q = np.asarray(q_init, dtype=float)
    except (TypeError, ValueError):  # ragged, strings, objects
        q = None
    if q is None or q.shape != (robot.n_joints,):
        raise OptionsError("q_init", q_init, f"({robot.n_joints},) joint values for {robot.joint_names}")
    if not np.all(np.isfinite(q)):
        raise OptionsError("q_init", q.tolist(), "finite joint values [rad or m]")
    outside = np.flatnonzero((q < robot.lower - 1e-12) | (q > robot.upper + 1e-12))
    if outside.size:
        k = int(outside[0])
        raise OptionsError(
            "q_init",
            q.tolist(),
            f"a configuration inside the joint limits: {robot.joint_names[k]}={q[k]:.6g} is outside [{robot.lower[k]:.6g}, {robot.upper[k]:.6g}]",
        )
    return q


def _make_plan(
    robot: PlanarRobot, path: Path, method: str, formulation: str, q: np.ndarray, fitness: Fitness,
    stages: list[Stage], seed: int | None, tolerance: float, interrupted: bool = False, note: str = "",
) -> Plan:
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
        robot_name=robot.name, joint_names=list(robot.joint_names), method=method, path=path, q=q, positions=positions,
        q_init=fitness.q_init.copy(), terms=terms, weights=fitness.weights.as_tuple(), formulation=formulation,
        stages=stages, success=success, message=message, seed=seed, interrupted=interrupted, tolerance=tolerance,
    )


def plan(
    robot: PlanarRobot,
    path: Path,
    method: str = "gps+smooth",
    *,
    formulation: str = "sequential",
    weights: Weights | Sequence[float] = (0.4, 0.1, 0.3, 0.2),
    q_init: np.ndarray | Sequence[float] | None = None,
    seed: int | np.random.Generator | None = None,
    ga_options: GAOptions | None = None,
    ps_options: PatternSearchOptions | None = None,
    phi: tuple[float, float] | str | np.ndarray = PAPER_PHI,
    elbow: str = "up",
    tolerance: float = 1e-9,
    restarts: int = 3,
    cyclic: bool | None = None,
    deviation: float | str | None = "auto",
    velocity: float | Sequence[float] | None = None,
    acceleration: float | Sequence[float] | None = None,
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
            retiming (see :func:`planar_redundant.retime.retime`); None: the URDF's
            ``<limit velocity>`` when ``acceleration`` is given, else no retiming.
        acceleration: Joint acceleration limits [rad/s^2 or m/s^2] for retiming; None for none.
        progress: Called with a dict (``stage``, ``generation``, ``best``, ``E_e``...) during searches.

    Returns:
        The :class:`~planar_redundant.result.Plan`.

    Raises:
        UnreachableError: Via points outside the arm's reach (before any search),
            or, for ``"analytic"``, outside the reach of the prescribed phi.
        OptionsError: Unknown method / formulation, bad weights, q_init...
        PlanInterrupted: Ctrl-C; its ``.plan`` is the best plan so far.
    """
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    if not isinstance(path, Path):
        raise OptionsError("path", type(path).__name__, "a planar_redundant.Path (see pr.paths)")
    if not isinstance(method, str) or method not in METHODS:
        raise OptionsError("method", method, f"one of {list(METHODS)}")
    if not isinstance(formulation, str) or formulation not in FORMULATIONS:
        raise OptionsError("formulation", formulation, f"one of {list(FORMULATIONS)}")
    if isinstance(tolerance, (bool, np.bool_)) or not isinstance(tolerance, numbers.Real) or not (np.isfinite(tolerance) and tolerance > 0):
        raise OptionsError("tolerance", tolerance, "a positive finite error [m]")
    tolerance = float(tolerance)
    if isinstance(restarts, bool) or not isinstance(restarts, (int, np.integer)) or restarts < 0:
        raise OptionsError("restarts", restarts, "an integer >= 0")
    if not isinstance(elbow, str) or elbow not in ("up", "down"):
        raise OptionsError("elbow", elbow, "'up' or 'down'")
    if cyclic is not None and not isinstance(cyclic, (bool, np.bool_)):
        raise OptionsError("cyclic", cyclic, "True, False or None (detect)")
    if progress is not None and not callable(progress):
        raise OptionsError("progress", type(progress).__name__, "a callable taking a dict, or None")
    if deviation is not None and not (isinstance(deviation, str) and deviation == "auto") and (
            isinstance(deviation, (bool, np.bool_, str)) or not isinstance(deviation, numbers.Real) or not (np.isfinite(deviation) and deviation > 0)):
        raise OptionsError("deviation", deviation, "a positive finite distance [m], 'auto' (1 mm, best effort) or None")
    limits = _motion_limits(robot, velocity, acceleration)
    w = check_weights(weights)
    q0 = _check_q_init(robot, q_init)
    ga_opts = DEFAULT_GA_OPTIONS if ga_options is None else ga_options
    ps_opts = DEFAULT_PS_OPTIONS if ps_options is None else ps_options
    if not isinstance(ga_opts, GAOptions):
        raise OptionsError("ga_options", type(ga_opts).__name__, "a GAOptions")
    if not isinstance(ps_opts, PatternSearchOptions):
        raise OptionsError("ps_options", type(ps_opts).__name__, "a PatternSearchOptions")
    ps_opts = ps_limits(ps_opts, robot.n_joints)
    robot.check_reachable(path.points)
    fitness = Fitness(robot, path.points, q0, w)
    rng = as_generator(seed)  # refuses what is not None, an int >= 0 or a Generator
    seed_value = int(seed) if isinstance(seed, (int, np.integer)) else None

    if method == "analytic":
        start = time.perf_counter()
        phi_arr = _analytic_phi(robot, path, phi)
        q = analytic.solve(robot, path, phi_arr, elbow=elbow)
        described = phi if isinstance(phi, str) else ("cubic" if np.ndim(phi) == 1 and np.size(phi) == 2 else "array")
        stage = Stage("analytic", nfev=path.n, nit=1, wall_time=time.perf_counter() - start, exit_reason="closed form",
                      info={"phi": described, "phi_deg": [] if phi_arr is None else np.rad2deg(phi_arr).tolist(), "elbow": elbow})
        return _finish(robot, path, method, "", q, q0, w, [stage], None, tolerance, "", deviation, limits)
    if method == "pinv":
        q, info = track(robot, path.points, q0)
        stage = Stage("pinv", nfev=int(info["nfev"]), nit=int(info["nit"]), wall_time=float(info["wall_time"]),
                      exit_reason="tracked every via point", info={"substeps": 10, "damping": 1e-4})
        return _finish(robot, path, method, "", q, q0, w, [stage], None, tolerance, "", deviation, limits)

    stages: list[Stage] = []
    lower, upper = _ga_bounds(robot, q0, path.points)
    holder: dict[str, Any] = {"q": np.tile(q0, (path.n, 1))}
    try:
        holder["running"] = _Running("ga", len(stages))
        q = _ga_stage(fitness, formulation, lower, upper, ga_opts, rng, stages, holder, progress)
        if method in ("gps", "gps+smooth"):
            holder["q"] = q
            holder["running"] = _Running("gps", len(stages))
            q = _gps_stage(robot, fitness, q, lower, upper, ps_opts, rng, restarts, stages, holder, progress)
        if method == "gps+smooth":
            from planar_redundant.smooth import smooth_stage

            holder["q"] = q
            holder["running"] = _Running("branch", len(stages))
            q = _branch_stage(robot, path, q0, q, stages)
            holder["q"] = q
            holder["running"] = _Running("smooth", len(stages))
            q = smooth_stage(robot, fitness, q, lower, upper, stages, cyclic=cyclic)
    except KeyboardInterrupt:
        # Keep the stages done and the one that was running, with its counts and time up to now.
        done = stages + _interrupted_stage(holder.get("running"), stages)
        partial = _make_plan(robot, path, method, formulation, np.asarray(holder["q"]), fitness, done, seed_value, tolerance, interrupted=True)
        raise PlanInterrupted(partial) from None
    note = ""
    if method == "ga":
        note = "the GA alone does not track the path exactly; method='gps' refines it"
    return _finish(robot, path, method, formulation, q, q0, w, stages, seed_value, tolerance, note, deviation, limits)


def _motion_limits(robot: PlanarRobot, velocity: Any, acceleration: Any) -> dict[str, Any]:
    """The arm's limits recorded in the plan, and the retiming limits asked for (checked here, before any search)."""
    from planar_redundant.retime import _limit_array

    limits: dict[str, Any] = {"lower": robot.lower.tolist(), "upper": robot.upper.tolist(), "velocity": urdf_velocity_limits(robot).tolist()}
    if velocity is not None or acceleration is not None:
        v = urdf_velocity_limits(robot) if velocity is None else _limit_array("velocity", velocity, robot.n_joints, list(robot.joint_names))
        a = _limit_array("acceleration", acceleration, robot.n_joints, list(robot.joint_names))
        limits.update(retime_velocity=v.tolist(), retime_acceleration=a.tolist())
    return limits


def urdf_velocity_limits(robot: PlanarRobot) -> np.ndarray:
    """(n_joints,) the URDF's ``<limit velocity>`` per joint [rad/s or m/s]; inf where none is given.

    URDF makes ``velocity`` a required attribute of ``<limit>``, so files without a real
    limit write 0 (example-robot-data's double pendulum): 0 is read as "not given".
    """
    model = robot.model
    values = np.full(robot.n_joints, np.inf)
    for k, name in enumerate(robot.joint_names):
        jid = model.getJointId(name)
        if jid < model.njoints:
            v = float(model.velocityLimit[model.joints[jid].idx_v])
            values[k] = v if 0 < v < 1e300 else np.inf
    return values


def _finish(
    robot: PlanarRobot, path: Path, method: str, formulation: str, q: np.ndarray, q0: np.ndarray, w: Weights, stages: list[Stage],
    seed: int | None, tolerance: float, note: str, deviation: float | str | None, limits: dict[str, Any],
) -> Plan:
    """The plan with its motion: via points inserted for the deviation bound, then retimed when limits were given."""
    continuous = np.array([t == "continuous" for t in robot.joint_types])
    # A pause (a via point repeated, with its own time) holds the arm still: the
    # same joints at both points, whatever a per-point solver found for the second.
    q = np.array(q, dtype=float, copy=True)
    for i in np.flatnonzero(np.all(path.points[1:] == path.points[:-1], axis=1)):
        q[i + 1] = q[i]
    errors = np.linalg.norm(robot.fk_unchecked(q) - path.points, axis=1)
    exact = bool(np.all(np.isfinite(errors)) and errors.max() <= tolerance)
    inserted = None
    measured: float | None = None
    if deviation is not None and exact:
        start = time.perf_counter()
        strict = deviation != "auto"
        bound = DEFAULT_DEVIATION if deviation == "auto" else float(deviation)
        path, q, mask, measured, missed = bound_deviation(robot, path, q, bound, continuous, robot.lower, robot.upper, strict=strict)
        inserted = mask if mask.any() else None
        held = f"deviation {measured:.3e} m <= {bound:g} m" if not missed else (
            f"deviation {measured:.3e} m: above {bound:g} m after via point(s) {missed[:10]} (best effort)")
        stages.append(Stage("deviation", nfev=int(mask.sum()), nit=int(mask.sum()), wall_time=time.perf_counter() - start,
                            exit_reason=f"{int(mask.sum())} via point(s) inserted; {held}",
                            info={"bound": bound, "inserted": int(mask.sum()), "strict": strict, "missed_segments": missed}))
        if missed:
            note = (note + "; " if note else "") + (
                f"the tip leaves the desired path by up to {measured:.3e} m between via points {missed[0]} and {missed[0] + 1}"
                + (f" and {len(missed) - 1} more segment(s)" if len(missed) > 1 else "") + f" (deviation bound {bound:g} m not kept there)")
    motion = Motion.through(path.times, q, continuous)
    if measured is None:
        measured = float(deviation_profile(robot, motion, path)[1].max())
    if "retime_velocity" in limits:
        start = time.perf_counter()
        motion, info = retime_motion(motion, np.array(limits["retime_velocity"]), np.array(limits["retime_acceleration"]), list(robot.joint_names))
        stages.append(Stage("retime", nfev=0, nit=1, wall_time=time.perf_counter() - start,
                            exit_reason=f"time-optimal under the limits: {path.duration:g} s -> {motion.duration:.6g} s", info=info))
    fitness = Fitness(robot, path.points, q0, w)
    result = _make_plan(robot, path, method, formulation, q, fitness, stages, seed, tolerance, note=note)
    result.motion, result.inserted, result.deviation, result.limits = motion, inserted, measured, limits
    return result


def _branch_stage(robot: PlanarRobot, path: Path, q0: np.ndarray, q: np.ndarray, stages: list[Stage]) -> np.ndarray:
    """The least-motion choice of solution branch (see :mod:`planar_redundant.branches`), before the smoothing."""
    start = time.perf_counter()
    chain, info = least_motion_chain(robot, path, q0, q, robot.lower, robot.upper)
    stages.append(Stage("branch", nfev=int(info["candidates"]), nit=path.n, wall_time=time.perf_counter() - start,
                        exit_reason=f"least-motion chain over exact candidates; {info['switched']} of {path.n} via points moved off GA + GPS's solution",
                        info=dict(info)))
    return chain


class _Running:
    """The stage in progress, for the record of an interrupted plan: its start and counts so far."""

    def __init__(self, method: str, index: int) -> None:
        self.method, self.index = method, index
        self.start = time.perf_counter()
        self.nfev = self.nit = 0
        self.info: dict[str, Any] = {}


def _interrupted_stage(running: _Running | None, stages: list[Stage]) -> list[Stage]:
    """``[Stage(..., exit_reason="interrupted ...")]`` for a stage cut short, ``[]`` if none was running."""
    if running is None or len(stages) > running.index:  # finished and recorded
        return []
    wall = time.perf_counter() - running.start
    done = running.info.get("points_done")
    where = f" after {done} of {running.info['points']} via points" if done is not None else ""
    return [Stage(running.method, nfev=running.nfev, nit=running.nit, wall_time=wall, exit_reason=f"interrupted{where}",
                  info={**running.info, "interrupted": True})]


def _analytic_phi(robot: PlanarRobot, path: Path, phi: Any) -> np.ndarray | None:
    if robot.n_joints != 3:
        return None
    if isinstance(phi, str):
        if phi != "radial":
            raise OptionsError("phi", phi, "(start, end) [rad], an (n,) array [rad] or 'radial'")
        d = path.points - robot.base
        return np.arctan2(d[:, 1], d[:, 0])
    try:
        arr = np.asarray(phi, dtype=float)
    except (TypeError, ValueError):  # ragged, strings, objects
        arr = None
    if arr is not None and arr.shape == (2,) and path.n != 2 and np.all(np.isfinite(arr)):
        return cubic_rest_to_rest(arr[0], arr[1], path.times)
    if arr is None or arr.shape != (path.n,) or not np.all(np.isfinite(arr)):
        raise OptionsError("phi", phi, f"(start, end) [rad], a finite ({path.n},) array [rad] or 'radial'")
    return arr


# -- stages ---------------------------------------------------------------------------------
def _ga_stage(
    fitness: Fitness, formulation: str, lower: np.ndarray, upper: np.ndarray, options: GAOptions,
    rng: np.random.Generator, stages: list[Stage], holder: dict[str, Any], progress: ProgressFn | None,
) -> np.ndarray:
    n, nj = fitness.n_points, fitness.n_joints
    start = time.perf_counter()
    if formulation == "trajectory":
        def callback(state: Any) -> bool:
            holder["q"] = np.asarray(state.best_x).reshape(n, nj)
            _count(holder, state.nfev, state.generation)
            if progress is not None:
                progress({"stage": "ga", "generation": state.generation, "of": options.max_generations, "best": float(state.best_f),
                          "E_e": float(fitness.terms(holder["q"])["E_e"])})
            return False

        res = ga(fitness.trajectory, np.tile(lower, n), np.tile(upper, n), options=options, seed=rng, callback=callback)
        q = np.asarray(res.x).reshape(n, nj)
        stages.append(Stage("ga", nfev=int(res.nfev), nit=int(res.nit), wall_time=time.perf_counter() - start,
                            exit_reason=str(res.message), history={k: np.asarray(v) for k, v in res.history.items()},
                            info={"formulation": "trajectory", "exit_flag": int(res.exit_flag), "n_variables": n * nj}))
        return q

    q = np.empty((n, nj))
    q_prev, p_prev, a_prev = fitness.q_init, None, None
    nfev = nit = 0
    solved_error = 0.0
    best_hist = []
    exits = []
    for i in range(n):
        share = fitness.point(i, q_prev, p_prev, a_prev)

        def callback(state: Any, i: int = i, solved_error: float = solved_error, nfev: int = nfev, nit: int = nit) -> bool:
            _count(holder, nfev + state.nfev, nit + state.generation, points_done=i, points=n)
            if progress is not None:
                # E_e of the via points solved so far plus this GA's current best.
                err = float(np.linalg.norm(fitness.robot.fk_unchecked(state.best_x) - fitness.targets[i]))
                progress({"stage": "ga", "point": i, "of_points": n, "generation": state.generation, "of": options.max_generations,
                          "best": float(state.best_f), "E_e": solved_error + err})
            return False

        # The previous via point's solution joins the uniform initial population
        # (MATLAB's InitialPopulation): the arm moves little between via points.
        res = ga(share, lower, upper, options=options, seed=rng, callback=callback if progress is not None else None,
                 initial_population=np.clip(q_prev, lower, upper)[None])
        q[i] = res.x
        holder["q"] = np.concatenate([q[: i + 1], np.tile(q[i], (n - i - 1, 1))])
        nfev += int(res.nfev)
        nit += int(res.nit)
        _count(holder, nfev, nit, points_done=i + 1, points=n)
        best_hist.append(float(res.fun))
        exits.append(int(res.exit_flag))
        p_prev = fitness.robot.fk_unchecked(q[i])
        solved_error += float(np.linalg.norm(p_prev - fitness.targets[i]))
        a_prev = float(np.abs(q[i] - q_prev).sum())
        q_prev = q[i]
    stages.append(Stage("ga", nfev=nfev, nit=nit, wall_time=time.perf_counter() - start,
                        exit_reason=f"one GA per via point ({n}); exit flags {sorted(set(exits))}",
                        history={"point_best": np.array(best_hist)},
                        info={"formulation": "sequential", "exit_flags": exits, "n_variables": nj}))
    return q


def _count(holder: dict[str, Any], nfev: int, nit: int, **info: Any) -> None:
    running = holder.get("running")
    if running is not None:
        running.nfev, running.nit = int(nfev), int(nit)
        running.info.update(info)


def _gps_stage(
    robot: PlanarRobot, fitness: Fitness, q_ga: np.ndarray, lower: np.ndarray, upper: np.ndarray,
    options: PatternSearchOptions, rng: np.random.Generator, restarts: int, stages: list[Stage],
    holder: dict[str, Any], progress: ProgressFn | None,
) -> np.ndarray:
    start = time.perf_counter()
    periodic = _periodic(robot, lower, upper)
    ps_lower = np.where(periodic, -np.inf, robot.lower)
    ps_upper = np.where(periodic, np.inf, robot.upper)
    # Continuous and unlimited joints: the URDF gives no bounds, so neither does the search.
    res = pattern_search(fitness.point_errors, q_ga, ps_lower, ps_upper, options=options)
    q = _wrap(np.asarray(res.x), lower, upper, periodic)
    err = np.asarray(res.fun, dtype=float)
    nfev, nit = int(np.sum(res.nfev)), int(np.max(res.nit))
    rounds = 0
    n = q.shape[0]
    boundary = _boundary_configurations(robot, fitness.targets, lower, upper, periodic)
    while rounds < restarts:
        off = np.flatnonzero(err > POINT_TOL)
        if off.size == 0:
            break
        rounds += 1
        # Candidate starts for each off-target via point: its neighbours' solutions
        # (the arm moves little between via points) and two random configurations.
        starts, owners = [], []
        for i in off:
            neighbours = [q[j] for j in (i - 1, i + 1) if 0 <= j < n and err[j] <= POINT_TOL] or [q[i]]
            starts += [neighbours[0], rng.uniform(lower, upper)]
            owners += [i, i]
            if boundary is not None and np.isfinite(boundary[i]).all():
                starts.append(boundary[i])
                owners.append(i)
        X0 = np.array(starts)
        idx = np.array(owners)

        def errors_for(X: np.ndarray, idx: np.ndarray = idx) -> np.ndarray:
            P = robot.fk_unchecked(X)
            return np.sqrt(np.sum((P - fitness.targets[idx][:, None, :]) ** 2, axis=-1))

        r2 = pattern_search(errors_for, X0, ps_lower, ps_upper, options=options)
        nfev += int(np.sum(r2.nfev))
        x2 = _wrap(np.asarray(r2.x), lower, upper, periodic)
        f2 = np.asarray(r2.fun, dtype=float)
        for k, i in enumerate(idx):
            if f2[k] < err[i]:
                q[i], err[i] = x2[k], f2[k]
    holder["q"] = q
    if progress is not None:
        progress({"stage": "gps", "E_e": float(err.sum()), "iterations": nit})
    stages.append(Stage("gps", nfev=nfev, nit=nit, wall_time=time.perf_counter() - start,
                        exit_reason=str(res.message) + (f"; {rounds} restart round(s)" if rounds else ""),
                        history={k: np.asarray(v) for k, v in getattr(res, "history", {}).items()},
                        info={"exit_flags": np.asarray(res.exit_flag).tolist(), "restart_rounds": rounds,
                              "periodic_joints": [robot.joint_names[k] for k in np.flatnonzero(periodic)]}))
    return q


def _boundary_configurations(
    robot: PlanarRobot, targets: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray, rel_tol: float = 1e-3,
) -> np.ndarray | None:
    """For a revolute arm, the boundary configuration aimed at each via point near the edge of the reach (NaN rows elsewhere).

    With link vectors ``v_k`` at rest (directions ``alpha_k``) the tip is
    ``c_1 + sum_k |v_k| exp(i psi_k)``, ``psi_k = Phi_k + alpha_k``, ``Phi_k = sum_{j<=k} s_j q_j``.
    On the outer boundary every ``psi_k`` is the target direction ``theta``; on
    the inner one the longest link has ``psi = theta`` and the others ``theta + pi``.
    Then ``s_k q_k = Phi_k - Phi_{k-1}``. None for arms with prismatic joints.
    """
    if "prismatic" in robot.joint_types:
        return None
    rest = robot.joint_positions(np.zeros(robot.n_joints))
    v = np.diff(rest, axis=0)
    lengths, alpha = np.hypot(v[:, 0], v[:, 1]), np.arctan2(v[:, 1], v[:, 0])
    inner, outer = robot.reach()
    d = targets - robot.base
    r, theta = np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0])
    against = np.where(np.arange(robot.n_joints) == int(np.argmax(lengths)), 0.0, np.pi)
    psi = np.where((outer - r <= rel_tol * outer)[:, None], theta[:, None], np.nan)
    if inner > 0:
        psi = np.where((r - inner <= rel_tol * outer)[:, None], theta[:, None] + against, psi)
    phi = psi - alpha
    q = np.diff(phi, axis=1, prepend=0.0) * robot.axis_signs
    q = np.remainder(q + np.pi, 2 * np.pi) - np.pi
    return np.where(np.isnan(q), np.nan, _wrap(np.nan_to_num(q), lower, upper, periodic))


def with_options(options: GAOptions, **changes: Any) -> GAOptions:
    """A copy of GA options with fields changed (validated again)."""
    try:
        return replace(options, **changes)
    except TypeError as exc:
        raise PlanarRedundantError(str(exc)) from None
