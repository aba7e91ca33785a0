"""The arm's own geometry for collision checks: one capsule (segment + radius) per link part.

Every point of a planar chain moves with one link ``k`` (0 is the base, ``k``
is moved by joints 1..k) by the planar rigid motion ``p -> E_k p + t_k`` (as
complex numbers, ``E_k = exp(i Phi_k)``) with, joint by joint::

    E_k = E_{k-1} exp(i s_k q_k)
    t_k = t_{k-1} + (E_{k-1} - E_k) c_k      revolute joint, centre c_k
    t_k = t_{k-1} + E_{k-1} q_k d_k          prismatic joint, direction d_k

(the same product of exponentials as the tip formula of :mod:`planar_redundant.model.plane`).
A capsule is given by its two endpoints at ``q = 0`` in plane coordinates, each
carried by a link, and its radius. Two sources:

* the URDF's ``<collision>`` elements, read through Pinocchio's GeometryModel
  (:func:`urdf_link_capsules`): each one becomes the capsule that encloses its
  projection on the plane (conservative, see below);
* otherwise (or when ``link_radius`` is given), one capsule per link around the
  segment between consecutive joint origins (the last one ends at the tracked
  point). The segment of a prismatic joint stretches with it: its start is carried
  by the previous link, its end by the slider.

Self-collision counts between capsules of links that are not adjacent (their
link indices differ by 2 or more): adjacent links meet at their joint.

The projection of URDF collision elements:

* **Projection** (the arm's own links, :func:`urdf_link_capsules`). A link moves
  in its plane, so a 3D link part ``K`` collides with an obstacle of the plane
  only through its orthogonal projection ``P(K)`` on the plane. Each shape is
  written as a *core* (a few local points) Minkowski-summed with a ball of radius
  ``r``: a cylinder, capsule or cone is its axis segment plus its radius (the
  end discs and the base disc lie in that ball around their centres), a sphere
  its centre plus its radius, a box or a mesh its vertices plus 0. As the
  projection of a ball of radius ``r`` is a disc of radius ``r``,
  ``P(K)`` lies within ``r`` of ``P(core)``, and the capsule returned is the one
  that encloses ``P(core)`` (a segment along its principal axis, see
  :func:`_enclosing_capsule`) with ``r`` added. A cylinder lying along its link
  is therefore exactly the capsule of its radius around its axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles.distance import point_segment
from planar_redundant.obstacles.shapes3d import _core, _geometry_model, _support

__all__ = ["ArmGeometry", "Capsule", "arm_geometry", "link_frames"]


@dataclass(frozen=True)
class Capsule:
    """Points within ``radius`` [m] of the segment ``a``-``b``.

    Attributes:
        name: For reports, e.g. ``link_2`` (the link's name in the model).
        link: The link it belongs to (0 base, k after joint k), for adjacency.
        a_link, b_link: The links that carry ``a`` and ``b``.
        a, b: (2,) endpoints at ``q = 0`` in plane coordinates [m].
        radius: [m], >= 0.
    """

    name: str
    link: int
    a_link: int
    b_link: int
    a: tuple[float, float]
    b: tuple[float, float]
    radius: float

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "link": self.link,
            "a": list(self.a),
            "b": list(self.b),
            "radius": self.radius,
            "links": [self.a_link, self.b_link],
        }


def link_frames(robot: PlanarRobot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(E, t)``: complex (..., n_joints + 1) rotations and translations of links 0..n at ``q`` (..., n_joints)."""
    theta = q * robot.axis_signs
    E = np.exp(1j * np.cumsum(theta, axis=-1))
    E_prev = np.concatenate([np.ones((*q.shape[:-1], 1), dtype=complex), E[..., :-1]], axis=-1)
    contrib = np.where(robot._revolute, (E_prev - E) * robot._c, E_prev * q * robot._d)
    t = np.cumsum(contrib, axis=-1)
    one = np.ones((*q.shape[:-1], 1), dtype=complex)
    return np.concatenate([one, E], axis=-1), np.concatenate([np.zeros_like(one), t], axis=-1)


@dataclass(frozen=True)
class ArmGeometry:
    """The arm's capsules and the pairs of them that may not touch.

    Attributes:
        capsules: The capsules, in link order.
        source: ``"links"`` (capsules around the joint-to-joint segments) or ``"urdf collision"``.
        self_pairs: (k, 2) indices of capsule pairs checked for self-collision.
    """

    capsules: tuple[Capsule, ...]
    source: str
    self_pairs: np.ndarray

    def __post_init__(self) -> None:
        cap = self.capsules
        object.__setattr__(self, "_a0", np.array([c.a[0] + 1j * c.a[1] for c in cap], dtype=complex))
        object.__setattr__(self, "_b0", np.array([c.b[0] + 1j * c.b[1] for c in cap], dtype=complex))
        object.__setattr__(self, "_a_link", np.array([c.a_link for c in cap], dtype=int))
        object.__setattr__(self, "_b_link", np.array([c.b_link for c in cap], dtype=int))
        object.__setattr__(self, "radii", np.array([c.radius for c in cap], dtype=float))

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.capsules]

    def segments(self, robot: PlanarRobot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(a, b)``: (..., m, 2) capsule endpoints [m] at configurations ``q`` (..., n_joints)."""
        E, t = link_frames(robot, q)
        a = E[..., self._a_link] * self._a0 + t[..., self._a_link]
        b = E[..., self._b_link] * self._b0 + t[..., self._b_link]
        return np.stack([a.real, a.imag], axis=-1), np.stack([b.real, b.imag], axis=-1)

    def describe(self) -> list[str]:
        """One line per capsule, for ``planar-redundant info``."""
        return [
            f"{c.name}: capsule radius {c.radius:g} m from {np.round(c.a, 4).tolist()} to {np.round(c.b, 4).tolist()} m at q = 0"
            for c in self.capsules
        ]


def _self_pairs(capsules: tuple[Capsule, ...]) -> np.ndarray:
    links = np.array([c.link for c in capsules], dtype=int)
    i, j = np.triu_indices(len(capsules), k=1)
    keep = np.abs(links[i] - links[j]) >= 2
    return np.stack([i[keep], j[keep]], axis=1) if keep.any() else np.zeros((0, 2), dtype=int)


def link_capsules(robot: PlanarRobot, radius: float = 0.0) -> ArmGeometry:
    """One capsule per link around the segment between consecutive joint origins (the last to the tracked point)."""
    radius = check.real("link_radius", radius, low=0, finite=True, expected="a finite radius >= 0 [m]")
    points = robot.joint_positions(np.zeros(robot.n_joints))
    names = link_names(robot)
    capsules = tuple(
        Capsule(
            names[k],
            k,
            k - 1,
            k,
            (float(points[k - 1, 0]), float(points[k - 1, 1])),
            (float(points[k, 0]), float(points[k, 1])),
            float(radius),
        )
        for k in range(1, robot.n_joints + 1)
    )
    return ArmGeometry(capsules, "links", _self_pairs(capsules))


def link_names(robot: PlanarRobot) -> list[str]:
    """Names of links 0..n: the base's parent frame, then each joint's child link in the model."""
    model = robot.model
    names = ["base"]
    for jname in robot.joint_names:
        jid = model.getJointId(jname)
        child = next((f.name for f in model.frames if f.parentJoint == jid and f.type == pin.FrameType.BODY), jname)
        names.append(child)
    return names


def arm_geometry(robot: PlanarRobot, link_radius: float | None = None) -> ArmGeometry:
    """The arm's collision capsules: the URDF's ``<collision>`` elements when it has them and ``link_radius`` is None,
    else :func:`link_capsules` with ``link_radius`` (0 when None)."""
    if link_radius is None:

        capsules = urdf_link_capsules(robot)
        if capsules:
            return ArmGeometry(tuple(capsules), "urdf collision", _self_pairs(tuple(capsules)))
        link_radius = 0.0
    return link_capsules(robot, link_radius)


# -- the projection of the URDF's collision elements ----------------------------------------------
def _enclosing_capsule(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """A capsule ``(a, b, R)`` containing every (m, 2) point [m]: a segment ``a``-``b`` and radius ``R``.

    Along the points' principal axis ``d`` (its normal ``e``) a point has
    coordinates ``(s, t)``. The segment lies on the line ``t = t0`` (the middle of
    the points' t-range, half-width ``w``); for a radius ``R >= w`` a point is
    covered by the segment ``[s_a, s_b]`` when ``|s - clip(s, s_a, s_b)| <= g`` with
    ``g = sqrt(R^2 - (t - t0)^2)``, hence ``s_a = min(s + g)``, ``s_b = max(s - g)``
    (a point with ``|t - t0| = w`` has ``g = 0`` at ``R = w``, so then ``s_a <= s_b``;
    when ``s_a > s_b`` any single point of ``[s_b, s_a]`` covers them all). Among a
    few radii from ``w`` to the bounding circle's the capsule of least area is kept:
    for points on a line (a cylinder's axis) that is the segment itself, ``R = 0``.
    """
    c = pts.mean(axis=0)
    x = pts - c
    if np.ptp(x, axis=0).max() <= 0.0:
        return c.copy(), c.copy(), 0.0
    _, _, vt = np.linalg.svd(x, full_matrices=False)
    d = vt[0]
    e = np.array([-d[1], d[0]])
    s, t = x @ d, x @ e
    t0 = 0.5 * (t.max() + t.min())
    dt = np.abs(t - t0)
    w = float(dt.max())
    s0 = 0.5 * (s.max() + s.min())
    r_circle = float(np.hypot(s - s0, dt).max())
    best = (np.inf, 0.0, 0.0, 0.0)  # (area, s_a, s_b, R)
    for R in np.unique(np.linspace(w, max(w, r_circle), 9)):
        g = np.sqrt(np.maximum(R * R - dt * dt, 0.0))
        sa, sb = float((s + g).min()), float((s - g).max())
        if sa > sb:
            sa = sb = 0.5 * (sa + sb)
        area = 2.0 * R * (sb - sa) + np.pi * R * R
        if area < best[0] - 1e-15:
            best = (area, sa, sb, float(R))
    _, sa, sb, R = best
    a = c + sa * d + t0 * e
    b = c + sb * d + t0 * e
    # Rounding: make sure every point is covered (a few ulps at most).
    R = max(R, float(point_segment(pts, a, b).max()))
    return a, b, R


def _arm_collision_objects(robot: PlanarRobot) -> list[tuple[pin.GeometryObject, pin.SE3]]:
    """The arm's collision geometry objects and their world placements at ``q = 0`` ([] without any)."""
    xml = robot.urdf_xml
    if xml is None or "<collision" not in xml:
        return []
    source = robot.source if robot.source and not robot.source.startswith("<") else None
    if source is not None:
        try:
            with open(source, encoding="utf-8") as fh:
                if fh.read() != xml:
                    source = None
        except OSError:
            source = None
    model = robot.model
    gmodel = _geometry_model(model, xml, source, robot.package_dirs)
    data, gdata = model.createData(), gmodel.createData()
    pin.updateGeometryPlacements(model, data, gmodel, gdata, robot.pin_configuration(np.zeros(robot.n_joints)))
    return [(obj, pin.SE3(M)) for obj, M in zip(gmodel.geometryObjects, gdata.oMg, strict=True)]


def arm_half_thickness(robot: PlanarRobot) -> float:
    """How far [m] the arm's URDF collision geometry reaches off its plane, on either side (0 without any).

    The largest ``|x . normal - offset|`` over the collision shapes (from their support
    functions): the same at every configuration, as the joints move the links within
    planes parallel to the arm's. Pass it as ``half_thickness`` to :func:`from_geometry`
    / :func:`from_urdf` so that obstacles count wherever the links' solid reaches
    (plus the clearance asked for, see the module's docstring): 0.02 m for the
    shipped arm (cylinders of radius 0.02 m centred on the plane).
    """
    extent = 0.0
    for obj, M in _arm_collision_objects(robot):
        m = np.array(M.rotation).T @ robot.normal
        centre = float(robot.normal @ np.array(M.translation)) - robot.offset
        try:
            up, down = float(_support(obj.geometry, m)), float(_support(obj.geometry, -m))
        except OptionsError as exc:
            raise OptionsError(f"collision geometry {obj.name!r}", type(obj.geometry).__name__, exc.expected) from None
        extent = max(extent, centre + up, down - centre)
    return extent


def urdf_link_capsules(robot: PlanarRobot) -> list[Capsule]:
    """The arm's URDF ``<collision>`` elements as capsules in its plane, each enclosing the element's projection.

    Read through Pinocchio's GeometryModel of :attr:`PlanarRobot.model` (the chain to
    the tip; links of other branches are locked there at their neutral position and
    keep their geometry), placed at ``q = 0``. Each element is carried by the link of
    its parent joint (0 for the base, ``k`` after joint ``k``). Its capsule encloses
    the orthogonal projection of the 3D shape on the plane (see the module's
    docstring): a cylinder, capsule or cone gives the capsule of its radius around
    its projected axis (exact for a cylinder along its link), a sphere a disc, a box
    or mesh the capsule enclosing its projected vertices. Named after the link, or
    after the geometry (``<link>_<i>``) when a link has several.

    Returns:
        One :class:`~planar_redundant.obstacles.Capsule` per element, endpoints at
        ``q = 0`` in plane coordinates [m]; [] when the robot has no URDF or its URDF
        no ``<collision>`` element.

    Raises:
        URDFError: Pinocchio cannot load the collision geometry (e.g. a missing mesh).
        OptionsError: An element of a shape that cannot be projected (a half-space, a plane, an octree...).
    """
    placed = _arm_collision_objects(robot)
    if not placed:
        return []
    model = robot.model
    link_of_joint = {0: 0, **{model.getJointId(name): k + 1 for k, name in enumerate(robot.joint_names)}}
    frames = [model.frames[obj.parentFrame].name for obj, _ in placed]
    names = link_names(robot)
    capsules = []
    for (obj, M), frame in zip(placed, frames, strict=True):
        k = link_of_joint[int(obj.parentJoint)]
        try:
            points, r = _core(obj.geometry)
        except OptionsError as exc:
            raise OptionsError(f"collision geometry {obj.name!r}", type(obj.geometry).__name__, exc.expected) from None
        world = points @ np.array(M.rotation).T + np.array(M.translation)
        a, b, R = _enclosing_capsule(robot.to_plane(world))
        name = frame if frames.count(frame) == 1 else obj.name
        if not name:
            name = names[k]
        capsules.append(Capsule(name, k, k, k, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), float(R + r)))
    return capsules
