"""meshcat and pyzmq, imported once for the viz package, and Pinocchio's meshcat visualizer.

meshcat 0.3.2 imports ``zmq.eventloop.ioloop``, deprecated since pyzmq 17; the
warning is about meshcat's code, not ours or the user's, so it is silenced here.
"""

from __future__ import annotations

import sys
import warnings
from importlib.util import find_spec
from typing import Any

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.animation
    import meshcat.geometry as mg
    import zmq

__all__ = ["meshcat", "mg", "pinocchio_meshcat_visualizer", "zmq"]


def pinocchio_meshcat_visualizer() -> Any:
    """``pinocchio.visualize.MeshcatVisualizer``, imported without the viser viewer's cost when viser is absent.

    ``pinocchio.visualize`` imports every viewer it knows; its viser viewer imports ``trimesh`` (and
    with it networkx: 0.3-0.45 s on a 2-core machine) before it tries ``viser`` and, finding none,
    switches itself off. Without viser installed, ``trimesh`` is hidden for the length of that import
    (``sys.modules[name] = None`` makes its import fail at once, the viewer's own fallback), so the
    result is the same module Pinocchio would build, 0.3-0.45 s sooner; ``trimesh`` imports normally
    afterwards. With viser installed, nothing is hidden.
    """
    if "pinocchio.visualize" in sys.modules or find_spec("viser") is not None or "trimesh" in sys.modules:
        from pinocchio.visualize import MeshcatVisualizer

        return MeshcatVisualizer
    sys.modules["trimesh"] = None  # type: ignore[assignment]
    try:
        from pinocchio.visualize import MeshcatVisualizer
    finally:
        if sys.modules.get("trimesh", 0) is None:
            del sys.modules["trimesh"]
    return MeshcatVisualizer
