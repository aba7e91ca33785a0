"""Geometry in three dimensions brought into the arm's plane: URDF collision elements, Pinocchio / coal shapes.

Slicing (the arm's own links are projected in :mod:`planar_redundant.obstacles.arm`); conservative (the planar shape always covers what matters of
the 3D one):

* **Slicing** (fixed obstacles, :func:`from_geometry`, :func:`from_urdf`). The arm
  moves in the plane ``x . normal = offset`` through its tracked point, so an
  obstacle matters through its cross-section with that plane. A sphere gives
  the exact circle ``sqrt(R^2 - h^2)`` (``h`` the centre's distance to the plane);
  a box, a convex mesh or a triangle mesh the exact convex polygon spanned by
  where its edges cross the plane (the convex hull of the slice for a
  non-convex mesh: the region between its parts counts as obstacle); a
  cylinder, capsule or cone cut square to its axis the exact circle; any other
  curved cut a polygon *circumscribed* about the exact slice, from its support
  function (see :func:`_slice_support`), so that it contains the slice.
  Links are solids, though: with ``half_thickness = d`` an obstacle is instead
  the projection of its part within ``d`` of the plane, which a link reaching
  ``d`` off the plane (:func:`arm_half_thickness`) can meet; then clearing the
  planar obstacles with the capsules clears the 3D shapes. For a clearance ``c``
  take ``d`` = the arm's half-thickness + ``c``: a link point ``x`` within ``c`` of
  an obstacle point ``y`` puts ``y`` within ``d`` of the plane, and their
  projections are at most ``|x - y|`` apart.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError, PlanarRedundantWarning, URDFError
from planar_redundant.model.robot import PlanarRobot, _quiet_stderr
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon
from planar_redundant.obstacles.shapes3d import (
    _edges,
    _geometry_model,
    _kind,
    _placement,
    _support,
    _swept,
    _vertices,
    coal,
)

__all__ = ["MissedGeometryWarning", "from_geometry", "from_urdf"]


class MissedGeometryWarning(PlanarRedundantWarning):
    """Collision geometry of an obstacle URDF that the arm's plane (its slab) does not cut: left out.

    Attributes:
        geometry: The names of the geometry objects left out (``<link>_<i>``).
    """

    def __init__(self, message: str, geometry: Sequence[str] = ()) -> None:
        self.geometry = list(geometry)
        super().__init__(message)

#: How far [m] the polygon circumscribed about a curved slice may stick out beyond it
#: (measured along the bisecting support directions, see ``_slice_support``).
DEFAULT_TOLERANCE = 2e-4


# -- shapes as data ----------------------------------------------------------------------------


# -- the arm's links: projection and enclosing capsule ---------------------------------------


# -- obstacles: slices of 3D shapes by the arm's plane ---------------------------------------
def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (k, 2) of (m, 2) points, counter-clockwise, collinear points dropped (Andrew's monotone chain)."""
    p = np.unique(points, axis=0)
    if p.shape[0] <= 2:
        return p

    def half(seq: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for q in seq:
            while len(out) >= 2:
                o, a = out[-2], out[-1]
                if (a[0] - o[0]) * (q[1] - o[1]) - (a[1] - o[1]) * (q[0] - o[0]) > 0:
                    break
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _region(points: np.ndarray, name: str | None) -> Obstacle | None:
    """The obstacle covering the (m, 2) points of a slice: their convex hull; None for no point.

    A hull of (nearly) no area (a plane grazing an edge or a side line) becomes the thin
    rectangle around the points' segment, 1e-9 of its length wide (or as wide as the points
    stray from it); points that all coincide (a plane touching a vertex) a circle of radius 0.
    """
    if points.shape[0] == 0:
        return None
    hull = _hull(points)
    scale = float(np.ptp(points, axis=0).max())
    if scale == 0.0:
        return Circle(_xy(points[0]), 0.0, name)
    if hull.shape[0] >= 3:
        # Merge vertices closer than 1e-12 of the size (Polygon refuses touching edges).
        keep = [hull[0]]
        for v in hull[1:]:
            if np.abs(v - keep[-1]).max() > 1e-12 * scale:
                keep.append(v)
        if len(keep) > 3 and np.abs(keep[-1] - keep[0]).max() <= 1e-12 * scale:
            keep.pop()
        hull = np.array(keep)
        x, y = hull[:, 0], hull[:, 1]
        area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
        if hull.shape[0] >= 3 and area > 1e-8 * scale * scale:
            return Polygon(hull, name)
    # Nearly a segment: along its principal direction d, from s_min to s_max, within w of it.
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c, full_matrices=False)
    d = vt[0]
    e = np.array([-d[1], d[0]])
    s, t = (points - c) @ d, (points - c) @ e
    w = max(float(np.abs(t).max()), 1e-9 * scale)
    s0, s1 = float(s.min()), float(s.max())
    return Polygon(np.array([c + s0 * d - w * e, c + s1 * d - w * e, c + s1 * d + w * e, c + s0 * d + w * e]), name)


