"""The studio: plan in the browser, with the arm's plane as the editor, replanning as you drag.

``planar-redundant studio`` serves a page (:mod:`~planar_redundant.studio.app`, assets in
``static/``) where the path and the obstacles are dragged in the plane and every edit is
planned again by a worker process (:mod:`~planar_redundant.studio.worker`) through
``pr.plan``; the page draws the motion in the plane and in meshcat's viewer
(:mod:`~planar_redundant.studio.view`). A scene (path, obstacles, options) is one JSON
document (:mod:`~planar_redundant.studio.scene`), which ``planar-redundant plan --scene FILE``
also plans. This part imports the planner, the obstacles and the viewer; nothing imports it.
"""

from __future__ import annotations

from planar_redundant.studio.scene import FORMAT, Scene, SceneError, SceneLimits, read_scene, write_scene

__all__ = ["FORMAT", "Scene", "SceneError", "SceneLimits", "read_scene", "write_scene"]
