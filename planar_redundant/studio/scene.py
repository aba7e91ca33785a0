"""A studio scene: the path, the obstacles and the planner's options, as one JSON document.

What the studio's page saves and loads, what ``POST /api/plan`` takes, and what
``planar-redundant plan --scene FILE`` plans::

    {"format": "planar_redundant.scene/1",
     "path": {"points": [[0.8, 0.4], [0.1, 0.9]], "times": [0.0, 5.0],
              "shape": {"kind": "line", "start": [0.8, 0.4], "end": [0.1, 0.9], "n": 20, "duration": 5.0}},
     "obstacles": [{"type": "circle", "center": [-0.04, 0.6], "radius": 0.04}],
     "options": {"method": "gps", "seed": 0, "clearance": 0.01}}

``path.points`` are plane coordinates [m], ``path.times`` [s] (optional: then
``path.duration`` [s], default 5, spread by arc length). ``path.shape`` is how the
page's editor drew the path (its handles); it is kept in saved files and ignored by the
planner, which plans the points as given. ``obstacles`` is the obstacle file format of
:mod:`planar_redundant.obstacles.files`. ``options`` are :func:`planar_redundant.plan`'s
keyword arguments in JSON: ``ga_options`` / ``ps_options`` as objects of
:class:`~planar_redundant.optim.GAOptions` / ``PatternSearchOptions`` fields, infinities
as the string ``"inf"``; ``progress`` and ``obstacles`` are not options.

Every bad scene raises a :class:`SceneError` whose message names the member
(``path.points[3]``, ``obstacles[1].radius``, ``options.seed``) and what was expected.
:class:`SceneLimits` bounds what one scene may ask for (via points, obstacles, vertices).
"""

from __future__ import annotations

import json
import math
import os
import pathlib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from planar_redundant._io import atomic_write_text, decode, encode
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles.shapes import Obstacle, as_obstacles, obstacle_from_dict
from planar_redundant.optim import GAOptions, PatternSearchOptions
from planar_redundant.paths.path import Path, from_points
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS, DEFAULT_PS_OPTIONS
from planar_redundant.planning.result import Plan
from planar_redundant.studies import paper

__all__ = ["FORMAT", "OPTIONS", "Scene", "SceneError", "SceneLimits", "default_scene", "read_scene", "write_scene"]

FORMAT = "planar_redundant.scene/1"

#: ``pr.plan``'s keyword arguments a scene may set (``obstacles`` is the scene's own member).
OPTIONS = (
    "method",
    "formulation",
    "weights",
    "q_init",
    "seed",
    "ga_options",
    "ps_options",
    "phi",
    "elbow",
    "tolerance",
    "restarts",
    "cyclic",
    "deviation",
    "velocity",
    "acceleration",
    "clearance",
    "link_radius",
    "keep_timing",
    "torque",
    "jerk",
)


class SceneError(PlanarRedundantError, ValueError):
    """A scene that cannot be planned as given.

    Attributes:
        member: Where in the scene (``"path.points[3]"``, ``"obstacles[1]"``, ``"options.seed"``).
        via_points: Via points the error is about (indices into ``path.points``), for the editor to highlight.
        obstacle: Index into ``obstacles`` of the obstacle concerned, or None.
    """

    def __init__(self, message: str, member: str = "", via_points: tuple[int, ...] = (), obstacle: int | None = None):
        self.member = member
        self.via_points = tuple(int(i) for i in via_points)
        self.obstacle = obstacle
        super().__init__(message)


@dataclass(frozen=True)
class SceneLimits:
    """The most one scene may ask for (the studio refuses larger ones before planning).

    Attributes:
        via_points: Via points of the path.
        obstacles: Obstacles.
        vertices: Vertices of one polygon.
        evaluations: GA population size x generations (per GA).
    """

    via_points: int = 400
    obstacles: int = 32
    vertices: int = 64
    evaluations: int = 200_000

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise OptionsError(f.name, value, "an integer >= 1")


