"""The shared validation vocabulary: what each check accepts, normalises and refuses, with the message it gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planar_redundant import _validate as v
from planar_redundant.errors import OptionsError, PlanarRedundantError


def test_real_accepts_numpy_and_python_numbers_and_returns_floats() -> None:
    assert v.real("x", np.float32(0.5)) == 0.5 and type(v.real("x", 3)) is float
    assert v.real("tol", 1e-9, low=0, low_open=True, finite=True, unit="m") == 1e-9


@pytest.mark.parametrize(("value", "kwargs", "match"), [
    (True, {}, r"x=True: expected a real number"),
    (np.bool_(False), {}, r"expected a real number"),
    (math.nan, {}, r"x=nan"),
    (math.inf, {"finite": True}, r"finite"),
    (0.0, {"low": 0, "low_open": True, "unit": "m"}, r"x=0.0: expected a number > 0 \[m\]"),
    (2.0, {"low": 0, "high": 1}, r"in \[0, 1\]"),
    (1.0, {"low": 0, "high": 1, "high_open": True}, r"in \[0, 1\)"),
    ("1", {}, r"x='1'"),
])
def test_real_refuses_with_the_value_and_the_range(value, kwargs, match) -> None:
    with pytest.raises(OptionsError, match=match):
        v.real("x", value, **kwargs)


def test_integer_boolean_choice() -> None:
    assert v.integer("n", np.int64(3), 1) == 3 and type(v.integer("n", np.int64(3), 1)) is int
    assert v.integer("n", None, 1, allow_none=True) is None
    for bad, match in ((True, "n=True: expected an integer >= 1"), (0, "n=0: expected an integer >= 1"), (2.0, "n=2.0"), (9, "<= 5")):
        with pytest.raises(OptionsError, match=match):
            v.integer("n", bad, 1, maximum=5)
    assert v.boolean("b", np.bool_(True)) is True
    with pytest.raises(OptionsError, match="b=1: expected True or False"):
        v.boolean("b", 1)
    assert v.choice("m", "gps", ("gps", "pinv")) == "gps"
    with pytest.raises(OptionsError, match=r"m='GPS': expected one of 'gps' \| 'pinv'"):
        v.choice("m", "GPS", ("gps", "pinv"))


def test_array_shapes_finiteness_and_custom_errors() -> None:
    np.testing.assert_array_equal(v.array("q", [1, 2, 3], (3,)), [1.0, 2.0, 3.0])
    assert v.array("p", np.zeros((4, 2)), (None, 2)).shape == (4, 2)
    with pytest.raises(OptionsError, match=r"q='array of shape \(2,\)': expected a finite \(3,\) array \[rad\]"):
        v.array("q", [1, 2], (3,), unit="rad")
    with pytest.raises(OptionsError, match="finite"):
        v.array("q", [1, np.nan, 3], (3,))
    with pytest.raises(OptionsError, match="q=\\[\\[1\\], 2\\]"):
        v.array("q", [[1], 2], (2,))

    class Mine(PlanarRedundantError):
        def __init__(self, name, value, expected):
            super().__init__(f"{name}: {expected}")

    with pytest.raises(Mine, match="p: a finite"):
        v.array("p", "text", (2,), error=Mine)


def test_integer_takes_the_callers_wording_of_what_is_expected() -> None:
    """``expected=`` replaces the range in the message, for refused types and values alike; the range still applies."""
    for bad in (-1, 2.0, np.bool_(True)):
        with pytest.raises(OptionsError, match=r"=.*: expected a via point index in \[0, 4\]$"):
            v.integer("i", bad, 0, maximum=4, expected="a via point index in [0, 4]")
    assert v.integer("i", np.uint8(4), 0, maximum=4, expected="a via point index") == 4
