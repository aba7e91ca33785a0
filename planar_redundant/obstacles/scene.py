"""Clearance of an arm among obstacles: signed distances of every checked pair, batched over configurations.

A :class:`Scene` holds the arm's capsules (:mod:`planar_redundant.obstacles.arm`),
the obstacles and the clearance asked for. The checked pairs are every capsule
with every obstacle, then the self-collision pairs (capsules of non-adjacent
links). For configurations ``q`` (..., n_joints) :meth:`Scene.distances` gives
each pair's signed distance minus the capsules' radii (..., n_pairs) [m]: the
arm keeps the clearance ``c`` when every one is >= ``c``. The planner's penalty
is the summed intrusion ``sum max(0, c - d)`` [m]; its constraint is ``d >= c``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles.arm import ArmGeometry, arm_geometry
from planar_redundant.obstacles.distance import pack_polygons, point_segment, segment_polygon, segment_segment
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon, as_obstacles

__all__ = ["Contact", "Scene"]


@dataclass(frozen=True)
class Contact:
    """The closest pair found: its signed distance [m], which link and which obstacle (or other link).

    Attributes:
        distance: Signed distance minus the capsules' radii [m] (negative: penetration).
        link: The link's capsule name.
        other: The obstacle's name, or the other link's for a self-collision.
        self_collision: Whether ``other`` is a link.
        time: When along the motion [s] (None for a configuration).
        segment: The via point the motion had left last (``segment`` to ``segment + 1``), None for a configuration.
    """

    distance: float
    link: str
    other: str
    self_collision: bool
    time: float | None = None
    segment: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "distance": self.distance,
            "link": self.link,
            "other": self.other,
            "self_collision": self.self_collision,
            "time": self.time,
            "segment": self.segment,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Contact:
        return cls(
            float(d["distance"]),
            str(d["link"]),
            str(d["other"]),
            bool(d["self_collision"]),
            d.get("time"),
            d.get("segment"),
        )

    def describe(self) -> str:
        where = (
            f" at t = {self.time:.4g} s (between via points {self.segment} and {self.segment + 1})"
            if self.segment is not None
            else ""
        )
        return f"{self.link} {'and' if self.self_collision else 'to'} {self.other}: {self.distance:.4g} m{where}"


class Scene:
    """Obstacles, the arm's capsules and a clearance: everything a collision check needs.

    Args:
        robot: The arm.
        obstacles: :class:`~planar_redundant.obstacles.Circle` / ``Polygon`` (or their dicts).
        clearance: Least distance [m] every link keeps from every obstacle and from its non-adjacent links, >= 0.
        link_radius: Radius [m] of the capsule around each link; None: the URDF's collision
            geometry when it has some, else 0 (see :func:`~planar_redundant.obstacles.arm_geometry`).
        self_collision: Check non-adjacent links against each other.
    """

    def __init__(
        self,
        robot: PlanarRobot,
        obstacles: Any = (),
        clearance: float = 0.0,
        link_radius: float | None = None,
        self_collision: bool = True,
        arm: ArmGeometry | None = None,
    ) -> None:
        if not isinstance(robot, PlanarRobot):
            raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
        self.robot = robot
        self.obstacles: tuple[Obstacle, ...] = as_obstacles(obstacles)
        self.clearance = check.real("clearance", clearance, low=0, finite=True, expected="a finite distance >= 0 [m]")
        self.arm = arm if arm is not None else arm_geometry(robot, link_radius)
        check.boolean("self_collision", self_collision)
        self.self_collision = bool(self_collision)
        circles = [o for o in self.obstacles if isinstance(o, Circle)]
        polygons = [o for o in self.obstacles if isinstance(o, Polygon)]
        self._circles = np.array([[*c.center, c.radius] for c in circles]).reshape(-1, 3)
        parts = [part for p in polygons for part in p.parts]
        self._V, self._valid = pack_polygons(parts)
        counts = [len(p.parts) for p in polygons]
        self._part_start = np.cumsum([0, *counts[:-1]]).astype(int) if polygons else np.zeros(0, dtype=int)
        self._pairs_self = self.arm.self_pairs if self.self_collision else np.zeros((0, 2), dtype=int)
        m = len(self.arm.capsules)
        names = self.arm.names
        others = [o.name for o in circles] + [o.name for o in polygons]
        self.pair_names: list[tuple[str, str]] = [(names[i], o) for o in others for i in range(m)]
        self.pair_names += [(names[i], names[j]) for i, j in self._pairs_self]
        self.n_obstacle_pairs = m * len(others)
        self.n_pairs = len(self.pair_names)
        self._order = [*circles, *polygons]  # the obstacles in pair order
        self._kernel_args = self._pack(parts, counts)

    def _pack(self, parts: list[np.ndarray], counts: list[int]) -> tuple[Any, ...]:
        """The compiled kernel's arrays (contiguous, fixed dtypes)."""
        robot, arm = self.robot, self.arm
        K = max([p.shape[0] for p in parts], default=3)
        packed = np.zeros((len(parts), K, 2))
        for i, p in enumerate(parts):
            packed[i, : p.shape[0]] = p
        owner = np.repeat(np.arange(len(counts)), counts).astype(np.int64)
        return (
            np.ascontiguousarray(robot.axis_signs, dtype=float),
            np.ascontiguousarray(robot._revolute, dtype=np.bool_),
            np.ascontiguousarray(np.stack([robot._c.real, robot._c.imag], axis=1)),
            np.ascontiguousarray(np.stack([robot._d.real, robot._d.imag], axis=1)),
            np.ascontiguousarray(np.stack([arm._a0.real, arm._a0.imag], axis=1)).reshape(-1, 2),
            np.ascontiguousarray(np.stack([arm._b0.real, arm._b0.imag], axis=1)).reshape(-1, 2),
            np.ascontiguousarray(arm._a_link, dtype=np.int64),
            np.ascontiguousarray(arm._b_link, dtype=np.int64),
            np.ascontiguousarray(arm.radii, dtype=float),
            np.ascontiguousarray(self._circles, dtype=float),
            packed,
            np.array([p.shape[0] for p in parts], dtype=np.int64),
            owner,
            len(counts),
            np.ascontiguousarray(self._pairs_self, dtype=np.int64).reshape(-1, 2),
        )

    @property
    def empty(self) -> bool:
        """Nothing to check: no obstacle and no self-collision pair."""
        return self.n_pairs == 0

    def distances(self, q: np.ndarray) -> np.ndarray:
        """Signed distances minus radii [m] of every checked pair, (..., n_pairs), for ``q`` (..., n_joints).

        Compiled (:mod:`planar_redundant.kernels.obstacles`); :meth:`distances_reference` is the
        NumPy version it is tested against.
        """
        from planar_redundant.kernels.obstacles import scene_distances

        q = np.asarray(q, dtype=float)
        flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
        return scene_distances(flat, *self._kernel_args).reshape(*q.shape[:-1], self.n_pairs)

    def distances_reference(self, q: np.ndarray) -> np.ndarray:
        """:meth:`distances` in NumPy (:mod:`planar_redundant.obstacles.distance`), the reference."""
        q = np.asarray(q, dtype=float)
        lead = q.shape[:-1]
        a, b = self.arm.segments(self.robot, q.reshape(-1, q.shape[-1]))  # (B, m, 2)
        B, m = a.shape[:2]
        r = self.arm.radii
        out = []
        if self._circles.shape[0]:
            c = self._circles
            d = point_segment(c[None, :, None, :2], a[:, None], b[:, None])  # (B, C, m)
            out.append((d - c[None, :, None, 2] - r).reshape(B, -1))
        if self._V.shape[0]:
            d = segment_polygon(a.reshape(-1, 2), b.reshape(-1, 2), self._V, self._valid)  # (B*m, parts)
            d = np.minimum.reduceat(d, self._part_start, axis=1) if d.shape[1] else d  # least over each polygon's parts
            out.append((d.reshape(B, m, -1) - r[None, :, None]).transpose(0, 2, 1).reshape(B, -1))
        if self._pairs_self.shape[0]:
            i, j = self._pairs_self[:, 0], self._pairs_self[:, 1]
            d = segment_segment(a[:, i], b[:, i], a[:, j], b[:, j]) - r[i] - r[j]
            out.append(d)
        if not out:
            return np.zeros((*lead, 0))
        return np.concatenate(out, axis=1).reshape(*lead, -1)

    def min_distance(self, q: np.ndarray) -> np.ndarray:
        """(...,) least signed distance [m] over the pairs (inf when nothing is checked)."""
        d = self.distances(q)
        return d.min(axis=-1) if d.shape[-1] else np.full(d.shape[:-1], np.inf)

    def intrusion(self, q: np.ndarray) -> np.ndarray:
        """(...,) summed intrusion ``sum max(0, clearance - d)`` [m] over the pairs: 0 exactly when clear."""
        d = self.distances(q)
        return np.maximum(self.clearance - d, 0.0).sum(axis=-1)

    def contact(self, q: np.ndarray) -> Contact:
        """The closest pair over every configuration of ``q`` (..., n_joints)."""
        d = self.distances(q).reshape(-1, self.n_pairs)
        if self.n_pairs == 0:
            return Contact(float("inf"), "", "", False)
        flat = int(np.argmin(d))
        k = flat % self.n_pairs
        link, other = self.pair_names[k]
        return Contact(float(d.reshape(-1)[flat]), link, other, k >= self.n_obstacle_pairs)

    def gradient(self, q: np.ndarray, margin: float = 0.02, h: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
        """A smooth repulsive potential and its gradient, for null-space avoidance.

        ``H(q) = sum max(0, c + margin - d)^2`` [m^2] over the pairs; its gradient by
        forward differences (one batched evaluation of n_joints + 1 configurations).

        Args:
            q: (b, n_joints).

        Returns:
            ``(H, grad)``: (b,) and (b, n_joints).
        """
        q = np.asarray(q, dtype=float)
        nj = q.shape[1]
        trial = np.repeat(q[:, None, :], nj + 1, axis=1)
        trial[:, 1:, :] += h * np.eye(nj)
        d = self.distances(trial)  # (b, nj + 1, pairs)
        H = np.square(np.maximum(self.clearance + margin - d, 0.0)).sum(axis=-1)
        return H[:, 0], (H[:, 1:] - H[:, :1]) / h

    def fixed_contacts(self) -> list[tuple[str, str, float]]:
        """Capsules that no joint moves (the base's own geometry, and the first joint's origin) that intrude on an obstacle.

        Returns (link, obstacle, distance [m]) for each pair closer than the clearance.
        """
        out = []
        base = self.robot.base
        fixed = [(c, np.array(c.a), np.array(c.b)) for c in self.arm.capsules if c.a_link == 0 and c.b_link == 0]
        fixed.append((None, base, base))
        for cap, a, b in fixed:
            for o in self._order:
                d = _point_or_segment_distance(o, a, b) - (cap.radius if cap is not None else 0.0)
                if d < self.clearance:
                    out.append((cap.name if cap is not None else "the base (first joint)", o.name, float(d)))
        return out

    @functools.cached_property
    def tip_radius(self) -> float:
        """Radius [m] of the capsule whose axis carries the tracked point (0 if none does): wherever the arm is,
        the capsule covers the ball of that radius around the tracked point.

        A capsule carried by the tip's link alone (both ends on the last link) whose axis passes through the
        tracked point at ``q = 0`` passes through it in every configuration (rigid in that link).
        """
        n = self.robot.n_joints
        tip = self.robot.fk_unchecked(np.zeros((1, n)))[0]
        radius = 0.0
        for c in self.arm.capsules:
            a, b = np.asarray(c.a, dtype=float), np.asarray(c.b, dtype=float)
            # An end carried by the tip's link at the tracked point stays there (both rigid in that link), whatever
            # carries the other end (the last joint's origin, on the previous link, for link_radius capsules).
            at_end = (c.b_link == n and np.linalg.norm(b - tip) <= 1e-9) or (
                c.a_link == n and np.linalg.norm(a - tip) <= 1e-9
            )
            on_axis = False
            if c.a_link == c.b_link == n:
                ab = b - a
                u = float(np.clip(np.dot(tip - a, ab) / max(float(np.dot(ab, ab)), 1e-300), 0.0, 1.0))
                on_axis = bool(np.linalg.norm(a + u * ab - tip) <= 1e-9)
            if at_end or on_axis:
                radius = max(radius, float(c.radius))
        return radius

    def point_contacts(self, points: np.ndarray) -> list[tuple[int, str, float]]:
        """Via points the tracked point cannot reach clear of an obstacle: (index, obstacle, distance [m]).

        The distance is the point's from the obstacle less :attr:`tip_radius` (the tip's capsule covers that
        ball around it in every configuration): closer than the clearance, no motion of the arm clears it.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ball = self.tip_radius
        out = []
        for o in self._order:
            if isinstance(o, Circle):
                d = np.linalg.norm(pts - np.asarray(o.center), axis=1) - o.radius
            else:  # every point at once (degenerate segments): the path checks pass ~2000 points
                V, valid = pack_polygons(list(o.parts))
                d = segment_polygon(pts, pts, V, valid).min(axis=1)
            d = d - ball
            for i in np.flatnonzero(d < self.clearance):
                out.append((int(i), o.name, float(d[i])))
        return out

    def describe(self) -> str:
        obs = "; ".join(f"{o.name}: {o.describe()}" for o in self.obstacles) or "none"
        return (
            f"{len(self.obstacles)} obstacle(s) ({obs}), clearance {self.clearance:g} m, "
            f"{len(self.arm.capsules)} link capsule(s) ({self.arm.source}), {self._pairs_self.shape[0]} self-collision pair(s)"
        )


def _point_or_segment_distance(o: Obstacle, a: np.ndarray, b: np.ndarray) -> float:
    if isinstance(o, Circle):
        return float(point_segment(np.array(o.center), a, b) - o.radius)
    V, valid = pack_polygons(list(o.parts))
    return float(segment_polygon(a[None], b[None], V, valid).min())
