"""Inputs at the numeric edge and input checks of every public function.

Each bad input must be refused with our own error (a PlanarRedundantError subclass)
whose message names the expected shape or the choices; no numpy broadcasting error,
IndexError, KeyError, TypeError or AttributeError may reach a user. Numeric edges
(via points on the outer reach, at the base, two points, 2000 points, pauses) must
give a plan that tracks the path, or a documented refusal. Plan files are written
atomically: a failed save leaves the previous file intact and no temporary file.
"""

from __future__ import annotations

import json
import os
import stat
import xml.etree.ElementTree as ET
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant._io import atomic_write_text
from planar_redundant.errors import InvalidPathError, OptionsError, PlanarRedundantError, UnreachableError, URDFError
from planar_redundant.model import urdf
from planar_redundant.optim import GAOptions, PatternSearchOptions
from planar_redundant.paths import analytic
from planar_redundant.paths import path as paths
from planar_redundant.planning import pinv, smooth
from planar_redundant.planning.fitness import Fitness, Weights, check_weights
from planar_redundant.planning.result import Plan, Stage
from planar_redundant.studies import drift, paper

TINY_GA = GAOptions(population_size=12, elite_count=1, max_generations=4)
ACCURATE = 1e-12  # [m]


def _plan(robot: pr.PlanarRobot, path: pr.Path, method: str, **kw: Any) -> pr.Plan:
    kw.setdefault("seed", 0)
    kw.setdefault("ga_options", TINY_GA)
    kw.setdefault("deviation", None)  # these tests are about the via points themselves
    return pr.plan(robot, path, method, **kw)


# -- numeric edges ---------------------------------------------------------------------------
@pytest.mark.parametrize("formulation", pr.FORMULATIONS)
@pytest.mark.parametrize("method", ["gps", "gps+smooth"])
def test_via_points_exactly_on_the_outer_reach_are_tracked(robot: pr.PlanarRobot, method: str, formulation: str) -> None:
    """r = 1.0 m for the paper arm: the only solution is the stretched arm (a singularity).
    The GPS restarts from that configuration; the smooth stage's projection survives the
    singular J J^T (it used to raise LinAlgError)."""
    path = paths.circle((0.0, 0.0), 1.0, 7)
    assert np.allclose(np.linalg.norm(path.points - robot.base, axis=1), robot.reach()[1], rtol=0, atol=1e-15)
    p = _plan(robot, path, method, formulation=formulation)
    assert p.success, p.message
    assert p.errors.max() <= ACCURATE
    assert np.all(robot.within_limits(p.q))


def test_outer_reach_by_the_analytic_method_and_just_beyond(robot: pr.PlanarRobot) -> None:
    on = paths.line((1.0, 0.0), (0.0, 1.0), 2)  # both end points on r = 1
    p = _plan(robot, on, "analytic", phi="radial")
    assert p.success and p.errors.max() <= ACCURATE
    np.testing.assert_allclose(p.q[:, 1:], 0.0, atol=1e-7)  # stretched
    beyond = paths.from_points([[0.5, 0.5], [1.0 + 1e-6, 0.0]])
    with pytest.raises(UnreachableError, match=r"1 via point\(s\) outside the workspace 0\.0000 m <= r <= 1\.0000 m .*#1 at r=1\.0000") as info:
        _plan(robot, beyond, "gps")
    assert info.value.indices == (1,)


def test_outer_reach_of_an_arm_with_a_hole_and_its_inner_boundary() -> None:
    """Links 0.6 / 0.2 / 0.1 m reach 0.3 <= r <= 0.9: both boundaries are singular and tracked."""
    arm = pr.PlanarRobot.from_urdf(urdf.planar_chain_urdf([0.6, 0.2, 0.1]))
    assert arm.reach() == pytest.approx((0.3, 0.9), abs=1e-15)
    for radius in (0.3, 0.9):
        p = _plan(arm, paths.circle((0.0, 0.0), radius, 6), "gps")
        assert p.success and p.errors.max() <= ACCURATE, (radius, p.message)


@pytest.mark.parametrize("method", ["pinv", "gps", "gps+smooth", "analytic"])
def test_via_point_at_the_base(robot: pr.PlanarRobot, method: str) -> None:
    """r = 0: inside the paper arm's workspace (inner radius 0), reached by a folded arm."""
    path = paths.from_points([[0.0, 0.0], [0.3, 0.3]])
    p = _plan(robot, path, method, q_init=pr.paper.Q_INIT, phi="radial")
    assert p.success and p.errors.max() <= ACCURATE, p.message


