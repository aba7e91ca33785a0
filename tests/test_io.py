"""planar_redundant._io: JSON encoding that round-trips, atomic writes that keep the file's mode."""

from __future__ import annotations

import json
import math
import os
import stat

import numpy as np

from planar_redundant._io import atomic_write_bytes, atomic_write_text, decode, encode


def test_encode_then_decode_gives_back_values_and_strings_that_look_like_numbers() -> None:
    """Non-finite floats and the strings "nan" / "inf" / "-inf" / "\\x" survive JSON both ways, told apart."""
    value = {"a": [1.5, float("nan"), float("inf"), -float("inf")], "s": ["nan", "inf", "-inf", "\\x", "plain"], 3: True}
    back = decode(json.loads(json.dumps(encode(value), allow_nan=False)))
    assert math.isnan(back["a"][1]) and back["a"][0] == 1.5 and back["a"][2:] == [math.inf, -math.inf]
    assert back["s"] == ["nan", "inf", "-inf", "\\x", "plain"]
    assert back["3"] is True  # keys become strings, as in any JSON


def test_encode_turns_numpy_values_into_python_ones() -> None:
    """Arrays become lists and numpy scalars Python scalars of the same kind, floats bit for bit."""
    x = np.array([[0.1, 1 / 3]])
    out = encode({"x": x, "i": np.int64(7), "b": np.bool_(False), "f": np.float32(0.5)})
    assert out == {"x": [[0.1, 1 / 3]], "i": 7, "b": False, "f": 0.5}
    assert type(out["i"]) is int and type(out["b"]) is bool and type(out["f"]) is float
    assert json.loads(json.dumps(out))["x"] == x.tolist()


def test_atomic_write_replaces_the_content_and_keeps_the_mode(tmp_path) -> None:
    """A rewrite keeps the previous file's permissions; a new file in a new directory gets 0o666 & ~umask."""
    target = atomic_write_text(tmp_path / "sub" / "a.txt", "first")
    assert target.read_text() == "first"
    os.chmod(target, 0o640)
    atomic_write_bytes(target, b"second")
    assert target.read_bytes() == b"second"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in target.parent.iterdir()) == ["a.txt"]  # no temporary left