def _xy(v: np.ndarray) -> tuple[float, float]:
    return float(v[0]), float(v[1])


def _plane_in_shape_frame(robot: PlanarRobot, R: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, float]:
    """``(m, c)``: the arm's plane ``x . normal = offset`` written ``y . m = c`` in the shape's frame (x = R y + p)."""
    return R.T @ robot.normal, float(robot.offset - robot.normal @ p)


def _slice_polytope(
    robot: PlanarRobot, shape: Any, R: np.ndarray, p: np.ndarray, name: str | None, slab: float = 0.0
) -> Obstacle | None:
    """Exact slice of a box / convex / mesh: the hull of its vertices on the plane and of its edges' crossings.

    With ``slab = d > 0``, the exact projection of its part within ``d`` of the plane: the hull of its
    vertices in the slab and of its edges' crossings with the slab's two faces, projected.
    """
    m, c = _plane_in_shape_frame(robot, R, p)
    v = _vertices(shape)
    s = v @ m - c
    scale = max(float(np.ptp(v, axis=0).max()), 1e-300)
    tol = 1e-12 * scale
    on = np.abs(s) <= slab + tol
    if not on.any() and (s.min() > slab or s.max() < -slab):
        return None
    e = _edges(shape)
    pieces = [v[on]]
    for level in (-slab, slab) if slab > 0 else (0.0,):
        si, sj = s[e[:, 0]] - level, s[e[:, 1]] - level
        cross = ((si < -tol) & (sj > tol)) | ((si > tol) & (sj < -tol))
        i, j = e[cross, 0], e[cross, 1]
        u = (si[cross] / (si[cross] - sj[cross]))[:, None]
        pieces.append(v[i] + u * (v[j] - v[i]))
    # to_plane drops the normal coordinate: the orthogonal projection on the plane.
    return _region(robot.to_plane(np.concatenate(pieces) @ R.T + p), name)


def _slice_support(
    robot: PlanarRobot, shape: Any, R: np.ndarray, p: np.ndarray, name: str | None, tolerance: float, slab: float = 0.0
) -> Obstacle | None:
    """Polygon circumscribed about the slice ``S`` of a convex shape ``K``, from support functions.

    For a plane direction ``d`` (in the shape's frame the vector ``w`` of the plane
    with plane coordinates ``d``), the slice's support is, by Lagrange duality,
    ``h_S(w) = min_t h_K(w + t m) - t c`` for the plane ``y . m = c``; *every* ``t``
    gives an upper bound, so each half-plane ``d . x <= h`` found by the minimisation
    (golden section, the function being convex in ``t``) contains ``S`` whatever the
    rounding, and so does their intersection, the polygon returned (the convex hull
    of the intersections of consecutive support lines). Directions start at 16,
    evenly spaced; a bisecting direction is added between two neighbours wherever
    the polygon's vertex between them sticks out beyond the support line along it by
    more than ``tolerance`` [m], until none does (or 4096 directions).

    With ``slab = d > 0`` it is the projection of ``K``'s part within ``d`` of the plane
    (``|y . m - c| <= d``), whose support is ``min_t h_K(w + t m) - t c + d |t|`` (the
    same duality with two constraints; again any ``t`` gives an upper bound).
    """
    m, c = _plane_in_shape_frame(robot, R, p)
    c_max, c_min = float(_support(shape, m)), -float(_support(shape, -m))
    if not (c - slab <= c_max and c + slab >= c_min):
        return None
    gap = min(c_max - (c - slab), (c + slab) - c_min)
    size = float(np.max(_support(shape, np.vstack([np.eye(3), -np.eye(3)])))) * np.sqrt(3.0)  # >= max |y| on K
    if gap <= 1e-12 * max(size, 1e-300):
        # Grazing: the slice is a face, an edge or a point of the boundary; the plane's
        # support is then the limit t -> +-inf, which no finite search reaches.
        return _grazing(robot, shape, R, p, m, c, name, slab)
    # phi(t) >= phi(0) once |t| > 2 size / gap (phi(t) >= -size + |t| gap, phi(0) <= size): bracket the minimum.
    T = 4.0 * size / gap + 1.0
    base = robot.to_plane(p)  # x = R y + p has plane coordinates B R y + B p

    def support(angles: np.ndarray) -> np.ndarray:
        # Plane coordinates (cos a, sin a) are the world vector cos a e1 + sin a e2.
        d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        w = (d @ robot._basis) @ R  # (k, 3) in the shape's frame
        h = _golden_minimum(
            lambda t: _support(shape, w + t[:, None] * m) - t * c + slab * np.abs(t), -T, T, len(angles)
        )
        return h + d @ base

    angles = 2.0 * np.pi * np.arange(16) / 16
    h = support(angles)
    while True:
        vertices = _consecutive_intersections(angles, h)
        mid = angles + 0.5 * np.diff(np.append(angles, angles[0] + 2.0 * np.pi))
        h_mid = support(mid)
        # Vertex i (between lines i and i + 1) beyond the bisecting support line.
        excess = vertices[:, 0] * np.cos(mid) + vertices[:, 1] * np.sin(mid) - h_mid
        refine = excess > tolerance
        if not refine.any() or angles.size >= 4096:
            break
        order = np.argsort(np.concatenate([angles, mid[refine]]))
        angles = np.concatenate([angles, mid[refine]])[order]
        h = np.concatenate([h, h_mid[refine]])[order]
    return _region(vertices, name)