@pytest.mark.parametrize("formulation", pr.FORMULATIONS)
@pytest.mark.parametrize("method", pr.METHODS)
def test_a_path_of_two_points(robot: pr.PlanarRobot, method: str, formulation: str) -> None:
    path = paths.line((0.6, 0.2), (0.2, 0.6), 2)
    p = _plan(robot, path, method, formulation=formulation, q_init=pr.paper.Q_INIT)
    assert p.q.shape == (2, 3) and p.positions.shape == (2, 2)
    if method != "ga":
        assert p.success and p.errors.max() <= ACCURATE, p.message
    if method == "analytic":
        # With two via points the default (start, end) phi is also the per-point array: the same angles.
        turn = robot.orientation(p.q) - np.array(pr.paper.PHI)
        np.testing.assert_allclose(np.remainder(turn + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-12)


def test_the_neutral_start_of_the_paper_arm_is_singular_and_pinv_copes(robot: pr.PlanarRobot) -> None:
    """q_init defaults to neutral = 0, the stretched (singular) arm: the damped step along the lost
    direction is ~ e / sigma_min; without the step cap pinv threw the joints to their limits
    and ended 1 m off target."""
    assert np.array_equal(robot.neutral(), np.zeros(3))
    p = _plan(robot, paths.line((0.6, 0.2), (0.2, 0.6), 5), "pinv")
    assert p.success and p.errors.max() <= ACCURATE, p.message
    q, _ = pinv.track(robot, np.array([[0.6, 0.2]]), np.zeros(3), damping=0.0)  # undamped: J J^T singular at the start
    assert np.linalg.norm(robot.fk(q[0]) - [0.6, 0.2]) <= ACCURATE


@pytest.mark.slow
@pytest.mark.parametrize("method", ["pinv", "gps"])
def test_two_thousand_via_points(robot: pr.PlanarRobot, method: str) -> None:
    path = pr.paper.line_path(n=2000)
    p = _plan(robot, path, method, q_init=pr.paper.Q_INIT, ga_options=GAOptions(population_size=8, elite_count=1, max_generations=2))
    assert p.q.shape == (2000, 3)
    assert p.success and p.errors.max() <= 1e-11, p.message


def test_duplicated_consecutive_points_need_explicit_times_and_then_plan(robot: pr.PlanarRobot) -> None:
    """A pause: refused with times following arc length (message tells what to do), planned with times."""
    pts = [[0.5, 0.2], [0.5, 0.2], [0.3, 0.5]]
    with pytest.raises(InvalidPathError, match=r"via points 0 and 1 coincide at \[0\.5, 0\.2\]: .* give explicit times \(times=, or a third CSV column"):
        paths.from_points(pts)
    path = paths.from_points(pts, times=[0.0, 1.0, 2.0])
    for method in ("gps", "gps+smooth", "pinv"):
        p = _plan(robot, path, method, q_init=pr.paper.Q_INIT)
        assert p.success and p.errors.max() <= ACCURATE, (method, p.message)


def test_a_circle_of_radius_zero_or_below_resolution_is_refused() -> None:
    """radius 0 is refused (see test_paths); so is a radius so small that every via point is the centre."""
    with pytest.raises(InvalidPathError, match=r"radius=5e-324: expected a positive radius"):
        paths.circle((0.3, 0.4), 5e-324)
    with pytest.raises(InvalidPathError, match=r"radius=1e-17: expected a positive radius"):
        paths.circle((0.3, 0.4), 1e-17)
    with pytest.raises(InvalidPathError, match=r"radius=-0.0: expected a positive radius"):
        paths.circle((0.3, 0.4), -0.0)
    assert paths.circle((0.0, 0.0), 1e-9).n == 20


LIMITED = [(0.5, 1.0), (-2.0, -1.5), (0.2, 0.4)]  # zero is outside every range


@pytest.mark.parametrize("k", range(3))
def test_joint_limits_that_exclude_q_init_name_the_joint(k: int) -> None:
    arm = pr.PlanarRobot.from_urdf(urdf.planar_chain_urdf([0.4, 0.3, 0.3], limits=LIMITED))
    q = np.array([np.mean(lim) for lim in LIMITED])
    q[k] = 0.0
    lo, hi = LIMITED[k]
    expected = rf"q_init=.*: expected a configuration inside the joint limits: joint_{k + 1}=0 rad is outside \[{lo:g}, {hi:g}\] rad"
    with pytest.raises(OptionsError, match=expected):
        _plan(arm, paths.line((0.3, 0.3), (0.4, 0.3), 2), "gps", q_init=q)
    # Without q_init the neutral configuration is moved into the limits, and the plan respects them.
    p = _plan(arm, paths.line((0.3, 0.3), (0.4, 0.3), 2), "gps")
    assert np.all(arm.within_limits(p.q)) and np.all(arm.within_limits(p.q_init))


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        ((0.4, 0.1, 0.3, 0.199), r"C1 \+ C2 \+ C3 \+ C4 = 1 as the paper requires \(they sum to 0\.999\)"),
        ((0.5, 0.5, 0.5, -0.5), r"four finite non-negative numbers"),
        ((np.nan, 0.5, 0.5, 0.0), r"four finite non-negative numbers"),
        ((np.inf, 0.0, 0.0, 0.0), r"four finite non-negative numbers"),
        ((1.0, 0.0, 0.0, -np.inf), r"four finite non-negative numbers"),
        ("1000", r"weights='1000': expected four numbers"),
        ((0.5, 0.5), r"expected four numbers \(C1, C2, C3, C4\)"),
        (("a", 0, 0, 1), r"expected four numbers"),
        ({"C1": 1.0}, r"expected four numbers"),
        (None, r"weights=None: expected four numbers"),
    ],
    ids=["sum-0.999", "negative", "nan", "inf", "-inf", "string", "two", "text", "dict", "none"],
)
def test_weights_are_refused_by_value(robot: pr.PlanarRobot, weights: Any, match: str) -> None:
    with pytest.raises(OptionsError, match=match):
        _plan(robot, paths.line((0.6, 0.2), (0.2, 0.6), 2), "ga", weights=weights)


