"""jerk=: acceleration-continuous motion under jerk limits, and zero acceleration at rest-to-rest ends.

Oracles that share no code with the enforcer (planar_redundant.motion.jerk): finite differences of
the sampled joints at 20-50 kHz, offset from every grid point (third differences: their Peano
kernel is a non-negative B-spline, so |third difference| <= the largest |jerk| over the stencil
whatever the jumps), Pinocchio's forward kinematics of a model built here from the URDF file,
point-to-segment and point-to-circle distances written here, and the monotone path's range checked
on 200k samples.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from _helpers import quintic_hermite

import planar_redundant as pr
from planar_redundant.motion.jerk import InvalidJerkError
from planar_redundant.motion.motion import Motion
from planar_redundant.optim import GAOptions
from planar_redundant.planning import contract

HERE = pathlib.Path(__file__).parent
DATA = HERE / "data"
QUICK_GA = GAOptions(population_size=40, max_generations=60, elite_count=2)
V, A, J = 1.5, 8.0, 200.0


class Tip:
    """The tip by Pinocchio on a model built here from the URDF file (world x, y: the arms here move in XY or XZ)."""

    def __init__(self, urdf: pathlib.Path, frame: str, axes: tuple[int, int] = (0, 1)) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(frame)
        self.axes = axes

    def __call__(self, q: np.ndarray) -> np.ndarray:
        out = np.empty((q.shape[0], 2))
        for k, qk in enumerate(q):
            pin.framesForwardKinematics(self.model, self.data, qk)
            out[k] = self.data.oMf[self.frame].translation[list(self.axes)]
        return out


def third_differences(plan: pr.Plan, rate: float, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """``(t, jerk)``: centred third differences of q sampled at ``rate``, offset by ``offset`` of a step."""
    h = 1.0 / rate
    t = np.arange(2 * h + offset * h, plan.duration - 2 * h, h)
    q = [plan.sample(t + k * h)[0] for k in (-1.5, -0.5, 0.5, 1.5)]
    return t, (q[3] - 3 * q[2] + 3 * q[1] - q[0]) / h**3


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    u = np.clip((p - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return np.linalg.norm(p - (a + u[:, None] * (b - a)), axis=1)


@pytest.fixture(scope="module")
def arm() -> pr.PlanarRobot:
    return pr.PlanarRobot.default()


@pytest.fixture(scope="module")
def line_plans(arm: pr.PlanarRobot) -> tuple[pr.Plan, pr.Plan]:
    kw = dict(seed=0, q_init=pr.paper.Q_INIT, weights=pr.paper.LINE_WEIGHTS, ga_options=QUICK_GA, velocity=V,
              acceleration=A)
    return pr.plan(arm, pr.paper.line_path(), **kw), pr.plan(arm, pr.paper.line_path(), jerk=J, **kw)


@pytest.fixture(scope="module")
def circle_plan(arm: pr.PlanarRobot) -> pr.Plan:
    return pr.plan(arm, pr.paper.circle_path(), seed=0, q_init=pr.paper.Q_INIT, weights=pr.paper.CIRCLE_WEIGHTS,
                   ga_options=QUICK_GA, velocity=V, acceleration=A, jerk=J)


# -- the C2 joint path ------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("smooth", [False, True], ids=["c1-rest-ends", "c2"])
def test_joint_path_stays_within_its_knot_values(seed: int, smooth: bool) -> None:
    """Monotone on every knot interval (so within the joint limits whenever the via points are), on 200k samples,
    including pauses (repeated via points) and local extrema."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.05, 0.5, 15))
    t -= t[0]
    q = np.cumsum(rng.normal(size=(15, 4)), axis=0)
    q[6] = q[5]  # a pause
    motion = Motion.through(t, q, smooth=smooth)
    s = np.linspace(t[0], t[-1], 200_001)
    values = motion.path(s)
    k = np.clip(np.searchsorted(t, s, side="right") - 1, 0, t.size - 2)
    assert np.all(values >= np.minimum(q[k], q[k + 1]) - 1e-12)
    assert np.all(values <= np.maximum(q[k], q[k + 1]) + 1e-12)
    np.testing.assert_array_equal(motion.path(t), q)
    assert np.all(motion.path(np.linspace(t[5], t[6], 101)) == q[5])  # the pause holds still exactly
    assert motion.smooth == smooth


