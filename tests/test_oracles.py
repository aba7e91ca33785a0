"""Every guarantee measured by an oracle independent of the code that enforces it.

* Deviation: the tip (Pinocchio's frame placement) against the desired geometry by our own brute
  force (the segment or arc sampled finely, then refined around the nearest sample), on a sampling
  10x denser than the planner's 1 kHz and offset from its instants; never ``Path.distance_to_segment``.
* Clearance: coal's signed distances between capsules posed from Pinocchio's joint placements (in the
  world, not the plane) and the obstacles extruded along the plane's normal, self-collision included.
* Retiming: the limits on a dense offset sampling to 1 + 1e-6; the minimum time against the closed
  form of a one-joint rest-to-rest move and against toppra run here on a fine grid of the same joint path.

``tests/mutants.py`` breaks each enforcing function in turn and checks that these tests notice.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.motion.motion import Motion
from planar_redundant.obstacles import Circle, Polygon, Scene
from planar_redundant.optim import GAOptions

QUICK_GA = GAOptions(population_size=40, max_generations=60, elite_count=2)
#: The planner checks at 1 kHz; the oracles sample 10x denser, shifted by an irrational fraction of a step.
ORACLE_RATE = 10_000.0
OFFSET = (np.sqrt(2.0) - 1.0) / ORACLE_RATE


def offset_times(duration: float, rate: float = ORACLE_RATE) -> np.ndarray:
    """Instants ``OFFSET + k / rate`` in (0, duration): none on the planner's 1 kHz grid nor on a knot."""
    return np.arange(OFFSET * ORACLE_RATE / rate, duration, 1.0 / rate)


# -- own geometry --------------------------------------------------------------------------------
def _refine_min(curve, p: np.ndarray, coarse: int = 33, rounds: int = 6) -> np.ndarray:
    """min over u in [0, 1] of |curve(u) - p| for points p (m, 2), by brute force: a grid of
    ``coarse`` samples, then ``rounds`` times a grid of as many around the best sample (each round
    narrows the bracket 16-fold: 1e-8 of the segment after 6). The distance to a chord or to an arc
    of less than half a turn is unimodal in u, so the coarse grid's best sample brackets the minimum."""
    m = p.shape[0]
    lo, hi = np.zeros(m), np.ones(m)
    best = np.full(m, np.inf)
    for _ in range(rounds + 1):
        u = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, coarse)[None, :]
        d = np.linalg.norm(curve(u) - p[:, None, :], axis=2)
        k = np.argmin(d, axis=1)
        best = np.minimum(best, d[np.arange(m), k])
        step = (hi - lo) / (coarse - 1)
        centre = u[np.arange(m), k]
        lo, hi = np.clip(centre - step, 0.0, 1.0), np.clip(centre + step, 0.0, 1.0)
    return best


def brute_deviation(path: pr.Path, original: pr.Path, segment: np.ndarray, tip: np.ndarray) -> np.ndarray:
    """Distance [m] from tips (m, 2) to the desired geometry between via points ``segment`` and the next of
    ``path``: the chord for a line, the arc of ``original``'s circle (its centre, radius and sense) for a circle."""
    a, b = path.points[segment], path.points[segment + 1]
    if "radius" not in original.meta:
        return _refine_min(lambda u: a[:, None, :] + u[..., None] * (b - a)[:, None, :], tip)
    c, r = np.asarray(original.meta["center"], dtype=float), float(original.meta["radius"])
    t0 = np.arctan2(a[:, 1] - c[1], a[:, 0] - c[0])
    t1 = np.arctan2(b[:, 1] - c[1], b[:, 0] - c[0])
    sense = -1.0 if original.meta.get("clockwise", False) else 1.0
    sweep = sense * np.mod(sense * (t1 - t0), 2 * np.pi)  # the way the path travels

    def arc(u: np.ndarray) -> np.ndarray:
        ang = t0[:, None] + u * sweep[:, None]
        return np.stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)], axis=-1)

    return _refine_min(arc, tip)


def pinocchio_tips(robot: pr.PlanarRobot, q: np.ndarray) -> np.ndarray:
    """Tips in plane coordinates (m, 2) from Pinocchio's world frame placement, one configuration at a time."""
    world = np.array([robot.fk_world_pinocchio(qi) for qi in q])
    return robot.to_plane(world)