def test_weights_accept_rounding_and_are_stored_as_floats() -> None:
    w = check_weights((0.1, 0.2, 0.3, 0.4 + 1e-12))  # sums to 1 within 1e-9
    assert all(type(v) is float for v in w.as_tuple())
    assert Weights(1, 0, 0, 0).as_tuple() == (1.0, 0.0, 0.0, 0.0) and type(Weights(1, 0, 0, 0).C1) is float
    with pytest.raises(OptionsError, match=r"weights=\('0\.4', '0\.1', '0\.3', '0\.2'\): expected four real numbers"):
        Weights("0.4", "0.1", "0.3", "0.2")  # used to be accepted and then break the fitness


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("population_size", 0, r"population_size=0: expected an integer >= 1"),
        ("max_generations", 0, r"max_generations=0: expected an integer >= 1"),
        ("elite_count", -1, r"elite_count=-1"),
        ("crossover_fraction", np.inf, r"crossover_fraction=inf"),
        ("mutation_scale", np.nan, r"mutation_scale=nan"),
        ("time_limit", np.nan, r"time_limit=nan"),
    ],
)
def test_ga_options_out_of_range_never_reach_the_planner(field: str, value: Any, match: str) -> None:
    """GAOptions refuses them on construction (OptionsError, our root), before any plan."""
    with pytest.raises(OptionsError, match=match) as info:
        GAOptions(**{field: value})
    assert isinstance(info.value, PlanarRedundantError)


# -- NaN and inf anywhere --------------------------------------------------------------------
NAN_INF = [np.nan, np.inf, -np.inf]


@pytest.mark.parametrize("bad", NAN_INF, ids=["nan", "inf", "-inf"])
def test_nan_and_inf_are_refused_everywhere(robot: pr.PlanarRobot, bad: float) -> None:
    line = paths.line((0.6, 0.2), (0.2, 0.6), 3)
    cases: list[tuple[Callable[[], Any], type[Exception], str]] = [
        (lambda: _plan(robot, line, "gps", q_init=[bad, 0.0, 0.0]), OptionsError, r"q_init=.*: expected finite joint values"),
        (lambda: _plan(robot, line, "gps", weights=[bad, 0.0, 0.0, 1.0]), OptionsError, r"weights=.*: expected four finite non-negative"),
        (lambda: _plan(robot, line, "analytic", phi=(bad, 1.0)), OptionsError, r"phi=.*: expected \(start, end\) \[rad\], a finite \(3,\) array"),
        (lambda: _plan(robot, line, "analytic", phi=[0.1, bad, 0.2]), OptionsError, r"phi=.*: expected \(start, end\) \[rad\], a finite \(3,\) array"),
        (lambda: _plan(robot, line, "gps", tolerance=bad), OptionsError, r"tolerance=.*: expected a positive finite error"),
        (lambda: GAOptions(crossover_fraction=bad), OptionsError, r"crossover_fraction="),
        (lambda: PatternSearchOptions(initial_mesh_size=bad), OptionsError, r"initial_mesh_size="),
        (lambda: paths.from_points([[0.0, 0.0], [bad, 1.0]]), InvalidPathError, r"via points \[1\] contain NaN or inf"),
        (lambda: paths.line((0.0, 0.0), (1.0, 0.0), duration=bad), InvalidPathError, r"duration=.*: expected a (finite number|positive time)"),
        (lambda: paths.circle((0.0, 0.0), 0.1, duration=bad), InvalidPathError, r"duration=.*: expected a (finite number|positive time)"),
        (lambda: paths.circle((0.0, 0.0), 0.1, start_angle=bad), InvalidPathError, r"start_angle=.*: expected a finite number"),
        (lambda: paths.Path([[0.0, 0.0], [1.0, 1.0]], [0.0, bad]), InvalidPathError, r"times contain NaN or inf|strictly increasing"),
        (lambda: paths.cubic_rest_to_rest(0.0, 1.0, [0.0, bad]), InvalidPathError, r"expected \(n,\) finite increasing times"),
        (lambda: robot.check_reachable([[0.5, bad]]), InvalidPathError, r"via points \[0\] contain NaN or inf"),
        (lambda: robot.check_reachable([[0.5, 0.5]], tol=bad), OptionsError, r"tol=.*: expected a finite number >= 0"),
        (lambda: robot.within_limits(np.zeros(3), tol=bad), OptionsError, r"tol=.*: expected a finite number >= 0"),
        (lambda: robot.to_world([bad, 0.0]), OptionsError, r"p=.*: expected finite plane coordinates"),
        (lambda: robot.to_plane([0.0, bad, 0.0]), OptionsError, r"x=.*: expected finite world coordinates"),
        (lambda: robot.pin_configuration([0.0, bad, 0.0]), OptionsError, r"q=.*: expected finite joint values"),
        (lambda: analytic.solve_points(robot, [[0.5, bad]], phi=0.0), OptionsError, r"points=.*: expected a finite \(n, 2\) array"),
        (lambda: analytic.solve_points(robot, [[0.5, 0.5]], phi=bad), OptionsError, r"phi=.*: expected a finite scalar or \(1,\) array"),
        (lambda: pinv.track(robot, [[0.5, bad]], np.zeros(3)), OptionsError, r"targets=.*: expected a finite \(n, 2\) array"),
        (lambda: pinv.track(robot, [[0.5, 0.5]], [bad, 0.0, 0.0]), OptionsError, r"q_init=.*: expected finite \(3,\) joint values"),
        (lambda: pinv.track(robot, [[0.5, 0.5]], np.zeros(3), damping=bad), OptionsError, r"damping=.*: expected a finite number >= 0"),
        (lambda: Fitness(robot, [[0.5, bad]], np.zeros(3), (1, 0, 0, 0)), OptionsError, r"targets=.*: expected a finite \(n, 2\) array"),
        (lambda: Fitness(robot, [[0.5, 0.5]], [0.0, bad, 0.0], (1, 0, 0, 0)), OptionsError, r"q_init=.*: expected finite \(3,\) joint values"),
        (lambda: smooth.project_onto_targets(robot, np.full((1, 3), bad), np.zeros((1, 2))), OptionsError, r"q=.*: expected a finite \(n, 3\) array"),
        (lambda: urdf.planar_chain_urdf([0.3, 0.3], base_xyz=(0.0, bad, 0.0)), OptionsError, r"base_xyz=.*: expected three finite numbers"),
        (lambda: urdf.planar_chain_urdf([0.3, 0.3], limits=[(0.0, bad), (0.0, 1.0)]), OptionsError, r"limits=.*: expected 2 finite \(lower, upper\)"),
        (lambda: urdf.planar_chain_urdf([0.3, bad]), OptionsError, r"lengths=.*: expected one or more finite link lengths > 0"),
    ]
    for call, kind, match in cases:
        with pytest.raises(kind, match=match):
            call()


