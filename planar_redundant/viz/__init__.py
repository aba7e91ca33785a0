"""Meshcat playback of plans: a live :class:`Viewer` and a self-contained HTML export.

Typical use::

    import planar_redundant as pr
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(), "gps", seed=0)
    with pr.viz.Viewer(robot) as viewer:      # starts a meshcat server, prints its URL
        viewer.show(plan)                     # robot, desired path and via points, traced path
        viewer.play(plan)                     # real time over plan.times
    pr.viz.export_html(robot, plan, "line.html")   # plays by itself in any browser; no server

Only the live :class:`Viewer` starts a meshcat server (a process and two ports);
:func:`export_html` builds the same page in this process.

Modules: :mod:`~planar_redundant.viz.server` (the meshcat server process),
:mod:`~planar_redundant.viz.scene` (what is drawn, the camera, the sampled motion),
:mod:`~planar_redundant.viz.viewer` (:class:`Viewer`, :class:`Playback`),
:mod:`~planar_redundant.viz.static` (meshcat's static page without a server),
:mod:`~planar_redundant.viz.export` (:func:`export_html`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from planar_redundant.viz.export import export_html
    from planar_redundant.viz.scene import LINK_COLOURS, SceneStyle
    from planar_redundant.viz.server import MeshcatServer, ViewerError, live_servers
    from planar_redundant.viz.viewer import Playback, Viewer

#: Public names -> their module, imported on first use (PEP 562), so that importing a light
#: sub-module (``planar_redundant.viz.background``) does not import meshcat.
_NAMES = {
    "export_html": "export",
    "LINK_COLOURS": "scene",
    "SceneStyle": "scene",
    "MeshcatServer": "server",
    "ViewerError": "server",
    "live_servers": "server",
    "Playback": "viewer",
    "Viewer": "viewer",
}

__all__ = [
    "LINK_COLOURS",
    "MeshcatServer",
    "Playback",
    "SceneStyle",
    "Viewer",
    "ViewerError",
    "export_html",
    "live_servers",
]


#: Sub-modules reachable as attributes (``pr.viz.export.static_html``) whether or not they were imported yet.
_MODULES = ("background", "export", "plots", "scene", "server", "static", "viewer")


def __getattr__(name: str) -> Any:
    if name in _MODULES:
        return importlib.import_module(f"planar_redundant.viz.{name}")  # sets the attribute on this package
    if name not in _NAMES:
        raise AttributeError(f"module 'planar_redundant.viz' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"planar_redundant.viz.{_NAMES[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES) | set(_MODULES))
