"""What ``plan()`` is asked to do: its options, their defaults, and one validated request.

:class:`PlanRequest` is built once from the user's arguments by
:meth:`PlanRequest.from_arguments`, which checks every one of them before any
search starts (in a fixed order, so that the first bad argument is the one
reported) and normalises it (weights to :class:`~planar_redundant.planning.fitness.Weights`,
``q_init`` to an array, pattern search limits filled in by :func:`ps_limits`).
The stages (:mod:`planar_redundant.planning.stages`) and the motion finishing
(:mod:`planar_redundant.planning.finish`) read it and never check again.

A new planning option goes here: a field, its check in ``from_arguments``, and
the stage that reads it.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import CollisionError, OptionsError, PlanarRedundantWarning
from planar_redundant.model.robot import PlanarRobot, urdf_joint_limits
from planar_redundant.obstacles import Scene
from planar_redundant.optim import GAOptions, PatternSearchOptions
from planar_redundant.optim._rng import as_generator
from planar_redundant.paths.path import Path, cubic_rest_to_rest
from planar_redundant.planning.fitness import Weights, check_weights

__all__ = [
    "DEFAULT_GA_OPTIONS",
    "DEFAULT_PS_OPTIONS",
    "FORMULATIONS",
    "METHODS",
    "PlanRequest",
    "VelocityAboveURDFWarning",
    "ps_limits",
    "urdf_velocity_limits",
    "warn_above_urdf",
]

METHODS = ("analytic", "ga", "gps", "pinv", "gps+smooth")
FORMULATIONS = ("sequential", "trajectory")

#: Table 1 of the paper. "Crossover rate 1.2" cannot be MATLAB's CrossoverFraction
#: (it must lie in [0, 1]); we keep MATLAB's default fraction 0.8 with the
#: scattered crossover the table names. Migration (forward, 0.2, every 20) is
#: kept although, with a single population of 100, MATLAB's migration does nothing.
#: The planner's default weights C1..C4 of eq. (8): the paper's weights for the line
#: (:data:`planar_redundant.studies.paper.LINE_WEIGHTS` is this object).
DEFAULT_WEIGHTS = Weights(0.4, 0.1, 0.3, 0.2)
#: The analytic method's default phi [rad]: cubic rest-to-rest from 30 to 70 degrees, the paper's eq. (4)
#: (:data:`planar_redundant.studies.paper.PHI`).
DEFAULT_PHI = (float(np.deg2rad(30.0)), float(np.deg2rad(70.0)))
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

ProgressFn = Callable[[dict[str, Any]], None]


def ps_limits(options: PatternSearchOptions, n_joints: int) -> PatternSearchOptions:
    """The planner's limits for the per-via-point searches where ``options`` leaves them None.

    Coordinate search on a position error converges linearly, more slowly with
    more joints: ``max_iterations = max(2000, 1000 n)`` and
    ``max_function_evaluations = 4 n max_iterations`` (room for every 2N poll).
    """
    iterations = options.max_iterations if options.max_iterations is not None else max(2000, 1000 * n_joints)
    evaluations = (
        options.max_function_evaluations if options.max_function_evaluations is not None else 4 * n_joints * iterations
    )
    return replace(options, max_iterations=iterations, max_function_evaluations=evaluations)


def urdf_velocity_limits(robot: PlanarRobot) -> np.ndarray:
    """(n_joints,) the URDF's ``<limit velocity>`` per joint [rad/s or m/s]; inf where none is given (0 or absent)."""
    return urdf_joint_limits(robot, "velocityLimit")


