"""Plain helpers shared by several test files (fixtures live in conftest.py)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.interpolate import PPoly


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF rpy [rad] -> (3, 3) rotation: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def quintic_hermite(m: Any) -> PPoly:
    """The joint path rebuilt by SciPy from its knot values, slopes and one-sided second derivatives (closed-form
    quintic Hermite coefficients; cubic intervals come out cubic, the rest-to-rest end intervals quintic)."""
    h = np.diff(m.knots)[:, None]
    q0, q1, m0, m1 = m.q[:-1], m.q[1:], m.slopes[:-1], m.slopes[1:]
    c0, c1 = m.curvatures[:, 0], m.curvatures[:, 1]
    a3 = (20 * (q1 - q0) - (8 * m1 + 12 * m0) * h - (3 * c0 - c1) * h**2) / (2 * h**3)
    a4 = (30 * (q0 - q1) + (14 * m1 + 16 * m0) * h + (3 * c0 - 2 * c1) * h**2) / (2 * h**4)
    a5 = (12 * (q1 - q0) - 6 * (m1 + m0) * h - (c0 - c1) * h**2) / (2 * h**5)
    return PPoly(np.stack([a5, a4, a3, c0 / 2, m0, q0]), m.knots)
