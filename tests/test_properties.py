"""Property tests (hypothesis): kinematics against Pinocchio on random planar chains, paths,
Plan JSON and the optimizers' contracts.

Every test is derandomized (``derandomize=True``, no example database): CI runs the same
examples every time. The chains are written as URDF strings here, independently of
:func:`planar_redundant.model.urdf.planar_chain_urdf`, and the reference placement comes from a
Pinocchio model built from the same string by this file, not from the robot under test.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest
from _helpers import rpy_matrix
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import planar_redundant as pr
from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search
from planar_redundant.paths import path as paths
from planar_redundant.planning.result import Plan, Stage

#: Shared settings: repeatable (derandomized, no database), no deadline (Pinocchio loads vary).
PROPERTY = settings(derandomize=True, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

FK_TOL = 1e-11  # [m], chains of at most ~3 m
X, Y, Z = np.eye(3)


# -- random planar chains as URDF strings ---------------------------------------------------
@dataclass(frozen=True)
class Chain:
    """A generated URDF and what the generator knows about it."""

    xml: str
    kinds: tuple[str, ...]  # moving joints only, in order
    normal: np.ndarray  # world direction of the revolute axes (up to sign)
    has_revolute: bool


def _num(v: float) -> str:
    return repr(float(v))


def _vec(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(_num(x) for x in v)


finite = st.floats(-1.0, 1.0, allow_nan=False, allow_subnormal=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False, allow_subnormal=False)
length = st.floats(0.0, 0.6, allow_nan=False, allow_subnormal=False)


@st.composite
def unit_vectors(draw: st.DrawFn) -> np.ndarray:
    v = np.array([draw(finite), draw(finite), draw(finite)])
    if np.linalg.norm(v) < 0.1:
        v = np.array([0.0, 0.0, 1.0])
    return v / np.linalg.norm(v)


@st.composite
def planar_chains(draw: st.DrawFn) -> Chain:
    """Serial planar chains with 1-5 moving joints, fixed joints in between, any plane.

    Two ways to tilt the plane: ``"mount"`` rotates a mounting frame by a random rpy
    and then keeps every joint about local +-Z (joint frames may turn about Z and flip
    upside down, roll = pi); ``"axis"`` keeps every frame aligned with the world and
    writes the axes as +-normal for a random unit normal. Origins have random in-plane
    components and random offsets along the normal.
    """
    n = draw(st.integers(1, 5))
    kinds = tuple(draw(st.lists(st.sampled_from(["revolute", "continuous", "prismatic"]), min_size=n, max_size=n)))
    mode = draw(st.sampled_from(["mount", "axis"]))
    if mode == "mount":
        mount_rpy = (draw(angle), draw(angle), draw(angle))
        normal_local, R = Z, rpy_matrix(*mount_rpy)
        normal = R @ Z
        t1, t2 = X, Y
    else:
        mount_rpy = (0.0, 0.0, 0.0)
        normal = draw(unit_vectors())
        normal_local = normal
        t1 = np.cross(normal, X if abs(normal[0]) < 0.9 else Y)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(normal, t1)

    def origin() -> str:
        a, r, h = draw(angle), draw(length), draw(finite) * 0.2  # h: offset along the normal
        xyz = r * (math.cos(a) * t1 + math.sin(a) * t2) + h * normal_local
        if mode == "mount":
            rpy = (math.pi if draw(st.booleans()) else 0.0, 0.0, draw(angle))
        else:
            rpy = (0.0, 0.0, 0.0)
        return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'

    base = f'<origin xyz="{_vec((draw(finite), draw(finite), draw(finite)))}" rpy="{_vec(mount_rpy)}"/>'
    links = ['<link name="base_link"/>', '<link name="mount"/>']
    joints = [f'<joint name="mount_joint" type="fixed"><parent link="base_link"/><child link="mount"/>{base}</joint>']
    parent = "mount"
    for k, kind in enumerate(kinds):
        if draw(st.integers(0, 3)) == 0:  # a fixed joint in between
            links.append(f'<link name="spacer_{k}"/>')
            joints.append(f'<joint name="spacer_joint_{k}" type="fixed"><parent link="{parent}"/><child link="spacer_{k}"/>{origin()}</joint>')
            parent = f"spacer_{k}"
        sign = -1.0 if draw(st.booleans()) else 1.0
        if kind == "prismatic":
            a = draw(angle)
            axis = math.cos(a) * t1 + math.sin(a) * t2
            limit = f'<limit lower="{_num(-draw(length))}" upper="{_num(draw(length) + 0.01)}" effort="1" velocity="1"/>'
        else:
            axis = sign * normal_local
            lo = -draw(st.floats(0.1, 4.0))
            limit = f'<limit lower="{_num(lo)}" upper="{_num(lo + draw(st.floats(0.1, 8.0)))}" effort="1" velocity="1"/>' if kind == "revolute" else ""
        links.append(f'<link name="link_{k}"/>')
        joints.append(
            f'<joint name="joint_{k}" type="{kind}"><parent link="{parent}"/><child link="link_{k}"/>{origin()}'
            f'<axis xyz="{_vec(axis)}"/>{limit}</joint>'
        )
        parent = f"link_{k}"
    links.append('<link name="tool0"/>')
    joints.append(f'<joint name="tool0_joint" type="fixed"><parent link="{parent}"/><child link="tool0"/>{origin()}</joint>')
    xml = '<robot name="random_chain">' + "".join(links) + "".join(joints) + "</robot>"
    return Chain(xml, kinds, normal, "prismatic" != kinds[0] or any(k != "prismatic" for k in kinds))


class Reference:
    """The chain's tip from a Pinocchio model built here from the URDF string."""

    def __init__(self, xml: str, kinds: tuple[str, ...]) -> None:
        self.model = pin.buildModelFromXML(xml)
        self.data = self.model.createData()
        self.tip = self.model.getFrameId("tool0")
        self.kinds = kinds

    def config(self, q: np.ndarray) -> np.ndarray:
        qp = pin.neutral(self.model)
        for k in range(len(self.kinds)):
            j = self.model.joints[k + 1]
            if j.nq == 2:
                qp[j.idx_q : j.idx_q + 2] = math.cos(q[k]), math.sin(q[k])
            else:
                qp[j.idx_q] = q[k]
        return qp

    def tip_world(self, q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self.config(q))
        return self.data.oMf[self.tip].translation.copy()


