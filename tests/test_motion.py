"""The executable motion: Plan.sample at 1 kHz inside limits, through via points, pauses held, deviation bounded, retimed."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.motion.motion import Motion, monotone_slopes
from planar_redundant.optim import GAOptions

DATA = Path(__file__).parent / "data"
QUICK_GA = GAOptions(population_size=40, max_generations=60, elite_count=2)
RATE = 1000.0


def dense(plan: pr.Plan) -> np.ndarray:
    """1 kHz sampling of the whole motion, the end included."""
    return np.append(np.arange(0.0, plan.duration, 1.0 / RATE), plan.duration)


def tip_deviation(robot: pr.PlanarRobot, plan: pr.Plan, t: np.ndarray) -> np.ndarray:
    """Distance from the tip to the desired segment it is on, computed independently of the library's bookkeeping."""
    q = plan.sample(t)[0]
    tip = robot.fk_pinocchio(q) if q.shape[0] < 50 else robot.fk(q)
    seg = np.clip(np.searchsorted(plan.times, t, side="right") - 1, 0, plan.path.n - 2)
    return plan.path.distance_to_segment(seg, tip)


@pytest.fixture(scope="module")
def paper_arm() -> pr.PlanarRobot:
    return pr.PlanarRobot.default()


ARMS = {
    "xy_3r": lambda: pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3])),
    "xz_raised": lambda: pr.PlanarRobot.from_urdf(planar_chain_urdf([0.35, 0.3, 0.2], axis=(0.0, 1.0, 0.0), base_xyz=(0.1, 0.0, 0.5))),
    "prismatic_rpr": lambda: pr.PlanarRobot.from_urdf(
        planar_chain_urdf([0.3, 0.3, 0.2], joint_types=["revolute", "prismatic", "revolute"], limits=[(-3.0, 3.0), (0.0, 0.3), (-2.5, 2.5)])),
    "narrow_limits": lambda: pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], limits=[(-0.5, 2.0), (-2.6, 2.6), (-1.2, 1.2)])),
}


def line_for(robot: pr.PlanarRobot) -> pr.Path:
    """A line well inside the reach of ``robot``, away from the base."""
    inner, outer = robot.reach()
    r0, r1 = inner + 0.45 * (outer - inner), inner + 0.75 * (outer - inner)
    a = robot.base + r0 * np.array([np.cos(0.3), np.sin(0.3)])
    b = robot.base + r1 * np.array([np.cos(1.2), np.sin(1.2)])
    return pr.paths.line(a, b, 12, duration=3.0)


# -- the motion object -----------------------------------------------------------------------
def test_monotone_slopes_match_hand_computed_values() -> None:
    """Fritsch-Carlson: slope 0 at ends, at extrema and across flat steps; harmonic mean of equal-step secants."""
    s = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    q = np.array([[0.0], [1.0], [3.0], [3.0], [2.0]])
    m = monotone_slopes(s, q)[:, 0]
    # interior 1: secants 1 and 2, equal steps: 2 / (1/1 + 1/2) = 4/3; 2: flat next step -> 0; 3: sign change -> 0.
    np.testing.assert_allclose(m, [0.0, 4.0 / 3.0, 0.0, 0.0, 0.0])