def _consecutive_intersections(angles: np.ndarray, h: np.ndarray) -> np.ndarray:
    """(k, 2) intersections of the support lines ``(cos a_i, sin a_i) . x = h_i`` and ``i + 1`` (angles increasing, gaps < pi).

    When every line touches the set, these are the vertices of the polygon of the
    half-planes; a line made redundant by rounding only adds points outside it, so
    their convex hull still contains the polygon.
    """
    a0, a1 = angles, np.roll(angles, -1)
    h0, h1 = h, np.roll(h, -1)
    # Solve [cos a0, sin a0; cos a1, sin a1] x = [h0, h1]: determinant sin(a1 - a0).
    det = np.sin(a1 - a0)
    x = (h0 * np.sin(a1) - h1 * np.sin(a0)) / det
    y = (h1 * np.cos(a0) - h0 * np.cos(a1)) / det
    return np.stack([x, y], axis=1)


def _golden_minimum(phi: Any, lo: float, hi: float, n: int, iterations: int = 160) -> np.ndarray:
    """(n,) least values found of n convex functions ``phi(t)`` (t (n,) -> (n,)) on ``[lo, hi]`` by golden section.

    Every value returned is a value of ``phi`` (the least one evaluated), so an upper
    bound on the minimum; 160 steps shrink the bracket by 0.618^160 = 1e-33.
    """
    ratio = 0.5 * (np.sqrt(5.0) - 1.0)
    a, b = np.full(n, lo), np.full(n, hi)
    x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
    f1, f2 = phi(x1), phi(x2)
    best = np.minimum(f1, f2)
    for _ in range(iterations):
        left = f1 <= f2  # the minimum lies in [a, x2]: drop (x2, b]; else in [x1, b]: drop [a, x1)
        b = np.where(left, x2, b)
        a = np.where(left, a, x1)
        new = np.where(left, b - ratio * (b - a), a + ratio * (b - a))
        fn = phi(new)
        best = np.minimum(best, fn)
        x1, f1, x2, f2 = (
            np.where(left, new, x2),
            np.where(left, fn, f2),
            np.where(left, x1, new),
            np.where(left, f1, fn),
        )
    return best