@dataclass(frozen=True)
class PlanRequest:
    """One call of :func:`planar_redundant.plan`, validated (see the argument list there for units).

    Attributes:
        q_init: (n_joints,) start configuration [rad or m], inside the limits.
        ps_options: With iteration and evaluation limits filled in (:func:`ps_limits`).
        phi_values: (n,) last-link angle [rad] of the analytic method for a 3-joint arm, else None.
        limits: The arm's limits recorded in the plan, with ``retime_velocity`` and
            ``retime_acceleration`` (n_joints lists) when retiming was asked for, and
            ``retime_torque`` with torque limits.
        seed_value: The seed recorded in the plan (an int seed, else None).
    """

    robot: PlanarRobot
    path: Path
    method: str
    formulation: str
    weights: Weights
    q_init: np.ndarray
    seed: int | np.random.Generator | None
    ga_options: GAOptions
    ps_options: PatternSearchOptions
    phi: Any
    phi_values: np.ndarray | None
    elbow: str
    tolerance: float
    restarts: int
    cyclic: bool | None
    deviation: float | str | None
    limits: dict[str, Any]
    progress: ProgressFn | None
    scene: Scene | None = None
    link_radius: float | None = None
    roadmap: Any = None  # RoadmapOptions of the global search among obstacles (planar_redundant.planning.roadmap)
    #: Slow the path's timing where the motion would break the URDF's velocity limits (``plan(keep_timing=False)``).
    slow_down: bool = True

    @property
    def seed_value(self) -> int | None:
        return int(self.seed) if isinstance(self.seed, (int, np.integer)) else None

    def rng(self) -> np.random.Generator:
        """A generator for this run: the same stream for the same int seed; the Generator itself if one was given."""
        return as_generator(self.seed)

    @classmethod
    def from_arguments(
        cls,
        robot: Any,
        path: Any,
        method: Any,
        *,
        formulation: Any,
        weights: Any,
        q_init: Any,
        seed: Any,
        ga_options: Any,
        ps_options: Any,
        phi: Any,
        elbow: Any,
        tolerance: Any,
        restarts: Any,
        cyclic: Any,
        deviation: Any,
        velocity: Any,
        acceleration: Any,
        progress: Any,
        obstacles: Any = None,
        clearance: Any = None,
        link_radius: Any = None,
        roadmap: Any = None,
        keep_timing: Any = False,
        torque: Any = None,
        jerk: Any = None,
    ) -> PlanRequest:
        """Check ``plan()``'s arguments (OptionsError, or UnreachableError for via points out of reach) and build the request."""
        if not isinstance(robot, PlanarRobot):
            raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
        if not isinstance(path, Path):
            raise OptionsError("path", type(path).__name__, "a planar_redundant.Path (see pr.paths)")
        check.choice("method", method, METHODS, error=lambda n, v, _: OptionsError(n, v, f"one of {list(METHODS)}"))
        check.choice(
            "formulation",
            formulation,
            FORMULATIONS,
            error=lambda n, v, _: OptionsError(n, v, f"one of {list(FORMULATIONS)}"),
        )
        tolerance = check.real(
            "tolerance", tolerance, low=0, low_open=True, finite=True, expected="a positive finite error [m]"
        )
        restarts = check.integer("restarts", restarts, 0)
        check.choice("elbow", elbow, ("up", "down"), error=lambda n, v, _: OptionsError(n, v, "'up' or 'down'"))
        if cyclic is not None:
            check.boolean("cyclic", cyclic, error=lambda n, v, _: OptionsError(n, v, "True, False or None (detect)"))
        if progress is not None and not callable(progress):
            raise OptionsError("progress", type(progress).__name__, "a callable taking a dict, or None")
        if deviation is not None and not (isinstance(deviation, str) and deviation == "auto"):
            check.real(
                "deviation",
                deviation,
                low=0,
                low_open=True,
                finite=True,
                expected="a positive finite distance [m], 'auto' (1 mm, best effort) or None",
            )
        limits = _motion_limits(robot, velocity, acceleration, torque, jerk)
        check.boolean("keep_timing", keep_timing, error=lambda n, v, _: OptionsError(n, v, "True or False"))
        w = check_weights(weights)
        q0 = check_q_init(robot, q_init)
        ga_opts = DEFAULT_GA_OPTIONS if ga_options is None else ga_options
        ps_opts = DEFAULT_PS_OPTIONS if ps_options is None else ps_options
        if not isinstance(ga_opts, GAOptions):
            raise OptionsError("ga_options", type(ga_opts).__name__, "a GAOptions")
        if not isinstance(ps_opts, PatternSearchOptions):
            raise OptionsError("ps_options", type(ps_opts).__name__, "a PatternSearchOptions")
        robot.check_reachable(path.points)
        as_generator(seed)  # refuses what is not None, an int >= 0 or a Generator (each run makes its own)
        phi_values = _analytic_phi(robot, path, phi) if method == "analytic" else None
        scene = _scene(robot, path, obstacles, clearance, link_radius)
        if roadmap is not None:
            from planar_redundant.planning.roadmap import RoadmapOptions

            if not isinstance(roadmap, RoadmapOptions):
                raise OptionsError("roadmap", type(roadmap).__name__, "a planar_redundant.roadmap.RoadmapOptions or None")
        return cls(
            robot=robot,
            path=path,
            method=method,
            formulation=formulation,
            weights=w,
            q_init=q0,
            seed=seed,
            ga_options=ga_opts,
            ps_options=ps_limits(ps_opts, robot.n_joints),
            phi=phi,
            phi_values=phi_values,
            elbow=elbow,
            tolerance=tolerance,
            restarts=restarts,
            cyclic=cyclic,
            deviation=deviation,
            limits=limits,
            progress=progress,
            scene=scene,
            link_radius=None if link_radius is None else float(link_radius),
            roadmap=roadmap,
            slow_down=not keep_timing,
        )