def _configurations(robot: pr.PlanarRobot, seed: int, count: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    prismatic = np.array([t == "prismatic" for t in robot.joint_types])
    return rng.uniform(np.where(prismatic, -0.5, -2 * np.pi), np.where(prismatic, 0.5, 2 * np.pi), (count, robot.n_joints))


@settings(PROPERTY, max_examples=120)
@given(planar_chains(), st.integers(0, 2**31 - 1))
def test_batched_fk_is_pinocchios_placement_for_random_chains(chain: Chain, seed: int) -> None:
    """fk (batched), lifted with to_world, equals the world tip of an independent Pinocchio model;
    fk equals fk_pinocchio; the plane normal is the chain's axis direction (when it has revolute joints)."""
    robot = pr.PlanarRobot.from_urdf(chain.xml)
    reference = Reference(chain.xml, chain.kinds)
    assert robot.joint_types == list(chain.kinds)
    q = _configurations(robot, seed, 8)
    plane = robot.fk(q)
    assert plane.shape == (8, 2)
    expected = np.array([reference.tip_world(qi) for qi in q])
    np.testing.assert_allclose(robot.to_world(plane), expected, rtol=0, atol=FK_TOL)
    np.testing.assert_allclose(plane, robot.fk_pinocchio(q), rtol=0, atol=FK_TOL)
    np.testing.assert_allclose(robot.fk(q.reshape(2, 4, -1)), plane.reshape(2, 4, 2), rtol=0, atol=1e-15)
    for qi, xi in zip(q[:2], expected[:2], strict=True):
        np.testing.assert_allclose(robot.fk_world_pinocchio(qi), xi, rtol=0, atol=FK_TOL)
    if any(k != "prismatic" for k in chain.kinds):
        assert abs(abs(robot.normal @ chain.normal) - 1.0) < 1e-9


@settings(PROPERTY, max_examples=80)
@given(planar_chains(), st.integers(0, 2**31 - 1))
def test_jacobian_matches_central_differences_and_the_batch(chain: Chain, seed: int) -> None:
    """robot.jacobian (Pinocchio) equals central differences of the independent reference tip,
    projected on the plane, and robot.jacobian_batch at the same configurations."""
    robot = pr.PlanarRobot.from_urdf(chain.xml)
    reference = Reference(chain.xml, chain.kinds)
    q = _configurations(robot, seed, 3)
    h = 1e-6
    basis = np.stack([robot.e1, robot.e2])
    batch = robot.jacobian_batch(q)
    assert batch.shape == (3, 2, robot.n_joints)
    for qi, Jb in zip(q, batch, strict=True):
        J = robot.jacobian(qi)
        fd = np.empty_like(J)
        for k in range(robot.n_joints):
            dq = np.zeros(robot.n_joints)
            dq[k] = h
            fd[:, k] = basis @ (reference.tip_world(qi + dq) - reference.tip_world(qi - dq)) / (2 * h)
        np.testing.assert_allclose(J, fd, rtol=0, atol=1e-8)
        np.testing.assert_allclose(Jb, J, rtol=0, atol=1e-12)


# -- paths ----------------------------------------------------------------------------------
coordinate = st.floats(-2.0, 2.0, allow_nan=False, allow_subnormal=False)
points2 = st.tuples(coordinate, coordinate)
durations = st.floats(1e-3, 1e3, allow_nan=False)


@settings(PROPERTY, max_examples=150)
@given(points2, points2, st.integers(2, 300), durations)
def test_line_keeps_spacing_ends_and_duration(start: tuple, end: tuple, n: int, duration: float) -> None:
    distance = math.dist(start, end)
    if distance <= 1e-15 * max(1.0, *map(abs, start + end)):  # the threshold from_points uses for coinciding points
        with pytest.raises(pr.InvalidPathError, match="equals end"):
            paths.line(start, end, n, duration)
        return
    path = paths.line(start, end, n, duration)
    assert path.n == n and path.times[0] == 0.0 and path.duration == duration
    assert tuple(path.points[0]) == start and tuple(path.points[-1]) == end
    np.testing.assert_allclose(path.step_lengths, distance / (n - 1), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.diff(path.times), duration / (n - 1), rtol=1e-9)
    assert np.all(np.diff(path.times) > 0)


@settings(PROPERTY, max_examples=150)
@given(points2, st.floats(1e-4, 3.0), st.integers(3, 200), durations, angle, st.booleans(), st.booleans(), st.integers(1, 4))
def test_circle_keeps_radius_spacing_closure_and_duration(
    centre: tuple, radius: float, n: int, duration: float, start_angle: float, clockwise: bool, closed: bool, loops: int
) -> None:
    path = paths.circle(centre, radius, n, duration, start_angle=start_angle, clockwise=clockwise, closed=closed, loops=loops)
    arcs = n - 1 if closed else n
    assert path.n == (loops * arcs + 1 if closed else loops * n)
    assert path.times[0] == 0.0 and path.duration == duration
    np.testing.assert_allclose(np.linalg.norm(path.points - centre, axis=1), radius, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(path.step_lengths, 2 * radius * math.sin(math.pi / arcs), rtol=1e-9)
    np.testing.assert_allclose(np.diff(path.times), duration / (path.n - 1), rtol=1e-9)
    if closed:
        assert np.array_equal(path.points[arcs::arcs], np.broadcast_to(path.points[0], path.points[arcs::arcs].shape))
    # Start and direction of travel: point k sits at start_angle -+ 2 pi k / arcs.
    step = (-1 if clockwise else 1) * 2 * math.pi / arcs
    for k in (0, 1):
        expected = np.array(centre) + radius * np.array([math.cos(start_angle + k * step), math.sin(start_angle + k * step)])
        np.testing.assert_allclose(path.points[k], expected, rtol=0, atol=1e-12 * (1 + radius))


@settings(PROPERTY, max_examples=150)
@given(st.lists(points2, min_size=2, max_size=60), durations)
def test_from_points_times_follow_arc_length(points: list, duration: float) -> None:
    pts = np.array(points)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.any(steps <= 1e-15 * max(1.0, np.abs(pts).max())):
        with pytest.raises(pr.InvalidPathError, match=r"coincide .* give explicit times"):
            paths.from_points(pts, duration)
        return
    path = paths.from_points(pts, duration)
    assert path.duration == duration and path.times[0] == 0.0
    s = np.concatenate([[0.0], np.cumsum(steps)])
    np.testing.assert_allclose(path.times, duration * s / s[-1], rtol=1e-12, atol=1e-12 * duration)
    assert np.all(np.diff(path.times) > 0)
    assert paths.Path.from_dict(json.loads(json.dumps(path.to_dict()))) == path


# -- Plan JSON ------------------------------------------------------------------------------
any_float = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
# Strings that look like the encoding of non-finite floats must stay strings.
text = st.one_of(st.text(max_size=12), st.sampled_from(["nan", "inf", "-inf", "NaN", "\\nan", "\\", "Infinity", ""]))
json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-(2**53), 2**53), any_float, text)
json_value = st.recursive(json_leaf, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(text, inner, max_size=4)), max_leaves=12)


