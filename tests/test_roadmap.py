"""The global search among obstacles (planar_redundant.planning.roadmap and its kernels).

Oracles independent of the code under test: Pinocchio's kinematics and finite differences for the
compiled tip and Jacobian, a brute-force enumeration for the chain DP, the NumPy reference distances
(``Scene.distances_reference``, tested against coal) with damped Newton in NumPy (``ik.solve``) for the
edge checks, and for whole plans the motion sampled at 10 kHz: clearance by the NumPy reference,
the tip's distance to the desired segment or arc by its own formula, the joint limits.
"""

from __future__ import annotations

import itertools

import coal
import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.kernels.roadmap import candidate_edges, chain_dp, edge_clearance, project_rows, tip_jacobian
from planar_redundant.obstacles import Circle, Polygon, Scene
from planar_redundant.paths import ik
from planar_redundant.planning.roadmap import NoChain, RoadmapOptions, _fk_args, layers, search

DATA = __import__("pathlib").Path(__file__).parent / "data"
Q0 = pr.paper.Q_INIT
RATE = 10_000.0


def wall(angle_deg: float, r0: float, r1: float, half_width: float = 0.01) -> Polygon:
    """A thin box along the ray from the base at ``angle_deg``, from ``r0`` to ``r1`` [m]."""
    a = np.deg2rad(angle_deg)
    u, n = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    return Polygon(
        [r0 * u - half_width * n, r1 * u - half_width * n, r1 * u + half_width * n, r0 * u + half_width * n],
        name="wall",
    )


@pytest.fixture(scope="module")
def arm5() -> pr.PlanarRobot:
    """A 5R arm of 0.3 / 0.25 / 0.2 / 0.15 / 0.1 m links with 2 cm collision capsules."""
    return pr.PlanarRobot.from_urdf(pr.urdf.planar_chain_urdf([0.3, 0.25, 0.2, 0.15, 0.1]))


# -- kernels ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name", ["paper", "prismatic.urdf", "flipped_axes.urdf", "tilted_base.urdf", "continuous.urdf"]
)
def test_the_compiled_tip_and_jacobian_match_pinocchio(name: str) -> None:
    robot = pr.PlanarRobot.default() if name == "paper" else pr.PlanarRobot.from_urdf(DATA / name)
    rng = np.random.default_rng(3)
    args = _fk_args(robot)
    J = np.empty((2, robot.n_joints))
    frames = np.empty((robot.n_joints + 1, 4))
    lo = np.where(np.isfinite(robot.lower), robot.lower, -2.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 2.0)
    for q in rng.uniform(lo, hi, (20, robot.n_joints)):
        tip = np.array(tip_jacobian(q, *args[:4], args[4], J, frames))
        assert np.allclose(tip, robot.fk_pinocchio(q), atol=1e-12)
        h = 1e-6
        fd = np.stack(
            [(robot.fk_pinocchio(q + h * e) - robot.fk_pinocchio(q - h * e)) / (2 * h) for e in np.eye(robot.n_joints)],
            axis=1,
        )
        assert np.allclose(J, fd, atol=1e-7)


def test_projection_puts_rows_on_their_targets_inside_the_limits(arm5: pr.PlanarRobot) -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(arm5.lower, arm5.upper, (200, 5))
    targets = arm5.fk_pinocchio(rng.uniform(-1, 1, (200, 5)) * 0.8)
    start = q.copy()
    err = project_rows(q, targets, arm5.lower, arm5.upper, 60, 1e-15, *_fk_args(arm5))
    ok = err <= 1e-12
    # From random starts inside +-pi stops Newton sometimes ends on a stop: as often as NumPy's ik.solve.
    reference = ik.solve(arm5, start, targets, arm5.lower, arm5.upper, iterations=60)[1]
    assert ok.mean() >= (reference <= 1e-12).mean() - 0.05 and ok.mean() > 0.5
    assert np.allclose(arm5.fk_pinocchio(q[ok]), targets[ok], atol=1e-12)
    assert np.all((q >= arm5.lower) & (q <= arm5.upper))


