"""What the page draws of a plan: the arm in the plane, the profiles, the meshcat scene.

Everything here is derived from a :class:`~planar_redundant.planning.result.Plan` through the
public API (``Plan.sample``, ``PlanarRobot.joint_positions``, the obstacle ``Scene``'s
distances and the viewer's own drawing code in :mod:`planar_redundant.viz.scene`), so
what the page shows is what ``plan.json`` describes.

* :func:`plane_view`: frames at ``fps`` along the motion: times (m,) [s], joint origins and tip
  (m, n_joints + 1, 2) [m], joint speeds |qd| (m, n_joints) [rad/s or m/s], and the least
  clearance over every checked pair (m,) [m] when the plan has obstacles or a clearance.
* :func:`robot_scene`: the meshcat commands that load the arm (once per page).
* :func:`meshcat_view`: the meshcat commands of one plan (desired and traced paths, obstacles,
  camera) and the transforms of every robot node at each frame, for the page's time slider.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles.scene import Scene as CollisionScene
from planar_redundant.planning.result import Plan

__all__ = ["meshcat_view", "plane_view", "robot_description", "robot_scene"]

#: Decimals kept in the page's drawing data (0.01 mm, 1e-6 rad): the JSON stays small.
_DECIMALS = 6


def _rounded(a: np.ndarray) -> list[Any]:
    return np.round(np.asarray(a, dtype=float), _DECIMALS).tolist()


def robot_description(robot: PlanarRobot) -> dict[str, Any]:
    """``GET /api/robot``: joints with types and limits, reach, plane, base and the arm at q = 0.

    Lengths [m], angles [rad]; infinite limits are ``null``.
    """
    inner, outer = robot.reach()
    limit = _velocity_limits(robot)
    return {
        "name": robot.name,
        "source": robot.source,
        "tip": robot.tip,
        "tip_offset": robot.tip_offset.tolist(),
        "joints": [
            {
                "name": name,
                "type": kind,
                "lower": _finite_or_none(lo),
                "upper": _finite_or_none(hi),
                "velocity": _finite_or_none(v),
            }
            for name, kind, lo, hi, v in zip(
                robot.joint_names, robot.joint_types, robot.lower, robot.upper, limit, strict=True
            )
        ],
        "reach": {"inner": inner, "outer": _finite_or_none(outer), "base": robot.base.tolist()},
        "plane": {
            "e1": robot.e1.tolist(),
            "e2": robot.e2.tolist(),
            "normal": robot.normal.tolist(),
            "offset": float(robot.offset),
        },
        "neutral": robot.neutral().tolist(),
        "link_lengths": robot.link_lengths().tolist(),
    }


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _velocity_limits(robot: PlanarRobot) -> np.ndarray:
    from planar_redundant.planning.request import urdf_velocity_limits

    return np.asarray(urdf_velocity_limits(robot), dtype=float)


def plane_view(robot: PlanarRobot, plan: Plan, fps: float = 50.0) -> dict[str, Any]:
    """The plan's motion in the plane at ``fps`` frames per second (see the module docstring)."""
    duration = plan.duration
    count = max(2, int(np.ceil(duration * fps)) + 1)
    t = np.linspace(0.0, duration, count)
    q, qd, _ = plan.sample(t)
    view: dict[str, Any] = {
        "t": _rounded(t),
        "arm": _rounded(robot.joint_positions(q)),
        "speed": _rounded(np.abs(qd)),
        "arrivals": _rounded(plan.times),
    }
    if plan.clearance is not None or plan.obstacles:
        scene = CollisionScene(robot, plan.obstacles, plan.clearance or 0.0, plan.link_radius)
        distance = scene.min_distance(q) if scene.n_pairs else np.full(t.shape, np.inf)
        view["clearance"] = [v if np.isfinite(v) else None for v in _rounded(distance)]
    limits = plan.limits.get("retime_velocity", plan.limits.get("velocity"))
    if limits is not None:
        view["velocity_limits"] = [
            _finite_or_none(v) for v in np.broadcast_to(np.asarray(limits, dtype=float), (robot.n_joints,))
        ]
    return view


def _packed(commands: list[bytes]) -> list[str]:
    return [base64.b64encode(c).decode("ascii") for c in commands]


def robot_scene(robot: PlanarRobot, style: Any = None) -> dict[str, Any]:
    """The meshcat commands (base64 msgpack) that load the arm and the names of its animated nodes."""
    from planar_redundant.viz._meshcat import meshcat
    from planar_redundant.viz.scene import ROOT, RobotDrawing, SceneStyle, css_colour
    from planar_redundant.viz.static import SceneRecorder

    style = style if style is not None else SceneStyle()
    drawing = RobotDrawing(robot, style)
    recorder = SceneRecorder()
    vis = meshcat.Visualizer(window=recorder)
    drawing.load(vis[ROOT])
    drawing.display(vis[ROOT], robot.neutral())
    names = [name for name, _, _ in drawing.node_poses(robot.neutral())]
    return {
        "root": ROOT,
        "commands": _packed(recorder.commands()),
        "nodes": names,
        "kind": drawing.kind,
        "background": css_colour(style.background),
    }


class MeshcatView:
    """The viewer's drawing of one robot, kept between plans (building it loads the URDF's visuals)."""

    def __init__(self, robot: PlanarRobot, style: Any = None) -> None:
        from planar_redundant.viz.scene import RobotDrawing, SceneStyle

        self.robot = robot
        self.style = style if style is not None else SceneStyle()
        self.drawing = RobotDrawing(robot, self.style)

    def view(self, plan: Plan, fps: float = 20.0) -> dict[str, Any]:
        """Commands of the plan's paths, obstacles and camera; per frame, every robot node's 4x4 transform.

        A transform is 16 numbers in column-major order (three.js's ``Matrix4.fromArray``),
        scale included, as :meth:`RobotDrawing.display` would set it.
        """
        from planar_redundant.viz._meshcat import meshcat
        from planar_redundant.viz.scene import draw_plan, sample_motion
        from planar_redundant.viz.static import SceneRecorder

        motion = sample_motion(self.robot, plan, fps)
        recorder = SceneRecorder()
        vis = meshcat.Visualizer(window=recorder)
        draw_plan(vis, self.robot, plan, motion, self.style)
        frames = []
        for q in motion.q:
            frame = []
            for _, T, scale in self.drawing.node_poses(q):
                # As Pinocchio's MeshcatVisualizer places a visual: the mesh scale on the transform's columns.
                M = T @ np.diag([*scale, 1.0])
                frame.append(np.round(M.T.ravel(), _DECIMALS).tolist())
            frames.append(frame)
        return {"commands": _packed(recorder.commands()), "t": _rounded(motion.times), "frames": frames}


def meshcat_view(robot: PlanarRobot, plan: Plan, fps: float = 20.0) -> dict[str, Any]:
    """:meth:`MeshcatView.view` for a one-off plan."""
    return MeshcatView(robot).view(plan, fps)
