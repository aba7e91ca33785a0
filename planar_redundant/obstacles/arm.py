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
  (:mod:`planar_redundant.obstacles.geometry3d`): each one becomes the capsule
  that encloses its projection on the plane (conservative);
* otherwise (or when ``link_radius`` is given), one capsule per link around the
  segment between consecutive joint origins (the last one ends at the tracked
  point). The segment of a prismatic joint stretches with it: its start is carried
  by the previous link, its end by the slider.

Self-collision counts between capsules of links that are not adjacent (their
link indices differ by 2 or more): adjacent links meet at their joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planar_redundant import _validate as check
from planar_redundant.model.robot import PlanarRobot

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
        from planar_redundant.obstacles.geometry3d import urdf_link_capsules

        capsules = urdf_link_capsules(robot)
        if capsules:
            return ArmGeometry(tuple(capsules), "urdf collision", _self_pairs(tuple(capsules)))
        link_radius = 0.0
    return link_capsules(robot, link_radius)