def test_the_chain_dp_is_the_cheapest_chain_by_enumeration() -> None:
    rng = np.random.default_rng(1)
    for _ in range(30):
        sizes = rng.integers(1, 4, size=4)
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        frm, to, cost, ok, eoff = [], [], [], [], [0]
        for i in range(3):
            for a, b in itertools.product(range(sizes[i]), range(sizes[i + 1])):
                frm.append(offsets[i] + a)
                to.append(offsets[i + 1] + b)
                cost.append(rng.uniform(0, 1))
                ok.append(rng.uniform() < 0.7)
            eoff.append(len(frm))
        first = rng.uniform(0, 1, sizes[0])
        c, parent, dead = chain_dp(
            first, offsets, np.array(frm), np.array(to), np.array(cost), np.array(ok), np.array(eoff, dtype=np.int64)
        )
        table = {(f, t): (w, k) for f, t, w, k in zip(frm, to, cost, ok, strict=True)}
        best = np.inf
        for chain in itertools.product(*[range(offsets[i], offsets[i + 1]) for i in range(4)]):
            total = first[chain[0]]
            for f, t in itertools.pairwise(chain):
                w, k = table[(f, t)]
                total = total + w if k else np.inf
            best = min(best, total)
        if not np.isfinite(best):
            assert dead >= 0
            continue
        assert dead == -1
        assert c[offsets[3] : offsets[4]].min() == pytest.approx(best, abs=1e-12)
        k = int(offsets[3] + np.argmin(c[offsets[3] : offsets[4]]))
        for _layer in range(3, 0, -1):  # the parents back-track a chain of kept edges
            assert table[(int(parent[k]), k)][1]
            k = int(parent[k])


def test_candidate_edges_are_the_pairs_within_the_joint_step() -> None:
    rng = np.random.default_rng(2)
    a, b = rng.uniform(-3, 3, (30, 3)), rng.uniform(-3, 3, (40, 3))
    continuous = np.array([False, True, False])
    pairs, cost, span = candidate_edges(a, b, continuous, 1.5, False)
    step = b[None] - a[:, None]
    step[..., 1] = np.remainder(step[..., 1] + np.pi, 2 * np.pi) - np.pi
    expected = np.argwhere(np.max(np.abs(step), axis=-1) <= 1.5)
    assert np.array_equal(pairs, expected)
    assert np.allclose(cost, np.sum(step[pairs[:, 0], pairs[:, 1]] ** 2, axis=1))
    assert np.allclose(span, np.max(np.abs(step[pairs[:, 0], pairs[:, 1]]), axis=1))


def test_edge_clearance_matches_numpy_newton_and_reference_distances(paper_robot: pr.PlanarRobot) -> None:
    """Each edge's samples redone with ik.solve (NumPy) and Scene.distances_reference: the same least clearance."""
    path = pr.paper.line_path()
    scene = Scene(paper_robot, [Circle((0.10, 0.50), 0.04), Polygon([[0.3, 0.1], [0.4, 0.1], [0.4, 0.2]])], 0.01)
    nodes, _ = layers(
        paper_robot, path, RoadmapOptions(), np.random.default_rng(0), paper_robot.lower, paper_robot.upper
    )
    a, b = nodes[8], nodes[9]
    pairs = candidate_edges(a, b, np.zeros(3, dtype=bool), 0.6, False)[0][::7][:40]
    G = 16
    targets = path.point_on_segment(np.full(G + 1, 8), np.arange(G + 1) / G)
    value, which = edge_clearance(
        a, b, pairs, targets, np.zeros(3, dtype=bool), paper_robot.lower, paper_robot.upper, -np.inf,
        _fk_args(paper_robot)[4], *_fk_args(paper_robot)[:4], *scene._kernel_args[4:],
    )  # fmt: skip
    assert (value > -1e8).sum() >= 10  # most edges are projected
    for (i, k), v, w in zip(pairs, value, which, strict=True):
        if v < -1e8:
            continue
        q, least = a[i].copy(), np.inf
        for s in range(1, G):
            q = q + (b[k] - a[i]) / G
            q = ik.solve(paper_robot, q[None], targets[s][None], paper_robot.lower, paper_robot.upper)[0][0]
            least = min(least, float(scene.distances_reference(q).min()))
        assert v == pytest.approx(least, abs=1e-7)
        assert 0 <= w < scene.n_pairs