# -- shapes, types and names -----------------------------------------------------------------
@pytest.mark.parametrize(
    ("call", "kind", "match"),
    [
        (lambda r: r.pin_configuration([0.0, 0.0]), OptionsError, r"q='array of shape \(2,\)': expected shape \(\.\.\., 3\)"),
        (lambda r: r.pin_configuration(np.zeros((2, 3))), OptionsError, r"expected one configuration of shape \(3,\)"),
        (lambda r: r.fk_world_pinocchio(np.zeros((2, 3))), OptionsError, r"expected one configuration of shape \(3,\)"),
        (lambda r: r.fk_world_pinocchio([0.0] * 4), OptionsError, r"expected shape \(\.\.\., 3\)"),
        (lambda r: r.to_world(["a", "b"]), OptionsError, r"p=\['a', 'b'\]: expected real numbers of shape \(\.\.\., 2\)"),
        (lambda r: r.check_reachable([[0.5, 0.5]], tol="small"), OptionsError, r"tol='small': expected a finite number >= 0"),
        (lambda r: analytic.solve_points("robot", [[0.5, 0.5]]), OptionsError, r"robot='str': expected a PlanarRobot"),
        (lambda r: pinv.track(r, [0.5, 0.5], np.zeros(3)), OptionsError, r"targets='array of shape \(2,\)': expected a finite \(n, 2\) array"),
        (lambda r: pinv.track(r, [[0.5, 0.5]], np.zeros(2)), OptionsError, r"q_init=.*: expected finite \(3,\) joint values"),
        (lambda r: pinv.track(r, [[0.5, 0.5]], np.zeros(3), max_newton="many"), OptionsError, r"max_newton='many': expected an integer >= 0"),
        (lambda r: Fitness(r, np.zeros(3), np.zeros(3), (1, 0, 0, 0)), OptionsError, r"targets='array of shape \(3,\)': expected a finite \(n, 2\) array"),
        (lambda r: Fitness(r, np.zeros((3, 2)), np.zeros(2), (1, 0, 0, 0)), OptionsError, r"q_init='array of shape \(2,\)': expected finite \(3,\)"),
        (lambda r: _fitness(r).terms(np.zeros((4, 3))), OptionsError, r"Q='array of shape \(4, 3\)': expected shape \(\.\.\., 3, 3\)"),
        (lambda r: _fitness(r).trajectory(np.zeros((4, 8))), OptionsError, r"X='array of shape \(4, 8\)': expected shape \(m, 9\)"),
        (lambda r: _fitness(r).point_errors(np.zeros((2, 5, 3))), OptionsError, r"X='array of shape \(2, 5, 3\)': expected shape \(3, k, 3\)"),
        (lambda r: _fitness(r).point(3, np.zeros(3), [0, 0], 0.0), OptionsError, r"i=3: expected a via point index in \[0, 2\]"),
        (lambda r: _fitness(r).point(-1, np.zeros(3), [0, 0], 0.0), OptionsError, r"i=-1: expected a via point index"),
        (lambda r: _fitness(r).point(1, np.zeros(3), None, None), OptionsError, r"None for the first via point"),
        (lambda r: smooth.project_onto_targets(r, np.zeros((3, 3)), np.zeros((2, 2))), OptionsError, r"targets='array of shape \(2, 2\)': expected a fin"),
        (lambda r: smooth.minimise_displacement(r, np.zeros((3, 3)), np.zeros((3, 2)), np.zeros(2)), OptionsError, r"q_init=.*: expected finite \(3,\)"),
        (lambda r: smooth.minimise_displacement(r, np.zeros((3, 3)), np.zeros((3, 2)), np.zeros(3), ties=[(0, 7)]), OptionsError, r"ties=.*in \[0, 2\]"),
        (lambda r: drift.loop_drift(r, np.zeros((5, 3)), 1, 2), OptionsError, r"points_per_loop=1: expected an integer >= 2"),
        (lambda r: drift.loop_drift(r, np.zeros((5, 3)), 5, 3), OptionsError, r"q='array of shape \(5, 3\)': expected shape \(13, 3\)"),
        (lambda r: drift.loop_drift(r, np.zeros((5, 2)), 3, 2), OptionsError, r"expected shape \(5, 3\)"),
        (lambda r: paper.weights_for("circle"), OptionsError, r"path='str': expected a planar_redundant\.Path"),
        (lambda r: paper.ReproductionTable().plan("line", "gps"), OptionsError, r"\(path, method, formulation\)=.*: expected one of \[\]"),
        (lambda r: paper.reproduce(runs=[("newton", "")]), OptionsError, r"runs=\('newton', ''\): expected \(method, formulation\) pairs, method in"),
        (lambda r: paper.reproduce(runs=[("gps", "both")]), OptionsError, r"formulation in \['', 'radial', 'sequential', 'trajectory'\]"),
        (lambda r: paper.reproduce(seed="zero"), OptionsError, r"seed='zero': expected an integer >= 0"),
        (lambda r: paths.Path.from_dict({"points": [[0, 0], [1, 1]]}), InvalidPathError, r"path data \['points'\]: expected a dict with 'points', 'times'"),
        (lambda r: paths.Path.from_dict([1, 2]), InvalidPathError, r"path data list: expected a dict"),
        (lambda r: paths.Path([[0, 0], [1, 1]], [0, 1], name=5), InvalidPathError, r"name=5: expected a string label"),
        (lambda r: paths.circle((0, 0), 1.0, clockwise="no"), InvalidPathError, r"clockwise='no': expected True or False"),
        (lambda r: paths.circle((0, 0), 1.0, closed="yes"), InvalidPathError, r"closed='yes': expected True or False"),
        (lambda r: paths.cubic_rest_to_rest(0.0, 1.0, ["a", "b"]), InvalidPathError, r"times=\['a', 'b'\]: expected \(n,\) finite increasing times"),
        (lambda r: urdf.leaf_links("<robot/>"), URDFError, r"root=str: expected the <robot> element"),
        (lambda r: pr.PlanarRobot.from_model("model"), OptionsError, r"model='str': expected a pinocchio\.Model"),
        (lambda r: pr.PlanarRobot.from_example_robot_data(["ur5"]), OptionsError, r"name=\['ur5'\]: expected one of example-robot-data's robots"),
    ],
)
def test_bad_arguments_are_refused_with_the_expected_shape_or_choices(robot: pr.PlanarRobot, call: Callable, kind: type, match: str) -> None:
    with pytest.raises(kind, match=match):
        call(robot)


