"""Continuous joints along the path: stored as the motion executes them, whole turns on a closed loop.

A base joint without limits that follows a circle around the base turns once per loop. Oracles of
this file's own: the motion sampled at its via points and densely (Pinocchio's forward kinematics of
a model built here), D_j summed here from the executed joints (eq. 8: squared steps from q_init).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf

URDF = planar_chain_urdf([0.3, 0.3, 0.3, 0.2], joint_types=["continuous", "revolute", "revolute", "revolute"])


@pytest.fixture(scope="module")
def arm() -> pr.PlanarRobot:
    return pr.PlanarRobot.from_urdf(URDF)


@pytest.mark.parametrize("cyclic", [None, False], ids=["loop-tied", "free"])
def test_a_loop_around_the_base_turns_the_base_joint_once(arm: pr.PlanarRobot, cyclic: bool | None) -> None:
    path = pr.paths.circle((0.0, 0.0), 0.8, n=20, duration=5.0)
    plan = pr.plan(arm, path, seed=0, cyclic=cyclic)
    assert plan.success, plan.message
    # plan.q is what the arm executes: the motion passes exactly these values at the via points.
    executed = plan.sample(plan.times)[0]
    np.testing.assert_allclose(executed, plan.q, atol=1e-12)
    steps = np.diff(np.vstack([plan.q_init, executed]), axis=0)
    assert np.abs(steps[1:]).max() < 0.5  # no whole-turn jump, no reconfiguration between via points
    assert plan.terms["D_j"] == pytest.approx(float(np.sum(steps**2)), rel=1e-12)
    turned = executed[-1, 0] - executed[0, 0]
    assert abs(turned) > 5.0  # the base goes round (a little less than a turn when the ends are free)
    if cyclic is None:
        # Tied: the arm comes back to the same pose, the base one whole turn further.
        assert turned == pytest.approx(2 * np.pi, abs=1e-9)
        np.testing.assert_allclose(executed[-1, 1:], executed[0, 1:], atol=1e-9)
    assert plan.inserted is None or not plan.inserted.any()  # no detour for the deviation bound
    # The tip within the 1 mm bound along the motion (Pinocchio on its own model, 1 kHz, offset).
    model = pin.buildModelFromXML(URDF)
    data, frame = model.createData(), model.getFrameId("tool0")
    t = np.arange(3.7e-4, plan.duration, 1e-3)
    tip = []
    for q in plan.sample(t)[0]:
        config = np.concatenate([[np.cos(q[0]), np.sin(q[0])], q[1:]])  # a continuous joint: (cos, sin)
        pin.framesForwardKinematics(model, data, config)
        tip.append(data.oMf[frame].translation[:2].copy())
    assert np.abs(np.linalg.norm(np.array(tip), axis=1) - 0.8).max() <= 1e-3 + 1e-9


@pytest.mark.parametrize("cyclic", [True, None], ids=["asked", "detected"])
def test_loops_are_tied_also_when_the_joint_limits_are_active(cyclic: bool | None) -> None:
    """The shipped arm on two loops of a circle whose smoothing meets the joint limits (the SLSQP fallback): the
    arm is back where it started after every loop, measured on the executed motion at the loops' ends."""
    robot = pr.PlanarRobot.default()
    path = pr.paths.circle((0.3, 0.3), 0.4, n=20, duration=8.0, loops=2)
    plan = pr.plan(robot, path, seed=0, cyclic=cyclic)
    (smooth,) = [s for s in plan.stages if s.method == "smooth"]
    assert "limits active" in smooth.exit_reason  # the case of the fallback
    assert plan.success, plan.message
    user = np.ones(len(plan.q), bool) if plan.inserted is None else ~plan.inserted
    ends = plan.sample(plan.times[user][[0, 19, 38]])[0]
    np.testing.assert_allclose(ends[1], ends[0], atol=1e-9)
    np.testing.assert_allclose(ends[2], ends[0], atol=1e-9)
