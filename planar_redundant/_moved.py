"""Old module paths (before the parts became packages), importable for one release with a DeprecationWarning.

(``planar_redundant.motion`` and ``planar_redundant.paths`` are packages now that re-export what the old modules
of those names made public.)

``import planar_redundant.robot`` gives the module ``planar_redundant.model.robot`` itself (the same object,
so ``isinstance`` checks, pickles of plans and monkeypatching keep working). A meta-path finder answers only
for the names below; everything else is imported as usual.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

# old dotted name -> where the module lives now
MOVED: dict[str, str] = {
    f"planar_redundant.{old}": f"planar_redundant.{new}"
    for old, new in {
        "robot": "model.robot",
        "urdf": "model.urdf",
        "chain": "model.chain",
        "plane": "model.plane",
        "dynamics": "model.dynamics",
        "analytic": "paths.analytic",
        "ik": "paths.ik",
        "_fk_kernels": "kernels.fk",
        "_roadmap_kernels": "kernels.roadmap",
        "obstacles._kernels": "kernels.obstacles",
        "interpolate": "motion.interpolate",
        "timing": "motion.timing",
        "deviation": "motion.deviation",
        "slow_down": "motion.slow_down",
        "approach": "motion.approach",
        "physics": "motion.physics",
        "planner": "planning.planner",
        "request": "planning.request",
        "stages": "planning.stages",
        "_compiled": "planning.compiled",
        "gps": "planning.gps",
        "finish": "planning.finish",
        "fitness": "planning.fitness",
        "smooth": "planning.smooth",
        "pinv": "planning.pinv",
        "branches": "planning.branches",
        "avoid": "planning.avoid",
        "result": "planning.result",
        "contract": "planning.contract",
        "roadmap": "planning.roadmap",
        "roadmap_report": "planning.roadmap_report",
        "roadmap_stage": "planning.roadmap_stage",
        "plots": "viz.plots",
        "paper": "studies.paper",
        "study": "studies.study",
        "drift": "studies.drift",
        "_cli_io": "cli.io",
    }.items()
}


class _MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module path and loads it as the module at its new path."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new}; the old path goes in the next release", DeprecationWarning, stacklevel=2)
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        # The module at its new path is already executed; nothing to run again.
        pass


def install() -> None:
    """Put the finder on ``sys.meta_path`` once (idempotent)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
    # ``pr.study`` is the function: importing the old module path through the finder makes the import
    # system set the package's attribute ``study`` to the module; the package's module type keeps the
    # function (a property, planar_redundant._Package), so that nothing is imported here: the study
    # module (and numpy, Pinocchio with it) loads on first use.
