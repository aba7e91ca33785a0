"""Obstacles in the arm's plane: circles and simple polygons, validated once.

Coordinates are the arm's plane coordinates [m] (``(p . e1, p . e2)`` of a world
point ``p``, see :class:`~planar_redundant.model.robot.PlanarRobot`). A polygon is
stored counter-clockwise and split into convex parts (itself when convex, else
the triangles of an ear-clipping triangulation), because the signed distance of
:mod:`planar_redundant.obstacles.distance` is exact for convex shapes: the
distance to a union is the least distance to its parts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError

__all__ = ["Circle", "Obstacle", "Polygon", "as_obstacles", "obstacle_from_dict"]


def _name(value: Any) -> str | None:
    if value is not None and not isinstance(value, str):
        raise OptionsError("name", value, "a string or None")
    return value


@dataclass(frozen=True)
class Circle:
    """A disc in the arm's plane.

    Args:
        center: (2,) plane coordinates [m].
        radius: [m], finite and >= 0 (0 is a point obstacle).
        name: Used in messages and reports; ``obstacle #k`` (its place in the list) when None.
    """

    center: tuple[float, float]
    radius: float
    name: str | None = None

    def __post_init__(self) -> None:
        c = check.array("center", self.center, (2,), expected="a finite (x, y) centre in plane coordinates [m]")
        r = check.real("radius", self.radius, low=0, finite=True, expected="a finite radius >= 0 [m]")
        object.__setattr__(self, "center", (float(c[0]), float(c[1])))
        object.__setattr__(self, "radius", float(r))
        object.__setattr__(self, "name", _name(self.name))

    kind = "circle"

    def to_dict(self) -> dict[str, Any]:
        return {"type": "circle", "center": list(self.center), "radius": self.radius, "name": self.name}

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(2,) lower and upper corners of the bounding box [m]."""
        c = np.array(self.center)
        return c - self.radius, c + self.radius

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(m,) whether each of the (m, 2) points [m] is inside or on the circle."""
        return np.hypot(*(np.asarray(points, dtype=float) - self.center).T) <= self.radius

    def describe(self) -> str:
        return f"circle at {np.round(self.center, 6).tolist()} m, radius {self.radius:g} m"


@dataclass(frozen=True, eq=False)
class Polygon:
    """A simple polygon (convex or not) in the arm's plane.

    Args:
        vertices: (k, 2) plane coordinates [m], k >= 3, in either orientation, not
            repeating the first vertex at the end; no two edges may cross and the
            area must be positive.
        name: Used in messages and reports; ``obstacle #k`` when None.

    Attributes:
        parts: Convex parts, counter-clockwise: a tuple of (k_i, 2) arrays.
    """

    vertices: np.ndarray
    name: str | None = None
    parts: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        v = check.array("vertices", self.vertices, (None, 2), expected="a finite (k, 2) array of polygon vertices [m]")
        if v.shape[0] >= 2 and np.array_equal(v[0], v[-1]):
            v = v[:-1]  # a closed ring as many files write it
        if v.shape[0] < 3:
            raise OptionsError("vertices", v.tolist(), "at least 3 vertices (k, 2) [m] for a polygon")
        if np.any(np.all(v == np.roll(v, -1, axis=0), axis=1)):
            k = int(np.flatnonzero(np.all(v == np.roll(v, -1, axis=0), axis=1))[0])
            raise OptionsError("vertices", v.tolist(), f"distinct consecutive vertices (vertex {k} is repeated)")
        crossing = _first_crossing(v)
        if crossing is not None:
            a, b = crossing
            raise OptionsError(
                "vertices",
                v.tolist(),
                f"a simple polygon: edge {a} ({a}-{(a + 1) % len(v)}) crosses edge {b} ({b}-{(b + 1) % len(v)})",
            )
        area = _signed_area(v)
        scale = float(np.ptp(v, axis=0).max())
        if abs(area) <= 1e-12 * scale * scale:
            raise OptionsError("vertices", v.tolist(), "a polygon of positive area (these vertices are collinear)")
        if area < 0:
            v = v[::-1]
        v = np.ascontiguousarray(v, dtype=float)
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "name", _name(self.name))
        object.__setattr__(self, "parts", (v,) if _is_convex(v) else tuple(_ear_clip(v)))

    kind = "polygon"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Polygon):
            return NotImplemented
        return self.name == other.name and np.array_equal(self.vertices, other.vertices)

    def __hash__(self) -> int:
        return hash((self.name, self.vertices.tobytes()))

    @property
    def convex(self) -> bool:
        return len(self.parts) == 1

    def to_dict(self) -> dict[str, Any]:
        return {"type": "polygon", "vertices": self.vertices.tolist(), "name": self.name}

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(m,) whether each of the (m, 2) points [m] is inside or on the polygon (even-odd rule)."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        inside = np.zeros(p.shape[0], dtype=bool)
        for part in self.parts:
            e = np.roll(part, -1, axis=0) - part
            cross = e[:, 0][None] * (p[:, 1:2] - part[:, 1][None]) - e[:, 1][None] * (p[:, 0:1] - part[:, 0][None])
            inside |= np.all(cross >= -1e-15, axis=1)
        return inside

    def describe(self) -> str:
        lo, hi = self.bounds()
        return (
            f"{'convex ' if self.convex else ''}polygon of {len(self.vertices)} vertices in "
            f"[{lo[0]:.4g}, {hi[0]:.4g}] x [{lo[1]:.4g}, {hi[1]:.4g}] m"
        )


Obstacle = Circle | Polygon


def obstacle_from_dict(d: Any) -> Obstacle:
    """A :class:`Circle` or :class:`Polygon` from its :meth:`to_dict` form (JSON files, saved plans)."""
    if not isinstance(d, dict) or d.get("type") not in ("circle", "polygon"):
        raise OptionsError(
            "obstacle", d, "{'type': 'circle', 'center': [x, y], 'radius': r} or {'type': 'polygon', 'vertices': [...]}"
        )
    try:
        if d["type"] == "circle":
            return Circle(d["center"], d["radius"], d.get("name"))
        return Polygon(d["vertices"], d.get("name"))
    except KeyError as exc:
        raise OptionsError("obstacle", d, f"a {d['type']} with its {exc.args[0]!r} field") from None


def as_obstacles(obstacles: Any) -> tuple[Obstacle, ...]:
    """Validate a sequence of obstacles (``Circle``, ``Polygon`` or their dicts); names default to ``obstacle #k``."""
    if obstacles is None:
        return ()
    if isinstance(obstacles, (str, bytes)):
        raise OptionsError(
            "obstacles", obstacles, "a list of pr.obstacles.Circle / Polygon (a file: pr.obstacles.read(path))"
        )
    if isinstance(obstacles, (Circle, Polygon, dict)):
        obstacles = [obstacles]
    try:
        items = list(obstacles)
    except TypeError:
        raise OptionsError(
            "obstacles", type(obstacles).__name__, "a list of pr.obstacles.Circle / Polygon (or their dicts)"
        ) from None
    out: list[Obstacle] = []
    for k, item in enumerate(items):
        if isinstance(item, dict):
            item = obstacle_from_dict(item)
        if not isinstance(item, (Circle, Polygon)):
            raise OptionsError(
                f"obstacles[{k}]", item, "a pr.obstacles.Circle((x, y), r) or Polygon(vertices) (see pr.obstacles)"
            )
        if item.name is None:
            item = Circle(item.center, item.radius, f"obstacle #{k}") if isinstance(item, Circle) else _renamed(item, k)
        out.append(item)
    names = [o.name for o in out]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate is not None:
        raise OptionsError("obstacles", duplicate, "distinct obstacle names (each names the obstacle in reports)")
    return tuple(out)