#: No limits to speak of, for scene files planned by the command line.
UNLIMITED = SceneLimits(10**9, 10**9, 10**9, 10**18)


@dataclass(frozen=True)
class Scene:
    """A validated scene: the path, the obstacles and ``pr.plan``'s keyword arguments.

    Attributes:
        path: The path to track.
        obstacles: The obstacles (plane coordinates [m]).
        options: Keyword arguments of :func:`planar_redundant.plan` (GA / PS options as their classes).
        shape: The editor's description of the path (kept, not planned), or None.
        data: The scene as JSON data (what :meth:`to_dict` returns).
    """

    path: Path
    obstacles: tuple[Obstacle, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    shape: Mapping[str, Any] | None = None
    data: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def from_dict(cls, data: Any, limits: SceneLimits = UNLIMITED) -> Scene:
        """Check and build a scene from JSON data (see the module docstring).

        Raises:
            SceneError: Naming the member that is wrong and what was expected.
        """
        if not isinstance(data, dict):
            raise SceneError(f"scene: expected a JSON object with 'path', 'obstacles' and 'options', got {_kind(data)}")
        data = decode(data)
        unknown = sorted(set(data) - {"format", "path", "obstacles", "options"})
        if unknown:
            raise SceneError(
                f"scene: unknown member {unknown[0]!r}; expected 'path', 'obstacles', 'options'", unknown[0]
            )
        if data.get("format", FORMAT) != FORMAT:
            raise SceneError(f"scene.format={data['format']!r}: expected {FORMAT!r}", "format")
        path, shape = _path(data.get("path"), limits)
        obstacles = _obstacles(data.get("obstacles", []), limits)
        options = _options(data.get("options", {}), limits)
        canonical = {
            "format": FORMAT,
            "path": {"points": path.points, "times": path.times, **({"shape": shape} if shape is not None else {})},
            "obstacles": [o.to_dict() for o in obstacles],
            "options": data.get("options", {}),
        }
        return cls(path, obstacles, options, shape, encode(canonical))

    def to_dict(self) -> dict[str, Any]:
        """The scene as JSON data (a copy); :meth:`from_dict` reads it back."""
        return json.loads(json.dumps(self.data))

    def plan_arguments(self, robot: PlanarRobot) -> dict[str, Any]:
        """``pr.plan``'s keyword arguments for ``robot``: the scene's options, obstacles, and the shipped arm's ``q_init``.

        On the shipped arm (the paper's) the paper's start configuration is the default
        ``q_init``, as in ``planar-redundant plan``.
        """
        kwargs = dict(self.options)
        if "q_init" not in kwargs and _is_shipped(robot):
            kwargs["q_init"] = paper.Q_INIT
        if self.obstacles:
            kwargs["obstacles"] = self.obstacles
        return kwargs

    def plan(self, robot: PlanarRobot, **extra: Any) -> Plan:
        """``pr.plan(robot, self.path, **self.plan_arguments(robot), **extra)``."""
        from planar_redundant.planning.planner import plan

        return plan(robot, self.path, **{**self.plan_arguments(robot), **extra})


def read_scene(filename: str | os.PathLike[str], limits: SceneLimits = UNLIMITED) -> Scene:
    """The scene of a JSON file (as the studio saves it).

    Raises:
        SceneError: Missing or unreadable file, not JSON, or a bad scene (the message starts with the file name).
    """
    path = pathlib.Path(filename)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise SceneError(f"{path}: no such scene file (JSON)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: cannot read the scene file ({exc})") from None
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise SceneError(f"{path}: not valid JSON ({exc})") from None
    try:
        return Scene.from_dict(data, limits)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}", exc.member, exc.via_points, exc.obstacle) from None