# -- layers -------------------------------------------------------------------------------------
def test_closed_form_layers_cover_the_self_motion_manifold_on_the_grid(paper_robot: pr.PlanarRobot) -> None:
    """3R: every grid angle of the last link whose wrist is reachable gives two configurations (elbows),
    each on target (Pinocchio) and inside the limits; their last-link angles are the grid's."""
    path = pr.paper.line_path()
    res = np.deg2rad(5.0)
    nodes, manifold = layers(
        paper_robot,
        path,
        RoadmapOptions(resolution=res),
        np.random.default_rng(0),
        paper_robot.lower,
        paper_robot.upper,
    )
    assert manifold == "closed form"
    grid = -np.pi + res * np.arange(72)
    for i in (0, 10, 19):
        q = nodes[i]
        assert np.allclose(paper_robot.fk_pinocchio(q), path.points[i], atol=1e-12)
        assert np.all((q >= paper_robot.lower) & (q <= paper_robot.upper))
        phi = np.remainder(q.sum(axis=1) + np.pi, 2 * np.pi) - np.pi  # the paper's arm: phi = q1 + q2 + q3
        on_grid = np.min(np.abs(np.remainder(phi[:, None] - grid[None] + np.pi, 2 * np.pi) - np.pi), axis=1)
        assert on_grid.max() < 1e-9
        wrist = path.points[i] - 0.3 * np.stack([np.cos(grid), np.sin(grid)], axis=1)
        r = np.linalg.norm(wrist, axis=1)
        reachable = int(np.sum((r <= 0.7) & (r >= 0.1)))
        assert q.shape[0] == 2 * reachable


def test_sampled_layers_of_a_5_link_arm_are_exact_and_seeded(arm5: pr.PlanarRobot) -> None:
    path = pr.paths.line((0.7, 0.3), (0.1, 0.7), n=6, duration=2.0)
    opts = RoadmapOptions(samples=100)
    one, manifold = layers(arm5, path, opts, np.random.default_rng(7), arm5.lower, arm5.upper)
    two, _ = layers(arm5, path, opts, np.random.default_rng(7), arm5.lower, arm5.upper)
    assert manifold == "sampled"
    for i, (a, b) in enumerate(zip(one, two, strict=True)):
        assert np.array_equal(a, b)
        assert a.shape[0] >= 50
        assert np.allclose(arm5.fk_pinocchio(a), path.points[i], atol=1e-12)
        # Merged: no two within the resolution in every joint.
        gaps = np.max(np.abs(a[:, None] - a[None]), axis=-1) + np.eye(a.shape[0]) * 9
        assert gaps.min() > 0


# -- scenes: planned collision-free whenever the roadmap holds a chain --------------------------
def _box(robot: pr.PlanarRobot) -> list:
    return pr.obstacles.from_geometry(
        robot, coal.Box(0.05, 0.05, 0.5), pin.SE3(np.eye(3), np.array([0.096, 0.767, 0.0])), name="box"
    )


ELL = Polygon([[-0.08, 0.56], [0.0, 0.56], [0.0, 0.6], [-0.04, 0.6], [-0.04, 0.66], [-0.08, 0.66]], name="ell")
ELL5 = Polygon([[0.3, 0.0], [0.45, 0.0], [0.45, 0.05], [0.35, 0.05], [0.35, 0.2], [0.3, 0.2]], name="ell")
LINE5 = {"start": (0.7, 0.3), "end": (0.1, 0.7)}

SCENES = {
    # The issue's examples.
    "paper line, one post": ("paper", "line", [Circle((0.10, 0.50), 0.04, "post")], 0.01),
    "paper circle, two posts": (
        "paper",
        "circle",
        [Circle((0.10, 0.50), 0.04, "a"), Circle((-0.15, 0.50), 0.04, "b")],
        0.01,
    ),
    "paper line, L-shape and a coal box": ("paper", "line", [ELL, "box"], 0.005),
    "paper line, two posts": ("paper", "line", [Circle((-0.042, 0.603), 0.04), Circle((0.096, 0.767), 0.04)], 0.01),
    "paper circle, two other posts": (
        "paper",
        "circle",
        [Circle((-0.25, 0.226), 0.04), Circle((-0.181, 0.396), 0.04)],
        0.01,
    ),
    "5R line, one post": ("arm5", "line5", [Circle((0.517, 0.107), 0.04, "post")], 0.01),
    "5R line, two posts": ("arm5", "line5", [Circle((0.517, 0.107), 0.04), Circle((0.25, 0.45), 0.04)], 0.01),
    "5R line, L-shape": ("arm5", "line5", [ELL5], 0.01),
}


def _setup(spec: tuple, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot) -> tuple:
    which, path_name, obstacles, clearance = spec
    robot = paper_robot if which == "paper" else arm5
    path = {
        "line": pr.paper.line_path(),
        "circle": pr.paper.circle_path(),
        "line5": pr.paths.line(LINE5["start"], LINE5["end"], n=20, duration=5.0),
    }[path_name]
    obstacles = [o for x in obstacles for o in (_box(robot) if x == "box" else [x])]
    q_init = Q0 if which == "paper" else None
    return robot, path, obstacles, clearance, q_init


