"""planar_redundant: joint trajectories for redundant planar arms that track Cartesian paths.

A Pinocchio-based reproduction and extension of Ata & Myo, "Optimal point-to-point
trajectory tracking of redundant manipulators using generalized pattern search":
a genetic algorithm finds the joints at each via point, generalized pattern search
refines them to near-zero tracking error.

Typical use::

    import planar_redundant as pr
    robot = pr.PlanarRobot.default()
    path = pr.paths.line((0.8, 0.4), (0.1, 0.9), n=20, duration=5.0)
    q = pr.analytic.solve(robot, path, pr.paths.cubic_rest_to_rest(0.52, 1.22, path.times))
"""

from __future__ import annotations

from planar_redundant import analytic, paths, urdf
from planar_redundant.errors import (
    InvalidPathError,
    NotPlanarError,
    OptionsError,
    PlanarRedundantError,
    UnreachableError,
    URDFError,
)
from planar_redundant.paths import Path
from planar_redundant.robot import PlanarRobot

__version__ = "0.1.0"

__all__ = [
    "InvalidPathError",
    "NotPlanarError",
    "OptionsError",
    "Path",
    "PlanarRedundantError",
    "PlanarRobot",
    "URDFError",
    "UnreachableError",
    "__version__",
    "analytic",
    "paths",
    "urdf",
]