def _grazing(
    robot: PlanarRobot,
    shape: Any,
    R: np.ndarray,
    p: np.ndarray,
    m: np.ndarray,
    c: float,
    name: str | None,
    slab: float = 0.0,
) -> Obstacle | None:
    """A plane (or a slab's face) that only touches the shape: the set where they touch (a face, a segment or a point)."""
    if _kind(shape) == "polytope" and _swept(shape) == 0.0:
        return _slice_polytope(robot, shape, R, p, name, slab)
    # The slab's face c - slab touches the top (support along +m) or its face c + slab the bottom.
    top, bottom = float(_support(shape, m)), -float(_support(shape, -m))
    side = 1.0 if abs(top - (c - slab)) <= abs(bottom - (c + slab)) else -1.0
    n = side * m / np.linalg.norm(m)
    disc = _support_disc(shape, n)
    if disc is not None:  # a cylinder's end face, a cone's base: a disc of the shape's radius
        centre, radius = disc
        return Circle(_xy(robot.to_plane(R @ centre + p)), radius, name)
    pts = _support_points(shape, n)
    return _region(robot.to_plane(pts @ R.T + p), name)


def _support_disc(shape: Any, n: np.ndarray) -> tuple[np.ndarray, float] | None:
    """``(centre, radius)`` (local frame) when a cylinder or cone touches its support plane along a flat end disc."""
    if not isinstance(shape, (coal.Cylinder, coal.Cone)) or abs(abs(n[2]) - 1.0) > 1e-12:
        return None
    hl, r = float(shape.halfLength), float(shape.radius)
    if isinstance(shape, coal.Cone) and n[2] > 0:
        return None  # the apex side: a point
    return np.array([0.0, 0.0, np.sign(n[2]) * hl]) + _swept(shape) * n, r


def _support_points(shape: Any, n: np.ndarray) -> np.ndarray:
    """Points of the shape (local frame) where the support in the unit direction ``n`` is reached: the ends of a
    touching segment (a side line, a cone's generatrix, a box's edge) or one point; a face of a polytope (its
    vertices). A swept-sphere radius ``s`` moves them by ``s n``."""
    hl = float(getattr(shape, "halfLength", 0.0))
    r = float(getattr(shape, "radius", 0.0))
    z = np.array([0.0, 0.0, 1.0])
    radial = np.array([n[0], n[1], 0.0])
    rn = np.linalg.norm(radial)
    ru = radial / rn if rn > 1e-15 else np.zeros(3)
    if isinstance(shape, coal.Sphere):
        pts = (r * n)[None]
    elif isinstance(shape, coal.Ellipsoid):
        a = np.asarray(shape.radii, dtype=float)
        pts = (a * a * n / np.linalg.norm(a * n))[None]
    elif isinstance(shape, (coal.Cylinder, coal.Capsule)):
        # The cylinder's rim point r ru, the capsule's sphere point r n, over the axis ends.
        near = r * ru if isinstance(shape, coal.Cylinder) else r * n
        if abs(n[2]) < 1e-12:  # a line along the side
            pts = np.array([near - hl * z, near + hl * z])
        else:
            pts = (near + np.sign(n[2]) * hl * z)[None]
    elif isinstance(shape, coal.Cone):
        # The apex, a base rim point, or the generatrix between them.
        apex, rim = hl * z, r * ru - hl * z
        ha, hr = apex @ n, rim @ n
        pts = np.array([apex, rim]) if abs(ha - hr) <= 1e-12 * max(hl, r) else (apex if ha > hr else rim)[None]
    else:  # a polytope: its vertices on the support plane
        v = _vertices(shape)
        top = v @ n
        pts = v[top >= top.max() - 1e-12 * max(float(np.ptp(v, axis=0).max()), 1e-300)]
    return pts + _swept(shape) * n


def _square_cut(robot: PlanarRobot, shape: Any, R: np.ndarray) -> bool:
    """Whether the plane is square to the axis (local z) of a cylinder / capsule / cone without swept sphere."""
    return _swept(shape) == 0.0 and abs(abs(float((R.T @ robot.normal)[2])) - 1.0) <= 1e-12