def check_q_init(robot: PlanarRobot, q_init: Any) -> np.ndarray:
    """(n_joints,) ``q_init`` inside the joint limits (1e-12 slack); the neutral configuration for None."""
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
        unit = "m" if robot.joint_types[k] == "prismatic" else "rad"
        degrees = (
            ""
            if unit == "m"
            else (
                f" ({np.rad2deg(q[k]):.4g} deg outside [{np.rad2deg(robot.lower[k]):.4g}, "
                f"{np.rad2deg(robot.upper[k]):.4g}] deg)"
            )
        )
        raise OptionsError(
            "q_init",
            q.tolist(),
            f"a configuration inside the joint limits: {robot.joint_names[k]}={q[k]:.6g} {unit} is outside "
            f"[{robot.lower[k]:.6g}, {robot.upper[k]:.6g}] {unit}{degrees}",
        )
    return q


def _ball(scene: Scene) -> str:
    """`` (in its link's 0.02 m capsule)`` when the tip's capsule covers a ball around the tracked point, else ``""``."""
    r = scene.tip_radius
    return f" (in its link's {r:g} m capsule)" if r > 0 else ""


def _where(scene: Scene, d: float) -> str:
    """``inside`` for a point inside the obstacle, else ``within the clearance of`` (``d`` from the tip's capsule)."""
    return "inside" if d + scene.tip_radius < 0 else "within the clearance of"


def _how(scene: Scene, d: float) -> str:
    """How close ``d`` [m] (the tracked point's distance less the tip capsule's radius) is, in words."""
    if d + scene.tip_radius < 0:
        return f"depth {abs(d + scene.tip_radius):.4g} m"
    if d < 0:
        return f"the tip's capsule intrudes by {-d:.4g} m"
    return f"distance {d:.4g} m"