@st.composite
def plans(draw: st.DrawFn) -> Plan:
    n = draw(st.integers(2, 6))
    nj = draw(st.integers(1, 4))
    xs = draw(st.lists(st.floats(-5, 5, allow_subnormal=True), min_size=2 * n, max_size=2 * n))
    points = np.array(xs).reshape(n, 2)
    gaps = draw(st.lists(st.floats(1e-6, 10.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(gaps)])
    if np.any(np.diff(times) <= 0):
        times = np.arange(n, dtype=float)
    path = paths.Path(points, times, draw(text), draw(st.dictionaries(text, json_value, max_size=3)))

    def floats(shape: tuple[int, ...]) -> np.ndarray:
        return np.array(draw(st.lists(any_float, min_size=math.prod(shape), max_size=math.prod(shape))), dtype=float).reshape(shape)

    def integers(shape: tuple[int, ...]) -> np.ndarray:
        return np.array(draw(st.lists(st.integers(-(2**31), 2**31), min_size=math.prod(shape), max_size=math.prod(shape))), dtype=np.int64).reshape(shape)

    stages = [
        Stage(
            draw(st.sampled_from(["ga", "gps", "smooth", "pinv"])), draw(st.integers(0, 10**9)), draw(st.integers(0, 10**6)),
            draw(st.floats(0, 1e4)), draw(text),
            {draw(text): draw(st.sampled_from([floats, integers]))((draw(st.integers(0, 5)),)) for _ in range(draw(st.integers(0, 2)))},
            draw(st.dictionaries(text, json_value, max_size=3)),
        )
        for _ in range(draw(st.integers(0, 3)))
    ]
    return Plan(
        robot_name=draw(text), joint_names=draw(st.lists(text, min_size=nj, max_size=nj)), method=draw(st.sampled_from(pr.METHODS)),
        path=path, q=floats((n, nj)), positions=floats((n, 2)), q_init=floats((nj,)),
        terms={k: draw(any_float) for k in ("E_e", "D_j", "V_e", "V_j", "F")},
        weights=draw(st.sampled_from([(0.4, 0.1, 0.3, 0.2), (1, 0, 0, 0), tuple(np.float32([0.5, 0.25, 0.125, 0.125]))])),
        formulation=draw(st.sampled_from(["", *pr.FORMULATIONS])), stages=stages, success=draw(st.booleans()), message=draw(text),
        seed=draw(st.one_of(st.none(), st.integers(0, 2**63 - 1), st.integers(0, 2**63 - 1).map(np.int64))),
        interrupted=draw(st.booleans()), tolerance=draw(st.floats(1e-15, 1.0)),
    )


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Same shape, dtype and values bit for bit, -0.0 and the sign of inf included; any NaN equals any NaN
    (JSON keeps no NaN payloads)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    return bool(np.array_equal(nan_a, nan_b) and a[~nan_a].tobytes() == b[~nan_b].tobytes())


@settings(PROPERTY, max_examples=200)
@given(plans())
def test_plan_json_round_trips_exactly(plan: Plan) -> None:
    """to_json -> from_dict gives the same JSON and the same bits in every array (NaN, inf, -0.0 too),
    and the same strings and nested info (even strings that spell 'nan')."""
    text_ = plan.to_json()
    back = Plan.from_dict(json.loads(text_))
    assert back.to_json() == text_
    for name in ("q", "positions", "q_init"):
        assert _same_bits(np.asarray(getattr(plan, name), dtype=float), getattr(back, name)), name
    assert back.path.name == plan.path.name and json.dumps(back.path.meta) == json.dumps(plan.path.meta)
    assert _same_bits(back.path.points, plan.path.points) and _same_bits(back.path.times, plan.path.times)
    assert back.robot_name == plan.robot_name and back.joint_names == plan.joint_names and back.message == plan.message
    assert back.seed == plan.seed and (back.seed is None or type(back.seed) is int)
    assert back.weights == tuple(float(w) for w in plan.weights)
    for k, v in plan.terms.items():
        assert _same_bits(np.float64(back.terms[k]), np.float64(v))
    for s, t in zip(plan.stages, back.stages, strict=True):
        assert (s.method, s.nfev, s.nit, s.wall_time, s.exit_reason) == (t.method, t.nfev, t.nit, t.wall_time, t.exit_reason)
        assert s.history.keys() == t.history.keys()
        for k in s.history:
            assert _same_bits(s.history[k], t.history[k]) or (s.history[k].size == 0 and t.history[k].size == 0)
        assert json.dumps(s.info) == json.dumps(t.info)
    assert back == plan


@settings(PROPERTY, max_examples=12)
@given(st.sampled_from(["ga", "gps", "gps+smooth", "pinv"]), st.sampled_from(pr.FORMULATIONS), st.integers(0, 2**31 - 1), st.integers(2, 5))
def test_planned_plans_round_trip_through_a_file(tmp_path_factory: pytest.TempPathFactory, method: str, formulation: str, seed: int, n: int) -> None:
    robot = _paper_robot()
    path = paths.line((0.6, 0.2), (0.2, 0.6), n)
    plan = pr.plan(robot, path, method, formulation=formulation, seed=seed, ga_options=TINY_GA)
    file = plan.save(tmp_path_factory.mktemp("plans") / "plan.json")
    back = Plan.load(file)
    assert back == plan and _same_bits(back.q, plan.q) and _same_bits(back.positions, plan.positions)
    assert back.stages[0].history.keys() == plan.stages[0].history.keys()


TINY_GA = GAOptions(population_size=8, elite_count=1, max_generations=3)
_ROBOT: list[pr.PlanarRobot] = []


def _paper_robot() -> pr.PlanarRobot:
    if not _ROBOT:
        _ROBOT.append(pr.PlanarRobot.default())
    return _ROBOT[0]


# -- optimizers: bounds and never worse ----------------------------------------------------
@st.composite
def boxes(draw: st.DrawFn, finite_only: bool = True) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(1, 4))
    lower = np.array(draw(st.lists(st.floats(-100, 100), min_size=n, max_size=n)))
    width = np.array(draw(st.lists(st.sampled_from([0.0, 1e-12, 1e-3, 0.5, 3.0, 50.0]), min_size=n, max_size=n)))
    upper = lower + width
    if not finite_only:
        lower = np.where(np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n))), -np.inf, lower)
        upper = np.where(np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n))), np.inf, upper)
    return lower, upper


