"""One validation vocabulary for every public argument (in the style of qpsolvers' ``Problem`` checks).

Each function takes the parameter's ``name`` (as the user would write it) and the
``value`` given, returns the value normalised to a plain type, and otherwise raises
:class:`~planar_redundant.errors.OptionsError` (or the ``error`` given) whose message
names the value and what would have been accepted. Booleans are never numbers here
(``True`` is not the integer 1); NumPy scalars are numbers.

    real("tolerance", tol, low=0, low_open=True, finite=True, unit="m")
    integer("restarts", restarts, minimum=0)
    array("q_init", q, (robot.n_joints,), unit="rad or m")
    boolean("closed", closed)
    choice("method", method, METHODS)

This module knows nothing about robots, so ``planar_redundant.optim`` uses it too.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any, Literal, TypeGuard, overload

import numpy as np

from planar_redundant.errors import OptionsError

__all__ = ["array", "boolean", "choice", "integer", "is_integer", "is_real", "real"]

#: How a check reports: ``error(name, value, expected)`` returns the exception to raise.
ErrorFactory = Callable[[str, Any, str], Exception]


def is_real(value: Any) -> TypeGuard[numbers.Real]:
    """A real number that is not a boolean (Python or NumPy)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def is_integer(value: Any) -> TypeGuard[numbers.Integral]:
    """An integer that is not a boolean (Python or NumPy)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def is_number_text(text: str) -> bool:
    """Whether ``text`` parses as a float (a CSV field that is a number, not a header name)."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def real(
    name: str,
    value: Any,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    finite: bool = False,
    unit: str = "",
    expected: str | None = None,
    error: ErrorFactory = OptionsError,
) -> float:
    """``value`` as a ``float`` in the interval ``low .. high`` (ends excluded when open); NaN is always refused.

    Args:
        finite: Refuse +-inf even where the interval would contain it.
        unit: Shown in the message, e.g. ``"m"``.
        expected: The message's "expected ..." text instead of the interval.
    """
    if expected is None:
        left, right = "(" if low_open else "[", ")" if high_open else "]"
        if math.isinf(low) and math.isinf(high):
            expected = "a real number" + (", finite" if finite else "")
        elif math.isinf(high):
            expected = f"a {'finite ' if finite else ''}number {'>' if low_open else '>='} {low:g}"
        elif math.isinf(low):
            expected = f"a number {'<' if high_open else '<='} {high:g}"
        else:
            expected = f"a real number in {left}{low:g}, {high:g}{right}"
        expected += _unit(unit)
    if not is_real(value):
        raise error(name, value, expected)
    number = float(value)
    if math.isnan(number) or (finite and math.isinf(number)):
        raise error(name, value, expected)
    too_low = number <= low if low_open else number < low
    too_high = number >= high if high_open else number > high
    if too_low or too_high:
        raise error(name, value, expected)
    return number


@overload
def integer(
    name: str,
    value: Any,
    minimum: int | None = None,
    *,
    maximum: int | None = None,
    allow_none: Literal[False] = False,
    expected: str | None = None,
    error: ErrorFactory = OptionsError,
) -> int: ...
@overload
def integer(
    name: str,
    value: Any,
    minimum: int | None = None,
    *,
    maximum: int | None = None,
    allow_none: bool,
    expected: str | None = None,
    error: ErrorFactory = OptionsError,
) -> int | None: ...
def integer(
    name: str,
    value: Any,
    minimum: int | None = None,
    *,
    maximum: int | None = None,
    allow_none: bool = False,
    expected: str | None = None,
    error: ErrorFactory = OptionsError,
) -> int | None:
    """``value`` as an ``int`` in ``minimum .. maximum`` (``None`` passes when ``allow_none``).

    Args:
        expected: The message's "expected ..." text instead of the range.
    """
    if value is None and allow_none:
        return None
    if expected is None:
        bounds = (f" >= {minimum}" if minimum is not None else "") + (
            f" and <= {maximum}" if maximum is not None else ""
        )
        expected = f"an integer{bounds}" + (" or None" if allow_none else "")
    if not is_integer(value):
        raise error(name, value, expected)
    number = int(value)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise error(name, value, expected)
    return number


@overload
def boolean(
    name: str, value: Any, *, allow_none: Literal[False] = False, error: ErrorFactory = OptionsError
) -> bool: ...
@overload
def boolean(name: str, value: Any, *, allow_none: bool, error: ErrorFactory = OptionsError) -> bool | None: ...
def boolean(name: str, value: Any, *, allow_none: bool = False, error: ErrorFactory = OptionsError) -> bool | None:
    """``value`` as a ``bool``: only real booleans (Python or NumPy), or None when ``allow_none``."""
    if value is None and allow_none:
        return None
    if not isinstance(value, (bool, np.bool_)):
        raise error(name, value, "True or False" + (" or None" if allow_none else ""))
    return bool(value)


def choice(name: str, value: Any, choices: Sequence[Any], *, error: ErrorFactory = OptionsError) -> Any:
    """``value`` if it is one of ``choices`` (strings compared exactly; None only if listed)."""
    accepted = (value is None and None in choices) or (isinstance(value, str) and value in choices)
    if not accepted:
        raise error(name, value, "one of " + " | ".join(repr(c) for c in choices))
    return value


def array(
    name: str,
    value: Any,
    shape: tuple[int | None, ...],
    *,
    finite: bool = True,
    unit: str = "",
    expected: str | None = None,
    error: ErrorFactory = OptionsError,
) -> np.ndarray:
    """``value`` as a float array of ``shape`` (None: any length >= 1 along that axis), finite unless told otherwise."""
    if expected is None:
        dims = ", ".join("n" if s is None else str(s) for s in shape)
        expected = f"a {'finite ' if finite else ''}({dims}{',' if len(shape) == 1 else ''}) array{_unit(unit)}"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(name, value, expected) from None
    fits = arr.ndim == len(shape) and all(
        (s is None and d >= 1) or d == s for d, s in zip(arr.shape, shape, strict=True)
    )
    if not fits:
        raise error(name, f"array of shape {arr.shape}", expected)
    if finite and not np.all(np.isfinite(arr)):
        raise error(name, arr, expected)
    return arr