def oracle_deviation(robot: pr.PlanarRobot, plan: pr.Plan, original: pr.Path, t: np.ndarray) -> np.ndarray:
    """Deviation [m] at ``t`` by own geometry. The tips: the arm's batched FK, which Pinocchio confirms
    here on every 25th sample (to 1e-12 m; tests/test_robot.py checks it everywhere) to keep the test fast."""
    q = plan.sample(t)[0]
    tips = robot.fk(q)
    np.testing.assert_allclose(tips[::25], pinocchio_tips(robot, q[::25]), rtol=0, atol=1e-12)
    segment = np.clip(np.searchsorted(plan.times, t, side="right") - 1, 0, plan.path.n - 2)
    return brute_deviation(plan.path, original, segment, tips)


def test_the_brute_force_distance_matches_hand_values() -> None:
    """The oracle itself: a point beside a chord, beyond its end, and off an arc (inside / outside its sector)."""
    line = pr.paths.line((0.0, 0.0), (1.0, 0.0), 2)
    p = np.array([[0.3, 0.2], [1.3, -0.4], [-0.3, 0.4], [0.5, 0.0]])
    np.testing.assert_allclose(brute_deviation(line, line, np.zeros(4, dtype=int), p), [0.2, 0.5, 0.5, 0.0], atol=1e-12)
    circle = pr.paths.circle((0.0, 0.0), 1.0, n=5)  # quarter arcs, counter-clockwise from angle 0
    p = np.array([[1.2 * np.cos(0.4), 1.2 * np.sin(0.4)], [0.5 * np.cos(1.0), 0.5 * np.sin(1.0)], [1.0, -1.0]])
    got = brute_deviation(circle, circle, np.zeros(3, dtype=int), p)
    np.testing.assert_allclose(got, [0.2, 0.5, 1.0], atol=1e-12)


@pytest.mark.parametrize("bound", [1e-3, 2e-4])
@pytest.mark.parametrize("kind", ["line", "circle"])
def test_deviation_bound_holds_by_own_geometry_at_10khz_offset(paper_robot: pr.PlanarRobot, kind: str, bound: float) -> None:
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    plan = pr.plan(paper_robot, path, "gps", weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT, seed=0, deviation=bound)
    assert plan.success, plan.message
    assert plan.inserted is not None and plan.inserted.sum() > 0  # the bound had work to do
    # The user's via points are kept; inserted ones lie on the user's geometry (own formula, < 1e-12 m).
    np.testing.assert_array_equal(plan.path.points[~plan.inserted], path.points)
    new = plan.path.points[plan.inserted]
    if kind == "circle":
        c, r = np.asarray(path.meta["center"]), path.meta["radius"]
        off = np.abs(np.hypot(*(new - c).T) - r)
    else:
        a, b = path.points[0], path.points[-1]
        u = (b - a) / np.linalg.norm(b - a)
        off = np.abs((new - a) @ np.array([-u[1], u[0]]))  # distance to the line through a, b
        along = (new - a) @ u
        assert np.all((along > 0) & (along < np.linalg.norm(b - a)))
    assert off.max() < 1e-12
    # ... and tracked exactly (Pinocchio).
    tips = pinocchio_tips(paper_robot, plan.q)
    assert np.max(np.linalg.norm(tips - plan.path.points, axis=1)) <= 1e-12
    # The motion between them, 10x denser than the planner's check and never on its instants.
    t = offset_times(plan.duration)
    assert t.size >= 10 * 1000 * plan.duration - 1
    dev = oracle_deviation(paper_robot, plan, path, t)
    assert dev.max() <= bound * (1 + 1e-9), dev.max()
    assert dev.max() >= 0.3 * bound  # a real bound: the motion uses it (not a trivially straight motion)


# -- clearance -----------------------------------------------------------------------------------
def _coal_distance(s1, T1, s2, T2) -> float:
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = 1e-13
    req.enable_signed_distance = True
    return float(coal.distance(s1, T1, s2, T2, req, res))


