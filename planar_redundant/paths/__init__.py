"""Cartesian paths: :class:`~planar_redundant.Path` and its constructors (``line``, ``circle``, ``read_csv`` ...).

``path`` (the via points, their times and segment shapes), ``analytic`` (closed-form inverse kinematics
of 2R/3R chains), ``ik`` (damped least-squares inverse kinematics on the Pinocchio model).
"""

from __future__ import annotations

from planar_redundant.paths.path import Path, circle, cubic_rest_to_rest, from_points, line, read_csv

__all__ = ["Path", "circle", "cubic_rest_to_rest", "from_points", "line", "read_csv"]