def _scene(robot: PlanarRobot, path: Path, obstacles: Any, clearance: Any, link_radius: Any) -> Scene | None:
    """The collision scene (None when neither obstacles nor a clearance are given), after the checks that need no search.

    Raises:
        CollisionError: An obstacle over the arm's base or its fixed geometry, or via points
            closer than the clearance to an obstacle (the tracked point itself would collide).
    """
    if obstacles is None and clearance is None and link_radius is None:
        return None
    scene = Scene(robot, obstacles, 0.0 if clearance is None else clearance, link_radius)
    fixed = scene.fixed_contacts()
    if fixed:
        link, name, d = fixed[0]
        raise CollisionError(
            f"{name} is {'over' if d < 0 else 'within the clearance of'} {link}: {'penetration' if d < 0 else 'distance'} {abs(d):.4g} m "
            f"(clearance {scene.clearance:g} m); no motion of the arm can clear it",
            (),
            name,
        )
    hits = scene.point_contacts(path.points)
    if hits:
        name = hits[0][1]
        idx = sorted({i for i, o, _ in hits if o == name})
        shown = ", ".join(f"#{i}" for i in idx[:10]) + (" ..." if len(idx) > 10 else "")
        worst = min(d for _, o, d in hits if o == name)
        raise CollisionError(
            f"via point(s) {shown} lie {_where(scene, worst)} {name} ({_how(scene, worst)}, clearance {scene.clearance:g} m): "
            f"the tracked point{_ball(scene)} cannot get there without colliding; move the via points or the obstacle",
            idx,
            name,
        )
    # The desired path between via points (segment or arc), sampled every 1 % of each segment.
    if path.n > 1:
        u = np.linspace(0.0, 1.0, 101)[1:-1]
        seg = np.repeat(np.arange(path.n - 1), u.size)
        points = path.point_on_segment(seg, np.tile(u, path.n - 1))
        hits = scene.point_contacts(points)
        if hits:
            k, name, d = hits[0]
            i = int(seg[k])
            raise CollisionError(
                f"the desired path between via points {i} and {i + 1} passes "
                f"{'through' if d + scene.tip_radius < 0 else 'within the clearance of'} "
                f"{name} at {np.round(points[k], 4).tolist()} m ({_how(scene, d)}, "
                f"clearance {scene.clearance:g} m): the tracked point{_ball(scene)} cannot follow it; move the path or the obstacle",
                [i, i + 1],
                name,
            )
    return scene


def _analytic_phi(robot: PlanarRobot, path: Path, phi: Any) -> np.ndarray | None:
    """(n,) last-link angles [rad] for the closed form of a 3-joint arm (None for other arms, which take no phi)."""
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


class VelocityAboveURDFWarning(PlanarRedundantWarning):
    """``velocity=`` allows a joint more than its URDF's ``<limit velocity>``: the limits given replace the URDF's
    (as documented), so the motion may be faster than the hardware allows."""


def warn_above_urdf(names: list[str], urdf: np.ndarray, velocity: np.ndarray, stacklevel: int = 4) -> None:
    """Warn once per call, naming each joint whose ``velocity`` limit (n_joints,) exceeds the URDF's ``urdf``."""
    urdf = np.asarray(urdf, dtype=float)
    over = [k for k in range(len(names)) if np.isfinite(urdf[k]) and velocity[k] > urdf[k]]
    if over:
        said = ", ".join(f"{names[k]} {velocity[k]:g} > {urdf[k]:g}" for k in over)
        warnings.warn(
            f"velocity= is above the URDF's <limit velocity> ({said}); the limits given replace the URDF's",
            VelocityAboveURDFWarning,
            stacklevel=stacklevel,
        )


def _motion_limits(
    robot: PlanarRobot, velocity: Any, acceleration: Any, torque: Any = None, jerk: Any = None
) -> dict[str, Any]:
    """The arm's limits recorded in the plan, and the retiming limits asked for (checked here, before any search)."""
    from planar_redundant.motion.timing import _limit_array, torque_limits

    limits: dict[str, Any] = {
        "lower": robot.lower.tolist(),
        "upper": robot.upper.tolist(),
        "velocity": urdf_velocity_limits(robot).tolist(),
    }
    if velocity is not None or acceleration is not None or torque is not None or jerk is not None:
        v = (
            urdf_velocity_limits(robot)
            if velocity is None
            else _limit_array("velocity", velocity, robot.n_joints, list(robot.joint_names))
        )
        a = _limit_array("acceleration", acceleration, robot.n_joints, list(robot.joint_names))
        if velocity is not None:
            warn_above_urdf(list(robot.joint_names), urdf_velocity_limits(robot), v, stacklevel=5)
        limits.update(retime_velocity=v.tolist(), retime_acceleration=a.tolist())
        if torque is not None:
            tau = torque_limits(torque, robot, list(robot.joint_names))
            if np.any(np.isfinite(tau)):
                from planar_redundant.model.dynamics import require_inertias

                require_inertias(robot)
                limits["retime_torque"] = tau.tolist()
        if jerk is not None:
            from planar_redundant.motion.jerk import jerk_limits

            limits["retime_jerk"] = jerk_limits(jerk, list(robot.joint_names)).tolist()
    return limits
