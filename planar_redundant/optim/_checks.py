"""Validation helpers shared by the option dataclasses and the solvers.

Every helper raises :class:`~planar_redundant.errors.OptionsError` naming the
parameter, the value given and what would have been accepted, and returns the
value normalised to a plain Python type (``int``, ``float``, ``bool``, ``str``).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError


def check_int(name: str, value: Any, minimum: int, *, allow_none: bool = False) -> int | None:
    """Return ``value`` as an ``int`` >= ``minimum`` (``bool`` is refused)."""
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        expected = f"an integer >= {minimum}" + (" or None" if allow_none else "")
        raise OptionsError(name, value, expected)
    if value < minimum:
        raise OptionsError(name, value, f"an integer >= {minimum}")
    return int(value)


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
    """Return ``value`` as a ``float`` in the interval described by the bounds.

    Args:
        name: Parameter name for the message.
        value: The value given.
        low, high: Interval ends.
        low_open, high_open: Whether the ends are excluded.
        finite: Refuse +-inf even when the interval would contain it.
    """
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    expected = f"a real number in {left}{low:g}, {high:g}{right}" + (", finite" if finite else "")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise OptionsError(name, value, expected)
    number = float(value)
    if math.isnan(number) or (finite and math.isinf(number)):
        raise OptionsError(name, value, expected)
    too_low = number <= low if low_open else number < low
    too_high = number >= high if high_open else number > high
    if too_low or too_high:
        raise OptionsError(name, value, expected)
    return number


def check_bool(name: str, value: Any) -> bool:
    """Return ``value`` as a ``bool``; only real booleans are accepted."""
    if not isinstance(value, (bool, np.bool_)):
        raise OptionsError(name, value, "True or False")
    return bool(value)


def check_choice(name: str, value: Any, choices: tuple[str | None, ...]) -> Any:
    """Return ``value`` if it is one of ``choices`` (compared exactly)."""
    accepted = (value is None and None in choices) or (isinstance(value, str) and value in choices)
    if not accepted:
        shown = " | ".join(repr(c) for c in choices)
        raise OptionsError(name, value, f"one of {shown}")
    return value


def matlab_round(value: float) -> int:
    """Round half away from zero, as MATLAB's ``round`` does (numpy rounds half to even)."""
    return math.floor(abs(value) + 0.5) * (1 if value >= 0 else -1)