def test_motion_hits_knots_and_matches_finite_differences() -> None:
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.1, 0.5, 8)) - 0.1
    t[0] = 0.0
    q = rng.normal(size=(8, 3))
    motion = Motion.through(t, q)
    np.testing.assert_array_equal(motion.sample(t)[0], q)
    ts = np.linspace(0.01, t[-1] - 0.01, 200)
    h = 1e-6
    qp, qm = motion.sample(ts + h)[0], motion.sample(ts - h)[0]
    np.testing.assert_allclose(motion.sample(ts)[1], (qp - qm) / (2 * h), atol=1e-6)
    # Retimed: velocities by finite differences of positions in time too.
    slow = motion.retimed(np.linspace(t[0], t[-1], 30), np.concatenate([[0.0], np.full(28, 0.7), [0.0]]))
    ts = np.linspace(0.05, slow.duration - 0.05, 100)
    _q1, qd1, _qdd1 = slow.sample(ts)
    np.testing.assert_allclose(qd1, (slow.sample(ts + h)[0] - slow.sample(ts - h)[0]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(slow.sample(slow.arrival_times)[0], q, atol=1e-12)
    # positions(t) is sample(t)'s first array, bit for bit, identity-timed or retimed, clipped ends included.
    for m in (motion, slow):
        times = np.concatenate([[-1.0], np.linspace(0.0, m.duration, 333), m.arrival_times, [m.duration + 1.0]])
        np.testing.assert_array_equal(m.positions(times), m.sample(times)[0])


def test_motion_never_overshoots_its_via_points() -> None:
    """Each joint stays between its two knot values on every interval: via points inside the limits keep the motion inside."""
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, size=(15, 4))
    t = np.linspace(0.0, 3.0, 15)
    motion = Motion.through(t, q)
    ts = np.linspace(0, 3, 3001)
    qs = motion.sample(ts)[0]
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, 13)
    lo, hi = np.minimum(q[k], q[k + 1]), np.maximum(q[k], q[k + 1])
    assert np.all(qs >= lo - 1e-15) and np.all(qs <= hi + 1e-15)


# -- plans ------------------------------------------------------------------------------------
@pytest.mark.parametrize("arm", sorted(ARMS))
def test_default_plan_motion_is_inside_limits_through_via_points_and_on_the_path(arm: str) -> None:
    robot = ARMS[arm]()
    path = line_for(robot)
    plan = pr.plan(robot, path, seed=0, ga_options=QUICK_GA)
    assert plan.success, plan.message
    t = dense(plan)
    q, qd, qdd = plan.sample(t)
    assert q.shape == qd.shape == qdd.shape == (t.size, robot.n_joints)
    assert np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))
    assert np.all(q >= robot.lower - 1e-12) and np.all(q <= robot.upper + 1e-12)
    # The user's via points are reached at their times.
    user = ~plan.inserted if plan.inserted is not None else np.ones(plan.path.n, dtype=bool)
    reached = robot.fk_pinocchio(plan.sample(plan.times[user])[0])
    assert np.max(np.linalg.norm(reached - path.points, axis=1)) <= 1e-9
    np.testing.assert_allclose(plan.times[user], path.times, atol=1e-12)
    dev = tip_deviation(robot, plan, t)
    assert dev.max() <= pr.planner.DEFAULT_DEVIATION * (1 + 1e-9)
    assert plan.deviation == pytest.approx(dev.max(), rel=0.05, abs=1e-6)
    assert plan.sample(0.0)[1] == pytest.approx(np.zeros((1, robot.n_joints)))  # starts at rest


@pytest.mark.parametrize("bound", [1e-3, 1e-4])
@pytest.mark.parametrize("kind", ["line", "circle"])
def test_deviation_bound_holds_at_1khz_and_inserts_marked_points(paper_arm: pr.PlanarRobot, kind: str, bound: float) -> None:
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    plan = pr.plan(paper_arm, path, "gps", weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT, seed=0, deviation=bound)
    dev = tip_deviation(paper_arm, plan, dense(plan))
    assert dev.max() <= bound
    assert plan.inserted is not None and plan.inserted.sum() == plan.path.n - path.n
    np.testing.assert_array_equal(plan.path.points[~plan.inserted], path.points)
    # Inserted points lie on the desired geometry (the arc for the circle) and are tracked exactly.
    seg = np.clip(np.searchsorted(plan.path.times, plan.path.times[plan.inserted]) - 1, 0, None)
    assert np.all(np.abs(np.linalg.norm(plan.path.points[plan.inserted] - np.asarray(path.meta.get("center", (0, 0))), axis=1)
                         - path.meta.get("radius", 0)) < 1e-12) if kind == "circle" else seg.size > 0
    assert plan.errors.max() <= 1e-12


