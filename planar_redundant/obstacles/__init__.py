"""Obstacles and the arm's collision geometry: ``pr.obstacles``.

* :class:`Circle`, :class:`Polygon`: obstacles in the arm's plane coordinates [m];
* :func:`arm_geometry`: the arm's capsules (URDF ``<collision>`` elements, or one
  capsule per link with ``link_radius``);
* :class:`Scene`: signed distances of every link to every obstacle and to its
  non-adjacent links, batched over configurations;
* :func:`read`: obstacles from a JSON or CSV file;
* :func:`from_geometry`, :func:`from_urdf`: obstacles from coal / Pinocchio shapes
  or a URDF of fixed objects, sliced by the arm's plane;
* :func:`urdf_link_capsules`: the arm's URDF ``<collision>`` elements as capsules, and
  :func:`arm_half_thickness`: how far they reach off the plane.

``pr.plan(robot, path, obstacles=[...], clearance=c)`` keeps every link at least
``c`` from every obstacle at every via point and along the motion between them.
"""

from __future__ import annotations

from planar_redundant.obstacles.arm import (
    ArmGeometry,
    Capsule,
    arm_geometry,
    arm_half_thickness,
    link_capsules,
    link_frames,
    urdf_link_capsules,
)
from planar_redundant.obstacles.files import read, write
from planar_redundant.obstacles.geometry3d import MissedGeometryWarning, from_geometry, from_urdf
from planar_redundant.obstacles.scene import Contact, Scene
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon, as_obstacles, obstacle_from_dict

__all__ = [
    "ArmGeometry",
    "Capsule",
    "Circle",
    "Contact",
    "MissedGeometryWarning",
    "Obstacle",
    "Polygon",
    "Scene",
    "arm_geometry",
    "arm_half_thickness",
    "as_obstacles",
    "from_geometry",
    "from_urdf",
    "link_capsules",
    "link_frames",
    "obstacle_from_dict",
    "read",
    "urdf_link_capsules",
    "write",
]
