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

Every name is imported on first use (PEP 562): ``import planar_redundant`` itself loads
only the exceptions (planar_redundant.errors), so a program or command pays for Pinocchio,
numba, toppra, scipy, matplotlib and meshcat only when it uses what needs them
(``pr.PlanarRobot`` loads Pinocchio, the first plan numba, ``pr.retime`` toppra,
``pr.plots`` matplotlib, ``pr.viz`` meshcat). Everything in ``__all__`` is public;
modules whose name starts with ``_`` are not.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

from planar_redundant import _moved
from planar_redundant.errors import (
    CollisionError,
    InvalidPathError,
    NotPlanarError,
    OptionsError,
    OutputError,
    PlanarRedundantError,
    PlanarRedundantWarning,
    UnreachableError,
    URDFError,
)

if TYPE_CHECKING:  # for type checkers and IDEs; at run time these load on first use (see __getattr__)
    from planar_redundant import obstacles, optim, paths, studio, viz
    from planar_redundant.model import dynamics, urdf
    from planar_redundant.model.dynamics import MissingInertiaError, MissingInertiaWarning
    from planar_redundant.model.robot import PlanarRobot
    from planar_redundant.motion import physics
    from planar_redundant.motion.motion import Motion
    from planar_redundant.motion.timing import InfeasibleLimitsError
    from planar_redundant.paths import analytic
    from planar_redundant.paths.path import Path
    from planar_redundant.planning import fitness, planner, roadmap, smooth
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
    from planar_redundant.studies import drift, paper
    from planar_redundant.studies.study import Study, StudyInterrupted, study
    from planar_redundant.viz import plots

_moved.install()

__version__ = "0.1.0"

#: Public modules -> where they live, imported on first use.
_LAZY = {
    "analytic": "paths.analytic",
    "drift": "studies.drift",
    "dynamics": "model.dynamics",
    "fitness": "planning.fitness",
    "obstacles": "obstacles",
    "optim": "optim",
    "paper": "studies.paper",
    "paths": "paths",
    "physics": "motion.physics",
    "planner": "planning.planner",
    "plots": "viz.plots",
    "roadmap": "planning.roadmap",
    "smooth": "planning.smooth",
    "studio": "studio",
    "urdf": "model.urdf",
    "viz": "viz",
}
#: Public names -> the module that defines them, imported on first use.
_NAMES = {
    "DEFAULT_GA_OPTIONS": "planning.planner",
    "DEFAULT_PS_OPTIONS": "planning.planner",
    "FORMULATIONS": "planning.planner",
    "METHODS": "planning.planner",
    "PlanInterrupted": "planning.planner",
    "plan": "planning.planner",
    "InfeasibleLimitsError": "motion.timing",
    "retime": "planning.retime",
    "MissingInertiaError": "model.dynamics",
    "MissingInertiaWarning": "model.dynamics",
    "Motion": "motion.motion",
    "Path": "paths.path",
    "Plan": "planning.result",
    "Stage": "planning.result",
    "PlanarRobot": "model.robot",
    "Study": "studies.study",
    "StudyInterrupted": "studies.study",
    "Weights": "planning.fitness",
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
    "MissingInertiaWarning",
    "Motion",
    "NotPlanarError",
    "OptionsError",
    "OutputError",
    "Path",
    "Plan",
    "PlanInterrupted",
    "PlanarRedundantError",
    "PlanarRedundantWarning",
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
    # PEP 562: `import planar_redundant` loads only the exceptions; Pinocchio (and coal), numba,
    # toppra, scipy, matplotlib and meshcat load with the first module that needs them
    # (`pr.PlanarRobot` imports Pinocchio, the first plan numba). Each name is bound on first
    # use, so later accesses are plain attribute reads.
    if name in _NAMES:
        value = getattr(importlib.import_module(f"planar_redundant.{_NAMES[name]}"), name)
    elif name in _LAZY:
        value = importlib.import_module(f"planar_redundant.{_LAZY[name]}")
    elif f"planar_redundant.{name}" in _moved.MOVED:
        # pr.robot, pr.timing ...: the modules before the parts became packages (one release, with a warning)
        return importlib.import_module(f"planar_redundant.{name}")
    else:
        raise AttributeError(f"module 'planar_redundant' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    # dir(pr) and tab completion list the lazy names before they are loaded.
    return sorted(set(globals()) | set(_LAZY) | set(_NAMES) | {"study"})


class _Package(types.ModuleType):
    """The package's module type: ``pr.study`` stays the function when a module named ``study`` is bound.

    Importing a sub-module binds it as an attribute of its package; the old path
    ``planar_redundant.study`` (planar_redundant._moved) would hide the function ``pr.study``
    behind the module of that name. A property keeps the function, whatever is imported first.
    """

    @property
    def study(self) -> Any:
        from planar_redundant.studies.study import study

        return study

    @study.setter
    def study(self, value: Any) -> None:  # the import system binding the sub-module: pr.study stays the function
        pass


sys.modules[__name__].__class__ = _Package
