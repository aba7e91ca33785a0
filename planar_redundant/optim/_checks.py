"""The optimizers' names for the shared checks of :mod:`planar_redundant._validate`, and MATLAB's rounding.

``check_int``, ``check_bool`` and ``check_choice`` are :func:`~planar_redundant._validate.integer`,
:func:`~planar_redundant._validate.boolean` and :func:`~planar_redundant._validate.choice`;
``check_real`` is :func:`~planar_redundant._validate.real` with the interval always spelled out
(``a real number in (0, inf]``), the wording the option messages have always had. Every check
raises :class:`~planar_redundant.errors.OptionsError` naming the parameter, the value given and
what would have been accepted, and returns the value as a plain ``int``, ``float``, ``bool``, ``str``.
"""

from __future__ import annotations

import math
from typing import Any

from planar_redundant._validate import boolean as check_bool
from planar_redundant._validate import choice as check_choice
from planar_redundant._validate import integer as check_int
from planar_redundant._validate import real

__all__ = ["check_bool", "check_choice", "check_int", "check_real", "matlab_round"]


def check_real(
    name: str,
    value: Any,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    finite: bool = False,
) -> float:
    """``value`` as a ``float`` in the interval ``low .. high`` (ends excluded when open); see :func:`_validate.real`."""
    left, right = "(" if low_open else "[", ")" if high_open else "]"
    expected = f"a real number in {left}{low:g}, {high:g}{right}" + (", finite" if finite else "")
    return real(
        name, value, low=low, high=high, low_open=low_open, high_open=high_open, finite=finite, expected=expected
    )


def matlab_round(value: float) -> int:
    """Round half away from zero, as MATLAB's ``round`` does (numpy rounds half to even)."""
    return math.floor(abs(value) + 0.5) * (1 if value >= 0 else -1)
