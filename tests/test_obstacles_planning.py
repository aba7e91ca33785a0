"""Planning among obstacles: every method keeps the clearance at every via point and along the motion.

The obstacles below are ones that every obstacle-free plan hits (checked in
``test_the_obstacle_free_plans_hit_the_obstacles``), placed away from the path
so that the arm can bend around them. Motions are measured at 1 kHz with the
Scene's distances, independently of the planner's own report.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.obstacles import Circle, Polygon, Scene
from planar_redundant.planning import planner
from planar_redundant.planning.finish import min_clearance
from planar_redundant.planning.fitness import OBSTACLE_WEIGHT, Fitness

Q0 = pr.paper.Q_INIT
LINE_OBSTACLE = Circle((-0.042, 0.603), 0.04, "post")
CLEARANCE = 0.01


def dense_min_distance(plan: pr.Plan, scene: Scene, rate: float = 1000.0) -> float:
    """Least signed distance [m] over the motion sampled at ``rate`` (plus the end)."""
    t = np.append(np.arange(0.0, plan.duration, 1.0 / rate), plan.duration)
    return float(scene.min_distance(plan.sample(t)[0]).min())


@pytest.fixture(scope="module")
def line() -> pr.Path:
    return pr.paper.line_path()


@pytest.fixture(scope="module")
def free_plans(paper_robot: pr.PlanarRobot, line: pr.Path) -> dict[str, pr.Plan]:
    return {m: pr.plan(paper_robot, line, m, seed=0, q_init=Q0) for m in ("gps+smooth", "gps", "pinv")}


def test_the_obstacle_free_plans_hit_the_obstacles(paper_robot: pr.PlanarRobot, free_plans: dict) -> None:
    """The premise: without obstacles every method's motion passes through the post."""
    scene = Scene(paper_robot, [LINE_OBSTACLE], 0.0)
    for plan in free_plans.values():
        assert dense_min_distance(plan, scene) < -0.01


@pytest.mark.slow
@pytest.mark.parametrize("method", ["gps+smooth", "gps", "pinv"])
def test_every_method_keeps_the_clearance_along_the_motion(
    paper_robot: pr.PlanarRobot, line: pr.Path, free_plans: dict, method: str
) -> None:
    plan = pr.plan(paper_robot, line, method, seed=0, q_init=Q0, obstacles=[LINE_OBSTACLE], clearance=CLEARANCE)
    scene = Scene(paper_robot, [LINE_OBSTACLE], CLEARANCE)
    assert plan.success, plan.message
    assert plan.terms["E_e"] <= 1e-12 * plan.path.n / 20
    assert plan.errors.max() <= 1e-13
    assert dense_min_distance(plan, scene) >= CLEARANCE - 1e-9
    assert plan.min_clearance.distance >= CLEARANCE - 1e-9
    assert plan.min_clearance.other == "post" and plan.min_clearance.link.startswith("link_")
    assert 0.0 <= plan.min_clearance.time <= plan.duration
    assert plan.obstacles == (LINE_OBSTACLE,) and plan.clearance == CLEARANCE
    if method == "pinv":
        assert plan.stages[0].info["avoidance"] is True


@pytest.mark.slow
def test_a_polygon_obstacle_is_avoided(paper_robot: pr.PlanarRobot, line: pr.Path) -> None:
    """A non-convex L-shaped polygon (split into triangles) in the way of the obstacle-free plan."""
    ell = Polygon([[-0.08, 0.56], [0.0, 0.56], [0.0, 0.6], [-0.04, 0.6], [-0.04, 0.66], [-0.08, 0.66]], "ell")
    assert not ell.convex and len(ell.parts) == 4
    free = pr.plan(paper_robot, line, seed=0, q_init=Q0)
    assert dense_min_distance(free, Scene(paper_robot, [ell], 0.0)) < 0
    plan = pr.plan(paper_robot, line, seed=0, q_init=Q0, obstacles=[ell], clearance=0.005)
    assert plan.success and plan.terms["E_e"] <= 1e-12
    assert dense_min_distance(plan, Scene(paper_robot, [ell], 0.005)) >= 0.005 - 1e-9


