"""Obstacles and the arm's collision geometry: ``pr.obstacles``.

* :class:`Circle`, :class:`Polygon`: obstacles in the arm's plane coordinates [m];
* :func:`arm_geometry`: the arm's capsules (URDF ``<collision>`` elements, or one
  capsule per link with ``link_radius``);
* :class:`Scene`: signed distances of every link to every obstacle and to its
  non-adjacent links, batched over configurations;
* :func:`read`: obstacles from a JSON or CSV file.

``pr.plan(robot, path, obstacles=[...], clearance=c)`` keeps every link at least
``c`` from every obstacle at every via point and along the motion between them.
"""

from __future__ import annotations

from planar_redundant.obstacles.arm import ArmGeometry, Capsule, arm_geometry, link_capsules, link_frames
from planar_redundant.obstacles.files import read, write
from planar_redundant.obstacles.scene import Contact, Scene
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon, as_obstacles, obstacle_from_dict

__all__ = [
    "ArmGeometry",
    "Capsule",
    "Circle",
    "Contact",
    "Obstacle",
    "Polygon",
    "Scene",
    "arm_geometry",
    "as_obstacles",
    "link_capsules",
    "link_frames",
    "obstacle_from_dict",
    "read",
    "write",
]