def check_motion(plan: pr.Plan, robot: pr.PlanarRobot, scene: Scene) -> None:
    """The plan's motion at 10 kHz: clearance by the NumPy reference, limits, the tip's deviation by hand."""
    t = np.append(np.arange(0.0, plan.duration, 1.0 / RATE), plan.duration)
    q = plan.sample(t)[0]
    assert scene.distances_reference(q).min() >= scene.clearance - 1e-9
    assert np.all((q >= robot.lower - 1e-12) & (q <= robot.upper + 1e-12))
    tip = robot.fk_unchecked(q)
    path = plan.path
    seg = np.clip(np.searchsorted(plan.motion.arrival_times, t, side="right") - 1, 0, path.n - 2)
    if path.is_arc:
        centre, radius = np.asarray(path.meta["center"]), float(path.meta["radius"])
        dev = np.abs(np.linalg.norm(tip - centre, axis=1) - radius)  # the arcs here are short: radial distance
    else:
        a, b = path.points[seg], path.points[seg + 1]
        u = np.clip(np.sum((tip - a) * (b - a), axis=1) / np.maximum(np.sum((b - a) ** 2, axis=1), 1e-300), 0, 1)
        dev = np.linalg.norm(tip - (a + u[:, None] * (b - a)), axis=1)
    assert dev.max() <= 1e-3 + 1e-9
    assert plan.errors.max() <= 1e-13


@pytest.mark.parametrize("name", list(SCENES))
def test_solvable_scenes_are_planned_collision_free(
    name: str, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot
) -> None:
    robot, path, obstacles, clearance, q_init = _setup(SCENES[name], paper_robot, arm5)
    scene = Scene(robot, obstacles, clearance)
    chain = search(robot, path, robot.neutral() if q_init is None else q_init, scene, rng=np.random.default_rng(0))
    assert chain.q.shape == (path.n, robot.n_joints)
    plan = pr.plan(robot, path, obstacles=obstacles, clearance=clearance, q_init=q_init, seed=0)
    assert plan.success, plan.message
    assert [s.method for s in plan.stages][:3] == ["global", "gps", "smooth"]
    check_motion(plan, robot, scene)


def test_the_paper_method_also_plans_the_issue_example(paper_robot: pr.PlanarRobot) -> None:
    obstacles = [Circle((0.10, 0.50), 0.04), Circle((-0.15, 0.50), 0.04)]
    plan = pr.plan(paper_robot, pr.paper.circle_path(), "gps", obstacles=obstacles, clearance=0.01, q_init=Q0, seed=0)
    assert plan.success
    check_motion(plan, paper_robot, Scene(paper_robot, obstacles, 0.01))


NARROW = {
    "paper": [Circle((-0.042, 0.603), 0.04, "near"), Circle((0.096, 0.767), 0.04, "far")],
    "arm5": [Circle((0.517, 0.107), 0.04, "near"), Circle((0.25, 0.45), 0.04, "far")],
}


@pytest.mark.parametrize("which", ["paper", "arm5"])
def test_a_narrow_passage_is_planned_and_a_narrower_one_named(
    which: str, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot
) -> None:
    """The largest clearance the roadmap keeps among two posts (bisection to 1 mm): just below it the
    plan is collision-free (measured independently), just above it the error names a post. (Posts
    straddling the path itself, 3.5-10 cm apart, were all found impassable by the roadmap: the inner
    post would have to pass through the arm; only the certified gaps below are tested as impassable.)"""
    robot, path, q_init = _robot_path(which, paper_robot, arm5)
    posts = NARROW[which]
    lo, hi = 0.01, 0.07  # at 7 cm the via points themselves come within the clearance of a post
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        try:
            plan = pr.plan(robot, path, obstacles=posts, clearance=mid, q_init=q_init, seed=0)
        except pr.CollisionError as err:
            # Never a motion the roadmap found and the finish refused; at large clearances the path itself is refused.
            assert "in the roadmap" in str(err) or "the tracked point (in its link's" in str(err)
            hi = mid
            continue
        assert plan.success, plan.message
        check_motion(plan, robot, Scene(robot, posts, mid))
        lo = mid
    assert 0.01 < lo < 0.069
    with pytest.raises(pr.CollisionError, match="no collision-free motion in the roadmap") as info:
        pr.plan(robot, path, obstacles=posts, clearance=hi + 1e-3, q_init=q_init, seed=0)
    assert info.value.obstacle in ("near", "far")
    assert "RoadmapOptions" in str(info.value)