@pytest.mark.slow
def test_clearance_is_held_between_via_points_by_inserting_some(
    paper_robot: pr.PlanarRobot, line: pr.Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The paper's gps with the local stages (GA, GPS, clear, branch; no deviation bound): its via points
    are clear, but the motion between two of them would clip the obstacle; the clearance step inserts via
    points there. (The global search's chain needs none here, so the local pipeline is what shows it.)"""
    monkeypatch.setitem(planner._AMONG_OBSTACLES, "gps", planner._LOCAL["gps"])
    obstacle = Circle((0.096, 0.767), 0.04)
    plan = pr.plan(
        paper_robot, line, "gps", seed=0, q_init=Q0, obstacles=[obstacle], clearance=CLEARANCE, deviation=None
    )
    stage = next(s for s in plan.stages if s.method == "clearance")
    assert stage.info["inserted"] >= 1 and plan.inserted is not None and plan.inserted.sum() == stage.info["inserted"]
    scene = Scene(paper_robot, [obstacle], CLEARANCE)
    # The via points the planner had before inserting were clear; the motion through them alone was not.
    given = plan.q[~plan.inserted]
    assert scene.min_distance(given).min() >= CLEARANCE - 1e-9
    assert min_clearance(scene, pr.Motion.through(line.times, given)).distance < CLEARANCE
    assert dense_min_distance(plan, scene) >= CLEARANCE - 1e-9
    assert np.allclose(paper_robot.fk(plan.q), plan.path.points, atol=1e-12)


def test_a_via_point_inside_an_obstacle_is_refused_before_any_search(
    paper_robot: pr.PlanarRobot, line: pr.Path
) -> None:
    inside = Circle(tuple(line.points[3] + [0.01, 0.0]), 0.02, "crate")
    with pytest.raises(pr.CollisionError, match=r"via point\(s\) (#2, )?#3 lie inside crate") as info:
        pr.plan(paper_robot, line, seed=0, q_init=Q0, obstacles=[inside])
    # Every via point whose distance to the crate is below the last link's 2 cm capsule (around the tracked point
    # in every configuration): #3 inside, #2 close by.
    near = np.linalg.norm(line.points - np.asarray(inside.center), axis=1) - inside.radius
    assert tuple(info.value.indices) == tuple(int(i) for i in np.flatnonzero(near < 0.02)) and 3 in info.value.indices
    assert info.value.obstacle == "crate" and info.value.plan is None


def test_a_path_through_an_obstacle_between_via_points_is_refused(paper_robot: pr.PlanarRobot) -> None:
    path = pr.paper.line_path(n=4)
    middle = path.point_on_segment(np.array([1]), 0.5)[0]
    with pytest.raises(pr.CollisionError, match=r"the desired path between via points 1 and 2 passes (through|within the clearance of)") as info:
        pr.plan(paper_robot, path, seed=0, q_init=Q0, obstacles=[Circle(tuple(middle), 0.01)])
    assert info.value.indices == (1, 2)


def test_an_obstacle_over_the_base_is_refused(paper_robot: pr.PlanarRobot, line: pr.Path) -> None:
    with pytest.raises(pr.CollisionError, match="obstacle #0 is over the base"):
        pr.plan(paper_robot, line, seed=0, q_init=Q0, obstacles=[Circle((0.01, 0.0), 0.03)])


@pytest.mark.slow
@pytest.mark.parametrize("method", ["gps+smooth", "gps", "pinv"])
def test_no_collision_free_motion_is_an_error_naming_the_obstacle(
    paper_robot: pr.PlanarRobot, line: pr.Path, method: str
) -> None:
    """Link 1 must point below the obstacle at the first via point (it cannot reach (0.8, 0.4) otherwise)
    and above it at the last: it has to sweep through it. Never a colliding plan reported as a success."""
    block = Circle((0.1, 0.1), 0.05, "block")
    with pytest.raises(pr.CollisionError, match="block") as info:
        pr.plan(paper_robot, line, method, seed=0, q_init=Q0, obstacles=[block], ga_options=_SMALL_GA)
    bad = info.value.plan
    assert bad is not None and not bad.success and info.value.obstacle == "block"
    assert bad.min_clearance.distance < 0 and "collides" in bad.message
    assert len(info.value.indices) >= 1


_SMALL_GA = pr.optim.GAOptions(population_size=40, elite_count=2, max_generations=60)


def test_the_obstacle_pipelines_add_the_clear_stage(paper_robot: pr.PlanarRobot) -> None:
    """Among obstacles the GA methods run their table in _AMONG_OBSTACLES; then the motion steps."""
    path = pr.paper.line_path(n=6)
    tiny = pr.optim.GAOptions(population_size=12, elite_count=1, max_generations=3)
    far = Circle((-0.6, -0.6), 0.05)
    for method, table in planner._AMONG_OBSTACLES.items():
        p = pr.plan(paper_robot, path, method, seed=0, ga_options=tiny, q_init=Q0, obstacles=[far], deviation=None)
        names = [s.__name__.removesuffix("_stage") for s in table]
        motion = ["clearance"] if p.success or method != "ga" else []
        assert [s.method for s in p.stages][: len(names)] == names
        assert [s.method for s in p.stages][len(names) :] in (motion, [])


def test_fitness_penalises_intrusion_by_hand(paper_robot: pr.PlanarRobot) -> None:
    """Arm stretched along x (q = 0): a circle of radius 1 cm centred 5 mm above link 1 at x = 0.2
    intrudes 5 mm into link 1 and nothing else (links 2 and 3 start at x = 0.4)."""
    scene = Scene(paper_robot, [Circle((0.2, 0.005), 0.01)], 0.0, link_radius=0.0)  # links as segments
    q = np.zeros((1, 3))
    d = scene.distances(q)[0]
    assert d[0] == pytest.approx(-0.005, abs=1e-15)
    assert d[1] == pytest.approx(np.hypot(0.2, 0.005) - 0.01, abs=1e-15)
    assert scene.intrusion(q)[0] == pytest.approx(0.005, abs=1e-15)
    targets = paper_robot.fk(q)
    fit = Fitness(paper_robot, targets, np.zeros(3), (1.0, 0.0, 0.0, 0.0), scene)
    terms = fit.terms(q)
    assert terms["I_o"][()] == pytest.approx(0.005) and terms["P_o"][()] == pytest.approx(OBSTACLE_WEIGHT * 0.005)
    assert terms["F"][()] == pytest.approx(OBSTACLE_WEIGHT * 0.005, abs=1e-12)  # E_e = 0 on target
    share = fit.point(0, np.zeros(3), None, None)
    assert share(q)[0] == pytest.approx(OBSTACLE_WEIGHT * 0.005, abs=1e-12)
    assert fit.point_errors(q[None])[0, 0] == pytest.approx(OBSTACLE_WEIGHT * 0.005, abs=1e-12)
    free = Fitness(paper_robot, targets, np.zeros(3), (1.0, 0.0, 0.0, 0.0))
    assert "I_o" not in free.terms(q)


def test_self_collision_of_a_folded_arm(paper_robot: pr.PlanarRobot) -> None:
    """q = (0, 2.8, 2.8): link 3 folds back across link 1 (crossing segments: negative distance);
    links 1-2 and 2-3 are adjacent and never checked."""
    scene = Scene(paper_robot, [], 0.0, link_radius=0.0)  # links as segments
    assert scene.pair_names == [("link_1", "link_3")]
    folded = np.array([[0.0, 2.8, 2.8]])
    assert scene.distances(folded)[0, 0] < 0
    assert scene.distances(np.zeros((1, 3)))[0, 0] == pytest.approx(0.3)  # end of link 1 to start of link 3


@pytest.mark.slow
def test_a_folded_four_link_arm_plans_without_self_collision() -> None:
    """A 4R arm of 0.3 m links tracking points near its base must fold; with clearance 2 cm between
    non-adjacent links, the motion keeps them apart."""
    robot = pr.PlanarRobot.from_urdf(pr.urdf.planar_chain_urdf([0.3, 0.3, 0.3, 0.3]))
    path = pr.paths.line((0.25, 0.05), (0.05, 0.25), n=8, duration=2.0)
    free = pr.plan(robot, path, seed=1)
    plan = pr.plan(robot, path, seed=1, clearance=0.02)
    scene = Scene(robot, [], 0.02)
    assert scene.n_pairs == 3  # (1, 3), (1, 4), (2, 4)
    assert plan.success and dense_min_distance(plan, scene) >= 0.02 - 1e-9
    assert plan.min_clearance.self_collision
    assert free.terms["E_e"] <= 1e-12 and plan.terms["E_e"] <= 1e-12


@pytest.mark.slow
def test_a_plan_among_obstacles_round_trips_through_json_and_is_deterministic(
    paper_robot: pr.PlanarRobot, tmp_path
) -> None:
    path = pr.paper.line_path(n=8)
    kwargs = dict(seed=4, q_init=Q0, obstacles=[LINE_OBSTACLE, Polygon([[0.5, 0.9], [0.6, 0.9], [0.55, 1.0]])])
    a = pr.plan(paper_robot, path, ga_options=_SMALL_GA, clearance=0.005, **kwargs)
    b = pr.plan(paper_robot, path, ga_options=_SMALL_GA, clearance=0.005, **kwargs)
    # Bit for bit, the wall times (the only measured quantities) aside.
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        for stage in d["stages"]:
            stage.pop("wall_time")
    assert json.dumps(da, sort_keys=True) == json.dumps(db, sort_keys=True)
    assert np.array_equal(a.q, b.q)
    back = pr.Plan.load(a.save(tmp_path / "p.json"))
    assert back == a and back.obstacles == a.obstacles and back.min_clearance == a.min_clearance


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            dict(obstacles=[Circle((0.5, 0.5), 0.1)], clearance=-0.1),
            r"clearance=-0\.1: expected a finite distance >= 0",
        ),
        (dict(obstacles="box"), r"obstacles='box': expected a list"),
        (dict(obstacles=[(0.5, 0.5, 0.1)]), r"obstacles\[0\]"),
        (dict(link_radius=-1.0), r"link_radius=-1\.0"),
        (dict(clearance=float("nan")), r"clearance=nan"),
    ],
)
def test_bad_obstacle_arguments_are_refused(paper_robot: pr.PlanarRobot, kwargs: dict, match: str) -> None:
    with pytest.raises(pr.OptionsError, match=match):
        pr.plan(paper_robot, pr.paper.line_path(n=4), seed=0, q_init=Q0, **kwargs)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Circle((0, 0), -1.0), r"radius=-1\.0: expected a finite radius >= 0"),
        (lambda: Circle((0, float("nan")), 1.0), "center"),
        (lambda: Polygon([[0, 0], [1, 0]]), "at least 3 vertices"),
        (lambda: Polygon([[0, 0], [1, 1], [1, 0], [0, 1]]), "a simple polygon: edge 0"),
        (lambda: Polygon([[0, 0], [1, 1], [2, 2]]), "positive area"),
    ],
)
def test_bad_obstacles_are_refused(make, match: str) -> None:
    with pytest.raises(pr.OptionsError, match=match):
        make()


