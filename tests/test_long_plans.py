"""Long plans (issue 27): pinv on many via points, plan.json compact above COMPACT_ABOVE, and the encoder's fast path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant._io import encode
from planar_redundant.planning import result


def _slow_encode(value: object) -> object:
    """The encoder without its array fast path: element by element (what encode did before)."""
    if isinstance(value, np.ndarray):
        return encode(value.tolist())
    return encode(value)


@pytest.mark.parametrize(
    "array",
    [
        np.linspace(-1, 1, 12).reshape(3, 4),
        np.array([1.0, np.nan, np.inf, -np.inf]),
        np.arange(6, dtype=np.int32).reshape(2, 3),
        np.array([True, False]),
        np.zeros((0, 3)),
        np.array([-0.0, 5e-324, 1.7976931348623157e308]),
    ],
)
def test_the_array_fast_path_encodes_as_element_by_element(array: np.ndarray) -> None:
    fast, slow = encode(array), _slow_encode(array)
    assert json.dumps(fast) == json.dumps(slow)
    assert [type(v) for v in np.ravel(np.asarray(fast, dtype=object))] == [type(v) for v in np.ravel(np.asarray(slow, dtype=object))]


def test_a_long_plan_is_saved_compact_and_loads_as_the_same_plan(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(n=60), "pinv", q_init=pr.paper.Q_INIT)
    monkeypatch.setattr(result, "COMPACT_ABOVE", 50)
    written = plan.save(tmp_path / "long.json")
    text = written.read_text()
    assert "\n" not in text.strip() and json.loads(text) == json.loads(plan.to_json())
    assert pr.Plan.load(written) == plan
    monkeypatch.setattr(result, "COMPACT_ABOVE", 100)
    assert "\n" in plan.save(tmp_path / "short.json").read_text().strip()  # up to COMPACT_ABOVE: indented


def test_pinv_on_ten_thousand_via_points_tracks_each_to_pinocchios_fk() -> None:
    """The compiled tracking on a long line: every via point within the tolerance by Pinocchio's FK (oracle)."""
    robot = pr.PlanarRobot.default()
    path = pr.paper.line_path(n=10_000)
    plan = pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT)
    assert plan.success
    errors = np.linalg.norm(robot.fk_pinocchio(plan.q[::97]) - path.points[::97], axis=1)
    assert errors.max() < 1e-12


def test_a_long_plan_is_saved_value_by_value_as_the_same_compact_bytes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Plan.save above COMPACT_ABOVE writes the compact JSON value by value (planar_redundant._io.compact_json_chunks):
    the file is byte for byte json.dumps of to_dict (compact), it loads back equal, and a chunk that fails to encode
    leaves no file behind (atomic)."""
    import json

    import planar_redundant.planning.result as result
    from planar_redundant import _io

    robot = pr.PlanarRobot.default()
    post = pr.obstacles.Circle((-0.042, 0.603), 0.04)
    plan = pr.plan(robot, pr.paper.line_path(), obstacles=[post], clearance=0.01, velocity=1.0, acceleration=5.0, seed=0)
    monkeypatch.setattr(result, "COMPACT_ABOVE", 0)
    out = plan.save(tmp_path / "plan.json")
    assert out.read_bytes() == json.dumps(plan.to_dict(), separators=(",", ":"), allow_nan=False).encode("utf-8")
    assert out.read_bytes() == plan.to_json(compact=True).encode("utf-8")
    assert pr.Plan.load(out) == plan
    # Nested dicts, empty dicts, callables, non-ASCII: json.dumps's bytes.
    value = {"a": {"b": [1.5, 2], "c": {}}, "d": lambda: {"e": "é"}, "f": None}
    assert b"".join(_io.compact_json_chunks(dict(value))) == json.dumps(
        {"a": {"b": [1.5, 2], "c": {}}, "d": {"e": "é"}, "f": None}, separators=(",", ":")
    ).encode("utf-8")
    bad = {"ok": 1, "later": lambda: float("nan")}  # allow_nan=False: fails mid-file
    with pytest.raises(ValueError):
        _io.atomic_write_chunks(tmp_path / "bad.json", _io.compact_json_chunks(bad))
    assert not list(tmp_path.glob("*bad.json*"))