def test_paper_reproduction_keeps_its_twenty_points(paper_arm: pr.PlanarRobot) -> None:
    table = pr.paper.reproduce(runs=[("gps", "sequential")], paths=[pr.paper.line_path()])
    p = table.plan("line", "gps", "sequential")
    assert p.path.n == 20 and p.inserted is None


def test_pause_holds_the_arm_still(paper_arm: pr.PlanarRobot) -> None:
    points = np.array([[0.7, 0.2], [0.6, 0.35], [0.6, 0.35], [0.45, 0.5], [0.3, 0.6]])
    path = pr.paths.from_points(points, times=[0.0, 1.0, 2.5, 3.5, 4.5])
    for method in ("gps", "gps+smooth", "pinv"):
        plan = pr.plan(paper_arm, path, method, seed=0, ga_options=QUICK_GA)
        k = [i for i in range(plan.path.n - 1) if np.array_equal(plan.path.points[i], plan.path.points[i + 1])]
        assert len(k) == 1
        i = k[0]
        np.testing.assert_array_equal(plan.q[i], plan.q[i + 1])
        t = np.linspace(plan.times[i], plan.times[i + 1], 500)
        q, qd, qdd = plan.sample(t)
        np.testing.assert_array_equal(q, np.broadcast_to(plan.q[i], q.shape))
        # At rest throughout; the acceleration of the next stretch starts at its first instant.
        assert np.all(qd == 0.0) and np.all(qdd[:-1] == 0.0)
        assert plan.times[i + 1] - plan.times[i] == pytest.approx(1.5)


def test_json_round_trip_with_motion_and_old_files_load(paper_arm: pr.PlanarRobot, tmp_path) -> None:
    plan = pr.plan(paper_arm, pr.paper.line_path(), seed=0, ga_options=QUICK_GA, acceleration=5.0)
    saved = plan.save(tmp_path / "plan.json")
    again = pr.Plan.load(saved)
    assert again.to_json() == plan.to_json()
    t = dense(plan)
    for a, b in zip(again.sample(t), plan.sample(t), strict=True):
        np.testing.assert_array_equal(a, b)
    # A version-1 file (no motion, no limits): the monotone cubic at the path's times.
    old = json.loads(plan.to_json())
    old["format"] = "planar_redundant.plan/1"
    for key in ("motion", "inserted", "deviation", "limits"):
        old.pop(key)
    legacy = pr.Plan.from_dict(old)
    assert legacy.motion is None and legacy.duration == plan.path.duration
    np.testing.assert_array_equal(legacy.sample(legacy.path.times)[0], plan.q)


def test_sample_refuses_times_outside_the_motion(paper_arm: pr.PlanarRobot) -> None:
    plan = pr.plan(paper_arm, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT)
    for bad in (-0.1, plan.duration + 0.1, np.nan, "soon"):
        with pytest.raises(pr.OptionsError, match="the plan's duration"):
            plan.sample(bad)


def test_sampling_rates_are_numbers_above_zero(paper_arm: pr.PlanarRobot, tmp_path) -> None:
    """``dense_times`` and ``export_trajectory`` take a finite rate > 0 (NumPy numbers too); booleans, text, 0 and inf are refused."""
    plan = pr.plan(paper_arm, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT)
    np.testing.assert_array_equal(plan.trajectory.dense_times(np.int64(50)), plan.trajectory.dense_times(50.0))
    for bad in (True, "100", 0.0, -1.0, np.inf, np.nan):
        with pytest.raises(pr.OptionsError, match=r"rate=.*: expected a sampling rate > 0 \[1/s\]"):
            plan.trajectory.dense_times(bad)
        with pytest.raises(pr.OptionsError, match=r"rate=.*: expected a sampling rate > 0 \[1/s\]"):
            plan.export_trajectory(tmp_path / "t.csv", rate=bad)
    assert not (tmp_path / "t.csv").exists()


