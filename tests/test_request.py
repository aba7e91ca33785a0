"""PlanRequest: plan()'s arguments checked once, normalised, and frozen."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.errors import OptionsError
from planar_redundant.planning.request import DEFAULT_PS_OPTIONS, PlanRequest, ps_limits

ARGUMENTS = dict(
    formulation="sequential", weights=(0.4, 0.1, 0.3, 0.2), q_init=None, seed=7, ga_options=None, ps_options=None,
    phi=pr.paper.PHI, elbow="up", tolerance=1e-9, restarts=3, cyclic=None, deviation="auto", velocity=None,
    acceleration=None, progress=None,
)


def _request(robot: pr.PlanarRobot, method: str = "gps", **changes: object) -> PlanRequest:
    return PlanRequest.from_arguments(robot, pr.paper.line_path(), method, **{**ARGUMENTS, **changes})


def test_a_request_is_normalised_and_cannot_be_changed(paper_robot: pr.PlanarRobot) -> None:
    """Weights become Weights, q_init None the neutral configuration, the search limits are filled in; fields are read-only."""
    req = _request(paper_robot)
    assert req.weights == pr.paper.LINE_WEIGHTS
    np.testing.assert_array_equal(req.q_init, paper_robot.neutral())
    assert req.ps_options == ps_limits(DEFAULT_PS_OPTIONS, paper_robot.n_joints) and req.ps_options.max_iterations is not None
    assert req.seed_value == 7 and req.phi_values is None  # phi is the analytic method's only
    with pytest.raises(dataclasses.FrozenInstanceError):
        req.method = "pinv"  # type: ignore[misc]


def test_each_run_of_one_request_draws_the_same_stream(paper_robot: pr.PlanarRobot) -> None:
    """An int seed gives every run a fresh generator with the same draws; a Generator is used as it is."""
    req = _request(paper_robot)
    np.testing.assert_array_equal(req.rng().uniform(size=5), req.rng().uniform(size=5))
    generator = np.random.default_rng(1)
    assert _request(paper_robot, seed=generator).rng() is generator
    assert _request(paper_robot, seed=generator).seed_value is None


def test_the_analytic_phi_is_checked_and_evaluated_in_the_request(paper_robot: pr.PlanarRobot) -> None:
    """The cubic (start, end) becomes one angle per via point from start to end [rad]; a bad phi is refused before planning."""
    req = _request(paper_robot, "analytic")
    assert req.phi_values.shape == (20,)
    np.testing.assert_allclose(req.phi_values[[0, -1]], pr.paper.PHI, atol=1e-15)
    with pytest.raises(OptionsError, match=r"phi='left': expected \(start, end\) \[rad\], an \(n,\) array \[rad\] or 'radial'"):
        _request(paper_robot, "analytic", phi="left")


def test_the_first_bad_argument_is_the_one_reported(paper_robot: pr.PlanarRobot) -> None:
    """Checks run in plan()'s order: the method before the tolerance, the tolerance before the seed."""
    with pytest.raises(OptionsError, match="method="):
        _request(paper_robot, "gpss", tolerance=-1.0, seed=-1)
    with pytest.raises(OptionsError, match=r"tolerance=-1\.0"):
        _request(paper_robot, tolerance=-1.0, seed=-1)
    with pytest.raises(OptionsError, match="seed=-1"):
        _request(paper_robot, seed=-1)


def test_retiming_limits_are_recorded_per_joint(paper_robot: pr.PlanarRobot) -> None:
    """velocity and acceleration given as one number become one limit per joint; without them no retiming is asked for."""
    req = _request(paper_robot, velocity=2.0, acceleration=5.0)
    assert req.limits["retime_velocity"] == [2.0] * 3 and req.limits["retime_acceleration"] == [5.0] * 3
    assert "retime_velocity" not in _request(paper_robot).limits