def _slice_circle(
    robot: PlanarRobot, shape: Any, R: np.ndarray, p: np.ndarray, name: str | None, slab: float = 0.0
) -> Obstacle | None:
    """Exact circle of a sphere, or of a cylinder / capsule / cone cut square to its axis; None when missed.

    With ``slab = d > 0``: the largest of the (concentric) sections within ``d`` of the plane.
    """
    m, c = _plane_in_shape_frame(robot, R, p)
    if isinstance(shape, coal.Sphere):
        # The centre's distance to the plane is |c| (m is unit); the circle is centred at the centre's foot.
        h = max(abs(c) - slab, 0.0)
        rad2 = (float(shape.radius) + _swept(shape)) ** 2 - h * h
        return Circle(_xy(robot.to_plane(p)), float(np.sqrt(rad2)), name) if rad2 >= 0 else None
    z = c * float(np.sign(m[2]))  # the plane is z = const in the shape's frame; the slab z +- slab
    lo, hi = z - slab, z + slab
    hl, r = float(shape.halfLength), float(shape.radius)
    centre = _xy(robot.to_plane(p))  # the axis is along the normal: every section is centred on it
    if isinstance(shape, coal.Cylinder):
        return Circle(centre, r, name) if lo <= hl and hi >= -hl else None
    if isinstance(shape, coal.Capsule):
        over = max(lo - hl, -hl - hi, 0.0)  # from the slab to the cylinder part; beyond it a slice of an end sphere
        return Circle(centre, float(np.sqrt(r * r - over * over)), name) if over <= r else None
    # Cone: radius r (hl - z) / (2 hl) from the base (z = -hl) to the apex (z = hl), largest at the lowest z.
    if lo > hl or hi < -hl:
        return None
    return Circle(centre, r * (hl - max(lo, -hl)) / (2.0 * hl), name)


def from_geometry(
    robot: PlanarRobot,
    shape: Any,
    placement: Any = None,
    name: str | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    half_thickness: float = 0.0,
) -> list[Obstacle]:
    """The obstacle a 3D shape makes in the arm's plane: its slice by the plane through the tracked point.

    The plane is ``x . robot.normal = robot.offset`` (world coordinates). The slice:

    * a sphere: the exact :class:`~planar_redundant.obstacles.Circle` of radius ``sqrt(R^2 - h^2)``;
    * a box, a ``coal.Convex`` or a mesh (``BVHModel``): the exact convex
      :class:`~planar_redundant.obstacles.Polygon` of where its edges cross the plane.
      A non-convex mesh gives the *convex hull* of its slice (conservative: the
      space between its parts in the plane counts as obstacle);
    * a cylinder, capsule or cone cut square to its axis: the exact circle; cut
      otherwise, and an ellipsoid: a polygon circumscribed about the exact slice (it
      contains it and sticks out beyond it by at most about ``tolerance``);
    * a plane that only grazes the shape gives where they touch: a face (its polygon,
      or the disc of a cylinder's end), a segment (a box's edge, a cylinder's side
      line: a rectangle 1e-9 of its length wide) or a point (a circle of radius 0).

    Links are solids: a link reaching ``d`` off the plane on either side (0.02 m for
    the shipped arm's cylinders, see :func:`arm_half_thickness`) meets an obstacle
    wherever the obstacle's sections within ``d`` of the plane reach. With
    ``half_thickness=d`` the obstacle is the projection on the plane of the shape's
    part in the slab ``|x . normal - offset| <= d`` (exact for spheres, square cuts
    and polytopes, circumscribed otherwise): conservative for links within the slab.
    The default 0 is the plain slice, exact for links drawn as segments in the plane.

    Args:
        robot: The arm, whose plane cuts the shape.
        shape: A coal shape (Box, Sphere, Ellipsoid, Cylinder, Capsule, Cone, Convex,
            BVHModel) in its own frame, or a ``pin.GeometryObject`` (its ``geometry``,
            ``placement`` and ``name``; its placement is taken as a world placement, as for an
            object fixed to the universe).
        placement: World placement of the shape's frame: a ``pin.SE3``, a ``coal.Transform3s``
            or a 4x4 homogeneous matrix [m]; None: the identity (or the GeometryObject's).
        name: The obstacle's name (default: the GeometryObject's name, else None).
        tolerance: How far [m] the polygon of a curved cut may stick out beyond the
            exact slice, > 0 (its vertices are added until it does no more, up to 4096).
        half_thickness: Half-thickness [m] of the slab around the plane whose part of the
            shape counts, >= 0 (0: the plane's slice).

    Returns:
        [] when the plane (the slab) misses the shape, else one obstacle.

    Raises:
        OptionsError: An unsupported shape (half-space, plane, octree, height field),
            a bad placement, ``tolerance`` or ``half_thickness``.
    """
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    tolerance = check.real(
        "tolerance", tolerance, low=0, low_open=True, finite=True, expected="a finite distance > 0 [m]"
    )
    slab = check.real("half_thickness", half_thickness, low=0, finite=True, expected="a finite distance >= 0 [m]")
    if isinstance(shape, pin.GeometryObject):
        if placement is None:
            placement = shape.placement
        if name is None:
            name = shape.name
        shape = shape.geometry
    kind = _kind(shape)
    R, p = _placement(placement)
    if kind == "sphere" or (kind == "axial" and _square_cut(robot, shape, R)):
        obstacle = _slice_circle(robot, shape, R, p, name, float(slab))
    elif kind == "polytope" and _swept(shape) == 0.0:
        obstacle = _slice_polytope(robot, shape, R, p, name, float(slab))
    else:
        obstacle = _slice_support(robot, shape, R, p, name, float(tolerance), float(slab))
    return [] if obstacle is None else [obstacle]


