"""plan(): the paper's accuracy, any planar arm, limits, refusals, determinism, JSON."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.optim import GAOptions

PAPER = {"line": (pr.paper.line_path, pr.paper.LINE_WEIGHTS), "circle": (pr.paper.circle_path, pr.paper.CIRCLE_WEIGHTS)}
SMALL_GA = GAOptions(population_size=40, elite_count=2, max_generations=40)


def paper_plan(robot: pr.PlanarRobot, name: str, method: str, seed: int = 0, **kw: object) -> pr.Plan:
    make, weights = PAPER[name]
    kw.setdefault("deviation", None)  # the paper's 20 via points, as in the reproduction
    return pr.plan(robot, make(), method, weights=weights, q_init=pr.paper.Q_INIT, seed=seed, **kw)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("name", ["line", "circle"])
def test_gps_tracks_the_paper_paths_to_1e12(robot: pr.PlanarRobot, name: str, seed: int) -> None:
    """The paper's claim, made precise: GA + GPS reaches E_e <= 1e-12 m for seeds 0-4."""
    p = paper_plan(robot, name, "gps", seed)
    assert p.total_error <= 1e-12
    assert p.success, p.message
    assert np.all(robot.within_limits(p.q))
    assert [s.method for s in p.stages] == ["ga", "gps"]


@pytest.mark.parametrize("formulation", ["sequential", "trajectory"])
def test_both_formulations_plan_and_gps_refines_them(robot: pr.PlanarRobot, formulation: str) -> None:
    path = pr.paper.line_path()
    ga = pr.plan(robot, path, "ga", formulation=formulation, q_init=pr.paper.Q_INIT, seed=1, ga_options=SMALL_GA)
    gps = pr.plan(robot, path, "gps", formulation=formulation, q_init=pr.paper.Q_INIT, seed=1, ga_options=SMALL_GA)
    assert ga.formulation == gps.formulation == formulation
    assert gps.total_error <= 1e-12 < ga.total_error
    # GA alone is reported, not hidden: success is False with a message naming the worst point.
    assert not ga.success and "off target" in ga.message
    assert np.array_equal(gps.stages[0].history.get("best", gps.stages[0].history.get("point_best")),
                          ga.stages[0].history.get("best", ga.stages[0].history.get("point_best")))


def test_plan_fields(robot: pr.PlanarRobot) -> None:
    p = paper_plan(robot, "line", "gps", ga_options=SMALL_GA)
    assert p.q.shape == (20, 3) and p.positions.shape == (20, 2) and p.targets.shape == (20, 2)
    assert p.errors.shape == (20,) and p.total_error == pytest.approx(p.terms["E_e"], abs=1e-15)
    assert set(p.terms) == {"E_e", "D_j", "V_e", "V_j", "F"}
    assert np.allclose(p.positions, robot.fk_pinocchio(p.q), atol=1e-12)
    for stage in p.stages:
        assert stage.nfev > 0 and stage.nit > 0 and stage.wall_time > 0 and stage.exit_reason


def test_plan_json_round_trip_is_lossless(robot: pr.PlanarRobot, tmp_path) -> None:
    p = paper_plan(robot, "circle", "gps", ga_options=SMALL_GA)
    file = p.save(tmp_path / "plan.json")
    back = pr.Plan.load(file)
    assert back == p
    assert np.array_equal(back.q, p.q) and np.array_equal(back.path.points, p.path.points)
    assert back.stages[0].history.keys() == p.stages[0].history.keys()
    assert [f.name for f in tmp_path.iterdir()] == ["plan.json"]  # no temporary file left


def test_plan_load_refuses_other_files(tmp_path) -> None:
    (tmp_path / "x.json").write_text(json.dumps({"format": "something else"}))
    with pytest.raises(pr.PlanarRedundantError, match="not a plan file"):
        pr.Plan.load(tmp_path / "x.json")
    (tmp_path / "y.json").write_text("{ not json")
    with pytest.raises(pr.PlanarRedundantError, match="not a readable plan"):
        pr.Plan.load(tmp_path / "y.json")
    with pytest.raises(pr.PlanarRedundantError, match="not found"):
        pr.Plan.load(tmp_path / "missing.json")