def test_c2_path_has_continuous_second_derivative() -> None:
    """q'' from both sides of every knot (one-sided evaluation) agree; finite differences of q'' stay bounded by q'''."""
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.1, 0.4, 12))
    motion = Motion.through(t, np.cumsum(rng.normal(size=(12, 3)), axis=0), smooth=True)
    inner = np.arange(1, 11)
    left = motion.path(t[inner], 2, inner - 1)
    right = motion.path(t[inner], 2, inner)
    np.testing.assert_allclose(left, right, rtol=1e-9, atol=1e-9)
    s = np.linspace(t[0], t[-1], 400_001)
    jump = np.abs(np.diff(motion.path(s, 2), axis=0)).max()
    assert jump <= np.abs(motion.path(s, 3)).max() * (s[1] - s[0]) * 1.01


@pytest.mark.parametrize("smooth", [False, True], ids=["c1-rest-ends", "c2"])
def test_joint_path_equals_scipys_quintic_hermite(smooth: bool) -> None:
    """Motion.path (cubic plus quintic corrections) against SciPy's PPoly of the closed-form quintic Hermite
    coefficients of its knot values, slopes and one-sided second derivatives, orders 0-3."""
    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.05, 0.5, 9))
    motion = Motion.through(t, np.cumsum(rng.normal(size=(9, 3)), axis=0), smooth=smooth)
    poly = quintic_hermite(motion)
    s = np.linspace(t[0], t[-1], 5001)[:-1] + 1e-7
    for order in range(4):
        scale = np.abs(poly(s, order)).max()
        np.testing.assert_allclose(motion.path(s, order), poly(s, order), atol=1e-9 * scale)


@pytest.mark.parametrize("n", [2, 3, 7])
def test_path_timed_motion_starts_and_ends_with_zero_acceleration(n: int) -> None:
    """The default motion (no jerk=): at rest with zero acceleration at both ends at the path's own times; the second
    difference of q next to the ends is O(h) (it was 5.2 rad/s^2 at t = 0 on the paper's line)."""
    rng = np.random.default_rng(n)
    t = np.linspace(0.0, 2.0, n)
    motion = Motion.through(t, rng.normal(size=(n, 3)))
    _, qd, qdd = motion.sample(np.array([0.0, motion.duration]))
    assert np.all(qd == 0.0) and np.all(np.abs(qdd) < 1e-12)
    for t0, sign in ((0.0, 1.0), (motion.duration, -1.0)):
        # Zero acceleration: the second difference grows like h (a step would keep its size as h -> 0).
        second = []
        for h in (1e-4, 1e-5):
            q = motion.positions(t0 + sign * np.array([0.0, h, 2 * h]))
            second.append(np.abs(q[2] - 2 * q[1] + q[0]) / h**2)
        assert np.all(second[1] <= 0.15 * second[0] + 1e-5)


def test_untimed_export_of_a_dense_pinv_plan_starts_with_zero_acceleration(arm: pr.PlanarRobot, tmp_path) -> None:
    """A 2000-point pinv plan at the path's own times (no limits): the exported first and last rows at rest with
    zero acceleration, and the finite differences of q at the ends agree."""
    path = pr.paths.line((0.8, 0.4), (0.1, 0.9), n=2000, duration=5.0)
    plan = pr.plan(arm, path, method="pinv", deviation=None, keep_timing=True)
    _, _, qd, qdd = plan.export_samples(rate=1000.0)
    assert np.all(qd[[0, -1]] == 0.0)
    assert np.abs(qdd[[0, -1]]).max() < 1e-9
    # No step (it was 28,235 rad/s^2 at t = 0 on a 100,000-point plan): next to the ends the second difference of q
    # grows like h (the first knot interval, 2.5 ms, is where the arm reaches the path's speed).
    for t0, sign in ((0.0, 1.0), (plan.duration, -1.0)):
        second = []
        for h in (1e-5, 1e-6):
            q = plan.sample(t0 + sign * np.array([0.0, h, 2 * h]))[0]
            second.append(np.abs(q[2] - 2 * q[1] + q[0]) / h**2)
        assert np.all(second[1] <= 0.15 * second[0] + 1e-3)


