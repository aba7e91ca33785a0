"""The paper's figures with matplotlib: configurations, joint angles, tracking errors.

For every path (plans grouped by ``plan.path.name``) and every plan on it:

- ``<path>_<method>_configuration`` (Figs. 2a, 3a, 4a, 5a, 6a): the arm drawn at the
  via points over the desired path, coloured by time, with the tips it reached;
- ``<path>_<method>_joint_angles`` (Figs. 2b, 3b, ...): each joint against time, the
  motion the arm executes (:func:`joint_motion`, i.e. :meth:`Plan.sample`) with the via
  points marked; revolute joints in [deg], prismatic ones in [m] on a second axis;
- with ``motion=True``, ``<path>_<method>_motion``: velocities and accelerations against
  their limits and the tip's deviation from the path (:func:`motion_figure`), and for a
  plan made among obstacles the clearance along the motion;

and per path one ``<path>_tracking_error`` (Figs. 3c, 4c, 5c, 6c): the error at each
via point on a log axis, one line per plan (analytic, GA, GA+GPS, pinv, ...). Errors
below ``error_floor`` (1e-17 m by default; the paper's GA+GPS reaches exactly 0 at
some points) are drawn at the floor, and the axes say so. Via points are numbered
from 0, as in the planner's messages ("via point #3") and ``plan.json``.

A plan made among obstacles (``plan.obstacles``) has them drawn in its configuration
figure as filled patches (:func:`draw_obstacles`), with the clearance kept around each
as a dashed outline.

Titles carry the paper's figure numbers ("(Fig. 4a)") only for the paper's set-up:
the paper's line or circle (:func:`planar_redundant.studies.paper.line_path`,
:func:`~planar_redundant.studies.paper.circle_path`: same via points and times, whatever
the path's name) on an arm of the paper's dimensions (three revolute joints, links
0.4 / 0.3 / 0.3 m, base at the plane origin). Any other path or arm gets plain titles.

The figures are :class:`matplotlib.figure.Figure` objects on the Agg canvas, made
without pyplot: nothing is shown, no global figure list grows.

Speed (``PaperFigures.save``): a figure's constrained layout is solved once, on the
first format written, and reused for the others; the log axis labels its decades
with Unicode superscripts ("10⁻¹⁵") instead of mathtext (whose grammar is built on
first use, about 35 ms, and which typesets each label again for every renderer).
See ``benchmarks/bench_viz.py``.
"""

from __future__ import annotations

import io
import os
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps, colors
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.ticker import LogFormatterSciNotation, MaxNLocator

from planar_redundant._io import atomic_write_bytes
from planar_redundant._validate import integer, real
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.interpolate import check_plan_robot
from planar_redundant.planning.result import Plan
from planar_redundant.studies import paper

__all__ = [
    "ERROR_FLOOR",
    "METHOD_LABELS",
    "PaperFigures",
    "configuration_figure",
    "draw_obstacles",
    "is_paper_setup",
    "joint_angles_figure",
    "joint_motion",
    "motion_figure",
    "paper_figures",
    "tracking_error_figure",
]

#: Errors below this [m] are drawn at it on the log axis (an exact 0 has no logarithm).
ERROR_FLOOR = 1e-17
#: Legend names of the planning methods, in the order the error figures list them.
METHOD_LABELS = {
    "analytic": "analytic",
    "ga": "GA",
    "gps": "GA+GPS",
    "pinv": "pinv (DLS)",
    "gps+smooth": "GA+GPS+smooth",
}
_METHOD_COLOURS = {
    "analytic": "black",
    "ga": "tab:orange",
    "gps": "tab:blue",
    "pinv": "tab:green",
    "gps+smooth": "tab:purple",
}
_LINESTYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "^", "d")
#: The paper's figure numbers of (paper path, method).
_PAPER_NUMBERS = {
    ("line", "analytic"): 2,
    ("line", "ga"): 3,
    ("line", "gps"): 4,
    ("circle", "ga"): 5,
    ("circle", "gps"): 6,
}
#: The paper's arm: link lengths [m] of its three revolute joints.
PAPER_LINK_LENGTHS = (0.4, 0.3, 0.3)