@pytest.mark.parametrize("method", ["ga", "gps", "gps+smooth"])
def test_same_seed_same_plan_bit_for_bit(robot: pr.PlanarRobot, method: str) -> None:
    a = paper_plan(robot, "line", method, seed=7, ga_options=SMALL_GA)
    b = paper_plan(robot, "line", method, seed=7, ga_options=SMALL_GA)
    c = paper_plan(robot, "line", method, seed=8, ga_options=SMALL_GA)
    assert np.array_equal(a.q, b.q)
    if method != "gps+smooth":
        # gps+smooth chooses the least-motion branch chain over the GA's solutions and the followed
        # ones, then smooths it: on this line every seed ends on the same chain.
        assert not np.array_equal(a.q, c.q)


@pytest.mark.slow
def test_same_seed_same_plan_across_processes(robot: pr.PlanarRobot) -> None:
    code = (
        "import planar_redundant as pr; from planar_redundant.optim import GAOptions;"
        "p = pr.plan(pr.PlanarRobot.default(), pr.paper.circle_path(), 'gps', weights=pr.paper.CIRCLE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=3,"
        " ga_options=GAOptions(population_size=40, elite_count=2, max_generations=40), deviation=None); print(p.q.tobytes().hex())"
    )
    outs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)]
    here = paper_plan(robot, "circle", "gps", seed=3, ga_options=SMALL_GA)
    assert outs[0] == outs[1] == here.q.tobytes().hex() + "\n"


def _arm(lengths: list[float], **kw: object) -> pr.PlanarRobot:
    return pr.PlanarRobot.from_urdf(planar_chain_urdf(lengths, **kw), tip="tool0")


@pytest.mark.parametrize(
    ("lengths", "kw", "start", "end"),
    [
        ([0.5, 0.4], {}, (0.6, 0.2), (0.2, 0.6)),
        ([0.3, 0.3, 0.2, 0.2], {}, (0.7, 0.3), (-0.2, 0.6)),
        ([0.25] * 5, {"axis": (0.0, 1.0, 0.0)}, (0.8, 0.2), (0.1, 0.9)),
        ([0.3, 0.3, 0.2, 0.2], {"joint_types": ["revolute", "continuous", "revolute", "continuous"]}, (0.5, 0.5), (0.6, -0.2)),
    ],
    ids=["2R", "4R", "5R-XZ-plane", "4R-continuous"],
)
def test_any_planar_arm_plans_with_the_same_call(lengths: list[float], kw: dict, start: tuple, end: tuple) -> None:
    arm = _arm(lengths, **kw)
    path = pr.paths.line(start, end, n=12)
    p = pr.plan(arm, path, "gps", seed=0, ga_options=SMALL_GA, deviation=None)
    assert p.q.shape == (12, len(lengths))
    assert p.total_error <= 1e-12, p.message
    assert np.all(arm.within_limits(p.q))
    # The plan's world positions are Pinocchio's.
    world = np.array([arm.fk_world_pinocchio(q) for q in p.q])
    assert np.allclose(arm.to_world(p.targets), world, atol=1e-12)


def test_unreachable_paths_are_refused_before_any_search(robot: pr.PlanarRobot) -> None:
    path = pr.paths.line((0.5, 0.5), (1.2, 0.9), n=10)
    outside = np.flatnonzero(np.linalg.norm(path.points, axis=1) > 1.0)
    with pytest.raises(pr.UnreachableError, match=rf"#{outside[0]} at r={np.linalg.norm(path.points[outside[0]]):.4f} m") as info:
        pr.plan(robot, path, "gps", seed=0)
    assert info.value.indices == tuple(outside)