# -- jerk-limited plans: the limits along the motion -----------------------------------------
@pytest.mark.parametrize("which", ["line", "circle"])
def test_jerk_plan_holds_jerk_acceleration_velocity_and_joint_limits(
    which: str, line_plans: tuple[pr.Plan, pr.Plan], circle_plan: pr.Plan, arm: pr.PlanarRobot
) -> None:
    plan = line_plans[1] if which == "line" else circle_plan
    assert plan.success, plan.message
    for rate, offset in ((20_000.0, 0.37), (50_000.0, 0.81)):
        _, jerk = third_differences(plan, rate, offset)
        assert np.abs(jerk).max() <= J * (1.0 + 1e-4)
    t = np.arange(0.123e-4, plan.duration, 1e-4)
    q, qd, qdd = plan.sample(t)
    assert np.abs(qd).max() <= V * (1 + 1e-6)
    assert np.abs(qdd).max() <= A * (1 + 1e-6)
    assert np.all(q >= arm.lower) and np.all(q <= arm.upper)
    # Acceleration continuous: consecutive samples 20 us apart differ by at most jerk * dt.
    t = np.arange(0.31 * 2e-5, plan.duration, 2e-5)
    assert np.abs(np.diff(plan.sample(t)[2], axis=0)).max() <= J * 2e-5 * (1 + 1e-3)
    # The jerk binds somewhere (the limit is used, not just met by a slow motion).
    assert np.abs(third_differences(plan, 20_000.0, 0.5)[1]).max() >= 0.95 * J


@pytest.mark.parametrize("which", ["line", "circle"])
def test_jerk_plan_starts_and_ends_at_rest_with_zero_acceleration(
    which: str, line_plans: tuple[pr.Plan, pr.Plan], circle_plan: pr.Plan, tmp_path: pathlib.Path
) -> None:
    plan = line_plans[1] if which == "line" else circle_plan
    _, qd, qdd = plan.sample(np.array([0.0, plan.duration]))
    assert np.abs(qd).max() < 1e-12 and np.abs(qdd).max() < 1e-9
    # Near the ends the acceleration grows at most like jerk * t (no step).
    for dt in (1e-4, 1e-3):
        _, _, qdd = plan.sample(np.array([dt, plan.duration - dt]))
        assert np.abs(qdd).max() <= J * dt * (1 + 1e-6)
    plan.export_trajectory(tmp_path / "traj.csv", rate=500.0)
    rows = np.loadtxt(tmp_path / "traj.csv", delimiter=",", skiprows=1)
    acc = rows[:, 7:10]
    assert np.abs(acc[[0, -1]]).max() < 1e-9


@pytest.mark.parametrize("which", ["line", "circle"])
def test_jerk_plan_keeps_the_deviation_bound_and_the_via_points(
    which: str, line_plans: tuple[pr.Plan, pr.Plan], circle_plan: pr.Plan
) -> None:
    """Pinocchio's tip at 10 kHz (offset) within 1 mm of the desired segment / circle; every via point reached."""
    plan = line_plans[1] if which == "line" else circle_plan
    tip = Tip(pr.model.robot.default_urdf_path(), "tool0")
    t = np.arange(0.77e-4, plan.duration, 1e-4)
    p = tip(plan.sample(t)[0])
    if which == "line":
        d = segment_distance(p, np.array([0.8, 0.4]), np.array([0.1, 0.9]))
    else:
        d = np.abs(np.linalg.norm(p - np.array([-0.05, 0.76]), axis=1) - 0.15)
    assert d.max() <= 1e-3 + 1e-9
    user = np.ones(plan.q.shape[0], dtype=bool) if plan.inserted is None else ~np.asarray(plan.inserted)
    reached = tip(plan.sample(plan.times[user])[0])
    assert np.linalg.norm(reached - plan.path.points[user], axis=1).max() <= 1e-9 + plan.tolerance