OBJECTIVES = {
    "far_sphere": lambda x, c: np.sum((x - 100 * c) ** 2, axis=-1),
    "abs_sine": lambda x, c: np.abs(x - c).sum(axis=-1) + np.sin(7 * x).sum(axis=-1),
    "nan_half": lambda x, c: np.where(x[..., 0] > c[0], np.nan, np.sum(x**2, axis=-1)),
    "plateau": lambda x, c: np.floor(np.sum(np.abs(x - c), axis=-1)),
    "inf_wall": lambda x, c: np.where(np.abs(x - c).max(axis=-1) > 1.0, np.inf, np.sum((x - c) ** 2, axis=-1)),
}


class Recorder:
    """Wraps an objective, keeps every point it is asked about."""

    def __init__(self, fun, centre: np.ndarray) -> None:
        self.fun, self.centre, self.points = fun, centre, []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.points.append(np.array(x, copy=True))
        return self.fun(x, self.centre)


@settings(PROPERTY, max_examples=120)
@given(
    boxes(), st.sampled_from(sorted(OBJECTIVES)), st.integers(0, 2**31 - 1),
    st.sampled_from([1, 2, 7, 16, (3, 4)]), st.integers(0, 1), st.sampled_from([0.0, 0.5, 1.0]),
    st.sampled_from(["scattered", "heuristic", "arithmetic"]), st.sampled_from(["stochastic_uniform", "roulette", "tournament"]),
    st.sampled_from(["rank", "proportional"]), st.sampled_from([0.0, 1.0, 25.0]), st.integers(1, 6), st.booleans(),
)
def test_ga_never_leaves_its_bounds_and_returns_its_best_point(
    box, objective: str, seed: int, size, elites: int, fraction: float, crossover: str, selection: str, scaling: str,
    mutation: float, generations: int, hybrid: bool,
) -> None:
    """Every point the objective sees, the final population and x lie in the box; fun = f(x) is
    the least value ever seen (NaN counts as +inf), also with a hybrid pattern search."""
    lower, upper = box
    sizes = size if isinstance(size, tuple) else (size,)
    if elites >= min(sizes):
        elites = 0
    centre = np.random.default_rng(seed).normal(size=lower.size)
    f = Recorder(OBJECTIVES[objective], centre)
    options = GAOptions(
        population_size=size, elite_count=elites, crossover_fraction=fraction, crossover=crossover, selection=selection,
        scaling=scaling, mutation_scale=mutation, max_generations=generations, migration_interval=1,
    )
    refine = PatternSearchOptions(max_iterations=20, polling_order="random") if hybrid else None
    res = ga(f, lower, upper, options, seed=seed, hybrid=refine)
    seen = np.concatenate([p.reshape(-1, lower.size) for p in f.points])
    assert np.all((seen >= lower) & (seen <= upper))
    assert np.all((res.population >= lower) & (res.population <= upper))
    assert np.all((res.x >= lower) & (res.x <= upper))
    if hybrid:  # an opportunistic poll may evaluate better points it does not take (MATLAB would not have evaluated them)
        seen = seen[: res.nfev - int(res.hybrid.nfev)]
    values = OBJECTIVES[objective](seen, centre)
    values = np.where(np.isnan(values), np.inf, values)
    fx = OBJECTIVES[objective](res.x[None], centre)[0]
    assert res.fun == fx or (np.isnan(fx) and res.fun == np.inf), (res.fun, fx)
    assert res.fun <= values.min()