# -- retiming ---------------------------------------------------------------------------------
@pytest.mark.parametrize(("velocity", "acceleration"), [(1.0, 5.0), (None, 5.0), (0.5, None), ([0.8, 1.5, 3.0], [4.0, 8.0, 20.0])])
@pytest.mark.parametrize("kind", ["line", "circle"])
def test_retime_respects_limits_at_1khz_and_is_near_time_optimal(paper_arm: pr.PlanarRobot, kind: str, velocity, acceleration) -> None:
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    base = pr.plan(paper_arm, path, seed=0, weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT, ga_options=QUICK_GA)
    plan = pr.retime(base, velocity=velocity, acceleration=acceleration)
    v = np.broadcast_to(np.asarray(10.0 if velocity is None else velocity, dtype=float), (3,))  # the shipped URDF: 10 rad/s
    a = np.broadcast_to(np.asarray(np.inf if acceleration is None else acceleration, dtype=float), (3,))
    t = dense(plan)
    _q, qd, qdd = plan.sample(t)
    assert np.all(np.abs(qd) <= v * 1.001)
    assert np.all(np.abs(qdd) <= a * 1.02)
    # Same geometric path: same via points, same joints there, same deviation.
    np.testing.assert_array_equal(plan.q, base.q)
    np.testing.assert_allclose(plan.sample(plan.times)[0], base.q, atol=1e-9)
    assert tip_deviation(paper_arm, plan, t).max() <= pr.planner.DEFAULT_DEVIATION
    # Near time-optimal: some limit is nearly active most of the time.
    usage = np.max(np.maximum(np.abs(qd) / v, np.abs(qdd) / a), axis=1)
    assert np.mean(usage >= 0.9) >= 0.6
    assert plan.duration == pytest.approx(plan.times[-1])
    assert plan.stages[-1].method == "retime"


def test_a_velocity_only_retiming_logs_nothing_and_holds_its_limits(caplog: pytest.LogCaptureFixture, capfd: pytest.CaptureFixture[str]) -> None:
    """Velocity limits alone (the quintic rest ends leave sd unbounded there): toppra loses its controllable set
    on the first try and used to log two WARNINGs on stderr per retiming, though the retiming succeeds. Nothing is
    logged or printed now, toppra's logger level is given back, and the limits hold (central finite differences
    of plan.sample at 10 kHz: the oracle does not use the sampled velocities)."""
    arm = pr.PlanarRobot.from_urdf(DATA / "noinertia_3r.urdf")  # <limit velocity="2"> on every joint
    path = pr.paths.line((0.8, -0.2), (0.3, 0.6), n=6, duration=3)
    toppra_logger = logging.getLogger("toppra")
    toppra_logger.setLevel(logging.INFO)  # the user's own level, which must survive our calls
    try:
        with caplog.at_level(logging.DEBUG):
            capfd.readouterr()
            planned = pr.plan(arm, path, seed=0, velocity=2.0)
            retimed = pr.retime(pr.plan(arm, path, seed=0, velocity=None), velocity=None)  # the URDF's 2 rad/s
            captured = capfd.readouterr()
        assert [r for r in caplog.records if r.name.startswith("toppra") and r.levelno >= logging.INFO] == []
        assert "controllable" not in captured.err and captured.err == ""
        assert toppra_logger.level == logging.INFO
    finally:
        toppra_logger.setLevel(logging.NOTSET)
    for plan in (planned, retimed):
        assert plan.success and plan.stages[-1].method == "retime"
        dt = 1e-4
        t = np.arange(dt, plan.duration - dt, dt)
        q = plan.sample(np.concatenate([t - dt, t + dt]))[0]
        qd = (q[t.size:] - q[: t.size]) / (2 * dt)
        assert np.abs(qd).max() <= 2.0 * (1 + 1e-3)
        assert np.abs(qd).max() >= 2.0 * 0.99  # time-optimal: the limit is reached