def test_reachable_but_not_within_limits_gives_an_unsuccessful_plan() -> None:
    # Joint 1 may only turn within [0, 0.3] rad: points at 90 deg are out of its reach.
    arm = _arm([0.5, 0.4], limits=[(0.0, 0.3), (-np.pi, np.pi)])
    path = pr.paths.line((0.8, 0.1), (0.0, 0.8), n=8)
    p = pr.plan(arm, path, "gps", seed=0, ga_options=SMALL_GA, q_init=[0.1, 0.0])
    assert not p.success and "off target" in p.message
    assert np.all(np.isfinite(p.errors)) and p.errors[-1] > 0.1
    assert np.all(arm.within_limits(p.q))


def test_narrow_joint_limit_is_bent_around_and_still_tracked() -> None:
    """Joint 2 limited to [0.2, 0.6] rad: the planner keeps it there and still tracks the line exactly."""
    arm = _arm([0.4, 0.3, 0.3], limits=[(-np.pi, np.pi), (0.2, 0.6), (-np.pi, np.pi)])
    path = pr.paper.line_path()
    q_init = np.array([0.3, 0.4, 0.2])
    for method in ("gps", "pinv", "gps+smooth"):
        p = pr.plan(arm, path, method, seed=0, q_init=q_init, ga_options=SMALL_GA)
        assert np.all((p.q[:, 1] >= 0.2 - 1e-12) & (p.q[:, 1] <= 0.6 + 1e-12)), method
        if method != "pinv":
            assert p.total_error <= 1e-12, (method, p.message)
    # The unconstrained paper arm would leave that range on this path.
    free = pr.plan(pr.PlanarRobot.default(), path, "gps", seed=0, q_init=q_init, ga_options=SMALL_GA)
    assert np.any((free.q[:, 1] < 0.2) | (free.q[:, 1] > 0.6))


@pytest.mark.parametrize("method", ["analytic", "pinv", "ga", "gps", "gps+smooth"])
def test_every_method_respects_the_urdf_limits(method: str) -> None:
    arm = _arm([0.4, 0.3, 0.3], limits=[(-1.0, 2.5), (-2.5, 0.0), (-2.0, 2.0)])
    p = pr.plan(arm, pr.paper.line_path(), method, seed=0, q_init=pr.paper.Q_INIT, ga_options=SMALL_GA)
    assert np.all(arm.within_limits(p.q))


def test_periodic_joints_reach_targets_past_pi() -> None:
    """A target that needs joint 1 past +pi is reached one turn around, inside the +-pi limits."""
    arm = pr.PlanarRobot.default()
    path = pr.paths.line((-0.8, 0.05), (-0.8, -0.05), n=5)
    p = pr.plan(arm, path, "gps", seed=0, q_init=[3.0, 0.0, 0.0], ga_options=SMALL_GA)
    assert p.total_error <= 1e-12
    assert np.all(arm.within_limits(p.q))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "newton"}, "method='newton'"),
        ({"formulation": "both"}, "formulation"),
        ({"weights": (1, 1, 1, 1)}, r"C1 \+ C2 \+ C3 \+ C4 = 1"),
        ({"q_init": [0.0, 0.0]}, r"\(3,\) joint values"),
        ({"q_init": [np.nan, 0.0, 0.0]}, "finite"),
        ({"q_init": [4.0, 0.0, 0.0]}, "inside the joint limits"),
        ({"tolerance": -1.0}, "tolerance"),
        ({"restarts": -1}, "restarts"),
        ({"ga_options": {"population_size": 5}}, "GAOptions"),
        ({"method": "analytic", "phi": "upwards"}, "radial"),
    ],
)
def test_bad_arguments_are_refused_by_name(robot: pr.PlanarRobot, kwargs: dict, match: str) -> None:
    kwargs = {"method": "gps", **kwargs}
    with pytest.raises(pr.OptionsError, match=match):
        pr.plan(robot, pr.paper.line_path(), **kwargs)


def test_analytic_method(robot: pr.PlanarRobot) -> None:
    p = paper_plan(robot, "line", "analytic")
    assert p.total_error <= 1e-12
    phi = robot.orientation(p.q)
    assert np.allclose(phi, pr.paths.cubic_rest_to_rest(np.deg2rad(30), np.deg2rad(70), p.times), atol=1e-12)
    with pytest.raises(pr.UnreachableError, match="prescribed phi"):
        paper_plan(robot, "circle", "analytic")
    radial = paper_plan(robot, "circle", "analytic", phi="radial")
    assert radial.total_error <= 1e-12


