"""The former name of :func:`planar_redundant._validate.array`, kept for the modules not yet moved to it."""

from __future__ import annotations

from typing import Any

import numpy as np

from planar_redundant._validate import array

__all__ = ["finite_array"]


def finite_array(name: str, value: Any, shape: tuple[int | None, ...], expected: str) -> np.ndarray:
    """``value`` as a finite float array of ``shape`` (None: any length >= 1), or OptionsError naming it: ``_validate.array``."""
    return array(name, value, shape, expected=expected)
