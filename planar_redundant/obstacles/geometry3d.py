"""Geometry in three dimensions brought into the arm's plane: URDF collision elements, Pinocchio / coal shapes.

(Filled in by the collision-geometry work: the arm's ``<collision>`` elements as
capsules, and obstacles sliced by the arm's plane.)
"""

from __future__ import annotations

from planar_redundant.robot import PlanarRobot

__all__ = ["urdf_link_capsules"]


def urdf_link_capsules(robot: PlanarRobot) -> list:
    """The arm's ``<collision>`` elements as capsules in the plane; [] when the URDF has none."""
    return []