# -- impassable scenes: the named error ---------------------------------------------------------
def gap(path: pr.Path, segment: int, u: float, half_gap: float, radius: float = 0.02) -> list[Circle]:
    """Two posts of ``radius`` either side of the desired path at fraction ``u`` of ``segment``, their
    surfaces ``half_gap`` [m] from it."""
    a, b = path.points[segment], path.points[segment + 1]
    centre = path.point_on_segment(segment, u)[0]
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    return [
        Circle(tuple(centre + side * (half_gap + radius) * normal), radius, f"post_{name}")
        for side, name in ((1, "left"), (-1, "right"))
    ]


def _robot_path(which: str, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot) -> tuple:
    if which == "paper":
        return paper_robot, pr.paper.line_path(), Q0
    return arm5, pr.paths.line(LINE5["start"], LINE5["end"], n=20, duration=5.0), None


def _tip_capsule_radius(robot: pr.PlanarRobot) -> float:
    """The radius of the capsule that ends at the tracked point (asserted: it does)."""
    cap = Scene(robot, [], 0.0).arm.capsules[-1]
    assert np.allclose(cap.b, robot.fk(np.zeros(robot.n_joints)), atol=1e-12)
    return cap.radius


@pytest.mark.parametrize("which", ["paper", "arm5"])
def test_a_gap_too_narrow_for_the_last_link_at_a_via_point_is_named(
    which: str, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot
) -> None:
    """Certificate (geometry, not the search): the last link's capsule ends at the tip with radius 2 cm, and
    via point 10 lies 1.5 cm from both posts' surfaces: every configuration there intrudes, whatever the others.
    Refused before any search, naming the via point and the capsule (no roadmap can help)."""
    robot, path, q_init = _robot_path(which, paper_robot, arm5)
    posts = gap(path, 10, 0.0, 0.015)
    assert _tip_capsule_radius(robot) > 0.015 + 0.002
    with pytest.raises(pr.CollisionError, match=r"via point\(s\) #10 lie within the clearance of post_") as info:
        pr.plan(robot, path, obstacles=posts, clearance=0.002, q_init=q_init, seed=0)
    err = info.value
    assert err.obstacle.startswith("post_") and list(err.indices) == [10]
    assert f"in its link's {_tip_capsule_radius(robot):g} m capsule" in str(err)
    assert "the tip's capsule intrudes by 0.005 m" in str(err)  # 1.5 cm from the surface, less the 2 cm capsule
    assert err.plan is None  # nothing searched
    # The roadmap itself, asked directly, names the via point and its resolution.
    with pytest.raises(NoChain, match="via point 10 on its self-motion manifold is clear") as info:
        search(robot, path, robot.neutral() if q_init is None else q_init, Scene(robot, posts, 0.002), RoadmapOptions(),
               np.random.default_rng(0))
    resolution = "grid of 2.5 deg" if which == "paper" else "random restarts per via point"
    assert resolution in str(info.value) and "RoadmapOptions(resolution=" in str(info.value)
    assert list(info.value.indices) == [10]


@pytest.mark.parametrize("which", ["paper", "arm5"])
def test_a_gap_too_narrow_between_via_points_is_named(
    which: str, paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot
) -> None:
    """Certificate: the posts' surfaces are 1.5 cm from the middle of segment 9-10; any motion keeping the
    deviation bound (1 mm) takes the tip within 1.6 cm of them, inside the last link's 2 cm capsule. Via
    points 9 and 10 themselves (2.1 cm along the path) come within the clearance of the posts in their capsule's
    ball: refused before any search, naming the pair."""
    robot, path, q_init = _robot_path(which, paper_robot, arm5)
    posts = gap(path, 9, 0.5, 0.015)
    assert _tip_capsule_radius(robot) > 0.016 + 0.0005
    with pytest.raises(pr.CollisionError, match=r"via point\(s\) #9, #10 lie within|desired path between via points 9 and 10") as info:
        pr.plan(robot, path, obstacles=posts, clearance=0.0005, q_init=q_init, seed=0)
    err = info.value
    assert err.obstacle.startswith("post_") and list(err.indices) == [9, 10]
    assert err.plan is None  # refused before any search: the tip's capsule cannot pass
    # The roadmap itself, asked directly, names the pair.
    with pytest.raises(NoChain, match="no collision-free motion in the roadmap") as info:
        search(robot, path, robot.neutral() if q_init is None else q_init, Scene(robot, posts, 0.0005),
               RoadmapOptions(), np.random.default_rng(0))
    assert 9 in info.value.indices or 10 in info.value.indices


def test_bad_roadmap_options_are_refused(paper_robot: pr.PlanarRobot) -> None:
    with pytest.raises(pr.OptionsError, match="resolution"):
        RoadmapOptions(resolution=0.0)
    with pytest.raises(pr.OptionsError, match="samples"):
        RoadmapOptions(samples=0)
    with pytest.raises(pr.OptionsError, match="cost"):
        RoadmapOptions(cost="energy")
    with pytest.raises(pr.OptionsError, match="roadmap"):
        pr.plan(paper_robot, pr.paper.line_path(n=4), obstacles=[Circle((0.1, 0.5), 0.04)], roadmap="fine")