@dataclass
class PaperFigures:
    """Figures by name, and which of them are the paper's.

    Attributes:
        figures: Name -> figure, e.g. ``"line_gps_configuration"``.
        paper: The paper's figure ids -> names, e.g. ``"4a" -> "line_gps_configuration"``
            (only for the paper's line and circle on the paper's arm, see :func:`is_paper_setup`).
    """

    figures: dict[str, Figure] = field(default_factory=dict)
    paper: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Figure:
        return self.figures[self.paper.get(name, name)]

    def __iter__(self) -> Iterator[str]:
        return iter(self.figures)

    def __len__(self) -> int:
        return len(self.figures)

    def save(
        self, directory: str | os.PathLike[str], formats: Iterable[str] = ("png", "svg"), dpi: float = 150
    ) -> list[Path]:
        """Write every figure as ``<directory>/<name>.<format>``, each file atomically.

        Returns:
            The paths written.
        """
        formats = tuple(formats)
        bad = [f for f in formats if f not in ("png", "svg", "pdf")]
        if bad or not formats:
            raise OptionsError("formats", formats, "some of 'png', 'svg', 'pdf'")
        out = []
        for name, fig in self.figures.items():
            for fmt, data in zip(formats, render_formats(fig, formats, dpi), strict=True):
                out.append(atomic_write_bytes(Path(directory) / f"{name}.{fmt}", data))
        return out


def render_formats(fig: Figure, formats: Iterable[str], dpi: float = 150) -> list[bytes]:
    """``fig`` saved in each format, its layout solved once.

    ``savefig`` on a figure with a layout engine first draws it once without
    rendering, to solve the layout, then draws it again to render; every format
    repeats both. Here the first format is saved as usual and the others with the
    layout engine switched off, on the positions the first one left (the layout is
    in figure fractions and text sizes in points: the same for every format and dpi).
    The engine is restored afterwards, so later edits are laid out again.
    """
    out = []
    engine = fig.get_layout_engine()
    try:
        for k, fmt in enumerate(formats):
            if k == 1 and engine is not None:
                fig.set_layout_engine("none")
            buffer = io.BytesIO()
            fig.savefig(buffer, format=fmt, dpi=dpi)
            out.append(buffer.getvalue())
    finally:
        if engine is not None and fig.get_layout_engine() is not engine:
            fig.set_layout_engine(engine)
    return out


_SUPERSCRIPTS = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")
_MATHTEXT_POWER = re.compile(r"^\$\\mathdefault\{(?:([0-9.]+)\\times)?10\^\{(-?\d+)\}\}\$$")


class _SuperscriptLogFormatter(LogFormatterSciNotation):
    """matplotlib's log tick labels (which ticks, which values), written ``10⁻¹⁵`` / ``2×10⁻¹⁶`` in plain Unicode.

    The default formatter writes mathtext (``$\\mathdefault{10^{-15}}$``), which
    is typeset by a pyparsing grammar built on first use and parsed again for each
    renderer; DejaVu Sans has the superscript digits, so plain text draws the same
    labels without it.
    """

    def __call__(self, x: float, pos: int | None = None) -> str:
        label = super().__call__(x, pos)
        match = _MATHTEXT_POWER.match(label)
        if match is None:
            return label
        mantissa, exponent = match.groups()
        power = "10" + exponent.translate(_SUPERSCRIPTS)
        return f"{mantissa}\u00d7{power}" if mantissa else power


