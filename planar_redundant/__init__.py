"""planar_redundant: joint trajectories for redundant planar arms that track Cartesian paths.

A Pinocchio-based reproduction and extension of Ata & Myo, "Optimal point-to-point
trajectory tracking of redundant manipulators using generalized pattern search":
a genetic algorithm finds the joints at each via point, generalized pattern search
refines them to near-zero tracking error.

Typical use::

    import planar_redundant as pr
    robot = pr.PlanarRobot.default()                      # the paper's 0.4 / 0.3 / 0.3 m arm
    path = pr.paper.line_path()                           # 20 via points over 5 s
    plan = pr.plan(robot, path, method="gps", seed=0)     # GA + pattern search
    plan.errors, plan.terms, plan.save("plan.json")

``pr.viz`` (meshcat playback), ``pr.plots`` (the paper's figures), ``pr.smooth``
(the least-displacement smoothing stage's maths) and ``pr.drift`` (the loop-drift
study) are public but imported on first use. Everything in ``__all__`` is public;
modules whose name starts with ``_`` are not.
"""

from __future__ import annotations

import importlib
from typing import Any

from planar_redundant import _moved, obstacles, optim, paths
from planar_redundant.errors import (
    CollisionError,
    InvalidPathError,
    NotPlanarError,
    OptionsError,
    PlanarRedundantError,
    UnreachableError,
    URDFError,
)
from planar_redundant.model import dynamics, urdf
from planar_redundant.model.dynamics import MissingInertiaError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.motion import Motion
from planar_redundant.motion.timing import InfeasibleLimitsError
from planar_redundant.paths import analytic
from planar_redundant.paths.path import Path
from planar_redundant.planning import fitness, planner, roadmap
from planar_redundant.planning.fitness import Weights
from planar_redundant.planning.planner import (
    DEFAULT_GA_OPTIONS,
    DEFAULT_PS_OPTIONS,
    FORMULATIONS,
    METHODS,
    PlanInterrupted,
    plan,
)
from planar_redundant.planning.result import Plan, Stage
from planar_redundant.planning.retime import retime
from planar_redundant.studies import paper
from planar_redundant.studies.study import Study, StudyInterrupted, study

_moved.install()

__version__ = "0.1.0"

# public modules imported on first use: name -> where it lives
_LAZY = {
    "plots": "viz.plots",
    "viz": "viz",
    "smooth": "planning.smooth",
    "drift": "studies.drift",
    "physics": "motion.physics",
    "studio": "studio",
}

__all__ = [
    "DEFAULT_GA_OPTIONS",
    "DEFAULT_PS_OPTIONS",
    "FORMULATIONS",
    "METHODS",
    "CollisionError",
    "InfeasibleLimitsError",
    "InvalidPathError",
    "MissingInertiaError",
    "Motion",
    "NotPlanarError",
    "OptionsError",
    "Path",
    "Plan",
    "PlanInterrupted",
    "PlanarRedundantError",
    "PlanarRobot",
    "Stage",
    "Study",
    "StudyInterrupted",
    "URDFError",
    "UnreachableError",
    "Weights",
    "__version__",
    "analytic",
    "drift",
    "dynamics",
    "fitness",
    "obstacles",
    "optim",
    "paper",
    "paths",
    "physics",
    "plan",
    "planner",
    "plots",
    "retime",
    "roadmap",
    "smooth",
    "studio",
    "study",
    "urdf",
    "viz",
]


def __getattr__(name: str) -> Any:
    # meshcat, matplotlib and scipy.optimize are slow to import: load these modules on first use (PEP 562).
    if name in _LAZY:
        return importlib.import_module(f"planar_redundant.{_LAZY[name]}")
    if f"planar_redundant.{name}" in _moved.MOVED:
        # pr.robot, pr.timing ...: the modules before the parts became packages (one release, with a warning)
        return importlib.import_module(f"planar_redundant.{name}")
    raise AttributeError(f"module 'planar_redundant' has no attribute {name!r}")


def __dir__() -> list[str]:
    # dir(pr) and tab completion list the lazy modules before they are loaded.
    return sorted(set(globals()) | set(_LAZY))