def _fitness(robot: pr.PlanarRobot) -> Fitness:
    return Fitness(robot, [[0.5, 0.2], [0.4, 0.3], [0.3, 0.4]], pr.paper.Q_INIT, (0.4, 0.1, 0.3, 0.2))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": "abc"}, r"seed='abc': expected a non-negative int, a numpy\.random\.Generator or None"),
        ({"seed": -1}, r"seed=-1: expected a non-negative int"),
        ({"seed": 1.5}, r"seed=1\.5: expected a non-negative int"),
        ({"q_init": [[1.0], [1.0, 2.0]]}, r"q_init=.*: expected \(3,\) joint values for \['joint_1', 'joint_2', 'joint_3'\]"),
        ({"q_init": ["a", "b", "c"]}, r"q_init=.*: expected \(3,\) joint values"),
        ({"q_init": np.zeros((1, 3))}, r"q_init=.*: expected \(3,\) joint values"),
        ({"method": "analytic", "phi": [[1.0], [1.0, 2.0]]}, r"phi=.*: expected \(start, end\) \[rad\], a finite \(2,\) array \[rad\] or 'radial'"),
        ({"elbow": "sideways"}, r"elbow='sideways': expected 'up' or 'down'"),
        ({"cyclic": "yes"}, r"cyclic='yes': expected True, False or None"),
        ({"progress": 5}, r"progress='int': expected a callable"),
        ({"tolerance": True}, r"tolerance=True: expected a positive finite error"),
        ({"ps_options": {"poll_method": "2N"}}, r"ps_options='dict': expected a PatternSearchOptions"),
        ({"formulation": "all"}, r"formulation='all': expected one of \['sequential', 'trajectory'\]"),
        ({"method": ["gps"]}, r"method=\['gps'\]: expected one of \['analytic', 'ga', 'gps', 'pinv', 'gps\+smooth'\]"),
    ],
    ids=["seed-str", "seed-negative", "seed-float", "q_init-ragged", "q_init-text", "q_init-2d", "phi-ragged", "elbow",
         "cyclic", "progress", "tolerance-bool", "ps_options-dict", "formulation", "method-list"],
)
def test_plan_refuses_bad_arguments_by_name(robot: pr.PlanarRobot, kwargs: dict, match: str) -> None:
    kwargs = {"method": "gps", **kwargs}
    with pytest.raises(OptionsError, match=match):
        pr.plan(robot, paths.line((0.6, 0.2), (0.2, 0.6), 2), ga_options=TINY_GA, **kwargs)