def test_pinv_baseline_tracks_from_q_init(robot: pr.PlanarRobot) -> None:
    p = paper_plan(robot, "line", "pinv")
    assert p.total_error <= 1e-12 and p.success
    assert p.stages[0].method == "pinv" and p.stages[0].nfev >= 20


def test_interrupt_returns_the_best_plan_so_far(robot: pr.PlanarRobot) -> None:
    calls = {"n": 0}

    def progress(info: dict) -> None:
        calls["n"] += 1
        if calls["n"] == 30:
            raise KeyboardInterrupt

    with pytest.raises(pr.PlanInterrupted) as info:
        paper_plan(robot, "line", "gps", progress=progress)
    partial = info.value.plan
    assert partial.interrupted and not partial.success and "interrupted" in partial.message
    assert partial.q.shape == (20, 3) and np.all(np.isfinite(partial.q))


@pytest.mark.slow
def test_many_joints_reach_1e12_with_the_default_search_limits() -> None:
    """A 10-link arm: MATLAB's 100 n iterations would stop near 1e-10 m; ps_limits scales them with n."""
    from planar_redundant.planning.planner import DEFAULT_PS_OPTIONS, ps_limits

    arm = _arm([0.1] * 10)
    p = pr.plan(arm, pr.paper.line_path(), "gps", seed=0)
    assert p.total_error <= 1e-12, p.message
    assert ps_limits(DEFAULT_PS_OPTIONS, 10).max_iterations == 10000
    assert ps_limits(DEFAULT_PS_OPTIONS, 1).max_iterations == 2000


def test_an_interrupted_plan_keeps_the_record_of_the_stage_that_was_running() -> None:
    """Ctrl-C in the 3rd via point's GA: the plan keeps a "ga" stage with the generations and evaluations done and its time, not `stages: []`."""
    robot = pr.PlanarRobot.default()
    path = pr.paper.line_path()
    population, elite, generations = 20, 2, 5
    options = pr.optim.GAOptions(population_size=population, elite_count=elite, max_generations=generations, max_stall_generations=1000)

    def stop_at_third_point(info: dict) -> None:
        if info.get("stage") == "ga" and info.get("point") == 2 and info.get("generation") == 3:
            raise KeyboardInterrupt

    with pytest.raises(pr.PlanInterrupted) as caught:
        pr.plan(robot, path, "gps", seed=0, ga_options=options, progress=stop_at_third_point)
    plan = caught.value.plan
    assert plan.interrupted and not plan.success
    (stage,) = plan.stages
    assert stage.method == "ga" and stage.exit_reason == f"interrupted after 2 of {path.n} via points"
    assert stage.nit == 2 * generations + 3  # two whole GAs, three generations of the third
    per_generation = population - elite  # children evaluated per generation; the first population once per GA
    assert stage.nfev == 2 * (population + generations * per_generation) + population + 3 * per_generation
    assert stage.wall_time > 0 and plan.wall_time == stage.wall_time
    assert stage.info["interrupted"] is True
    np.testing.assert_array_equal(plan.q[2:], np.tile(plan.q[1], (path.n - 2, 1)))  # the solved via points, then the last one held


def test_pinv_from_a_singular_start_says_which_via_points_it_left_off_target() -> None:
    """The stretched default q_init cannot move the tip inward at first: the stage says so, as the plan does."""
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paths.circle((0.0, 0.0), 0.5, n=20, duration=5.0), "pinv")
    errors = np.linalg.norm(robot.fk_pinocchio(plan.q) - plan.path.points, axis=1)  # Pinocchio, not the stage's FK
    assert not plan.success and errors[0] > 0.1
    off = int(np.sum(errors > plan.tolerance))
    assert plan.stages[0].exit_reason.startswith(f"{off} via point(s) off target, #{int(np.argmax(errors))} by ")