def _renamed(poly: Polygon, k: int) -> Polygon:
    return Polygon(poly.vertices, f"obstacle #{k}")


# -- polygon maths ---------------------------------------------------------------------------
def _signed_area(v: np.ndarray) -> float:
    """Shoelace formula: positive for counter-clockwise vertices [m^2]."""
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of (a - o) x (b - o), broadcast."""
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _first_crossing(v: np.ndarray) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges that intersect (touching included), or None for a simple polygon."""
    k = v.shape[0]
    a, b = v, np.roll(v, -1, axis=0)
    for i in range(k):
        j = np.arange(i + 2, k)
        if i == 0:
            j = j[j != k - 1]  # edge k-1 shares vertex 0 with edge 0
        if j.size == 0:
            continue
        d1 = _cross(a[i], b[i], a[j])
        d2 = _cross(a[i], b[i], b[j])
        d3 = _cross(a[j], b[j], np.broadcast_to(a[i], a[j].shape))
        d4 = _cross(a[j], b[j], np.broadcast_to(b[i], a[j].shape))
        proper = (d1 * d2 < 0) & (d3 * d4 < 0)
        # Touching: a vertex of one edge on the other edge.
        touch = np.zeros_like(proper)
        for d, p, s0, s1 in ((d1, a[j], a[i], b[i]), (d2, b[j], a[i], b[i])):
            touch |= (np.abs(d) <= 1e-15) & _between(p, s0, s1)
        for d, p in ((d3, a[i]), (d4, b[i])):
            touch |= (np.abs(d) <= 1e-15) & _between(np.broadcast_to(p, a[j].shape), a[j], b[j])
        hit = np.flatnonzero(proper | touch)
        if hit.size:
            return i, int(j[hit[0]])
    return None


