"""One self-contained HTML file that plays a plan by itself, in any browser, offline.

The scene is built on a private meshcat server, the motion is attached as a meshcat
animation (``meshcat.animation.Animation`` and ``set_animation(play=True, ...)``),
and the server's static export (``static_html()``) inlines meshcat's JavaScript and
every scene command into one page. The server is ended before returning, also on
errors; the file is written atomically.
"""

from __future__ import annotations

import os
from pathlib import Path as FsPath

from planar_redundant.plan import Plan
from planar_redundant.robot import PlanarRobot
from planar_redundant.viz.scene import SceneStyle
from planar_redundant.viz.viewer import Viewer

__all__ = ["export_html"]


def export_html(
    robot: PlanarRobot,
    plan: Plan,
    filename: str | os.PathLike[str],
    *,
    loop: bool = True,
    fps: float = 30.0,
    style: SceneStyle | None = None,
) -> FsPath:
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
        ViewerError: The meshcat server could not be started or did not answer.
        OptionsError: The plan is not for this robot, or a bad ``fps``.
    """
    with Viewer(robot, style=style, fps=fps, quiet=True) as viewer:
        return viewer.export_html(filename, plan, loop=loop)