def test_plan_with_limits_equals_plan_then_retime(paper_arm: pr.PlanarRobot) -> None:
    kw = dict(seed=0, q_init=pr.paper.Q_INIT, ga_options=QUICK_GA)
    one = pr.plan(paper_arm, pr.paper.line_path(), velocity=1.0, acceleration=5.0, **kw)
    two = pr.retime(pr.plan(paper_arm, pr.paper.line_path(), **kw), velocity=1.0, acceleration=5.0)
    np.testing.assert_array_equal(one.times, two.times)


def test_retime_keeps_pauses(paper_arm: pr.PlanarRobot) -> None:
    points = np.array([[0.7, 0.2], [0.6, 0.35], [0.6, 0.35], [0.45, 0.5]])
    plan = pr.retime(pr.plan(paper_arm, pr.paths.from_points(points, times=[0.0, 1.0, 3.0, 4.0]), "pinv"), velocity=2.0, acceleration=4.0)
    (i,) = [k for k in range(plan.path.n - 1) if np.array_equal(plan.path.points[k], plan.path.points[k + 1])]
    assert plan.times[i + 1] - plan.times[i] == pytest.approx(2.0)
    _q, qd, qdd = plan.sample(np.linspace(plan.times[i], plan.times[i + 1], 200))
    assert np.all(qd == 0.0) and np.all(qdd[1:-1] == 0.0)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"velocity": [1.0, 0.0, 1.0]}, "joint 'joint_2' must move .* velocity limit is 0"),
    ({"velocity": -1.0}, "velocity limit of joint 'joint_1' is -1.0"),
    ({"acceleration": [1.0, np.nan, 1.0]}, "acceleration limit of joint 'joint_2' is nan"),
    ({"velocity": np.inf, "acceleration": np.inf}, "no finite velocity, acceleration or torque limit"),
    ({"velocity": "fast"}, "velocity='fast'"),
])
def test_limits_that_cannot_be_met_name_the_joint(paper_arm: pr.PlanarRobot, kwargs, match: str) -> None:
    plan = pr.plan(paper_arm, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT)
    with pytest.raises(pr.PlanarRedundantError, match=match):
        pr.retime(plan, **kwargs)
    with pytest.raises(pr.PlanarRedundantError, match=match):
        pr.plan(paper_arm, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT, **kwargs)


# -- no joint flips ---------------------------------------------------------------------------
def test_default_plan_moves_no_more_than_pinv_on_a_four_link_line() -> None:
    """The issue's case: a 4-link arm from its neutral pose; the paper's gps jumps between branches."""
    robot = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.25, 0.2, 0.15]))
    path = pr.paths.line((0.6, 0.3), (0.1, 0.7), 20)
    default = pr.plan(robot, path, seed=0, deviation=None)
    pinv = pr.plan(robot, path, "pinv", deviation=None)
    assert default.method == "gps+smooth"
    assert default.terms["D_j"] <= 1.1 * pinv.terms["D_j"]
    assert default.errors.max() <= 1e-12


def test_non_redundant_arm_keeps_its_elbow_branch() -> None:
    """A 2R arm has two solutions per point; the default continues the branch it starts on."""
    robot = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.25]))
    angle = np.deg2rad(np.linspace(0, 60, 15))
    path = pr.paths.from_points(0.4 * np.stack([np.cos(angle), np.sin(angle)], axis=1))
    q_init = [0.2, 1.2]
    gps = pr.plan(robot, path, "gps", seed=3, q_init=q_init, deviation=None)
    default = pr.plan(robot, path, seed=3, q_init=q_init, deviation=None)
    pinv = pr.plan(robot, path, "pinv", q_init=q_init, deviation=None)
    elbow = np.sign(default.q[:, 1])
    assert np.all(elbow == elbow[0])
    assert default.terms["D_j"] <= 1.1 * pinv.terms["D_j"]
    assert default.terms["D_j"] <= gps.terms["D_j"] + 1e-12