def _capsule_between(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[coal.Capsule, coal.Transform3s]:
    """A coal capsule (axis along its local z) from world point a to world point b (3,)."""
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    R = np.stack([x, np.cross(z, x), z], axis=1)
    return coal.Capsule(radius, length), coal.Transform3s(R, 0.5 * (a + b))


def _obstacle_shapes(robot: pr.PlanarRobot, obstacles) -> list[tuple[coal.CollisionGeometry, coal.Transform3s]]:
    """Circles as cylinders, polygons (their convex parts) as prisms, 2 m tall along the plane's normal, in the world."""
    n = np.asarray(robot.normal, dtype=float)
    out = []
    for o in obstacles:
        if isinstance(o, Circle):
            centre = robot.to_world(np.asarray(o.center))
            z = n
            helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
            x = np.cross(helper, z)
            x /= np.linalg.norm(x)
            out.append((coal.Cylinder(o.radius, 2.0), coal.Transform3s(np.stack([x, np.cross(z, x), z], axis=1), centre)))
        else:
            for part in o.parts:
                w = robot.to_world(np.asarray(part))
                prism = [np.asarray(x, dtype=float) for x in np.concatenate([w - n, w + n])]
                out.append((coal.Convex.convexHull(prism, False, ""), coal.Transform3s()))
    return out


def posed_capsules(robot: pr.PlanarRobot, q: np.ndarray, radius: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """World endpoints of each link's capsule at q: Pinocchio's joint origins, the last link to the tip frame."""
    model, data = robot.model, robot.data
    pin.framesForwardKinematics(model, data, robot.pin_configuration(q))
    origins = [data.oMi[model.getJointId(name)].translation.copy() for name in robot.joint_names]
    origins.append(robot.fk_world_pinocchio(q))
    return [(origins[k], origins[k + 1]) for k in range(robot.n_joints)]


def coal_min_distance(robot: pr.PlanarRobot, q: np.ndarray, radius: float, obstacles, self_collision: bool) -> np.ndarray:
    """(m,) least signed distance by coal over every link-obstacle pair and (optionally) every non-adjacent link pair."""
    shapes = _obstacle_shapes(robot, obstacles)
    out = np.empty(q.shape[0])
    for i, qi in enumerate(q):
        caps = [_capsule_between(a, b, radius) for a, b in posed_capsules(robot, qi, radius)]
        best = np.inf
        for cap, T in caps:
            for shape, S in shapes:
                best = min(best, _coal_distance(cap, T, shape, S))
        if self_collision:
            for j in range(len(caps)):
                for k in range(j + 2, len(caps)):
                    best = min(best, _coal_distance(*caps[j], *caps[k]))
        out[i] = best
    return out


def test_scene_self_distances_equal_coal_capsule_to_capsule(paper_robot: pr.PlanarRobot) -> None:
    """Scene's self-collision pairs (non-adjacent links) at random configurations: coal's capsule-capsule distance."""
    robot = pr.PlanarRobot.from_urdf(pr.urdf.planar_chain_urdf([0.3, 0.25, 0.2, 0.15]))
    scene = Scene(robot, [], 0.0, link_radius=0.02, self_collision=True)
    pairs = scene.arm.self_pairs  # capsule k is link k + 1, from joint k's origin to joint k + 1's (or the tip)
    assert [tuple(p) for p in pairs] == [(0, 2), (0, 3), (1, 3)]
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (300, 4))
    ours = scene.distances(q)
    assert ours.shape == (300, 3)
    compared = 0
    for i, qi in enumerate(q):
        caps = [_capsule_between(a, b, 0.02) for a, b in posed_capsules(robot, qi, 0.02)]
        for p, (j, k) in enumerate(pairs):
            expected = _coal_distance(*caps[j], *caps[k])
            if expected > 1e-6:  # apart: equal; touching or crossing: both say so
                assert ours[i, p] == pytest.approx(expected, abs=1e-9)
                compared += 1
            else:
                assert ours[i, p] <= 1e-6
    assert compared > 500


RADIUS = 0.015
POST = Circle((-0.042, 0.603), 0.04, "post")
WEDGE = Polygon([[0.42, 0.98], [0.55, 0.96], [0.5, 1.08]], "wedge")


@pytest.fixture(scope="module", params=["xy", "xz_raised"])
def obstacle_plan(request: pytest.FixtureRequest, paper_robot: pr.PlanarRobot) -> tuple[pr.PlanarRobot, pr.Plan, list]:
    """A plan among a circle and a polygon: the paper's arm, and the same arm in the world's XZ plane on a raised,
    offset base (normal -Y: plane coordinates mirrored, so the path and obstacles are mirrored about the base)."""
    line = pr.paper.line_path(n=10)
    if request.param == "xy":
        robot, path, obstacles = paper_robot, line, [POST, WEDGE]
    else:
        robot = pr.PlanarRobot.from_urdf(pr.urdf.planar_chain_urdf([0.4, 0.3, 0.3], axis=(0.0, 1.0, 0.0), base_xyz=(0.1, 0.0, 0.5)))
        b, m = robot.base, np.array([1.0, -1.0])
        path = pr.paths.line(line.points[0] * m + b, line.points[-1] * m + b, 10, duration=5.0)
        obstacles = [Circle(tuple(np.array(POST.center) * m + b), POST.radius, "post"),
                     Polygon((np.array(WEDGE.vertices) * m + b).tolist(), "wedge")]
    plan = pr.plan(robot, path, seed=0, q_init=pr.paper.Q_INIT, obstacles=obstacles, clearance=0.01,
                   link_radius=RADIUS, ga_options=QUICK_GA)
    return robot, plan, obstacles


def test_clearance_holds_by_coal_on_posed_geometry_at_10khz_offset(obstacle_plan: tuple) -> None:
    robot, plan, obstacles = obstacle_plan
    assert plan.success, plan.message
    # Where the motion comes closest (the planner's own contact +- 50 ms), at 10 kHz offset; elsewhere at 2 kHz offset.
    t_all = offset_times(plan.duration, 2000.0)
    t0 = plan.min_clearance.time
    near = offset_times(plan.duration)
    near = near[np.abs(near - t0) <= 0.05]
    t = np.unique(np.concatenate([t_all, near]))
    d = coal_min_distance(robot, plan.sample(t)[0], RADIUS, obstacles, self_collision=True)
    assert d.min() >= 0.01 - 1e-9, d.min()
    assert d.min() <= 0.01 + 0.005, d.min()  # the obstacles are in the way: the clearance binds
    # The planner's own report agrees with coal's least distance (its sampling is coarser: to 0.1 mm).
    assert plan.min_clearance.distance == pytest.approx(d.min(), abs=1e-4)


def test_self_collision_clearance_holds_by_coal(paper_robot: pr.PlanarRobot) -> None:
    """Starting folded (link 3 back across link 1), tracking a line from there: without a clearance the
    motion starts in self-collision; with one, coal finds every non-adjacent pair >= the clearance."""
    q0 = np.array([0.3, 2.4, 2.2])
    start = paper_robot.fk(q0)
    path = pr.paths.line(start, start + np.array([-0.1, 0.08]), 8, duration=2.0)
    free = pr.plan(paper_robot, path, "gps", seed=1, q_init=q0, ga_options=QUICK_GA)
    plan = pr.plan(paper_robot, path, "gps", seed=1, q_init=q0, clearance=0.03, link_radius=0.01, ga_options=QUICK_GA)
    assert plan.success, plan.message
    assert plan.min_clearance.self_collision  # no obstacle: the closest pair is two links
    t = offset_times(plan.duration, 5000.0)
    d = coal_min_distance(paper_robot, plan.sample(t)[0], 0.01, [], self_collision=True)
    assert d.min() >= 0.03 - 1e-9, d.min()
    assert plan.min_clearance.distance == pytest.approx(d.min(), abs=1e-4)
    t_free = offset_times(free.duration, 1000.0)  # only to show the premise: the free motion self-collides
    assert coal_min_distance(paper_robot, free.sample(t_free)[0], 0.01, [], self_collision=True).min() < 0


# -- retiming ------------------------------------------------------------------------------------
def dense_offset_times(motion: Motion) -> np.ndarray:
    """20 kHz offset, plus 9 offset instants inside every interval of the timing law (some last microseconds:
    the retimer puts a grid point just before every knot, where the joint path's curvature jumps)."""
    g = motion.grid_t
    u = (np.arange(9) + np.sqrt(2.0) - 1.0) / 9.0
    inside = (g[:-1, None] + u[None, :] * np.diff(g)[:, None]).ravel()
    return np.unique(np.concatenate([offset_times(motion.duration, 20_000.0), inside]))


def closed_form_rest_to_rest(d: float, v: float, a: float) -> float:
    """Least time [s] to move one joint by d at rest at both ends with |qd| <= v, |qdd| <= a."""
    return d / v + v / a if d > v * v / a else 2.0 * np.sqrt(d / a)


ONE_JOINT = [(1.2, 0.8, 2.0), (0.3, 2.0, 1.5), (2.0, 1.0, 1.0)]


def _one_joint(d: float, v: float, a: float) -> tuple[Motion, float]:
    """A one-joint move 0 -> d through 11 evenly spaced via points, retimed; and the closed-form least time."""
    motion = Motion.through(np.linspace(0.0, 4.0, 11), d * np.linspace(0.0, 1.0, 11)[:, None])
    retimed, _ = pr.motion.timing.retime_motion(motion, v, a, ["j"])
    return retimed, closed_form_rest_to_rest(d, v, a)


@pytest.mark.parametrize(("d", "v", "a"), ONE_JOINT)
def test_one_joint_retime_is_never_faster_than_the_closed_form_and_keeps_the_limits(d: float, v: float, a: float) -> None:
    """Below the bang(-coast)-bang time some limit must be broken: the retimed duration is never below it
    (a 5 % looser limit would bring it 2.5-5 % below), and the limits hold to 1e-6 at 20 kHz offset."""
    retimed, best = _one_joint(d, v, a)
    assert retimed.duration >= best * (1 - 1e-9), (retimed.duration, best)
    # Measured: 1.14-1.22 x the closed form (before the dynamics issue: now within the bound below); a bound on how far from optimal it may drift.
    assert retimed.duration <= best * 1.25, (retimed.duration, best)
    t = dense_offset_times(retimed)
    _, qd, qdd = retimed.sample(t)
    assert np.abs(qd).max() <= v * (1 + 1e-6) and np.abs(qdd).max() <= a * (1 + 1e-6)
    assert max(np.abs(qd).max() / v, np.abs(qdd).max() / a) >= 0.99  # a limit binds
    # The joint really moves by d and stops.
    qe, qde, _ = retimed.sample(np.array([0.0, retimed.duration]))
    np.testing.assert_allclose(qe[:, 0], [0.0, d], atol=1e-12)
    np.testing.assert_allclose(qde, 0.0, atol=1e-9)


@pytest.mark.parametrize(("d", "v", "a"), ONE_JOINT)
def test_one_joint_retime_is_within_2_percent_of_the_closed_form(d: float, v: float, a: float) -> None:
    retimed, best = _one_joint(d, v, a)
    assert retimed.duration <= best * 1.02, (retimed.duration, best)


def toppra_reference(motion: Motion, vmax: np.ndarray, amax: np.ndarray, n_grid: int = 3000) -> tuple[float, float]:
    """toppra run here on the same joint path (a cubic spline through 4000 samples of it) and a 3000-point grid.

    Returns ``(raw, feasible)`` [s]: toppra's duration, which enforces the limits at its grid points only
    (so it is a lower bound up to the discretisation), and that duration stretched uniformly until the limits
    hold at 200,000 instants (a feasible motion: an upper bound on the least time)."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    s = np.linspace(motion.knots[0], motion.knots[-1], 4000)
    path = toppra.SplineInterpolator(s, motion.path(s, 0))
    cons = [
        constraint.JointVelocityConstraint(np.stack([-vmax, vmax], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-amax, amax], axis=1),
                                               discretization_scheme=constraint.DiscretizationType.Interpolation),
    ]
    instance = algo.TOPPRA(cons, path, gridpoints=np.linspace(s[0], s[-1], n_grid), solver_wrapper="seidel",
                           parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0.0, 0.0)
    assert traj is not None
    t = np.linspace(0.0, traj.duration, 200_001)
    rv, ra = (np.abs(traj(t, 1)) / vmax).max(), (np.abs(traj(t, 2)) / amax).max()
    return float(traj.duration), float(traj.duration * max(1.0, rv, np.sqrt(ra)))


RETIME_CASES = [("line", 1.0, 4.0), ("circle", [1.2, 0.9, 1.5], [3.0, 2.0, 5.0])]


def _retimed(robot: pr.PlanarRobot, kind: str, velocity, acceleration) -> tuple[pr.Plan, pr.Plan, np.ndarray, np.ndarray]:
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    base = pr.plan(robot, path, "gps", weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT, seed=0)
    vmax = np.broadcast_to(np.asarray(velocity, dtype=float), (3,))
    amax = np.broadcast_to(np.asarray(acceleration, dtype=float), (3,))
    return base, pr.retime(base, velocity=velocity, acceleration=acceleration), vmax, amax


@pytest.mark.parametrize(("kind", "velocity", "acceleration"), RETIME_CASES)
def test_retime_keeps_limits_to_1e6_on_dense_offset_sampling_against_toppra(
    paper_robot: pr.PlanarRobot, kind: str, velocity, acceleration
) -> None:
    base, plan, vmax, amax = _retimed(paper_robot, kind, velocity, acceleration)
    t = dense_offset_times(plan.trajectory)
    _, qd, qdd = plan.sample(t)
    rv, ra = (np.abs(qd) / vmax).max(), (np.abs(qdd) / amax).max()
    assert rv <= 1 + 1e-6 and ra <= 1 + 1e-6, (rv, ra)
    assert max(rv, ra) >= 0.9  # some limit binds (the uniform correction t -> k t leaves the others below)
    # Against toppra run here on a grid 10x finer: never faster than its grid-point-only timing; no slower than
    # 1.7 x its feasible (stretched) timing. Measured before the dynamics issue: line 1.06 x, circle 1.61-1.66 x; now within 3 % (below).
    raw, feasible = toppra_reference(base.trajectory, vmax, amax)
    # (raw is not a strict lower bound: the reference is a cubic spline through 4000 samples of the C1 joint
    # path, whose curvature overshoots near the knots; 1.9 % faster than it on the circle was measured.)
    assert plan.duration >= raw * 0.95, (plan.duration, raw)
    assert plan.duration <= feasible * 1.7, (plan.duration, feasible)
    # The tip still traces the same curve: the via points in order, at the new arrival times.
    tips = pinocchio_tips(paper_robot, plan.sample(plan.times)[0])
    np.testing.assert_allclose(tips, plan.path.points, atol=1e-9)


@pytest.mark.parametrize(("kind", "velocity", "acceleration"), RETIME_CASES)
def test_retime_is_within_3_percent_of_a_feasible_fine_grid_toppra(paper_robot: pr.PlanarRobot, kind: str, velocity, acceleration) -> None:
    base, plan, vmax, amax = _retimed(paper_robot, kind, velocity, acceleration)
    assert plan.duration <= toppra_reference(base.trajectory, vmax, amax)[1] * 1.03


def _line_within_reach(robot: pr.PlanarRobot) -> pr.Path:
    """A 12-point line well inside the reach of ``robot``, away from the base."""
    inner, outer = robot.reach()
    a = robot.base + (inner + 0.45 * (outer - inner)) * np.array([np.cos(0.3), np.sin(0.3)])
    b = robot.base + (inner + 0.75 * (outer - inner)) * np.array([np.cos(1.2), np.sin(1.2)])
    return pr.paths.line(a, b, 12, duration=3.0)


@pytest.mark.parametrize("arm", ["xz_raised", "prismatic_rpr"])
def test_deviation_bound_holds_by_own_geometry_on_other_arms(arm: str) -> None:
    """The same oracle on an arm in the XZ plane on a raised base, and on one with a prismatic joint (gps)."""
    if arm == "xz_raised":
        urdf = pr.urdf.planar_chain_urdf([0.35, 0.3, 0.2], axis=(0.0, 1.0, 0.0), base_xyz=(0.1, 0.0, 0.5))
    else:
        urdf = pr.urdf.planar_chain_urdf([0.3, 0.3, 0.2], joint_types=["revolute", "prismatic", "revolute"],
                                         limits=[(-3.0, 3.0), (0.0, 0.3), (-2.5, 2.5)])
    robot = pr.PlanarRobot.from_urdf(urdf)
    path = _line_within_reach(robot)
    bound = 2e-4
    plan = pr.plan(robot, path, "gps", seed=0, ga_options=QUICK_GA, deviation=bound)
    assert plan.success, plan.message
    dev = oracle_deviation(robot, plan, path, offset_times(plan.duration))
    assert dev.max() <= bound * (1 + 1e-9), dev.max()
    assert plan.inserted is not None and plan.inserted.sum() > 0  # unbounded, the gps motion strays 3 mm - 0.3 m
    new = plan.path.points[plan.inserted]
    a, b = path.points[0], path.points[-1]
    u = (b - a) / np.linalg.norm(b - a)
    assert np.abs((new - a) @ np.array([-u[1], u[0]])).max() < 1e-12