def write_scene(filename: str | os.PathLike[str], scene: Scene | Mapping[str, Any]) -> pathlib.Path:
    """Write a scene as JSON, atomically (checked first when given as data). Returns the path written."""
    if not isinstance(scene, Scene):
        scene = Scene.from_dict(dict(scene))
    return atomic_write_text(filename, json.dumps(scene.to_dict(), indent=1) + "\n")


def default_scene(robot: PlanarRobot) -> dict[str, Any]:
    """The scene the page opens with: the paper's line on the shipped arm, else a line across the reach.

    For another arm: 20 via points over 5 s on a chord of the circle of radius
    ``inner + 0.6 (outer - inner)`` around the base, from 40 to 100 degrees of e1.
    """
    if _is_shipped(robot):
        start, end = [float(v) for v in paper.line_path().points[0]], [float(v) for v in paper.line_path().points[-1]]
    else:
        inner, outer = robot.reach()
        outer = outer if math.isfinite(outer) else inner + 1.0
        r = inner + 0.6 * (outer - inner)
        start, end = (
            [float(v) for v in robot.base + r * np.array([math.cos(math.radians(a)), math.sin(math.radians(a))])]
            for a in (40.0, 100.0)
        )
    n, duration = 20, 5.0
    s = np.linspace(0.0, 1.0, n)[:, None]
    points = (1.0 - s) * np.array(start) + s * np.array(end)
    return {
        "format": FORMAT,
        "path": {
            "points": points.tolist(),
            "times": (duration * s[:, 0]).tolist(),
            "shape": {"kind": "line", "start": start, "end": end, "n": n, "duration": duration},
        },
        "obstacles": [],
        "options": {"method": "gps", "seed": 0, "deviation": "auto"},
    }


# -- members --------------------------------------------------------------------------------
def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null"}.get(
        type(value), "a number" if isinstance(value, (int, float)) else type(value).__name__
    )


def _path(data: Any, limits: SceneLimits) -> tuple[Path, dict[str, Any] | None]:
    if not isinstance(data, dict):
        raise SceneError(
            f'path: expected an object {{"points": [[x, y], ...], "times": [...]}}, got {_kind(data)}', "path"
        )
    unknown = sorted(set(data) - {"points", "times", "duration", "shape", "name"})
    if unknown:
        raise SceneError(
            f"path.{unknown[0]}: unknown member; expected 'points', 'times' (or 'duration'), 'shape', 'name'", "path"
        )
    points = data.get("points")
    if not isinstance(points, list) or len(points) < 2:
        raise SceneError(
            f"path.points: expected a list of at least 2 [x, y] via points [m], got {_kind(points)}", "path.points"
        )
    if len(points) > limits.via_points:
        raise SceneError(
            f"path.points: {len(points)} via points; expected at most {limits.via_points} (the studio's limit)",
            "path.points",
        )
    for k, p in enumerate(points):
        if not (isinstance(p, list) and len(p) == 2 and all(_is_real(v) for v in p)):
            raise SceneError(
                f"path.points[{k}]={_short(p)}: expected [x, y], two finite numbers [m]", f"path.points[{k}]", (k,)
            )
    times = data.get("times")
    name = data.get("name", "studio")
    if not isinstance(name, str) or not name:
        raise SceneError(f"path.name={_short(name)}: expected a non-empty string", "path.name")
    try:
        if times is None:
            duration = data.get("duration", 5.0)
            if not _is_real(duration) or duration <= 0:
                raise SceneError(f"path.duration={_short(duration)}: expected a duration > 0 [s]", "path.duration")
            path = from_points(np.array(points, dtype=float), float(duration), name=name)
        else:
            if not isinstance(times, list) or len(times) != len(points) or not all(_is_real(t) for t in times):
                raise SceneError(
                    f"path.times: expected {len(points)} finite times [s], one per via point, got {_short(times)}",
                    "path.times",
                )
            path = from_points(np.array(points, dtype=float), times=[float(t) for t in times], name=name)
    except SceneError:
        raise
    except PlanarRedundantError as exc:
        raise SceneError(f"path: {exc}", "path") from None
    shape = data.get("shape")
    if shape is not None and not isinstance(shape, dict):
        raise SceneError(
            f"path.shape: expected an object (the editor's handles) or null, got {_kind(shape)}", "path.shape"
        )
    return path, shape