# -- export -----------------------------------------------------------------------------------
def test_export_trajectory_csv_and_ros_json(paper_arm: pr.PlanarRobot, tmp_path) -> None:
    plan = pr.retime(pr.plan(paper_arm, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT), velocity=1.0, acceleration=5.0)
    csv = plan.export_trajectory(tmp_path / "traj.csv", rate=200)
    lines = csv.read_text().splitlines()
    assert lines[0] == "t,joint_1,joint_2,joint_3,joint_1_vel,joint_2_vel,joint_3_vel,joint_1_acc,joint_2_acc,joint_3_acc"
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(plan.duration)
    q, qd, qdd = plan.sample(data[:, 0])
    np.testing.assert_array_equal(data[:, 1:], np.hstack([q, qd, qdd]))
    ros = json.loads(plan.export_trajectory(tmp_path / "traj.json", rate=50).read_text())
    assert ros["joint_names"] == ["joint_1", "joint_2", "joint_3"]
    last = ros["points"][-1]
    assert last["time_from_start"]["sec"] + 1e-9 * last["time_from_start"]["nanosec"] == pytest.approx(plan.duration, abs=1e-9)
    assert set(last) >= {"positions", "velocities", "accelerations", "time_from_start"}
    with pytest.raises(pr.OptionsError, match=r"\.csv or \.json"):
        plan.export_trajectory(tmp_path / "traj.txt")


def test_playback_frames_stay_inside_narrow_limits() -> None:
    """The issue's case: the former playback spline left a wrist limit; the frames are Plan.sample now."""
    from planar_redundant.motion.interpolate import sample_plan

    robot = ARMS["narrow_limits"]()
    plan = pr.plan(robot, line_for(robot), "gps", seed=1, ga_options=QUICK_GA)
    frames = sample_plan(robot, plan, fps=151 / plan.duration)
    assert np.all(frames.q >= robot.lower - 1e-12) and np.all(frames.q <= robot.upper + 1e-12)
    np.testing.assert_array_equal(frames.q, plan.sample(frames.times)[0])


def test_monotone_slopes_equal_scipys_pchip_inside() -> None:
    from scipy.interpolate import PchipInterpolator

    rng = np.random.default_rng(5)
    s = np.cumsum(rng.uniform(0.05, 1.0, 30))
    q = np.cumsum(rng.normal(size=(30, 4)), axis=0)
    ours = monotone_slopes(s, q)
    reference = PchipInterpolator(s, q, axis=0).derivative()(s)
    np.testing.assert_allclose(ours[1:-1], reference[1:-1], rtol=1e-12, atol=1e-12)
    assert np.all(ours[[0, -1]] == 0.0)


def test_a_three_point_plan_with_long_rest_ends_is_retimed_within_its_limits() -> None:
    """Two long quintic rest-end intervals (2.5 s each, large joint moves): toppra's seidel solver loses the
    controllable set at the default bound on sd, and the retiming tries a tighter one (was: an
    InfeasibleLimitsError for a plan whose limits are easily met). Checked on our own dense sampling, and
    against the same joint path with cubic ends (Motion.cubic()), which the timing must not be much slower than."""
    from dataclasses import replace

    robot = pr.PlanarRobot.default()
    ga = GAOptions(population_size=12, max_generations=4)
    plan = pr.plan(robot, pr.paths.line((0.6, 0.2), (0.2, 0.6), 3), "gps", q_init=pr.paper.Q_INIT, seed=0,
                   ga_options=ga, deviation=None)  # fmt: skip
    fast = pr.retime(plan, velocity=1.0, acceleration=5.0)
    t = np.linspace(0.0, fast.duration, 200_001)
    q, qd, qdd = fast.sample(t)
    assert np.abs(qd).max() <= 1.0 * (1 + 1e-6) and np.abs(qdd).max() <= 5.0 * (1 + 1e-6)
    np.testing.assert_allclose(q[[0, -1]], plan.q[[0, -1]], atol=1e-12)
    cubic = pr.retime(replace(plan, motion=plan.trajectory.cubic()), velocity=1.0, acceleration=5.0)
    assert fast.duration <= 1.01 * cubic.duration