@settings(PROPERTY, max_examples=150)
@given(
    boxes(finite_only=False), st.sampled_from(sorted(OBJECTIVES)), st.integers(0, 2**31 - 1), st.sampled_from(["2N", "N+1"]),
    st.booleans(), st.sampled_from(["consecutive", "success", "random"]), st.sampled_from([None, "latin_hypercube", "ga"]),
    st.booleans(), st.integers(1, 3), st.sampled_from([1.0, 2.0, 3.0]), st.sampled_from([0.25, 0.5, 0.9]),
)
def test_pattern_search_stays_feasible_and_never_worsens_its_start(
    box, objective: str, seed: int, poll: str, complete: bool, order: str, search, scale_mesh: bool, m: int,
    expansion: float, contraction: float,
) -> None:
    """Batched or single, with search steps and random polling, on boxes with infinite sides and
    objectives with NaN / inf regions: every evaluated point is feasible, x is feasible and
    f(x) <= f(projected x0) for every problem."""
    lower, upper = box
    rng = np.random.default_rng(seed)
    n = lower.size
    centre = rng.normal(size=n)
    x0 = rng.uniform(-150, 150, (m, n))  # often outside the box: projected first
    f_single = Recorder(OBJECTIVES[objective], centre)
    options = PatternSearchOptions(
        poll_method=poll, complete_poll=complete, polling_order=order, search=search, search_points=5, search_iterations=2,
        search_generations=2, scale_mesh=scale_mesh, expansion_factor=expansion, contraction_factor=contraction,
        max_iterations=25, max_function_evaluations=400,
    )
    start = np.clip(x0, lower, upper)
    f0 = OBJECTIVES[objective](start, centre)
    f0 = np.where(np.isnan(f0), np.inf, f0)
    if m == 1:
        res = pattern_search(f_single, x0[0], lower, upper, options, seed=seed)
        xs, fs = res.x[None], np.array([res.fun])
    else:
        res = pattern_search(f_single, x0, lower, upper, options, seed=seed)
        xs, fs = res.x, np.asarray(res.fun)
    seen = np.concatenate([p.reshape(-1, n) for p in f_single.points])
    assert np.all((seen >= lower) & (seen <= upper))
    assert np.all((xs >= lower) & (xs <= upper))
    fx = OBJECTIVES[objective](xs, centre)
    assert np.all((fs <= f0) | (np.isnan(fs) & np.isinf(f0)) | (np.isnan(fs) & np.isnan(f0)))
    assert np.all((fs == fx) | (np.isnan(fs) & np.isnan(fx)) | (np.isinf(fs) & np.isnan(fx)))