def test_a_clearance_larger_than_the_scene_is_said_as_such_not_as_an_obstacle_over_the_base(
    paper_robot: pr.PlanarRobot,
) -> None:
    far = Circle((0.5, -0.6), 0.05)  # 0.73 m from the base's first joint
    with pytest.raises(pr.CollisionError, match=r"obstacle #0 is within the clearance of the base \(first joint\): "
                       r"distance 0\.731 m \(clearance 5 m\)"):
        pr.plan(paper_robot, pr.paper.line_path(), obstacles=[far], clearance=5.0)


def test_a_bad_polygon_is_refused_on_one_line() -> None:
    with pytest.raises(pr.OptionsError) as info:
        pr.obstacles.Polygon([[0.0, 0.0], [1.0, np.nan], [1.0, 1.0]])
    assert "\n" not in str(info.value) and "nan" in str(info.value)


@pytest.mark.parametrize("link_radius", [None, 0.02], ids=["urdf-cylinders", "link-radius"])
def test_a_via_point_the_tips_capsule_cannot_clear_is_refused_before_any_search(
    paper_robot: pr.PlanarRobot, line: pr.Path, link_radius: float | None
) -> None:
    """A post 2.5 cm from via point 7, clearance 1 cm: the capsule ending at the tracked point (2 cm, the URDF's
    cylinders or link_radius=0.02) is 0.5 cm from it in every configuration, so no search can help."""
    d = line.points[8] - line.points[7]
    normal = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    post = Circle(tuple(line.points[7] - 0.03 * normal), 0.005, "post")
    with pytest.raises(pr.CollisionError, match=r"via point\(s\) #7 lie within the clearance of post") as info:
        pr.plan(paper_robot, line, seed=0, q_init=Q0, obstacles=[post], clearance=0.01, link_radius=link_radius)
    assert info.value.plan is None and "(distance 0.005 m, clearance 0.01 m)" in str(info.value)