@pytest.mark.parametrize(
    ("source", "match"),
    [
        (123, r"urdf=int: expected a path to a \.urdf file or the URDF XML as a string"),
        (None, r"urdf=NoneType: expected a path"),
        ("", r"empty URDF: expected a path to a \.urdf file or the URDF XML"),
        ("x" * 5000, r"^'x{120}'\.\.\.: URDF file not found"),  # stat() would raise ENAMETOOLONG
        ("no\x00file", r"URDF file not found"),
        (b"\xff\xfe<robot/>", r"URDF bytes are not UTF-8 text"),
        ('<?xml version="1.0" encoding="bogus"?><robot name="r"/>', r"malformed XML|no <link>"),
        (
            '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            '<axis/><limit lower="-1" upper="1"/></joint></robot>',
            r"joint 'j' <axis>: missing attribute 'xyz'",
        ),
    ],
    ids=["int", "none", "empty", "long-string", "nul", "bad-bytes", "bad-encoding", "axis-without-xyz"],
)
def test_urdf_sources_are_refused_with_our_error(source: Any, match: str) -> None:
    with pytest.raises(URDFError, match=match):
        pr.PlanarRobot.from_urdf(source)


def test_urdf_bytes_load_and_package_dirs_as_one_path(tmp_path) -> None:
    text = urdf.planar_chain_urdf([0.3, 0.2])
    arm = pr.PlanarRobot.from_urdf(text.encode("utf-8"), package_dirs=str(tmp_path))
    assert arm.n_joints == 2 and arm.package_dirs == [str(tmp_path)]  # not one directory per character


def test_a_single_slider_along_any_direction_is_planar() -> None:
    """Parallel sliders span a line and lie in some plane: a slider along (1, 1, 1) used to be
    refused as not planar (the normal was a world axis not perpendicular to it)."""
    d = np.ones(3) / np.sqrt(3)
    xml = (
        '<robot name="s"><link name="base_link"/><link name="carriage"/><link name="tool0"/>'
        f'<joint name="slide" type="prismatic"><parent link="base_link"/><child link="carriage"/><axis xyz="{d[0]} {d[1]} {d[2]}"/>'
        '<limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>'
        '<joint name="tip" type="fixed"><parent link="carriage"/><child link="tool0"/><origin xyz="0.1 0.2 0.3"/></joint></robot>'
    )
    arm = pr.PlanarRobot.from_urdf(xml)
    assert abs(arm.normal @ d) < 1e-12
    q = np.array([[-0.4], [0.1], [0.5]])
    np.testing.assert_allclose(arm.to_world(arm.fk(q)), [arm.fk_world_pinocchio(qi) for qi in q], atol=1e-14)


# -- every public function: garbage in, our error (or a result) out -------------------------------
GARBAGE = [None, "x", [[1.0], [1.0, 2.0]], np.nan, -1, object(), np.zeros((2, 7)), True, {}, b"\x00"]
GARBAGE_IDS = ["none", "str", "ragged", "nan", "minus1", "object", "zeros27", "true", "dict", "bytes"]