def test_a_finer_grid_is_used_and_reported(paper_robot: pr.PlanarRobot) -> None:
    obstacles = [Circle((0.10, 0.50), 0.04)]
    plan = pr.plan(
        paper_robot, pr.paper.line_path(), obstacles=obstacles, clearance=0.01, q_init=Q0, seed=0,
        roadmap=RoadmapOptions(resolution=np.deg2rad(1.0)),
    )  # fmt: skip
    coarse = pr.plan(paper_robot, pr.paper.line_path(), obstacles=obstacles, clearance=0.01, q_init=Q0, seed=0)
    stage = plan.stages[0]
    assert stage.method == "global" and stage.info["resolution"] == pytest.approx(np.deg2rad(1.0))
    ratio = np.array(stage.info["sampled"]) / np.array(coarse.stages[0].info["sampled"])
    assert np.all((ratio > 2.3) & (ratio < 2.7))  # 360 against 144 angles (x 2 elbows, those reachable)
    assert plan.success and coarse.success


def test_one_seed_one_chain_and_a_pause_holds_still(arm5: pr.PlanarRobot) -> None:
    """5R (sampled manifold): the same seed gives the same plan bit for bit; a repeated via point (a pause)
    gets the same joints as the one before it."""
    a = pr.paths.line((0.7, 0.3), (0.4, 0.5), n=5, duration=2.0)
    points = np.vstack([a.points[:3], a.points[2:]])  # via point 2 twice
    path = pr.Path(points, np.linspace(0.0, 2.0, points.shape[0]))
    posts = [Circle((0.517, 0.107), 0.04)]
    one = pr.plan(arm5, path, obstacles=posts, clearance=0.01, seed=4)
    two = pr.plan(arm5, path, obstacles=posts, clearance=0.01, seed=4)
    assert np.array_equal(one.q, two.q) and one.success
    chain = one.stages[0]
    assert chain.method == "global" and chain.info["manifold"] == "sampled"
    user = one.q if one.inserted is None else one.q[~one.inserted]
    assert np.array_equal(user[2], user[3])


def test_with_velocity_limits_the_chain_takes_the_least_time(paper_robot: pr.PlanarRobot) -> None:
    """cost="auto" with velocity limits: the chain's summed least step times (max_j |dq_j| / v_j) are no more
    than the least-D_j chain's, measured here from the chains themselves."""
    path, posts = pr.paper.line_path(), [Circle((0.10, 0.50), 0.04)]
    scene = Scene(paper_robot, posts, 0.01)
    v = np.array([1.0, 2.0, 4.0])

    def step_time(q: np.ndarray) -> float:
        return float(np.sum(np.max(np.abs(np.diff(np.vstack([Q0[None], q]), axis=0)) / v, axis=1)))

    fast = search(paper_robot, path, Q0, scene, velocity=v)
    least = search(paper_robot, path, Q0, scene, RoadmapOptions(cost="D_j"), velocity=v)
    assert fast.info["cost"] == "time" and least.info["cost"] == "D_j"
    assert step_time(fast.q) <= step_time(least.q) + 1e-12
    assert fast.info["step_time_bound"] == pytest.approx(step_time(fast.q), abs=1e-12)
    assert fast.cost >= least.cost - 1e-12  # D_j is the other chain's optimum
    with pytest.raises(pr.OptionsError, match="velocity limits"):
        search(paper_robot, path, Q0, scene, RoadmapOptions(cost="time"))
    plan = pr.plan(paper_robot, path, obstacles=posts, clearance=0.01, q_init=Q0, seed=0, velocity=v, acceleration=5.0)
    assert plan.success and plan.stages[0].info["cost"] == "time"
    check_motion(plan, paper_robot, scene)