def test_jerk_costs_time_and_removes_the_jumps(line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    """Without jerk= the acceleration jumps (TOPP-RA's bang-bang law); with it the motion is longer but smooth."""
    plain, smooth = line_plans
    t = np.arange(0.5e-4, plain.duration, 1e-4)
    assert np.abs(np.diff(plain.sample(t)[2], axis=0)).max() > 100 * J * 1e-4
    assert smooth.duration > plain.duration
    assert smooth.stages[-1].info["jerk_ratio"] <= 1.0
    assert smooth.limits["retime_jerk"] == [J] * 3


# -- the contract's jerk kind ------------------------------------------------------------------
def test_contract_reports_a_jerk_violation(arm: pr.PlanarRobot, line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    """The C1 plan against a jerk limit: a 'jerk' violation (its acceleration steps); the jerk plan against a limit
    10 % below its own peak: one too, naming the joint; against its own limit: none."""
    plain, smooth = line_plans
    limits = {"lower": arm.lower, "upper": arm.upper, "velocity": [V] * 3, "acceleration": [A] * 3}

    def kinds(plan: pr.Plan, jerk: float) -> list[contract.Violation]:
        return contract.check(arm, pr.paper.line_path(), plan.q, plan.inserted, plan.trajectory, plan.tolerance,
                              1e-3, {**limits, "jerk": [jerk] * 3})

    assert [v.kind for v in kinds(smooth, J)] == []
    peak = np.abs(third_differences(smooth, 20_000.0, 0.5)[1]).max()
    found = [v for v in kinds(smooth, 0.9 * peak) if v.kind == "jerk"]
    assert found and found[0].where in arm.joint_names and "jerk" in found[0].message
    assert any(v.kind == "jerk" for v in kinds(plain, J))


# -- other arms --------------------------------------------------------------------------------
def test_vertical_four_link_arm_with_a_continuous_joint_under_jerk_and_torque_limits() -> None:
    """planar_xz_inertial.urdf (gravity in the plane, last joint continuous): jerk, torque (pin.rnea here) and
    deviation held."""
    urdf = DATA / "planar_xz_inertial.urdf"
    robot = pr.PlanarRobot.from_urdf(urdf)
    path = pr.paths.line((0.75, 0.95), (0.3, 1.35), n=12, duration=3.0)
    plan = pr.plan(robot, path, seed=0, ga_options=QUICK_GA, velocity=3.0, acceleration=20.0, torque="urdf", jerk=400.0)
    assert plan.success, plan.message
    assert np.abs(third_differences(plan, 20_000.0, 0.29)[1]).max() <= 400.0 * (1 + 1e-4)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    t = np.arange(0.3e-3, plan.duration, 1e-3)
    q, qd, qdd = plan.sample(t)
    tau = np.empty_like(q)
    for k in range(t.size):
        qp = pin.neutral(model)
        qp[:3] = q[k, :3]
        qp[3:5] = np.cos(q[k, 3]), np.sin(q[k, 3])
        tau[k] = pin.rnea(model, data, qp, qd[k], qdd[k])
    assert np.all(np.abs(tau[:, :3]) <= np.array([8.0, 4.0, 2.0]) * (1 + 1e-6))
    _, _, qdd_ends = plan.sample(np.array([0.0, plan.duration]))
    assert np.abs(qdd_ends).max() < 1e-9
    assert plan.deviation <= 1e-3


def test_prismatic_arm_with_offsets_under_jerk_limits_per_joint() -> None:
    """prismatic.urdf (R-P-R, offset and rotated base): one jerk limit per joint, m/s^3 for the slider."""
    robot = pr.PlanarRobot.from_urdf(DATA / "prismatic.urdf")
    a, b = robot.fk(np.array([[0.2, 0.05, 0.4], [0.9, 0.25, -0.3]]))
    path = pr.paths.line(tuple(a), tuple(b), n=10, duration=2.0)
    jerk = [50.0, 5.0, 80.0]
    plan = pr.plan(robot, path, seed=1, ga_options=QUICK_GA, velocity=[1.0, 0.2, 1.0], acceleration=[4.0, 1.0, 4.0], jerk=jerk)
    assert plan.success, plan.message
    fd = np.abs(third_differences(plan, 20_000.0, 0.41)[1]).max(axis=0)
    assert np.all(fd <= np.array(jerk) * (1 + 1e-4))
    q = plan.sample(np.arange(0.0, plan.duration, 1e-4))[0]
    assert np.all(q >= robot.lower - 1e-12) and np.all(q <= robot.upper + 1e-12)
    tip = robot.fk(plan.sample(np.arange(0.5e-4, plan.duration, 1e-4))[0])
    assert segment_distance(tip, a, b).max() <= 1e-3 + 1e-9


# -- retime, JSON, bad input -------------------------------------------------------------------
def test_retime_with_jerk_remeasures_the_deviation(arm: pr.PlanarRobot, line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    plain, _ = line_plans
    out = pr.retime(plain, V, A, jerk=J, robot=arm)
    assert out.trajectory.smooth and out.trajectory.grid_sdd is not None
    assert np.abs(third_differences(out, 20_000.0, 0.6)[1]).max() <= J * (1 + 1e-4)
    tip = Tip(pr.model.robot.default_urdf_path(), "tool0")
    d = segment_distance(tip(out.sample(np.arange(0.0, out.duration, 1e-3))[0]), np.array([0.8, 0.4]), np.array([0.1, 0.9]))
    assert out.deviation == pytest.approx(d.max(), abs=2e-6)
    np.testing.assert_array_equal(out.q, plain.q)


def _capsule_clearance(robot: pr.PlanarRobot, plan: pr.Plan, centre: np.ndarray, radius: float, rate: float) -> float:
    """Least distance [m] between the links' 0.02 m capsules (the shipped arm's) and a circle, sampled at ``rate``."""
    t = np.arange(0.0, plan.duration, 1.0 / rate)
    joints = robot.joint_positions(plan.sample(t)[0])  # (m, n + 1, 2)
    a, b = joints[:, :-1], joints[:, 1:]
    u = np.clip(np.sum((centre - a) * (b - a), axis=-1) / np.sum((b - a) ** 2, axis=-1), 0.0, 1.0)
    return float((np.linalg.norm(a + u[..., None] * (b - a) - centre, axis=-1) - 0.02 - radius).min())


def test_retime_with_jerk_remeasures_the_clearance(arm: pr.PlanarRobot, line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    """The C2 path passes an obstacle closer than the C1 one: a clearance between the two is kept by the plan and
    broken by its jerk= retiming, which says so (measured here on both motions at 20 kHz)."""
    plain, _ = line_plans
    smooth = pr.retime(plain, V, A, jerk=J, robot=arm)
    # A small circle just outside the tip's C2 path where it strays most from the line, on the side away from the arm.
    a, b = np.array([0.8, 0.4]), np.array([0.1, 0.9])
    normal = np.array([b[1] - a[1], a[0] - b[0]]) / np.linalg.norm(b - a)  # away from the base
    t = np.arange(0.0, smooth.duration, 5e-5)
    tip = arm.fk(smooth.sample(t)[0])
    far = tip[np.argmax((tip - a) @ normal)]
    radius = 0.01
    centre = far + normal * (0.02 + 0.005 + radius)
    d_c1 = _capsule_clearance(arm, plain, centre, radius, 20_000.0)
    d_c2 = _capsule_clearance(arm, smooth, centre, radius, 20_000.0)
    assert d_c1 - d_c2 > 1e-5  # the scene tells the two paths apart
    clearance = 0.5 * (d_c1 + d_c2)
    among = replace(plain, obstacles=(pr.obstacles.Circle(tuple(centre), radius),), clearance=clearance)
    out = pr.retime(among, V, A, jerk=J, robot=arm)
    assert not out.success and "clearance" in out.message
    assert [v["kind"] for v in out.violations] == ["clearance"]
    assert out.min_clearance.distance == pytest.approx(d_c2, abs=2e-6)
    # Kept when the clearance asked is below the C2 path's.
    kept = pr.retime(replace(among, clearance=d_c2 - 1e-5), V, A, jerk=J, robot=arm)
    assert kept.success and kept.min_clearance.distance == pytest.approx(d_c2, abs=2e-6)


def test_retime_with_jerk_needs_the_plans_arm(line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    plain, _ = line_plans
    with pytest.raises(pr.OptionsError, match="robot=None: expected the plan's arm with jerk="):
        pr.retime(plain, V, A, jerk=J)
    other = pr.PlanarRobot.from_urdf(DATA / "planar_xz.urdf")  # joints named as the shipped arm's, other links
    assert other.joint_names == plain.joint_names
    with pytest.raises(pr.OptionsError, match=r"expected the arm of the plan, joints .*its tip is"):
        pr.retime(plain, V, A, robot=other)
    with pytest.raises(pr.OptionsError, match=r"expected the arm of the plan, joints \['joint_1'"):
        pr.retime(plain, V, A, robot=pr.PlanarRobot.from_urdf(DATA / "prismatic.urdf"))


def test_jerk_plan_round_trips_through_json(line_plans: tuple[pr.Plan, pr.Plan], tmp_path: pathlib.Path) -> None:
    plan = line_plans[1]
    back = pr.Plan.load(plan.save(tmp_path / "plan.json"))
    t = np.linspace(0.0, plan.duration, 777)
    for x, y in zip(plan.sample(t), back.sample(t), strict=True):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(plan.trajectory.jerk(t), back.trajectory.jerk(t))


def test_plan_is_deterministic_with_jerk(arm: pr.PlanarRobot, line_plans: tuple[pr.Plan, pr.Plan]) -> None:
    kw = dict(seed=0, q_init=pr.paper.Q_INIT, weights=pr.paper.LINE_WEIGHTS, ga_options=QUICK_GA, velocity=V,
              acceleration=A, jerk=J)
    again = pr.plan(arm, pr.paper.line_path(), **kw)
    np.testing.assert_array_equal(again.times, line_plans[1].times)


@pytest.mark.parametrize(
    ("jerk", "match"),
    [(-1.0, "-1.0"), (float("nan"), "nan"), (0.0, "0.0"), ([1.0, 2.0], r"\[1.0, 2.0\]"), ("fast", "fast")],
)
def test_bad_jerk_is_refused_naming_the_value(arm: pr.PlanarRobot, line_plans: tuple[pr.Plan, pr.Plan], jerk, match) -> None:
    with pytest.raises(InvalidJerkError, match=match):
        pr.plan(arm, pr.paper.line_path(), jerk=jerk)
    with pytest.raises(InvalidJerkError, match=match):
        pr.retime(line_plans[0], V, A, jerk=jerk)
    assert issubclass(InvalidJerkError, pr.PlanarRedundantError)


@pytest.mark.parametrize("args", [["--max-jerk", "-3"], ["--max-jerk", "1", "2"], ["--max-jerk", "nan"]])
def test_cli_bad_jerk_is_one_line_and_exit_2(args: list[str], tmp_path: pathlib.Path) -> None:
    out = subprocess.run([sys.executable, "-m", "planar_redundant", "plan", "--path", "line", *args, "--out",
                          str(tmp_path / "o")], capture_output=True, text=True)
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and "--max-jerk" in out.stderr
    assert not (tmp_path / "o").exists()


def test_retime_with_jerk_among_obstacles_needs_the_plans_collision_geometry(
    arm: pr.PlanarRobot, tmp_path: pathlib.Path
) -> None:
    """The shipped arm without its <collision> cylinders has the plan's joints and kinematics but thinner links:
    the clearance re-measured with it would be wrong (3.3 against 1.3 cm), so it is refused; the plan's own arm,
    also for a plan loaded from its file, is not."""
    import re

    post = pr.obstacles.Circle((-0.042, 0.603), 0.04)
    plan = pr.plan(arm, pr.paper.line_path(), seed=0, q_init=pr.paper.Q_INIT, ga_options=QUICK_GA, velocity=V,
                   acceleration=A, obstacles=[post], clearance=0.01)
    xml = pr.model.robot.default_urdf_path().read_text()
    bare = pr.PlanarRobot.from_urdf(re.sub(r"<collision name=.*?</collision>", "", xml, flags=re.S))
    assert bare.joint_names == arm.joint_names and xml.count("<collision name=") == 3
    with pytest.raises(pr.OptionsError, match="the collision geometry it was planned with"):
        pr.retime(plan, V, A, jerk=J, robot=bare)
    back = pr.Plan.load(plan.save(tmp_path / "plan.json"))
    assert pr.retime(back, V, A, jerk=J, robot=arm).min_clearance.distance >= 0.01 - 1e-9
    slower = pr.retime(plan, 1.0, 4.0)  # the same joint path on another timing, sampled elsewhere
    assert pr.retime(slower, V, A, jerk=J, robot=arm).min_clearance.distance >= 0.01 - 1e-9