def _public_calls(robot: pr.PlanarRobot) -> list[tuple[str, Callable[..., Any], list[Any], dict[str, Any]]]:
    """(name, function, valid positional args, valid keyword args) for the public functions of the core modules."""
    line = paths.line((0.6, 0.2), (0.2, 0.6), 3)
    q3 = np.array(pr.paper.Q_INIT)
    fit = _fitness(robot)
    targets = line.points
    return [
        ("PlanarRobot.from_urdf", pr.PlanarRobot.from_urdf, [urdf.planar_chain_urdf([0.3, 0.2])], {"tip": "tool0", "package_dirs": ["."]}),
        ("PlanarRobot.from_model", pr.PlanarRobot.from_model, [robot.model], {"tip": "tool0"}),
        ("robot.fk", robot.fk, [q3], {}),
        ("robot.jacobian", robot.jacobian, [q3], {}),
        ("robot.jacobian_batch", robot.jacobian_batch, [q3], {}),
        ("robot.joint_positions", robot.joint_positions, [q3], {}),
        ("robot.orientation", robot.orientation, [q3], {}),
        ("robot.within_limits", robot.within_limits, [q3], {"tol": 1e-12}),
        ("robot.fk_pinocchio", robot.fk_pinocchio, [q3], {}),
        ("robot.fk_world_pinocchio", robot.fk_world_pinocchio, [q3], {}),
        ("robot.pin_configuration", robot.pin_configuration, [q3], {}),
        ("robot.to_world", robot.to_world, [[0.1, 0.2]], {}),
        ("robot.to_plane", robot.to_plane, [[0.1, 0.2, 0.3]], {}),
        ("robot.check_reachable", robot.check_reachable, [targets], {"tol": 1e-9}),
        ("urdf.read_urdf", urdf.read_urdf, [urdf.planar_chain_urdf([0.3])], {}),
        ("urdf.validate_urdf", urdf.validate_urdf, [urdf.planar_chain_urdf([0.3])], {"source": "s"}),
        ("urdf.describe_urdf", urdf.describe_urdf, [urdf.planar_chain_urdf([0.3])], {}),
        ("urdf.leaf_links", urdf.leaf_links, [ET.fromstring(urdf.planar_chain_urdf([0.3]))], {}),
        (
            "urdf.planar_chain_urdf", urdf.planar_chain_urdf, [[0.3, 0.2]],
            {"joint_types": ["revolute", "prismatic"], "axis": (0, 0, 1), "limits": [(-1, 1), (0, 0.2)], "base_xyz": (0, 0, 0),
             "base_rpy": (0, 0, 0), "name": "n", "tip": "t", "visuals": True, "link_radius": 0.02},
        ),
        ("paths.Path", paths.Path, [[[0, 0], [1, 1]], [0.0, 1.0]], {"name": "p", "meta": {}}),
        ("paths.Path.from_dict", paths.Path.from_dict, [line.to_dict()], {}),
        ("paths.from_points", paths.from_points, [[[0, 0], [1, 1]]], {"duration": 2.0, "times": None, "name": "p"}),
        ("paths.line", paths.line, [(0, 0), (1, 1)], {"n": 3, "duration": 2.0, "name": "l"}),
        (
            "paths.circle", paths.circle, [(0, 0), 0.5],
            {"n": 5, "duration": 2.0, "start_angle": 0.1, "clockwise": False, "closed": True, "loops": 2, "name": "c"},
        ),
        ("paths.cubic_rest_to_rest", paths.cubic_rest_to_rest, [0.0, 1.0, [0.0, 0.5, 1.0]], {}),
        ("analytic.solve", analytic.solve, [robot, line], {"phi": [0.5, 0.6, 0.7], "elbow": "up"}),
        ("analytic.solve_points", analytic.solve_points, [robot, targets], {"phi": 0.6, "elbow": "down"}),
        ("fitness.Weights", Weights, [0.4, 0.1, 0.3, 0.2], {}),
        ("fitness.check_weights", check_weights, [(0.4, 0.1, 0.3, 0.2)], {}),
        ("fitness.Fitness", Fitness, [robot, targets, q3, (0.4, 0.1, 0.3, 0.2)], {}),
        ("Fitness.terms", fit.terms, [np.tile(q3, (3, 1))], {}),
        ("Fitness.trajectory", fit.trajectory, [np.tile(q3, (2, 3))], {}),
        ("Fitness.point", fit.point, [1, q3, [0.5, 0.2], 0.1], {}),
        ("Fitness.point_errors", fit.point_errors, [np.tile(q3, (3, 2, 1))], {}),
        ("Plan.from_dict", Plan.from_dict, [_tiny_plan(robot).to_dict()], {}),
        ("Stage.from_dict", Stage.from_dict, [Stage("ga", 1, 1).to_dict()], {}),
        ("pinv.track", pinv.track, [robot, targets, q3], {"substeps": 2, "damping": 1e-4, "tolerance": 1e-14, "max_newton": 5}),
        ("smooth.project_onto_targets", smooth.project_onto_targets, [robot, np.tile(q3, (3, 1)), targets], {"iterations": 3, "tol": 1e-15}),
        (
            "smooth.minimise_displacement", smooth.minimise_displacement, [robot, _tiny_plan(robot).q, targets, q3],
            {"max_iterations": 3, "tol": 1e-13, "ties": ()},
        ),
        ("drift.loop_drift", drift.loop_drift, [robot, np.zeros((7, 3)), 4, 2], {}),
        ("paper.line_path", paper.line_path, [], {"n": 3, "duration": 1.0}),
        ("paper.circle_path", paper.circle_path, [], {"n": 4, "duration": 1.0, "loops": 1}),
        ("paper.weights_for", paper.weights_for, [line], {}),
        (
            "plan", pr.plan, [robot, line, "gps"],
            {"formulation": "sequential", "weights": (0.4, 0.1, 0.3, 0.2), "q_init": q3, "seed": 0, "ga_options": TINY_GA,
             "ps_options": PatternSearchOptions(max_iterations=20), "phi": (0.5, 0.7), "elbow": "up", "tolerance": 1e-9, "restarts": 0,
             "cyclic": None, "progress": None, "deviation": 1e-3, "velocity": 2.0, "acceleration": 5.0},
        ),
        ("retime", pr.retime, [_tiny_plan(robot)], {"velocity": 1.0, "acceleration": 5.0}),
        ("Plan.sample", _tiny_plan(robot).sample, [[0.0, 0.5]], {}),
    ]


_TINY: list[Plan] = []


def _tiny_plan(robot: pr.PlanarRobot) -> Plan:
    if not _TINY:
        _TINY.append(pr.plan(robot, paths.line((0.6, 0.2), (0.2, 0.6), 3), "gps", q_init=pr.paper.Q_INIT, seed=0, ga_options=TINY_GA, deviation=None))
    return _TINY[0]


def test_every_public_function_refuses_garbage_with_our_error(robot: pr.PlanarRobot) -> None:
    """Each argument of each public function, in turn replaced by garbage (None, text, ragged lists,
    NaN, -1, an object, a (2, 7) array, True, a dict, bytes): the call returns or raises a
    PlanarRedundantError with a message; nothing else escapes."""
    escaped, calls = [], 0
    for name, fn, args, kwargs in _public_calls(robot):
        fn(*args, **kwargs)  # the valid call works
        slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
        for kind, slot in slots:
            for value, label in zip(GARBAGE, GARBAGE_IDS, strict=True):
                a, kw = list(args), dict(kwargs)
                if kind == "arg":
                    a[slot] = value
                else:
                    kw[slot] = value
                calls += 1
                try:
                    fn(*a, **kw)
                except PlanarRedundantError as exc:
                    if not str(exc).strip():
                        escaped.append(f"{name}({slot}={label}): {type(exc).__name__} with an empty message")
                except Exception as exc:  # everything else is a defect
                    escaped.append(f"{name}({slot}={label}): {type(exc).__name__}: {str(exc)[:120]}")
    print(f"\n{calls} garbage calls")
    assert calls > 1000
    assert not escaped, f"{len(escaped)} calls leaked a foreign exception:\n" + "\n".join(escaped)