def from_urdf(
    robot: PlanarRobot,
    urdf: str | os.PathLike[str],
    package_dirs: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
    *,
    tolerance: float = DEFAULT_TOLERANCE,
    half_thickness: float = 0.0,
) -> list[Obstacle]:
    """Obstacles from a URDF of fixed objects: every link's ``<collision>`` geometry sliced by the arm's plane.

    Each link sits at the world placement its joints give at the model's neutral
    configuration (a URDF of fixed joints only, e.g. a table and a few boxes, is the
    intended use; its root link is the world frame, the same world as the arm's).
    Each element is sliced as in :func:`from_geometry` and named after Pinocchio's
    geometry object (``<link>_<i>``); elements the plane misses are left out, and a
    :class:`MissedGeometryWarning` names them (a sphere meant for the arm's plane but
    placed above it would otherwise vanish without a word). The obstacles come in the
    URDF's order of links.

    Args:
        robot: The arm.
        urdf: Path to a ``.urdf`` file, or the XML text.
        package_dirs: Where ``package://`` meshes are looked up first (then as for
            :meth:`PlanarRobot.from_urdf`).
        tolerance, half_thickness: As in :func:`from_geometry` [m].

    Raises:
        URDFError: The URDF cannot be read or parsed, has no ``<collision>`` element,
            or Pinocchio cannot load its geometry (a missing mesh).
        OptionsError: An unsupported shape, or a bad ``tolerance`` or ``half_thickness``.
    """
    from planar_redundant.model.robot import _as_dirs
    from planar_redundant.model.urdf import package_search_dirs, read_urdf, validate_urdf

    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    xml, path = read_urdf(urdf)
    root = validate_urdf(xml, path)
    if not any(link.findall("collision") for link in root.findall("link")):
        raise URDFError("no <collision> element: obstacles are read from the links' collision geometry", path)
    dirs = package_search_dirs(xml, path, _as_dirs(package_dirs))
    try:
        with _quiet_stderr():
            model = pin.buildModelFromXML(xml)
    except Exception as exc:  # urdfdom / Pinocchio report defects as assorted C++ exceptions
        raise URDFError(f"Pinocchio cannot build a model from it: {type(exc).__name__}: {exc}", path) from None
    gmodel = _geometry_model(model, xml, path, dirs)
    data, gdata = model.createData(), gmodel.createData()
    pin.updateGeometryPlacements(model, data, gmodel, gdata, pin.neutral(model))
    # In the URDF's order of links (Pinocchio visits the tree depth first).
    order = {link.get("name"): k for k, link in enumerate(root.findall("link"))}
    placed = sorted(
        zip(gmodel.geometryObjects, gdata.oMg, strict=True),
        key=lambda item: order.get(model.frames[item[0].parentFrame].name, len(order)),
    )
    out: list[Obstacle] = []
    missed: list[str] = []
    for obj, M in placed:
        try:
            sliced = from_geometry(robot, obj.geometry, M, obj.name, tolerance=tolerance, half_thickness=half_thickness)
        except OptionsError as exc:
            if exc.name != "shape":
                raise
            raise URDFError(
                f"collision geometry {obj.name!r} is a {type(obj.geometry).__name__}: expected {exc.expected}", path
            ) from None
        out += sliced
        if not sliced:
            missed.append(obj.name)
    if missed:
        where = "the arm's plane" if half_thickness == 0 else f"the slab within {float(half_thickness):g} m of the arm's plane"
        warnings.warn(
            MissedGeometryWarning(
                f"{path or 'obstacle URDF'}: {where} does not cut the collision geometry "
                f"{', '.join(repr(n) for n in missed)}: left out of the obstacles",
                missed,
            ),
            stacklevel=2,
        )
    return out