def _obstacles(data: Any, limits: SceneLimits) -> tuple[Obstacle, ...]:
    if isinstance(data, dict) and isinstance(data.get("obstacles"), list):  # an obstacle file's object form
        data = data["obstacles"]
    if not isinstance(data, list):
        raise SceneError(f"obstacles: expected a list of obstacles, got {_kind(data)}", "obstacles")
    if len(data) > limits.obstacles:
        raise SceneError(
            f"obstacles: {len(data)} obstacles; expected at most {limits.obstacles} (the studio's limit)", "obstacles"
        )
    out = []
    for k, entry in enumerate(data):
        vertices = entry.get("vertices") if isinstance(entry, dict) else None
        if isinstance(vertices, list) and len(vertices) > limits.vertices:
            raise SceneError(
                f"obstacles[{k}]: a polygon of {len(vertices)} vertices; expected at most {limits.vertices} (the studio's limit)",
                f"obstacles[{k}]",
                obstacle=k,
            )
        try:
            out.append(obstacle_from_dict(entry))
        except OptionsError as exc:
            raise SceneError(f"obstacles[{k}]: {exc}", f"obstacles[{k}]", obstacle=k) from None
    try:
        return as_obstacles(out)
    except OptionsError as exc:
        raise SceneError(f"obstacles: {exc}", "obstacles") from None


def _options(data: Any, limits: SceneLimits) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise SceneError(f"options: expected an object of pr.plan's keyword arguments, got {_kind(data)}", "options")
    unknown = sorted(set(data) - set(OPTIONS))
    if unknown:
        raise SceneError(
            f"options.{unknown[0]}: unknown option; expected some of {', '.join(OPTIONS)}", f"options.{unknown[0]}"
        )
    out = dict(data)
    for name, cls, default in (
        ("ga_options", GAOptions, DEFAULT_GA_OPTIONS),
        ("ps_options", PatternSearchOptions, DEFAULT_PS_OPTIONS),
    ):
        value = out.get(name)
        if value is None:
            continue
        if not isinstance(value, dict):
            raise SceneError(
                f"options.{name}: expected an object of {cls.__name__} fields, got {_kind(value)}", f"options.{name}"
            )
        known = {f.name for f in fields(cls)}
        bad = sorted(set(value) - known)
        if bad:
            raise SceneError(
                f"options.{name}.{bad[0]}: unknown field; expected some of {', '.join(sorted(known))}",
                f"options.{name}",
            )
        try:
            out[name] = replace(default, **value)
        except (OptionsError, TypeError) as exc:
            raise SceneError(f"options.{name}: {exc}", f"options.{name}") from None
    ga = out.get("ga_options", DEFAULT_GA_OPTIONS)
    size = ga.population_size * ga.max_generations
    if size > limits.evaluations:
        raise SceneError(
            f"options.ga_options: population_size x max_generations = {size}; expected at most {limits.evaluations} "
            "(the studio's limit)",
            "options.ga_options",
        )
    for name in ("weights", "q_init", "velocity", "acceleration", "torque", "jerk"):
        if isinstance(out.get(name), list):
            out[name] = [float(v) if _is_real(v) or isinstance(v, float) else v for v in out[name]]
    return out


def _is_real(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_shipped(robot: PlanarRobot) -> bool:
    from planar_redundant.model.robot import default_urdf_path

    try:
        return (
            robot.source is not None
            and pathlib.Path(robot.source).resolve() == default_urdf_path().resolve()
            and (robot.tip == "tool0" and not np.any(robot.tip_offset))
        )
    except (OSError, TypeError):
        return False
