"""Cyclic drift study: pinv drifts (Klein and Huang), gps+smooth does not."""

from __future__ import annotations

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.studies.drift import loop_drift, study


def test_loop_drift_by_hand() -> None:
    robot = pr.PlanarRobot.default()
    q = np.zeros((7, 3))  # 2 loops of 4 points (3 arcs)
    q[3] = [0.1, 0.0, 2 * np.pi]  # a whole turn is no drift
    q[6] = [0.1, 0.3, 0.0]
    assert np.allclose(loop_drift(robot, q, 4, 2), [0.1, 0.3])


@pytest.mark.slow
def test_drift_study_on_the_paper_circle() -> None:
    s = study(loops=3)
    assert set(s.drift) == {"pinv", "gps", "gps+smooth"}
    for method, p in s.plans.items():
        assert p.total_error <= 1e-12, method
    assert np.all(s.drift["pinv"] > 1e-5)  # the pseudo-inverse is not integrable
    assert np.all(s.drift["gps+smooth"] == 0.0)
    table = s.to_markdown()
    assert table.count("\n") == 4 and "loop 3 drift" in table
    fig = s.plot()
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 3