def _new_figure(size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _axis_name(e: np.ndarray, fallback: str) -> str:
    """``"x"``, ``"y"`` or ``"z"`` when the plane axis is a world axis, else ``fallback``."""
    k = int(np.argmax(np.abs(e)))
    return "xyz"[k] if abs(e[k]) > 1 - 1e-9 else fallback


def method_label(plan: Plan) -> str:
    """Legend name of a plan: its method, and its formulation when it has one."""
    label = METHOD_LABELS.get(plan.method, plan.method)
    return f"{label} ({plan.formulation})" if plan.formulation else label


def _snapshot_indices(n: int, snapshots: int | None) -> np.ndarray:
    if snapshots is None:
        snapshots = n if n <= 25 else 20
    count = integer("snapshots", snapshots, 1, expected="a number of configurations >= 1")
    return np.unique(np.round(np.linspace(0, n - 1, min(count, n))).astype(int))


def configuration_figure(
    robot: PlanarRobot, plan: Plan, *, snapshots: int | None = None, title: str | None = None
) -> Figure:
    """The arm at the via points over the desired path (the paper's Figs. 2a-6a).

    Lines (``gid``): one ``"arm"`` per drawn configuration (joint origins to the tip),
    ``"desired"`` (the desired polyline) and ``"reached"`` (tips reached, markers only).

    Args:
        robot: The arm of the plan.
        plan: The plan.
        snapshots: How many configurations to draw, evenly spread (all via points up to 25 by default).
        title: Axes title.
    """
    check_plan_robot(robot, plan)
    fig = _new_figure((6.0, 5.2))
    ax = fig.add_subplot()
    ax.set_label("configuration")
    idx = _snapshot_indices(plan.path.n, snapshots)
    # Time colours from the first 90 % of viridis: its last tenth is too pale on white.
    cmap = colors.ListedColormap(colormaps["viridis"](np.linspace(0.0, 0.9, 256)))
    t = plan.times
    span = max(float(t[-1] - t[0]), 1e-12)
    points = robot.joint_positions(plan.q[idx])  # (k, n_joints + 1, 2)
    for k, pts in zip(idx, points, strict=True):
        ax.plot(pts[:, 0], pts[:, 1], "-o", color=cmap((t[k] - t[0]) / span), lw=1.6, ms=3.0, alpha=0.85, gid="arm")
    ax.plot(
        plan.targets[:, 0],
        plan.targets[:, 1],
        "--",
        color="tab:red",
        lw=1.2,
        marker="o",
        ms=3.5,
        mfc="none",
        label="desired path",
        gid="desired",
    )
    ax.plot(plan.positions[:, 0], plan.positions[:, 1], "x", color="black", ms=5, label="reached tip", gid="reached")
    ax.scatter([robot.base[0]], [robot.base[1]], marker="s", s=40, color="dimgray", zorder=3, label="base")
    if plan.obstacles:
        draw_obstacles(ax, plan.obstacles, (plan.clearance or 0.0) + (plan.link_radius or 0.0))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{_axis_name(robot.e1, 'e1')} [m]")
    ax.set_ylabel(f"{_axis_name(robot.e2, 'e2')} [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.colorbar(
        ScalarMappable(norm=colors.Normalize(t[0], t[0] + span), cmap=cmap), ax=ax, label="time [s]", shrink=0.8
    )
    ax.set_title(title or f"{plan.path.name}: robot configurations, {method_label(plan)}")
    return fig


#: Obstacle fill and edge, and the clearance outline (a grey that the arm's viridis colours and the red path stand out from).
OBSTACLE_FACE, OBSTACLE_EDGE, CLEARANCE_EDGE = "0.72", "0.35", "0.45"


def draw_obstacles(ax: Any, obstacles: Iterable[Any], clearance: float = 0.0) -> None:
    """Draw obstacles (plane coordinates [m]) on ``ax`` as filled patches, below the arm, and the clearance outline.

    Patches have ``gid`` ``"obstacle:<name>"``; with ``clearance`` > 0 [m], a dashed
    outline (``gid`` ``"clearance:<name>"``) marks the points at that distance from the
    obstacle, which the links' axes do not cross: a circle of radius ``r + clearance``, or
    for a polygon its offset curve (the level ``clearance`` of the signed distance).
    ``configuration_figure`` passes the plan's clearance plus its link radius.
    """
    clearance = real("clearance", clearance, low=0.0, finite=True, expected="a distance >= 0 [m]")
    for k, obstacle in enumerate(obstacles):
        name = obstacle.name or f"obstacle #{k}"
        first = k == 0
        if obstacle.kind == "circle":
            patch = CirclePatch(obstacle.center, obstacle.radius)
        else:
            patch = PolygonPatch(obstacle.vertices, closed=True)
        patch.set(
            facecolor=OBSTACLE_FACE, edgecolor=OBSTACLE_EDGE, lw=1.0, zorder=1, gid=f"obstacle:{name}",
            label="obstacle" if first else None,
        )  # fmt: skip
        ax.add_patch(patch)
        if clearance <= 0:
            continue
        outlines = (
            [CirclePatch(obstacle.center, obstacle.radius + clearance)]
            if obstacle.kind == "circle"
            else [PolygonPatch(ring, closed=True) for ring in _offset_outline(obstacle, clearance)]
        )
        for j, outline in enumerate(outlines):
            outline.set(
                fill=False, edgecolor=CLEARANCE_EDGE, ls="--", lw=0.9, zorder=1, gid=f"clearance:{name}",
                label=f"clearance {clearance:g} m" if first and j == 0 else None,
            )  # fmt: skip
            ax.add_patch(outline)


def _offset_outline(polygon: Any, distance: float, cells: int = 240) -> list[np.ndarray]:
    """The curve at ``distance`` [m] outside a polygon: closed (m, 2) rings [m].

    The level ``distance`` of the polygon's signed distance (negative inside), traced by
    contourpy on a grid of ``cells`` per side over the polygon's box grown by twice the
    distance: straight where it runs along an edge, round around the convex corners, to
    within a grid cell.
    """
    import contourpy

    from planar_redundant.obstacles.distance import point_segment

    lo, hi = polygon.bounds()
    lo, hi = lo - 2 * distance, hi + 2 * distance
    x = np.linspace(lo[0], hi[0], cells + 1)
    y = np.linspace(lo[1], hi[1], cells + 1)
    X, Y = np.meshgrid(x, y)
    P = np.stack([X.ravel(), Y.ravel()], axis=1)
    V = polygon.vertices
    d = point_segment(P[:, None, :], V[None], np.roll(V, -1, axis=0)[None]).min(axis=1)
    d = np.where(_inside(V, P), -d, d).reshape(X.shape)
    lines = contourpy.contour_generator(x, y, d).lines(distance)
    # Closed rings only (contourpy repeats their first point): the level lies inside the grid.
    return [np.asarray(line) for line in lines if len(line) >= 4 and np.array_equal(line[0], line[-1])]


def _inside(V: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(m,) whether the points P (m, 2) are inside the simple polygon V (k, 2): even-odd rule, a ray along +x."""
    a, b = V[None], np.roll(V, -1, axis=0)[None]
    p = P[:, None]
    straddles = (a[..., 1] > p[..., 1]) != (b[..., 1] > p[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = a[..., 0] + (p[..., 1] - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    return (np.count_nonzero(straddles & (p[..., 0] < x_cross), axis=1) % 2) == 1


def joint_angles_figure(robot: PlanarRobot, plan: Plan, *, samples: int = 200, title: str | None = None) -> Figure:
    """Joints against time (the paper's Figs. 2b-6b): the spline through the via points (marked).

    One line per joint (``gid="joint:<name>"``); revolute joints in [deg] on the left
    axis, prismatic joints in [m] on a right axis (on the left when all are prismatic).
    """
    check_plan_robot(robot, plan)
    fig = _new_figure((6.4, 4.2))
    ax = fig.add_subplot()
    ax.set_label("joint_angles")
    t = plan.times
    dense = np.union1d(np.linspace(t[0], t[-1], max(int(samples), 2)), t)
    marks = np.searchsorted(dense, t)
    q = joint_motion(robot, plan, dense)
    prismatic = np.array([kind == "prismatic" for kind in robot.joint_types])
    # Revolute joints on ``ax`` in [deg]; prismatic ones on a twin axis in [m] (on ``ax`` when all are).
    linear_ax = None
    if prismatic.any():
        linear_ax = ax if prismatic.all() else ax.twinx()
        if linear_ax is not ax:
            linear_ax.set_label("joint_positions")
        linear_ax.set_ylabel("joint position [m]")
    if not prismatic.all():
        ax.set_ylabel("joint angle [deg]")
    colours = colormaps["tab10"]
    handles = []
    for j, name in enumerate(robot.joint_names):
        target = linear_ax if prismatic[j] and linear_ax is not None else ax
        values = q[:, j] if prismatic[j] else np.rad2deg(q[:, j])
        (line,) = target.plot(
            dense,
            values,
            "-",
            color=colours(j % 10),
            marker="o",
            ms=3.5,
            markevery=list(marks),
            label=name,
            gid=f"joint:{name}",
        )
        handles.append(line)
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="best", fontsize="small", ncols=2 if len(handles) > 4 else 1)
    ax.set_title(title or f"{plan.path.name}: joints, {method_label(plan)}")
    return fig


def tracking_error_figure(
    plans: Iterable[Plan], *, error_floor: float = ERROR_FLOOR, title: str | None = None
) -> Figure:
    """Tracking error per via point on a log axis, one line per plan (the paper's Figs. 3c-6c).

    Errors below ``error_floor`` [m] are drawn at it, and a note on the axes says so.
    Lines have ``gid="error:<label>"``.
    """
    plans = list(plans)
    error_floor = real(
        "error_floor",
        error_floor,
        low=0.0,
        low_open=True,
        finite=True,
        expected="a positive error [m] for the log axis",
    )
    fig = _new_figure((6.4, 4.2))
    ax = fig.add_subplot()
    ax.set_label("tracking_error")
    clipped = 0
    seen: dict[str, int] = {}
    for plan in plans:
        errors = plan.errors
        clipped += int(np.sum(errors < error_floor))
        label = method_label(plan)
        # One colour per method; its second, third... plan (other formulations) changes line and marker.
        k = seen[plan.method] = seen.get(plan.method, -1) + 1
        # Via point #i at x = i: numbered from 0, as in the planner's messages and plan.json.
        ax.plot(
            np.arange(plan.path.n),
            np.maximum(errors, error_floor),
            linestyle=_LINESTYLES[k % 4],
            marker=_MARKERS[k % 4],
            ms=3.5,
            color=_METHOD_COLOURS.get(plan.method),
            label=label,
            gid=f"error:{label}",
        )
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(_SuperscriptLogFormatter())
    ax.yaxis.set_minor_formatter(_SuperscriptLogFormatter(labelOnlyBase=False))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("via point # [index from 0]")
    ax.set_ylabel("tracking error [m]")
    ax.grid(True, which="both", alpha=0.3)
    if plans:
        ax.legend(loc="best", fontsize="small")
    if clipped:
        note = f"{clipped} error(s) below {error_floor:.0e} m drawn at {error_floor:.0e} m"
        ax.text(0.01, 0.01, note, transform=ax.transAxes, fontsize="x-small", va="bottom", gid="floor_note")
    name = plans[0].path.name if plans else ""
    ax.set_title(title or f"{name}: tracking error per via point")
    return fig


def _collect(plans: Any) -> list[Plan]:
    if isinstance(plans, Plan):
        return [plans]
    if hasattr(plans, "plans") and isinstance(plans.plans, Mapping):  # a paper.ReproductionTable
        plans = plans.plans
    items = list(plans.values()) if isinstance(plans, Mapping) else list(plans)
    bad = [type(p).__name__ for p in items if not isinstance(p, Plan)]
    if bad or not items:
        given = f"{len(items)} items" + (f" ({', '.join(sorted(set(bad)))} not Plan)" if bad else "")
        raise OptionsError("plans", given, "one or more Plan objects (a Plan, a list or a dict of them)")
    return items


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").lower() or "plan"


def paper_figures(
    plans: Plan | Mapping[Any, Plan] | Iterable[Plan],
    robot: PlanarRobot | None = None,
    *,
    snapshots: int | None = None,
    error_floor: float = ERROR_FLOOR,
    motion: bool = False,
) -> PaperFigures:
    """Every figure of the paper that ``plans`` allow, for any arm and any number of paths.

    Args:
        plans: Plans (a Plan, a list or dict of them, or a ``paper.ReproductionTable``),
            for one or several paths (grouped by ``plan.path.name``).
        robot: The arm of every plan; the paper's arm by default.
        snapshots: Configurations per configuration figure (see :func:`configuration_figure`).
        error_floor: Floor of the log error axis [m].
        motion: Also ``<path>_<method>_motion`` per plan (:func:`motion_figure`: velocities,
            accelerations, deviation against time).

    Returns:
        The :class:`PaperFigures`; ``.save(dir)`` writes PNG and SVG.

    Raises:
        OptionsError: No plans, something that is not a Plan, or plans for other joints than ``robot``'s.
    """
    items = _collect(plans)
    robot = PlanarRobot.default() if robot is None else robot
    for plan in items:
        check_plan_robot(robot, plan)
    order = {m: i for i, m in enumerate(METHOD_LABELS)}
    by_path: dict[str, list[Plan]] = {}
    for plan in items:
        by_path.setdefault(plan.path.name, []).append(plan)
    out = PaperFigures()
    for path_name, group in by_path.items():
        group.sort(key=lambda p: order.get(p.method, len(order)))
        methods = [p.method for p in group]
        path_slug = _slug(path_name)
        error_name = f"{path_slug}_tracking_error"
        for plan in group:
            label = method_label(plan)
            stem = f"{path_slug}_{_slug(plan.method)}"
            if methods.count(plan.method) > 1 and plan.formulation:
                stem += f"_{_slug(plan.formulation)}"
            stem = _unique(stem, out.figures)
            number = _PAPER_NUMBERS.get((is_paper_setup(robot, plan), plan.method))
            suffix = f" (Fig. {number}a)" if number else ""
            out.figures[f"{stem}_configuration"] = configuration_figure(
                robot, plan, snapshots=snapshots, title=f"{path_name}: robot configurations, {label}{suffix}"
            )
            out.figures[f"{stem}_joint_angles"] = joint_angles_figure(
                robot, plan, title=f"{path_name}: joints, {label}" + (f" (Fig. {number}b)" if number else "")
            )
            if motion:
                out.figures[f"{stem}_motion"] = motion_figure(robot, plan)
            if number and f"{number}a" not in out.paper:
                out.paper[f"{number}a"] = f"{stem}_configuration"
                out.paper[f"{number}b"] = f"{stem}_joint_angles"
                if plan.method != "analytic":
                    out.paper[f"{number}c"] = error_name
        out.figures[error_name] = tracking_error_figure(group, error_floor=error_floor)
    return out


def joint_motion(robot: PlanarRobot, plan: Plan, times: np.ndarray) -> np.ndarray:
    """The plan's joints at ``times`` (m,) [s] between its via points, (m, n_joints) [rad or m].

    The one call of the figures into the motion: :meth:`Plan.sample`, the motion the arm executes.
    """
    check_plan_robot(robot, plan)
    return plan.sample(np.clip(np.asarray(times, dtype=float), 0.0, plan.duration))[0]


def colours_for(j: int) -> Any:
    """The colour of joint ``j`` in the motion figures (matplotlib's tab10)."""
    return colormaps["tab10"](j % 10)


def motion_figure(
    robot: PlanarRobot, plan: Plan, *, rate: float = 1000.0, title: str | None = None, torque: bool | None = None
) -> Figure:
    """Joint velocities and accelerations against their limits, and the tip's deviation from the path, against time.

    Three panels sampled from :meth:`Plan.sample` at ``rate`` [1/s]: joint velocities
    [rad/s or m/s] with the velocity limits dashed (the retiming limits if the plan was
    retimed, else the URDF's when finite), joint accelerations [rad/s^2 or m/s^2] with the
    retiming limits, and the distance of the tip from the desired segment or arc [mm]
    (the deviation bound dotted when the planner kept one). With ``torque`` (None: when the
    plan was retimed under torque limits) a panel after the accelerations shows the joint
    torques [N m or N] (``pin.rnea`` of the motion, :func:`planar_redundant.model.dynamics.motion_torques`)
    with the torque limits dashed. Lines have ``gid`` ``velocity:<joint>``,
    ``acceleration:<joint>``, ``torque:<joint>``, ``deviation``.
    """
    from planar_redundant.motion.deviation import deviation_profile

    check_plan_robot(robot, plan)
    t = np.append(np.arange(0.0, plan.duration, 1.0 / rate), plan.duration)
    _, qd, qdd = plan.sample(t)
    _, dev, _ = deviation_profile(robot, plan.trajectory, plan.path, t)
    among = bool(plan.obstacles) or plan.clearance is not None
    show_torque = ("retime_torque" in plan.limits) if torque is None else bool(torque)
    tlim = np.asarray(plan.limits.get("retime_torque", [np.inf] * robot.n_joints), dtype=float)
    tau = None
    if show_torque:
        from planar_redundant.model.dynamics import motion_torques

        tau = motion_torques(robot, plan.trajectory, t)
    panels = 3 + int(among) + int(show_torque)
    fig = _new_figure((6.4, {3: 7.2, 4: 9.4, 5: 11.6}[panels]))
    axes = list(fig.subplots(panels, 1, sharex=True))
    if show_torque:
        tax = axes.pop(2)
        for j, name in enumerate(robot.joint_names):
            colour = colours_for(j)
            tax.plot(t, tau[:, j], color=colour, label=name, gid=f"torque:{name}")
            if j < tlim.size and np.isfinite(tlim[j]):
                for sign in (1.0, -1.0):
                    tax.axhline(sign * tlim[j], color=colour, ls="--", lw=0.8, gid=f"torque_limit:{name}")
        tax.set_ylabel("joint torque\n[N m or N]")
        tax.grid(True, alpha=0.3)
        tax.vlines(plan.times, 0, 1, transform=tax.get_xaxis_transform(), color="0.85", lw=0.5, zorder=0)
    colours = colormaps["tab10"]
    vlim = np.asarray(
        plan.limits.get("retime_velocity", plan.limits.get("velocity", [np.inf] * robot.n_joints)), dtype=float
    )
    alim = np.asarray(plan.limits.get("retime_acceleration", [np.inf] * robot.n_joints), dtype=float)
    for j, name in enumerate(robot.joint_names):
        colour = colours(j % 10)
        axes[0].plot(t, qd[:, j], color=colour, label=name, gid=f"velocity:{name}")
        axes[1].plot(t, qdd[:, j], color=colour, label=name, gid=f"acceleration:{name}")
        for ax, limit in ((axes[0], vlim), (axes[1], alim)):
            if j < limit.size and np.isfinite(limit[j]):
                for sign in (1.0, -1.0):
                    ax.axhline(sign * limit[j], color=colour, ls="--", lw=0.8, gid=f"limit:{name}")
    axes[0].set_ylabel("joint velocity\n[rad/s or m/s]")
    axes[1].set_ylabel("joint acceleration\n[rad/s² or m/s²]")
    axes[2].plot(t, dev * 1e3, color="black", gid="deviation")
    bound = next((s.info.get("bound") for s in plan.stages if s.method == "deviation"), None)
    if bound is not None:
        axes[2].axhline(bound * 1e3, color="tab:red", ls=":", label=f"bound {bound * 1e3:g} mm")
        axes[2].legend(loc="best", fontsize="small")
    axes[2].set_ylabel("tip deviation\nfrom the path [mm]")
    if among:
        _clearance_panel(axes[3], robot, plan, t)
    if show_torque:
        axes.insert(2, tax)
    axes[-1].set_xlabel("time [s]")
    for ax in axes if not show_torque else [a for a in axes if a is not tax]:
        ax.grid(True, alpha=0.3)
        # The via points' arrival times, as one collection (60 separate lines cost 0.1 s to draw).
        ax.vlines(plan.times, 0, 1, transform=ax.get_xaxis_transform(), color="0.85", lw=0.5, zorder=0)
    axes[0].legend(loc="best", fontsize="small", ncols=2 if robot.n_joints > 4 else 1)
    axes[0].set_title(title or f"{plan.path.name}: motion, {method_label(plan)} ({plan.duration:.3g} s)")
    return fig


def _clearance_panel(ax: Any, robot: PlanarRobot, plan: Plan, t: np.ndarray) -> None:
    """The least distance [mm] over every checked pair (links to obstacles, non-adjacent links) against time.

    The scene is rebuilt from the plan (its obstacles, clearance and link radius) and measured
    on ``t`` with :func:`planar_redundant.planning.contract.clearance_profile`; the clearance asked for is dashed.
    """
    from planar_redundant.obstacles import Scene
    from planar_redundant.planning.contract import clearance_profile

    clearance = plan.clearance or 0.0
    scene = Scene(robot, plan.obstacles, clearance, plan.link_radius)
    if scene.n_pairs:
        _, d, _ = clearance_profile(scene, plan.trajectory, t)
        ax.plot(t, d.min(axis=1) * 1e3, color="black", gid="clearance")
    ax.axhline(
        clearance * 1e3, color="tab:red", ls="--", lw=0.9, label=f"clearance {clearance:g} m", gid="clearance_limit"
    )
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.legend(loc="best", fontsize="small")
    ax.set_ylabel("least distance to obstacles\nand other links [mm]")


def is_paper_setup(robot: PlanarRobot, plan: Plan) -> str:
    """``"line"`` or ``"circle"`` when ``plan`` follows that path of the paper on an arm of the paper's dimensions, else ``""``.

    The path must have the paper's via points and times (to 1e-9 m and s: a plan read
    back from JSON counts); its name does not matter. The arm must have three revolute
    joints with links of :data:`PAPER_LINK_LENGTHS` [m] and its base at the plane origin.
    """
    if robot.n_joints != len(PAPER_LINK_LENGTHS) or any(kind != "revolute" for kind in robot.joint_types):
        return ""
    if not (
        np.allclose(robot.link_lengths(), PAPER_LINK_LENGTHS, rtol=0.0, atol=1e-9)
        and np.allclose(robot.base, 0.0, rtol=0.0, atol=1e-9)
    ):
        return ""
    # The user's via points: those the planner inserted for a deviation bound do not count.
    user = np.ones(plan.path.n, dtype=bool) if plan.inserted is None else ~np.asarray(plan.inserted, dtype=bool)
    points, times = plan.path.points[user], plan.path.times[user]
    for name, reference in (("line", paper.line_path()), ("circle", paper.circle_path())):
        if (
            points.shape == reference.points.shape
            and np.allclose(points, reference.points, rtol=0.0, atol=1e-9)
            and np.allclose(times, reference.times, rtol=0.0, atol=1e-9)
        ):
            return name
    return ""


def _unique(stem: str, taken: Mapping[str, Any]) -> str:
    if f"{stem}_configuration" not in taken:
        return stem
    k = 2
    while f"{stem}_{k}_configuration" in taken:
        k += 1
    return f"{stem}_{k}"
