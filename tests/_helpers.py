"""Plain helpers shared by several test files (fixtures live in conftest.py)."""

from __future__ import annotations

import math

import numpy as np


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF rpy [rad] -> (3, 3) rotation: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx
