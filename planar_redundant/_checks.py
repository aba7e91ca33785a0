"""Cheap argument checks shared by the robotics modules (the optimizers have their own in optim/)."""

from __future__ import annotations

from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError

__all__ = ["finite_array"]


def finite_array(name: str, value: Any, shape: tuple[int | None, ...], expected: str) -> np.ndarray:
    """``value`` as a finite float array of ``shape`` (None: any length >= 1), or OptionsError naming it."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError(name, value, expected) from None
    fits = arr.ndim == len(shape) and all((s is None and d >= 1) or d == s for d, s in zip(arr.shape, shape, strict=True))
    if not fits:
        raise OptionsError(name, f"array of shape {arr.shape}", expected)
    if not np.all(np.isfinite(arr)):
        raise OptionsError(name, arr, expected)
    return arr