def _between(p: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """Whether collinear point(s) p lie within the bounding box of segment s0-s1."""
    lo, hi = np.minimum(s0, s1), np.maximum(s0, s1)
    return np.all((p >= lo - 1e-15) & (p <= hi + 1e-15), axis=-1)


def _is_convex(v: np.ndarray) -> bool:
    """Counter-clockwise ``v`` with no reflex vertex (collinear vertices allowed)."""
    turn = _cross(v, np.roll(v, -1, axis=0), np.roll(v, -2, axis=0))
    return bool(np.all(turn >= -1e-15 * max(1.0, float(np.abs(v).max()) ** 2)))


def _ear_clip(v: np.ndarray) -> list[np.ndarray]:
    """Triangles (3, 2) of a simple counter-clockwise polygon by ear clipping (O(k^3), k is small).

    Flat ears (three collinear vertices, which enclose no area) are clipped without a triangle:
    a zero-area part would count its line as inside.
    """
    scale = float(np.ptp(v, axis=0).max())
    flat = 1e-12 * scale * scale
    idx = list(range(v.shape[0]))
    triangles = []
    while len(idx) > 3:
        for m in range(len(idx)):
            i0, i1, i2 = idx[m - 1], idx[m], idx[(m + 1) % len(idx)]
            a, b, c = v[i0], v[i1], v[i2]
            turn = _cross(a, b, c)
            if abs(turn) <= flat:  # collinear: drop the middle vertex, no area lost
                del idx[m]
                break
            if turn < 0:  # reflex: not an ear
                continue
            others = [v[k] for k in idx if k not in (i0, i1, i2)]
            if others:
                p = np.array(others)
                inside = (_cross(a, b, p) >= 0) & (_cross(b, c, p) >= 0) & (_cross(c, a, p) >= 0)
                if inside.any():
                    continue
            triangles.append(np.array([a, b, c]))
            del idx[m]
            break
        else:  # numerically flat remainder: nothing left worth a triangle
            break
    if len(idx) == 3 and _cross(v[idx[0]], v[idx[1]], v[idx[2]]) > flat:
        triangles.append(v[idx])
    return triangles