def test_the_cli_takes_the_grid_step_and_refuses_a_bad_one(tmp_path) -> None:
    """``plan --roadmap-resolution DEG`` reaches the global stage (its record in plan.json); 0 is refused (exit 2)."""
    import json
    import subprocess
    import sys

    out = tmp_path / "out"
    args = [sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--obstacle", "0.10", "0.50", "0.04"]
    args += ["--clearance", "0.01", "--seed", "0"]
    done = subprocess.run(
        [*args, "--roadmap-resolution", "5", "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "plan.json").read_text())
    stage = next(s for s in record["stages"] if s["method"] == "global")
    assert stage["info"]["resolution"] == pytest.approx(np.deg2rad(5.0))
    bad = subprocess.run(
        [*args, "--roadmap-resolution", "0", "--out", str(tmp_path / "bad")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 2 and "--roadmap-resolution" in bad.stderr and "(0, 180]" in bad.stderr


def _coal_capsule(a: np.ndarray, b: np.ndarray, radius: float) -> tuple:
    """A coal capsule (its axis along its z) lying in the plane z = 0 along a-b."""
    d = np.array([*(b - a), 0.0])
    length = float(np.linalg.norm(d))
    z = d / length
    x = np.array([0.0, 0.0, 1.0])
    R = np.stack([x, np.cross(z, x), z], axis=1)
    return coal.Capsule(radius, length), coal.Transform3s(R, np.array([*(0.5 * (a + b)), 0.0]))


def test_the_issue_example_keeps_the_clearance_by_coal_on_pinocchio_frames(paper_robot: pr.PlanarRobot) -> None:
    """Fully independent of our geometry code: at 1 kHz along the issue's example, link capsules (2 cm, the
    shipped URDF's cylinders) between Pinocchio's joint placements and the tip, against tall coal cylinders
    for the posts and against each other (links 1 and 3), by coal's distance."""
    posts = [Circle((0.10, 0.50), 0.04), Circle((-0.15, 0.50), 0.04)]
    plan = pr.plan(paper_robot, pr.paper.circle_path(), obstacles=posts, clearance=0.01, q_init=Q0, seed=0)
    assert plan.success
    model, data = paper_robot.model, paper_robot.data
    ids = [model.getJointId(name) for name in paper_robot.joint_names]
    assert np.allclose(paper_robot.normal, [0, 0, 1])  # the plane is the world's XY: plane = world x, y
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    cylinders = [
        (coal.Cylinder(p.radius, 10.0), coal.Transform3s(np.eye(3), np.array([*p.center, 0.0]))) for p in posts
    ]
    t = np.append(np.arange(0.0, plan.duration, 1e-3), plan.duration)
    least = np.inf
    for q in plan.sample(t)[0]:
        pin.forwardKinematics(model, data, paper_robot.pin_configuration(q))
        points = [data.oMi[j].translation[:2].copy() for j in ids] + [paper_robot.fk_pinocchio(q)]
        links = [_coal_capsule(points[k], points[k + 1], 0.02) for k in range(3)]
        for cap, T in links:
            for cyl, Tc in cylinders:
                least = min(least, float(coal.distance(cap, T, cyl, Tc, req, res)))
        least = min(least, float(coal.distance(*links[0], *links[2], req, res)))
    assert least >= 0.01 - 1e-6


@pytest.mark.slow
def test_on_random_scenes_the_plan_is_clear_exactly_when_the_roadmap_holds_a_chain(
    paper_robot: pr.PlanarRobot, arm5: pr.PlanarRobot
) -> None:
    """Seeded random posts and boxes (3R and 5R, three paths, clearance 0-1 cm): where the roadmap search
    finds a chain the plan succeeds and its motion is clear at 10 kHz (NumPy reference); where it finds none
    the plan raises the named error; nothing else (a refusal before any search, e.g. a via point inside an
    obstacle, is skipped)."""
    rng = np.random.default_rng(11)
    paths = [pr.paper.line_path(), pr.paper.circle_path(), pr.paths.line((0.6, -0.3), (-0.4, 0.6), n=15, duration=4.0)]
    outcomes = {"chain": 0, "none": 0, "refused": 0}
    for trial in range(16):
        robot = paper_robot if trial % 2 == 0 else arm5
        path = paths[trial % 3]
        obstacles: list = []
        for j in range(int(rng.integers(2, 7))):
            c = rng.uniform([-0.8, -0.4], [0.8, 0.95])
            if rng.uniform() < 0.3:
                w, h = rng.uniform(0.03, 0.1, 2)
                obstacles.append(
                    Polygon([c, c + np.array([w, 0.0]), c + np.array([w, h]), c + np.array([0.0, h])], name=f"box{j}")
                )
            else:
                obstacles.append(Circle(tuple(c), float(rng.uniform(0.03, 0.09)), f"post{j}"))
        clearance = float(rng.choice([0.0, 0.005, 0.01]))
        q_init = Q0 if robot is paper_robot else None
        try:
            plan = pr.plan(robot, path, obstacles=obstacles, clearance=clearance, q_init=q_init, seed=0)
        except pr.CollisionError as err:
            if "in the roadmap" not in str(err):
                assert "tracked point" in str(err) or "desired path" in str(err) or "base" in str(err), str(err)
                outcomes["refused"] += 1
                continue
            outcomes["none"] += 1
            assert err.plan is not None and not err.plan.success
            if robot is paper_robot:  # the closed-form roadmap does not depend on the seed: the search agrees
                with pytest.raises(NoChain):
                    search(robot, path, Q0, Scene(robot, obstacles, clearance))
            continue
        outcomes["chain"] += 1
        assert plan.success, plan.message
        check_motion(plan, robot, Scene(robot, obstacles, clearance))
    # The impassable scenes here are refused before any search since the check counts the tip's capsule, or
    # solved on the finer roadmap; the named error after a search is tested on certified scenes above.
    assert outcomes["chain"] >= 5 and outcomes["none"] + outcomes["refused"] >= 1


# -- the finer roadmap, and what a best-effort chain breaks ------------------------------------------------
#: A scene of the obstacle review (5R arm, 1.5 cm capsules): the default roadmap holds no chain for these seeds,
#: the finer one does for seed 1 and not for seed 5.
REVIEW_LINE = ((-0.47281989623209136, 0.5682418889228676), (-0.02446632219675382, 0.7529646699222915))
REVIEW_OBSTACLES = [
    Polygon([[-0.47767, 0.74128], [-0.38744, 0.72198], [-0.38068, 0.75355], [-0.43933, 0.76610], [-0.42678, 0.82475],
             [-0.45836, 0.83151]], name="ob0"),
    Polygon([[-0.31846, 0.84470], [-0.31789, 0.80397], [-0.29371, 0.80431], [-0.29428, 0.84504]], name="ob1"),
    Circle((-0.20885614302038913, 0.44785472197202403), 0.027139081572042294, name="ob2"),
    Circle((0.0036381539069918756, 0.5525590499757508), 0.039822316636483834, name="ob3"),
]


def _review_plan(arm5: pr.PlanarRobot, seed: int) -> pr.Plan:
    path = pr.paths.line(*REVIEW_LINE, n=21, duration=4.181120219646893)
    return pr.plan(arm5, path, obstacles=REVIEW_OBSTACLES, clearance=0.0491, link_radius=0.015, seed=seed)


def test_a_scene_the_default_roadmap_misses_is_planned_on_the_finer_one(arm5: pr.PlanarRobot) -> None:
    plan = _review_plan(arm5, seed=1)
    assert plan.success, plan.message
    (stage,) = [s for s in plan.stages if s.method == "global"]
    assert stage.info["roadmaps"] == 2 and stage.info["resolution"] == pytest.approx(np.deg2rad(1.0))
    check_motion(plan, arm5, Scene(arm5, REVIEW_OBSTACLES, 0.0491, 0.015))
    # Options given are used as given: the default roadmap alone holds no chain here.
    with pytest.raises(pr.CollisionError, match="400 random restarts"):
        pr.plan(arm5, plan.path, obstacles=REVIEW_OBSTACLES, clearance=0.0491, link_radius=0.015, seed=1,
                roadmap=RoadmapOptions())


def test_a_best_effort_chain_says_what_it_breaks(arm5: pr.PlanarRobot) -> None:
    """The CollisionError's plan: its violations are the contract's, measured here again (10 kHz, own deviation)."""
    with pytest.raises(pr.CollisionError, match="1200 random restarts") as info:
        _review_plan(arm5, seed=5)
    plan = info.value.plan
    assert plan is not None and not plan.success and plan.violations
    t = np.append(np.arange(0.0, plan.duration, 1.0 / RATE), plan.duration)
    q = plan.sample(t)[0]
    closest = float(Scene(arm5, REVIEW_OBSTACLES, 0.0491, 0.015).distances_reference(q).min())
    kinds = {v["kind"] for v in plan.violations}
    within = closest < 0.0491 - 1e-6
    said = ("the best-effort chain collides" if closest < 0 else "the best-effort chain comes within the clearance")
    assert (said in plan.message) == within and ("clearance" in kinds) == within
    a, b = np.asarray(REVIEW_LINE[0]), np.asarray(REVIEW_LINE[1])
    tip = arm5.fk_unchecked(q)
    u = np.clip((tip - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    deviation = float(np.linalg.norm(tip - (a + u[:, None] * (b - a)), axis=1).max())
    assert ("deviation" in kinds) == (deviation > 1e-3 + 1e-6)
    assert plan.deviation == pytest.approx(deviation, abs=1e-4)
    for v in [v for v in plan.violations if v["kind"] != "clearance"][:3]:  # the message names the first three
        assert v["message"] in plan.message