def test_plan_load_refuses_malformed_files_with_our_error(tmp_path, robot: pr.PlanarRobot) -> None:
    good = _tiny_plan(robot).to_dict()
    broken = {
        "terms-list": {**good, "terms": [1, 2]},
        "path-list": {**good, "path": [1, 2]},
        "stages-dicts": {**good, "stages": [{"method": "ga"}]},
        "q-ragged": {**good, "q": [[1.0], [1.0, 2.0]]},
        "weights-none": {**good, "weights": None},
        "seed-text": {**good, "seed": "seven"},
        "path-nan-name": {**good, "path": {**good["path"], "name": 5}},
    }
    for label, data in broken.items():
        (tmp_path / f"{label}.json").write_text(json.dumps(data))
        with pytest.raises(PlanarRedundantError, match=r"malformed plan (file|stage)|name=5"):
            Plan.load(tmp_path / f"{label}.json")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(PlanarRedundantError, match=r"not a readable plan JSON file|not a plan file"):
        Plan.load(tmp_path / "deep.json")
    with pytest.raises(PlanarRedundantError, match=r"filename=None: expected a path"):
        Plan.load(None)


def test_strings_that_spell_nan_survive_a_save(tmp_path, robot: pr.PlanarRobot) -> None:
    """Non-finite floats are written as "nan" / "inf"; strings that read the same used to come back as floats."""
    base = _tiny_plan(robot)
    path = paths.Path(base.path.points, base.path.times, "nan", {"label": "-inf", "escaped": "\\inf", "value": float("nan")})
    stage = Stage("gps", 1, 1, 0.0, "inf", {"best": np.array([1.0, np.inf, np.nan])}, {"note": "nan", "x": float("inf")})
    p = Plan(**{**base.__dict__, "path": path, "stages": [stage]})
    back = Plan.load(p.save(tmp_path / "p.json"))
    assert back.path.name == "nan" and back.path.meta["label"] == "-inf" and back.path.meta["escaped"] == "\\inf"
    assert np.isnan(back.path.meta["value"]) and back.stages[0].info == {"note": "nan", "x": float("inf")}
    assert back.stages[0].exit_reason == "inf" and back == p


# -- nothing lost: atomic saves ------------------------------------------------------------------
@pytest.mark.parametrize("where", ["replace", "encode", "fsync-interrupt", "write"])
def test_a_failed_save_leaves_the_previous_file_and_no_temporary(tmp_path, monkeypatch, robot: pr.PlanarRobot, where: str) -> None:
    target = tmp_path / "plan.json"
    first = _tiny_plan(robot)
    first.save(target)
    before = target.read_bytes()
    second = Plan(**{**first.__dict__, "message": "the second plan"})

    def boom(*args: Any, **kwargs: Any) -> None:
        raise (KeyboardInterrupt if where == "fsync-interrupt" else OSError(28, "No space left on device"))

    if where == "replace":
        monkeypatch.setattr(os, "replace", boom)
    elif where == "encode":
        monkeypatch.setattr(json, "dumps", boom)
    elif where == "fsync-interrupt":
        monkeypatch.setattr(os, "fsync", boom)
    else:
        real_fdopen = os.fdopen

        class FailingHandle:
            def __init__(self, handle: Any) -> None:
                self.handle = handle

            def __enter__(self) -> FailingHandle:
                return self

            def __exit__(self, *exc: object) -> None:
                self.handle.close()

            def close(self) -> None:
                self.handle.close()

            def write(self, text: str) -> None:
                self.handle.write(text[: len(text) // 2])  # half written, then the disk fills up
                raise OSError(28, "No space left on device")

        monkeypatch.setattr(os, "fdopen", lambda *a, **k: FailingHandle(real_fdopen(*a, **k)))
    with pytest.raises((OSError, KeyboardInterrupt)):
        second.save(target)
    monkeypatch.undo()
    assert target.read_bytes() == before
    assert sorted(f.name for f in tmp_path.iterdir()) == ["plan.json"]
    assert Plan.load(target) == first
    second.save(target)  # and a save that works replaces it completely
    assert Plan.load(target).message == "the second plan"


def test_saved_files_are_readable_like_any_new_file_and_keep_their_mode(tmp_path) -> None:
    """mkstemp creates 0o600 files: a plan saved for a colleague or a CI artifact used to be private."""
    umask = os.umask(0o022)
    try:
        new = atomic_write_text(tmp_path / "new.txt", "a")
        assert stat.S_IMODE(new.stat().st_mode) == 0o644
        os.chmod(new, 0o640)
        atomic_write_text(new, "b")
        assert stat.S_IMODE(new.stat().st_mode) == 0o640 and new.read_text() == "b"
    finally:
        os.umask(umask)
