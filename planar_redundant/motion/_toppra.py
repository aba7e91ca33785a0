"""toppra, imported without matplotlib (0.3-0.45 s of toppra's 0.6-1 s import on a 2-core machine).

toppra imports ``matplotlib.pyplot`` at the top of two modules (``toppra.algorithm.algorithm`` and
``toppra.parametrizer``) for its plotting helpers (``plot_parameterization`` ...), which the retiming
never calls. :func:`import_toppra` imports toppra with a stand-in for ``matplotlib`` and
``matplotlib.pyplot`` in ``sys.modules`` for the length of that import: toppra's modules get a
stand-in ``plt`` that imports the real ``matplotlib.pyplot`` on its first attribute (a toppra plot
then works as before), and the stand-ins leave ``sys.modules`` at once, so that any other
``import matplotlib`` gets the real package. When matplotlib is already imported, nothing is stood in.

:func:`quiet_toppra` silences toppra's logger (``toppra`` and its children) while we call it: toppra
logs a WARNING each time its solver loses the controllable set ("A numerical error occurs ...",
"The path is not controllable, or is badly conditioned"), which the retiming expects (it retries
under a tighter bound, see :data:`planar_redundant.motion.timing.X_BOUND_RETRIES`) and which, when
it matters, ends in our own :class:`~planar_redundant.motion.timing.InfeasibleLimitsError`.
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import sys
import threading
import types
from collections.abc import Iterator
from typing import Any

__all__ = ["import_toppra", "quiet_toppra"]

#: The logger every toppra module logs under (``logging.getLogger(__name__)`` in toppra's modules).
LOGGER = "toppra"

_NAMES = ("matplotlib", "matplotlib.pyplot")


class _Deferred(types.ModuleType):
    """A module that imports its real namesake on its first attribute and forwards every attribute to it."""

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__") and attr.endswith("__"):
            raise AttributeError(attr)  # import machinery probes (__path__, __spec__ ...): not a package
        if sys.modules.get(self.__name__) is self:  # toppra used it while it was being imported
            del sys.modules[self.__name__]
        return getattr(importlib.import_module(self.__name__), attr)


def import_toppra() -> types.ModuleType:
    """``toppra`` (imported once per process; see the module docstring)."""
    if "toppra" in sys.modules:
        return sys.modules["toppra"]
    if any(name in sys.modules for name in _NAMES):
        return importlib.import_module("toppra")
    parent, pyplot = _Deferred("matplotlib"), _Deferred("matplotlib.pyplot")
    parent.__dict__["pyplot"] = pyplot  # `import matplotlib.pyplot as plt` reads it off the parent
    sys.modules.update({"matplotlib": parent, "matplotlib.pyplot": pyplot})
    try:
        return importlib.import_module("toppra")
    finally:
        for name, stand_in in zip(_NAMES, (parent, pyplot), strict=True):
            if sys.modules.get(name) is stand_in:
                del sys.modules[name]


_quiet_lock = threading.Lock()
_quiet_depth = 0
_saved_level = logging.NOTSET


@contextlib.contextmanager
def quiet_toppra() -> Iterator[None]:
    """During the block, toppra's logger drops everything below CRITICAL; its level is restored afterwards.

    Nested and concurrent blocks (threads of a study, the studio) share one silencing: the first to enter
    saves the level, the last to leave restores it, so the user's own level for ``toppra`` is kept.
    """
    global _quiet_depth, _saved_level
    logger = logging.getLogger(LOGGER)
    with _quiet_lock:
        if _quiet_depth == 0:
            _saved_level = logger.level
            logger.setLevel(logging.CRITICAL)
        _quiet_depth += 1
    try:
        yield
    finally:
        with _quiet_lock:
            _quiet_depth -= 1
            if _quiet_depth == 0:
                logger.setLevel(_saved_level)
