"""One self-contained HTML file that plays a plan by itself, in any browser, offline.

The scene is drawn into a :class:`~planar_redundant.viz.static.SceneRecorder`
(a meshcat window kept in memory, no server), the motion is attached as a meshcat
animation (``meshcat.animation.Animation`` and ``set_animation(play=True, ...)``),
and the page inlines meshcat's JavaScript and every scene command, exactly as
meshcat's server-side static export (``Visualizer.static_html()``) would. No process
is started and no port is opened; the file is written atomically.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from planar_redundant._io import atomic_write_text
from planar_redundant._validate import real
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.planning.result import Plan
from planar_redundant.viz._meshcat import meshcat
from planar_redundant.viz.scene import (
    ROOT,
    RobotDrawing,
    SceneStyle,
    build_animation,
    css_colour,
    draw_plan,
    sample_motion,
)
from planar_redundant.viz.static import SceneRecorder

__all__ = ["export_html", "static_html"]


def static_html(
    robot: PlanarRobot, plan: Plan, *, loop: bool = True, fps: float = 30.0, style: SceneStyle | None = None
) -> str:
    """The HTML page of :func:`export_html`, as a string.

    Raises:
        OptionsError: The plan is not for this robot, or a bad ``fps``.
    """
    fps = real("fps", fps, low=0.0, low_open=True, finite=True, expected="a frame rate > 0 [1/s]")
    style = style if style is not None else SceneStyle()
    motion = sample_motion(robot, plan, float(fps))  # checks that the plan is for this robot
    drawing = RobotDrawing(robot, style)
    recorder = SceneRecorder(
        title=f"{robot.name}: {plan.path.name}, {plan.method}", background=css_colour(style.background)
    )
    vis = meshcat.Visualizer(window=recorder)
    root = vis[ROOT]
    drawing.load(root)
    draw_plan(vis, robot, plan, motion, style)
    drawing.display(root, plan.q[0])
    vis.set_animation(build_animation(drawing, root, motion), play=True, repetitions=math.inf if loop else 1)
    return vis.static_html()


def export_html(
    robot: PlanarRobot,
    plan: Plan,
    filename: str | os.PathLike[str],
    *,
    loop: bool = True,
    fps: float = 30.0,
    style: SceneStyle | None = None,
) -> Path:
    """Write ``plan`` on ``robot`` as an HTML page that animates it when opened.

    Args:
        robot: The arm the plan was made for.
        plan: The plan to play (over ``plan.times``).
        filename: Where to write; parent directories are created.
        loop: Repeat forever; otherwise play once and hold the last pose.
        fps: Frame rate of the animation [1/s].
        style: Colours and sizes of the scene.

    Returns:
        The path written.

    Raises:
        OptionsError: The plan is not for this robot, or a bad ``fps``.
    """
    return atomic_write_text(filename, static_html(robot, plan, loop=loop, fps=fps, style=style))
