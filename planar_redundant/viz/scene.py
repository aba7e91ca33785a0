"""What the viewer draws: the robot, the desired and traced paths, the camera.

Layout of the meshcat tree (all in world coordinates, under one root node)::

    /meshcat/planar_redundant            translated by -c (c: centre of the framed area)
        robot/visuals/<geometry>         URDF visuals, through Pinocchio's MeshcatVisualizer
        robot/links/link_<k>             or a cylinder per link when there are none
        robot/joints/joint_<k>           a sphere at each joint origin (k from 1, as the links)
        paths/desired, paths/via/<i>     desired polyline and via points (one colour)
        paths/traced                     tip path of the interpolated motion (another colour)
        obstacles/<k>                    the plan's obstacles (k from 0, as plan.obstacles): circles
                                         as cylinders, polygons as prisms, across the arm's plane

Camera: meshcat's orbit controls always look at the scene origin, so the scene is
translated to put the centre of the framed area there, and the camera sits on the
plane's normal through it. The framed area is everything drawn over the whole
motion (the arm at every frame and both paths) plus a margin.

Colours: the URDF's materials are kept; a visual without one (Pinocchio would draw
it in its default light grey, which a light page swallows) takes the link colour of
its joint from :attr:`SceneStyle.link_colours`, as the cylinder fallback does. The
background is a dark slate, against which both light and saturated arms, the
off-white joint spheres, the magenta desired path and the mint traced path read.
Obstacles are a warm stone grey (unlit, so one flat colour whatever the view):
unsaturated, unlike every link colour and both paths, darker than the joint spheres
and about 6:1 in contrast against the background.

Obstacles are solids through the arm's plane: ``SceneStyle.obstacle_height`` thick,
centred on the plane (at ``robot.offset`` along its normal), so that from the camera
on the normal they show their true outline in plane coordinates.

The motion between via points comes from :func:`sample_motion`, the one place
the viewer asks for the interpolated joints.

Paths are flat ribbons in the tip's plane rather than WebGL lines, which are one
pixel wide whatever their ``linewidth``. The traced ribbon is narrower and lies
half a millimetre towards the camera, so that where both coincide (zero tracking
error) the desired path shows as a border around the traced one.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.interpolate import SampledMotion, sample_plan
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon
from planar_redundant.planning.result import Plan
from planar_redundant.viz._meshcat import meshcat, mg, pinocchio_meshcat_visualizer

__all__ = [
    "CAMERA_FOV",
    "LINK_COLOURS",
    "ROOT",
    "CameraView",
    "RobotDrawing",
    "SceneStyle",
    "apply_camera",
    "arm_length",
    "build_animation",
    "camera_for",
    "css_colour",
    "draw_obstacles",
    "draw_paths",
    "draw_plan",
    "hex_colour",
    "obstacle_mesh",
    "ribbon",
    "sample_motion",
]

#: Link colours of the cylinder fallback and of URDF visuals without a material (those of :func:`planar_redundant.model.urdf.planar_chain_urdf`).
LINK_COLOURS = ((0.85, 0.33, 0.10), (0.00, 0.45, 0.74), (0.47, 0.67, 0.19), (0.49, 0.18, 0.56), (0.93, 0.69, 0.13))

#: The meshcat node everything is drawn under.
ROOT = "/meshcat/planar_redundant"
#: meshcat's default camera: vertical field of view [deg].
CAMERA_FOV = 75.0


def _rgb(value: tuple[float, float, float], name: str) -> tuple[float, float, float]:
    rgb = tuple(float(v) for v in value)
    if len(rgb) != 3 or not all(0.0 <= v <= 1.0 for v in rgb):
        raise OptionsError(name, value, "an (r, g, b) colour with components in [0, 1]")
    return rgb  # type: ignore[return-value]


def hex_colour(rgb: tuple[float, float, float]) -> int:
    """(r, g, b) in [0, 1] -> 0xRRGGBB."""
    r, g, b = (round(255 * v) for v in rgb)
    return (r << 16) + (g << 8) + b


def css_colour(rgb: tuple[float, float, float]) -> str:
    """(r, g, b) in [0, 1] -> ``"#rrggbb"``."""
    return f"#{hex_colour(rgb):06x}"


@dataclass(frozen=True)
class SceneStyle:
    """Colours and sizes of the scene; sizes are fractions of the arm's length (sum of link lengths).

    Attributes:
        desired_colour: Desired path and via points, (r, g, b) in [0, 1] (magenta).
        traced_colour: Traced tip path (mint).
        background: Background colour (dark slate: light, white and saturated arms read against it).
        link_colours: Colours of the fallback cylinders and of URDF visuals without a material, by joint, cycled.
        joint_colour: The spheres marking the joint origins (off-white).
        obstacle_colour: Obstacles (warm stone grey, unlit).
        desired_width: Width of the desired path ribbon [arm lengths].
        traced_width: Width of the traced path ribbon [arm lengths].
        via_radius: Radius of the via point spheres [arm lengths].
        link_radius: Radius of the fallback cylinders [arm lengths].
        joint_radius: Radius of the joint spheres [arm lengths].
        obstacle_height: Thickness of the obstacle solids across the plane [arm lengths].
        margin: Free border around the framed area [fraction of its size].
    """

    desired_colour: tuple[float, float, float] = (0.90, 0.00, 0.90)
    traced_colour: tuple[float, float, float] = (0.25, 0.95, 0.75)
    background: tuple[float, float, float] = (0.16, 0.18, 0.22)
    link_colours: tuple[tuple[float, float, float], ...] = LINK_COLOURS
    joint_colour: tuple[float, float, float] = (0.93, 0.92, 0.86)
    obstacle_colour: tuple[float, float, float] = (0.66, 0.60, 0.56)
    desired_width: float = 0.012
    traced_width: float = 0.005
    via_radius: float = 0.009
    link_radius: float = 0.015
    joint_radius: float = 0.026
    obstacle_height: float = 0.04
    margin: float = 0.08

    def __post_init__(self) -> None:
        for name in ("desired_colour", "traced_colour", "background", "joint_colour", "obstacle_colour"):
            _rgb(getattr(self, name), name)
        if not self.link_colours:
            raise OptionsError("link_colours", self.link_colours, "at least one (r, g, b) colour")
        for colour in self.link_colours:
            _rgb(colour, "link_colours")
        for name in ("desired_width", "traced_width", "via_radius", "link_radius", "joint_radius", "obstacle_height"):
            value = getattr(self, name)
            if not (np.isfinite(value) and 0 < value < 1):
                raise OptionsError(name, value, "a size in (0, 1) arm lengths")
        if not (np.isfinite(self.margin) and 0 <= self.margin <= 1):
            raise OptionsError("margin", self.margin, "a fraction in [0, 1]")


def _frame(origin: np.ndarray, axis_y: np.ndarray, axis_z: np.ndarray) -> np.ndarray:
    """Homogeneous transform with local y along ``axis_y`` and z along ``axis_z`` (orthonormal)."""
    T = np.eye(4)
    T[:3, 0] = np.cross(axis_y, axis_z)
    T[:3, 1] = axis_y
    T[:3, 2] = axis_z
    T[:3, 3] = origin
    return T


class RobotDrawing:
    """The arm in meshcat: its URDF visuals, or a cylinder per link when there are none.

    Pinocchio's :class:`~pinocchio.visualize.MeshcatVisualizer` loads and places the
    URDF's visual geometry (built for the robot's possibly reduced model, and placed
    from :meth:`PlanarRobot.pin_configuration`, so continuous joints are right). When
    the URDF has no visuals, or they cannot be loaded (a missing mesh), each link is
    drawn as a cylinder from one joint origin to the next (the last one to the tip),
    from :meth:`PlanarRobot.joint_positions`, so any planar arm shows up.

    Visuals without a URDF material (and not COLLADA meshes, which carry their own)
    take the link colour of the joint that moves them (see the module docstring).

    Attributes:
        kind: ``"urdf"`` or ``"cylinders"``.
        reason: Why the cylinders are used (empty for ``"urdf"``).
        recoloured: Names of the URDF visuals given a link colour.
    """

    def __init__(self, robot: PlanarRobot, style: SceneStyle) -> None:
        self.robot = robot
        self.style = style
        self.reason = ""
        self.recoloured: list[str] = []
        self.visual_model: pin.GeometryModel | None = None
        self.pin_viz = None
        if robot.urdf_xml is None:
            self.reason = "the robot was not built from a URDF"
        else:
            try:
                model = pin.buildGeomFromUrdfString(
                    robot.model, robot.urdf_xml, pin.VISUAL, package_dirs=robot.package_dirs
                )
            except (ValueError, RuntimeError) as exc:
                self.reason = f"its visual geometry cannot be loaded ({exc})"
                warnings.warn(
                    f"{robot.name}: {self.reason}; drawing each link as a cylinder", UserWarning, stacklevel=3
                )
            else:
                if model.ngeoms == 0:
                    self.reason = "the URDF has no <visual> elements"
                else:
                    self.visual_model = model
                    self.recoloured = _colour_plain_visuals(model, style.link_colours)
        self.kind = "urdf" if self.visual_model is not None else "cylinders"
        self._radius = style.link_radius * arm_length(robot)
        if self.visual_model is not None:
            # Own kinematics data: poses() works before load() and never races the live display.
            self._data = robot.model.createData()
            self._visual_data = self.visual_model.createData()
            # Pinocchio's node names: <root node>/visuals/<geometry name> (checked in load()).
            self._names = [f"robot/visuals/{obj.name}" for obj in self.visual_model.geometryObjects]

    # -- loading -------------------------------------------------------------------------
    def load(self, root: meshcat.Visualizer) -> None:
        """Create the robot's nodes under the meshcat node ``root``."""
        if self.visual_model is not None:
            viz = pinocchio_meshcat_visualizer()(self.robot.model, None, self.visual_model)
            viz.initViewer(viewer=root)
            viz.loadViewerModel(rootNodeName="robot")
            self._names = [
                viz.getViewerNodeName(obj, pin.GeometryType.VISUAL) for obj in self.visual_model.geometryObjects
            ]
            self.pin_viz = viz
        else:
            colours = self.style.link_colours
            for k in range(self.robot.n_joints):
                material = mg.MeshPhongMaterial(color=hex_colour(colours[k % len(colours)]))
                # A unit-height cylinder along local y, stretched to the link's length by the node's scale.
                root[self._link_node(k)].set_object(mg.Cylinder(1.0, self._radius), material)
        sphere = mg.Sphere(self.style.joint_radius * arm_length(self.robot))
        material = mg.MeshPhongMaterial(color=hex_colour(self.style.joint_colour))
        for k in range(self.robot.n_joints):
            root[self._joint_node(k)].set_object(sphere, material)

    @staticmethod
    def _link_node(k: int) -> str:
        return f"robot/links/link_{k + 1}"

    @staticmethod
    def _joint_node(k: int) -> str:
        return f"robot/joints/joint_{k + 1}"

    # -- poses ---------------------------------------------------------------------------
    def poses(self, q: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Node name (relative to the root), rigid transform (4, 4) and scale (3,) of every link node at ``q``.

        The links are the URDF visuals or the cylinders; :meth:`node_poses` adds the joint spheres.
        """
        q = np.asarray(q, dtype=float)
        if self.visual_model is not None:
            pin.forwardKinematics(self.robot.model, self._data, self.robot.pin_configuration(q))
            pin.updateGeometryPlacements(self.robot.model, self._data, self.visual_model, self._visual_data)
            return [
                (name, self._visual_data.oMg[k].homogeneous.copy(), np.asarray(obj.meshScale, dtype=float).copy())
                for k, (name, obj) in enumerate(zip(self._names, self.visual_model.geometryObjects, strict=True))
            ]
        points = self.robot.to_world(self.robot.joint_positions(q))
        normal = self.robot.normal
        out = []
        for k in range(self.robot.n_joints):
            a, b = points[k], points[k + 1]
            length = float(np.linalg.norm(b - a))
            # Links of zero length (coincident joint origins) are shrunk out of sight.
            direction = (b - a) / length if length > 1e-12 else self.robot.e1
            out.append(
                (self._link_node(k), _frame(0.5 * (a + b), direction, normal), np.array([1.0, max(length, 1e-9), 1.0]))
            )
        return out

    def joint_poses(self, q: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Like :meth:`poses`, for the spheres at the joint origins."""
        points = self.robot.to_world(self.robot.joint_positions(np.asarray(q, dtype=float)))
        out = []
        for k in range(self.robot.n_joints):
            T = np.eye(4)
            T[:3, 3] = points[k]
            out.append((self._joint_node(k), T, np.ones(3)))
        return out

    def node_poses(self, q: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Every robot node at ``q``: :meth:`poses` (links), then :meth:`joint_poses`."""
        return self.poses(q) + self.joint_poses(q)

    def display(self, root: meshcat.Visualizer, q: np.ndarray) -> None:
        """Place the robot at ``q`` (n_joints,) [rad or m]."""
        if self.pin_viz is not None:
            self.pin_viz.display(self.robot.pin_configuration(q))
            for name, T, _ in self.joint_poses(q):
                root[name].set_transform(T)
            return
        for name, T, scale in self.node_poses(q):
            root[name].set_transform(T @ np.diag([*scale, 1.0]))

    @property
    def animates_scale(self) -> bool:
        """Fallback cylinders change length with prismatic joints: their scale is animated too."""
        return self.visual_model is None


def _colour_plain_visuals(model: pin.GeometryModel, colours: tuple[tuple[float, float, float], ...]) -> list[str]:
    """Give each visual without a material the colour of its joint (joint k -> ``colours[(k - 1) % len]``); their names.

    Pinocchio marks a visual whose URDF names a material with ``overrideMaterial``;
    the others get its default light grey (0.9, 0.9, 0.9). COLLADA meshes bring their
    own materials and are left alone, and so are visuals fixed to the base (joint 0).
    """
    names = []
    for obj in model.geometryObjects:
        if obj.overrideMaterial or obj.meshPath.lower().endswith(".dae") or obj.parentJoint == 0:
            continue
        obj.meshColor = np.array([*colours[(obj.parentJoint - 1) % len(colours)], 1.0])
        names.append(obj.name)
    return names


def arm_length(robot: PlanarRobot) -> float:
    """Sum of the link lengths at q = 0 [m] (1 m when degenerate): the unit of :class:`SceneStyle` sizes."""
    total = float(robot.link_lengths().sum())
    return total if total > 1e-9 else 1.0


def ribbon(points: np.ndarray, normal: np.ndarray, width: float) -> mg.TriangularMeshGeometry:
    """A flat strip of ``width`` [m] along the polyline ``points`` (m, 3), in the plane of normal ``normal``.

    Each vertex is offset by ``+-width/2`` across the bisector of its two segments,
    lengthened by ``1 / cos(turn / 2)`` (a miter, at most 2x) so that the strip
    keeps its width through corners.
    """
    P = np.asarray(points, dtype=float)
    # Drop repeated points (a closed circle repeats its first via point).
    keep = np.concatenate([[True], np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-12])
    P = P[keep]
    if P.shape[0] < 2:
        P = np.vstack([P, P + 1e-6 * np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])])
    seg = np.diff(P, axis=0)
    seg /= np.linalg.norm(seg, axis=1, keepdims=True)
    # Vertex i joins the segment before it and the one after it (the ends repeat their only one).
    before = np.vstack([seg[:1], seg])
    after = np.vstack([seg, seg[-1:]])
    bisector = before + after
    length = np.linalg.norm(bisector, axis=1, keepdims=True)
    bisector = np.where(length > 1e-9, bisector / np.maximum(length, 1e-12), after)
    # Miter: offset (w/2) / cos(turn/2) across the bisector, cos(turn/2) = bisector . after.
    # Beyond a 120 degree turn (a cusp, where the tip reverses) the miter would collapse the
    # strip to a point, so those vertices are offset across the next segment instead.
    cos_half = np.einsum("ij,ij->i", bisector, after)
    sharp = cos_half < 0.5
    bisector[sharp] = after[sharp]
    cos_half[sharp] = 1.0
    side = np.cross(normal, bisector) * (0.5 * width / cos_half)[:, None]
    vertices = np.empty((2 * len(P), 3))
    vertices[0::2] = P + side
    vertices[1::2] = P - side
    i = 2 * np.arange(len(P) - 1)
    faces = np.concatenate([np.stack([i, i + 1, i + 2], axis=1), np.stack([i + 1, i + 3, i + 2], axis=1)])
    return mg.TriangularMeshGeometry(vertices, faces)


def draw_paths(
    root: meshcat.Visualizer, robot: PlanarRobot, targets: np.ndarray, traced: np.ndarray, style: SceneStyle
) -> None:
    """Desired polyline, via point spheres and traced polyline, all in plane coordinates (n, 2) [m]."""
    unit = arm_length(robot)
    normal = robot.normal
    desired_material = mg.MeshBasicMaterial(color=hex_colour(style.desired_colour))
    traced_material = mg.MeshBasicMaterial(color=hex_colour(style.traced_colour))
    root["paths"].delete()
    root["paths/desired"].set_object(
        mg.Mesh(ribbon(robot.to_world(targets), normal, style.desired_width * unit), desired_material)
    )
    lifted = robot.to_world(traced) + 0.0005 * normal
    root["paths/traced"].set_object(mg.Mesh(ribbon(lifted, normal, style.traced_width * unit), traced_material))
    sphere = mg.Sphere(style.via_radius * unit)
    for i, point in enumerate(robot.to_world(targets)):
        node = root[f"paths/via/{i}"]
        node.set_object(sphere, desired_material)
        T = np.eye(4)
        T[:3, 3] = point
        node.set_transform(T)


def obstacle_mesh(robot: PlanarRobot, polygon: Polygon, height: float) -> mg.TriangularMeshGeometry:
    """A polygon as a prism ``height`` [m] thick, centred on the arm's plane, in world coordinates.

    The caps are the triangles of the polygon's convex parts (a fan over each part, all
    counter-clockwise), the sides two triangles per edge of its outline; the caps face
    out along +-normal and the sides outward (counter-clockwise outline seen from the
    side of ``e1 x e2``).
    """
    n = robot.normal
    flip = float(np.dot(np.cross(robot.e1, robot.e2), n)) < 0  # plane coordinates left-handed about the normal
    up, down = 0.5 * height * n, -0.5 * height * n
    triangles = []
    for part in polygon.parts:
        world = robot.to_world(part)
        for k in range(1, len(part) - 1):
            a, b, c = world[0], world[k], world[k + 1]
            triangles.append((a + up, b + up, c + up))
            triangles.append((a + down, c + down, b + down))
    outline = robot.to_world(polygon.vertices)
    for a, b in zip(outline, np.roll(outline, -1, axis=0), strict=True):
        triangles.append((a + down, b + down, b + up))
        triangles.append((a + down, b + up, a + up))
    vertices = np.array(triangles, dtype=float)  # (m, 3, 3)
    if flip:
        vertices = vertices[:, ::-1]
    faces = np.arange(3 * len(vertices)).reshape(-1, 3)
    return mg.TriangularMeshGeometry(vertices.reshape(-1, 3), faces)


def draw_obstacles(
    root: meshcat.Visualizer, robot: PlanarRobot, obstacles: Sequence[Obstacle], style: SceneStyle
) -> list[str]:
    """Draw ``obstacles`` (plane coordinates [m]) as solids across the arm's plane; their node names under ``root``.

    Circles are cylinders (meshcat's axis is the local y, turned onto the plane's normal),
    polygons prisms (:func:`obstacle_mesh`); both ``style.obstacle_height`` arm lengths thick,
    centred on the plane. The previous obstacles are removed first.
    """
    height = style.obstacle_height * arm_length(robot)
    material = mg.MeshBasicMaterial(color=hex_colour(style.obstacle_colour))
    root["obstacles"].delete()
    names = []
    for k, obstacle in enumerate(obstacles):
        name = f"obstacles/{k}"
        node = root[name]
        if isinstance(obstacle, Circle):
            # A zero radius (a point obstacle) is drawn as a thin post, so that it shows.
            radius = max(obstacle.radius, 0.25 * style.via_radius * arm_length(robot))
            node.set_object(mg.Cylinder(height, radius), material)
            node.set_transform(_frame(robot.to_world(obstacle.center), robot.normal, robot.e1))
        else:
            node.set_object(obstacle_mesh(robot, obstacle, height), material)
        names.append(name)
    return names


def _obstacle_points(robot: PlanarRobot, obstacles: Sequence[Obstacle]) -> np.ndarray:
    """(m, 2) corners of the obstacles' bounding boxes [m], clipped to the square around the arm's reach:
    the camera frames the obstacles near the arm, not a whole room of them."""
    if not obstacles:
        return np.zeros((0, 2))
    corners = []
    for o in obstacles:
        lo, hi = o.bounds()
        corners += [lo, hi, (lo[0], hi[1]), (hi[0], lo[1])]
    outer = robot.reach()[1]
    radius = outer if np.isfinite(outer) else arm_length(robot)
    return np.clip(np.array(corners, dtype=float), robot.base - radius, robot.base + radius)


@dataclass(frozen=True)
class CameraView:
    """Where the scene root goes and where the camera sits.

    Attributes:
        centre: World point shown at the centre of the view, (3,) [m].
        eye: Camera position relative to ``centre`` in meshcat's world axes, (3,) [m].
        half_extent: Half width and half height of the framed area in the plane [m].
    """

    centre: np.ndarray
    eye: np.ndarray
    half_extent: tuple[float, float]


def camera_for(
    robot: PlanarRobot, plane_points: np.ndarray, style: SceneStyle, min_aspect: float = 4 / 3
) -> CameraView:
    """Frame ``plane_points`` (..., 2) [m] for a window at least ``min_aspect`` wide, looking along -normal.

    With vertical field of view ``f``, a half height ``h`` fills the view at the
    distance ``d = h / tan(f/2)``; a half width ``w`` needs ``d = w / (aspect tan(f/2))``.
    """
    pts = np.asarray(plane_points, dtype=float).reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = style.margin * float(np.max(hi - lo)) + 2 * style.link_radius * arm_length(robot)
    lo, hi = lo - pad, hi + pad
    half_w, half_h = 0.5 * (hi - lo)
    tan_half = np.tan(np.deg2rad(CAMERA_FOV) / 2)
    distance = max(half_h, half_w / min_aspect) / tan_half
    # The orbit controls keep world z up on screen; looking straight down z is their pole,
    # where "up" is undefined. A tilt of 1e-3 rad towards -e2 (sign chosen by the side of
    # the normal) makes e2 point up on screen without visibly tilting the view.
    sign = 1.0 if robot.normal[2] >= 0 else -1.0
    eye = distance * (robot.normal - 1e-3 * sign * robot.e2)
    return CameraView(centre=robot.to_world(0.5 * (lo + hi)), eye=eye, half_extent=(float(half_w), float(half_h)))


def apply_camera(vis: meshcat.Visualizer, view: CameraView, style: SceneStyle) -> None:
    """Move the root so ``view.centre`` is at the origin, place the camera, set the background."""
    T = np.eye(4)
    T[:3, 3] = -view.centre
    vis[ROOT].set_transform(T)
    # The camera node's frame is three.js's y-up world: meshcat (x, y, z) is three.js (x, z, -y).
    x, y, z = view.eye
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(x), float(z), float(-y)])
    vis["/Background"].set_property("top_color", list(style.background))
    vis["/Background"].set_property("bottom_color", list(style.background))
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)


def sample_motion(robot: PlanarRobot, plan: Plan, fps: float) -> SampledMotion:
    """The plan's motion at ``fps`` frames per second: frame times (m,) [s], joints (m, n_joints), traced tip (m, 2) [m].

    The one call of the viewer into the interpolation between via points (the live
    view, real-time playback, animations and the exported page all go through here).
    """
    return sample_plan(robot, plan, fps)


def draw_plan(
    vis: meshcat.Visualizer, robot: PlanarRobot, plan: Plan, motion: SampledMotion, style: SceneStyle
) -> None:
    """Draw the plan's desired path, via points, traced tip path and obstacles, and frame the whole motion (camera, background)."""
    draw_paths(vis[ROOT], robot, plan.targets, motion.tip, style)
    draw_obstacles(vis[ROOT], robot, plan.obstacles, style)
    swept = np.concatenate(
        [
            plan.targets,
            motion.tip,
            robot.joint_positions(motion.q).reshape(-1, 2),
            _obstacle_points(robot, plan.obstacles),
        ]
    )
    apply_camera(vis, camera_for(robot, swept, style), style)


def build_animation(
    drawing: RobotDrawing, root: meshcat.Visualizer, motion: SampledMotion
) -> meshcat.animation.Animation:
    """A ``meshcat.animation.Animation`` of the robot's nodes over ``motion`` (frame k at (t_k - t_0) * fps)."""
    animation = meshcat.animation.Animation(default_framerate=motion.fps)
    for t, q in zip(motion.times, motion.q, strict=True):
        with animation.at_frame(root, float((t - motion.times[0]) * motion.fps)) as frame:
            for name, T, scale in drawing.node_poses(q):
                frame[name].set_transform(T)  # meshcat's animation keeps a matrix's position and rotation only
                # The cylinders' length, and a URDF mesh's <mesh scale> (Pinocchio's display multiplies the
                # placement by it): a scale track, or the animated node loses it.
                if drawing.animates_scale or np.any(scale != 1.0):
                    frame[name].set_property("scale", "vector3", [float(s) for s in scale])
    return animation
