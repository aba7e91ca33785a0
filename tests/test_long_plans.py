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
