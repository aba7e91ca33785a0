"""Pinocchio / coal collision shapes as data: support points, cores, vertices, edges, placements.

Shared by the projection of the arm's own links (:mod:`planar_redundant.obstacles.arm`) and the slicing of
fixed obstacles (:mod:`planar_redundant.obstacles.geometry3d`). Every shape is a *core* (a few local points)
Minkowski-summed with a ball of radius ``r`` (:func:`_core`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from planar_redundant.errors import OptionsError, URDFError
from planar_redundant.model.robot import _quiet_stderr

try:  # Pinocchio >= 3.4 ships coal; older releases its predecessor hpp-fcl, the same API.
    import coal
except ImportError:  # pragma: no cover - depends on the installed Pinocchio
    import hppfcl as coal  # type: ignore[no-redef]

__all__: list[str] = []


def _support(shape: Any, w: np.ndarray) -> np.ndarray:
    """Support function ``h_K(w) = max_{y in K} w . y`` of a coal shape in its own frame, for w (..., 3)."""
    norm = np.linalg.norm(w, axis=-1)
    swept = _swept(shape)
    if isinstance(shape, coal.Sphere):
        h = float(shape.radius) * norm
    elif isinstance(shape, coal.Ellipsoid):
        h = np.linalg.norm(w * np.asarray(shape.radii, dtype=float), axis=-1)
    elif isinstance(shape, coal.Box):
        h = np.abs(w) @ np.asarray(shape.halfSide, dtype=float)
    elif isinstance(shape, coal.Cylinder):
        h = float(shape.radius) * np.hypot(w[..., 0], w[..., 1]) + float(shape.halfLength) * np.abs(w[..., 2])
    elif isinstance(shape, coal.Capsule):
        h = float(shape.radius) * norm + float(shape.halfLength) * np.abs(w[..., 2])
    elif isinstance(shape, coal.Cone):
        # coal's cone: base disc of radius r at z = -h, apex at z = +h; the hull of the two.
        hl, r = float(shape.halfLength), float(shape.radius)
        h = np.maximum(hl * w[..., 2], -hl * w[..., 2] + r * np.hypot(w[..., 0], w[..., 1]))
    else:
        h = (w @ _vertices(shape).T).max(axis=-1)
    return h + swept * norm


def _swept(shape: Any) -> float:
    """coal's swept-sphere radius [m]: the shape is inflated by a ball of that radius (0 for meshes)."""
    return float(shape.getSweptSphereRadius()) if hasattr(shape, "getSweptSphereRadius") else 0.0


def _kind(shape: Any) -> str:
    """``"sphere"``, ``"axial"`` (cylinder, capsule, cone), ``"ellipsoid"``, ``"polytope"`` (box, convex, mesh)."""
    if isinstance(shape, coal.Sphere):
        return "sphere"
    if isinstance(shape, (coal.Cylinder, coal.Capsule, coal.Cone)):
        return "axial"
    if isinstance(shape, coal.Ellipsoid):
        return "ellipsoid"
    if isinstance(shape, (coal.Box, coal.ConvexBase, coal.BVHModelBase)):
        return "polytope"
    raise OptionsError(
        "shape",
        type(shape).__name__,
        "a coal Box, Sphere, Ellipsoid, Cylinder, Capsule, Cone, Convex or BVHModel (mesh) shape",
    )


def _vertices(shape: Any) -> np.ndarray:
    """(m, 3) vertices of a polytope shape in its frame [m]."""
    if isinstance(shape, coal.Box):
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        return signs * np.asarray(shape.halfSide, dtype=float)
    if isinstance(shape, coal.ConvexBase):
        v = np.array(shape.points(), dtype=float).reshape(-1, 3)
    else:
        v = np.array(shape.vertices(), dtype=float).reshape(-1, 3)
    if v.shape[0] == 0:
        raise OptionsError("shape", f"{type(shape).__name__} without vertices", "a mesh with at least one vertex")
    return v


def _edges(shape: Any) -> np.ndarray:
    """(e, 2) vertex index pairs of a polytope's edges (a mesh: its triangles' sides)."""
    if isinstance(shape, coal.Box):
        # Corners k = 4 ix + 2 iy + iz: an edge flips one bit.
        return np.array([(k, k | bit) for k in range(8) for bit in (1, 2, 4) if not k & bit])
    if isinstance(shape, coal.ConvexBase):
        pairs = [(i, j) for i in range(shape.num_points) for j in shape.neighbors(i) if i < j]
        if not pairs:  # a convex of 1 or 2 points: every pair
            m = shape.num_points
            pairs = [(i, j) for i in range(m) for j in range(i + 1, m)]
        return np.array(pairs, dtype=int).reshape(-1, 2)
    if shape.num_tris == 0:  # a point cloud: every pair spans its convex hull
        m = shape.num_vertices
        i, j = np.triu_indices(m, k=1)
        return np.stack([i, j], axis=1)
    tris = np.array([[t[0], t[1], t[2]] for t in (shape.tri_indices(k) for k in range(shape.num_tris))], dtype=int)
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


def _core(shape: Any) -> tuple[np.ndarray, float]:
    """``(points, r)``: the shape is inside the points' convex hull plus a ball of radius ``r`` [m] (local frame)."""
    swept = _swept(shape)
    kind = _kind(shape)
    if kind == "sphere":
        return np.zeros((1, 3)), float(shape.radius) + swept
    if kind == "ellipsoid":
        return np.zeros((1, 3)), float(np.max(shape.radii)) + swept
    if kind == "axial":
        hl = float(shape.halfLength)
        return np.array([[0.0, 0.0, -hl], [0.0, 0.0, hl]]), float(shape.radius) + swept
    return _vertices(shape), swept


def _placement(placement: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(R, p)``: rotation (3, 3) and translation (3,) [m] of a pin.SE3, coal.Transform3s or 4x4 matrix."""
    if placement is None:
        return np.eye(3), np.zeros(3)
    if isinstance(placement, pin.SE3):
        return np.array(placement.rotation), np.array(placement.translation)
    if hasattr(coal, "Transform3s") and isinstance(placement, coal.Transform3s):
        return np.array(placement.getRotation()), np.array(placement.getTranslation())
    try:
        T = np.asarray(placement, dtype=float)
    except (TypeError, ValueError):
        T = None
    if T is None or T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise OptionsError("placement", placement, "a pin.SE3, a coal.Transform3s or a finite 4x4 homogeneous matrix")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise OptionsError("placement", T.tolist(), "a rigid placement (its 3x3 block a rotation)")
    return R, T[:3, 3].copy()


def _geometry_model(model: pin.Model, xml: str, path: str | None, package_dirs: Sequence[str]) -> pin.GeometryModel:
    """The URDF's collision GeometryModel for ``model`` (URDFError for Pinocchio's failures, e.g. a missing mesh)."""
    dirs = [os.fspath(d) for d in package_dirs]
    try:
        with _quiet_stderr():
            if path is not None and os.path.isfile(path):
                # From the file, so that relative mesh paths resolve beside it.
                return pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION, None, dirs)
            return pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.COLLISION, None, dirs)
    except Exception as exc:  # urdfdom / coal report missing or unreadable meshes as assorted C++ exceptions
        raise URDFError(
            f"Pinocchio cannot read its <collision> geometry: {type(exc).__name__}: {exc} "
            "(check the mesh files and package_dirs)",
            path,
        ) from None
