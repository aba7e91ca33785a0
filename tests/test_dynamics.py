"""Dynamics: the shipped arm's inertias, torque-limited retiming checked by pin.rnea at 1 kHz, time-optimality
against toppra on a fine grid (run here, on its own path object), gravity in a vertical plane, torque exports."""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import re
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from _helpers import quintic_hermite

import planar_redundant as pr
from planar_redundant.optim import GAOptions

HERE = pathlib.Path(__file__).parent
XZ = HERE / "data" / "planar_xz_inertial.urdf"
MASSLESS_XZ = HERE / "data" / "planar_xz.urdf"
QUICK_GA = GAOptions(population_size=40, max_generations=60, elite_count=2)


@pytest.fixture(scope="module")
def arm() -> pr.PlanarRobot:
    return pr.PlanarRobot.default()


@pytest.fixture(scope="module")
def xz_arm() -> pr.PlanarRobot:
    return pr.PlanarRobot.from_urdf(XZ)


def _paper_plan(arm: pr.PlanarRobot, kind: str, **kw) -> pr.Plan:
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    return pr.plan(arm, path, seed=0, weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT, ga_options=QUICK_GA, **kw)


def _xz_line() -> pr.Path:
    return pr.paths.line((0.75, 0.95), (0.3, 1.35), n=12, duration=3.0)


class _Rnea:
    """The oracle: pin.rnea on a model built here from the URDF file (not the library's), configurations by hand."""

    def __init__(self, urdf: pathlib.Path, joint_names: list[str]) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.joints = [self.model.joints[self.model.getJointId(n)] for n in joint_names]

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        out = np.empty_like(q)
        for k in range(q.shape[0]):
            qp = pin.neutral(self.model)
            v = np.zeros(self.model.nv)
            a = np.zeros(self.model.nv)
            for i, j in enumerate(self.joints):
                if j.nq == 2:  # continuous: (cos, sin)
                    qp[j.idx_q : j.idx_q + 2] = np.cos(q[k, i]), np.sin(q[k, i])
                else:
                    qp[j.idx_q] = q[k, i]
                v[j.idx_v], a[j.idx_v] = qd[k, i], qdd[k, i]
            tau = pin.rnea(self.model, self.data, qp, v, a)
            out[k] = [tau[j.idx_v] for j in self.joints]
        return out


def _times(plan: pr.Plan, rate: float = 1000.0, offset: float = 3.7e-4) -> np.ndarray:
    """1 kHz, the same offset by a fraction of a step, and the via point arrivals."""
    t = np.arange(0.0, plan.duration, 1.0 / rate)
    return np.unique(np.concatenate([t, (t + offset)[t + offset < plan.duration], plan.times, [plan.duration]]))


# -- inertias ---------------------------------------------------------------------------------
def test_shipped_arm_has_aluminium_tube_inertias(arm: pr.PlanarRobot) -> None:
    """Each link's <inertial> is a 2700 kg/m^3 tube, r = 20 mm, wall 2 mm, of the link's length (closed form here)."""
    root = ET.parse(pr.model.robot.default_urdf_path()).getroot()
    for name, length in (("link_1", 0.4), ("link_2", 0.3), ("link_3", 0.3)):
        inertial = root.find(f"link[@name='{name}']/inertial")
        assert inertial is not None
        ro, ri = 0.02, 0.018
        m = 2700.0 * np.pi * (ro**2 - ri**2) * length
        assert float(inertial.find("mass").get("value")) == pytest.approx(m, rel=1e-5)
        inertia = inertial.find("inertia")
        assert float(inertia.get("ixx")) == pytest.approx(m * (ro**2 + ri**2) / 2, rel=1e-5)
        for axis in ("iyy", "izz"):
            assert float(inertia.get(axis)) == pytest.approx(m * (3 * (ro**2 + ri**2) + length**2) / 12, rel=1e-5)
        assert [float(x) for x in inertial.find("origin").get("xyz").split()] == [length / 2, 0.0, 0.0]
    masses = [arm.model.inertias[j].mass for j in range(1, arm.model.njoints)]
    assert sum(masses) == pytest.approx(2700.0 * np.pi * (0.02**2 - 0.018**2) * 1.0, rel=1e-5)


def test_tube_inertial_refuses_bad_tubes() -> None:
    with pytest.raises(pr.OptionsError, match="wall"):
        pr.dynamics.tube_inertial(0.3, 0.02, 0.03)


def test_arm_without_inertias_plans_but_refuses_torques() -> None:
    robot = pr.PlanarRobot.from_urdf(MASSLESS_XZ)
    path = pr.paths.line((0.7, 0.35), (0.4, 0.65), n=6, duration=2.0)
    plan = pr.plan(robot, path, "pinv", q_init=[0.3, -0.8, 0.4], deviation=None)
    retimed = pr.retime(plan, velocity=1.0, acceleration=4.0)  # kinematic limits need no inertias
    assert retimed.duration > 0
    with pytest.raises(pr.MissingInertiaError, match=r"planar_xz.*no <inertial>.*joint_1"):
        pr.retime(plan, velocity=1.0, torque=1.0, robot=robot)
    with pytest.raises(pr.MissingInertiaError, match="no <inertial>"):
        pr.plan(robot, path, "pinv", q_init=[0.3, -0.8, 0.4], torque="urdf")
    with pytest.raises(pr.MissingInertiaError):
        plan.export_trajectory(pathlib.Path("never-written.json"), robot=robot)
    assert not pathlib.Path("never-written.json").exists()


def test_torque_limits_need_the_robot_and_sane_values(arm: pr.PlanarRobot) -> None:
    plan = pr.plan(arm, pr.paper.line_path(n=6), "pinv", q_init=pr.paper.Q_INIT, deviation=None)
    with pytest.raises(pr.InfeasibleLimitsError, match="pass robot="):
        pr.retime(plan, velocity=1.0, torque=1.0)
    with pytest.raises(pr.InfeasibleLimitsError, match=r"torque limit of joint 'joint_2' is -1\.0"):
        pr.retime(plan, torque=[1.0, -1.0, 1.0], robot=arm)
    with pytest.raises(pr.InfeasibleLimitsError, match="torque='effort'"):
        pr.retime(plan, torque="effort", robot=arm)
    with pytest.raises(pr.InfeasibleLimitsError, match=r"joint 'joint_1' must move .* torque limit is 0"):
        pr.retime(plan, torque=[0.0, 1.0, 1.0], robot=arm)


# -- torque-limited retiming, checked by pin.rnea ----------------------------------------------
@pytest.mark.parametrize("kind", ["line", "circle"])
def test_torque_limited_retime_holds_every_limit_by_rnea_at_1khz(arm: pr.PlanarRobot, kind: str) -> None:
    base = _paper_plan(arm, kind)
    limits = dict(velocity=1.5, acceleration=8.0, torque=[0.35, 0.12, 0.03])
    plan = pr.retime(base, robot=arm, **limits)
    t = _times(plan)
    q, qd, qdd = plan.sample(t)
    tau = _Rnea(pr.model.robot.default_urdf_path(), arm.joint_names)(q, qd, qdd)
    ratio_tau = np.abs(tau) / np.array(limits["torque"])
    assert ratio_tau.max() <= 1.0 + 1e-6
    assert np.abs(qd).max() <= 1.5 * (1 + 1e-6) and np.abs(qdd).max() <= 8.0 * (1 + 1e-6)
    # The torque limits bind (the retiming uses them), and some limit is close to active most of the time.
    assert ratio_tau.max() >= 0.999
    usage = np.max(np.hstack([ratio_tau, np.abs(qd) / 1.5, np.abs(qdd) / 8.0]), axis=1)
    assert np.mean(usage >= 0.9) >= 0.8
    # Slower than without the torque limits; same joints at the via points.
    assert plan.duration > pr.retime(base, velocity=1.5, acceleration=8.0).duration
    np.testing.assert_allclose(plan.sample(plan.times)[0], base.q, atol=1e-9)
    assert plan.limits["retime_torque"] == limits["torque"]
    assert plan.stages[-1].info["torque_ratio"] <= 1.0 + 1e-9


def test_plan_with_torque_equals_plan_then_retime(arm: pr.PlanarRobot) -> None:
    one = _paper_plan(arm, "line", velocity=1.5, acceleration=8.0, torque=0.2)
    two = pr.retime(_paper_plan(arm, "line"), velocity=1.5, acceleration=8.0, torque=0.2, robot=arm)
    assert one.motion == two.motion
    assert one.limits["retime_torque"] == [0.2] * 3


def test_torque_urdf_reads_limit_effort(arm: pr.PlanarRobot) -> None:
    base = _paper_plan(arm, "line")
    plan = pr.retime(base, velocity=10.0, torque="urdf", robot=arm)
    assert plan.limits["retime_torque"] == [10.0, 10.0, 10.0]
    t = _times(plan)
    tau = _Rnea(pr.model.robot.default_urdf_path(), arm.joint_names)(*plan.sample(t))
    assert np.abs(tau).max() <= 10.0 * (1 + 1e-6)


# -- time-optimality against toppra on a fine grid --------------------------------------------
def _toppra_fine(plan: pr.Plan, robot_urdf: pathlib.Path, names: list[str], v: float, a: float, tau: list[float], n: int) -> float:
    """toppra's duration on an n-point grid of the same joint cubic (SciPy's Hermite spline of the knots and slopes).

    toppra's own velocity, acceleration and torque constraints (``inv_dyn`` = pin.rnea), collocated: the limits
    at the grid points only, which on a fine grid is the optimum, slightly optimistic (it ignores what happens
    between grid points and at the knots, where q'' jumps).
    """
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("WARNING")
    m = plan.motion
    spline = quintic_hermite(m)

    class Path:
        dof = m.n_joints
        path_interval = np.array([m.knots[0], m.knots[-1]])

        def __call__(self, s, order=0):
            return spline(s, order)

        def eval(self, s):
            return spline(s)

        def evald(self, s):
            return spline(s, 1)

        def evaldd(self, s):
            return spline(s, 2)

    rnea = _Rnea(robot_urdf, names)
    dof = m.n_joints
    cons = [
        constraint.JointVelocityConstraint(np.tile([-v, v], (dof, 1))),
        constraint.JointAccelerationConstraint(np.tile([-a, a], (dof, 1)), discretization_scheme=constraint.DiscretizationType.Collocation),
        constraint.JointTorqueConstraint(
            lambda q, qd, qdd: rnea(q[None], qd[None], qdd[None])[0],
            np.stack([-np.array(tau), np.array(tau)], axis=1),
            np.zeros(dof),
            discretization_scheme=constraint.DiscretizationType.Collocation,
        ),
    ]
    grid = np.linspace(m.knots[0], m.knots[-1], n)
    instance = algo.TOPPRA(cons, Path(), gridpoints=grid, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    instance.compute_parameterization(0.0, 0.0)
    sd = np.maximum(np.asarray(instance.problem_data.sd_vec), 0.0)
    return float(np.sum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:])))


@pytest.mark.parametrize("kind", ["line", "circle"])
def test_retime_is_within_1_percent_of_fine_grid_toppra(arm: pr.PlanarRobot, kind: str) -> None:
    # The plan's joint path with cubic end intervals (Motion.cubic: the same knots and slopes): toppra's own solver
    # fails on the quintic rest-to-rest ends of a path-timed plan (q' ~ (s - s_0)^2: no controllable set), which
    # ours times by capping sd (timing.X_BOUND).
    plan = _paper_plan(arm, kind)
    base = dataclasses.replace(plan, motion=plan.trajectory.cubic())
    tau = [0.35, 0.12, 0.03]
    plan = pr.retime(base, velocity=1.5, acceleration=8.0, torque=tau, robot=arm)
    fine = _toppra_fine(plan, pr.model.robot.default_urdf_path(), list(arm.joint_names), 1.5, 8.0, tau, 12_000)
    assert plan.duration <= 1.01 * fine
    # Not faster than the optimum (up to the fine grid's own optimism).
    assert plan.duration >= 0.998 * fine


# -- a vertical plane: gravity in the joint torques -------------------------------------------
def test_vertical_arm_carries_its_weight(xz_arm: pr.PlanarRobot) -> None:
    """At rest with the arm horizontal, joint 1 holds g sum(m_i x_i) (closed form); a horizontal-plane arm holds nothing."""
    lengths = [0.35, 0.3, 0.25, 0.2]
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    masses = [2700.0 * np.pi * (0.02**2 - 0.018**2) * length for length in lengths]
    moment = 9.81 * sum(m * (x0 + length / 2) for m, x0, length in zip(masses, starts, lengths, strict=True))
    zero = np.zeros((1, 4))
    tau = pr.dynamics.inverse_dynamics(xz_arm, zero, zero, zero)
    assert abs(tau[0, 0]) == pytest.approx(moment, rel=1e-6)
    flat = pr.PlanarRobot.default()
    assert np.abs(pr.dynamics.inverse_dynamics(flat, np.zeros(3), np.zeros(3), np.zeros(3))).max() < 1e-12


def test_vertical_arm_retimed_under_torque_limits_by_rnea(xz_arm: pr.PlanarRobot) -> None:
    base = pr.plan(xz_arm, _xz_line(), seed=0, ga_options=QUICK_GA)
    plan = pr.retime(base, velocity=3.0, acceleration=20.0, torque="urdf", robot=xz_arm)
    limit = np.array([8.0, 4.0, 2.0, np.inf])
    t = _times(plan)
    q, qd, qdd = plan.sample(t)
    rnea = _Rnea(XZ, xz_arm.joint_names)
    tau = rnea(q, qd, qdd)
    assert np.all(np.abs(tau[:, :3]) <= limit[:3] * (1 + 1e-6))
    gravity = rnea(q, np.zeros_like(q), np.zeros_like(q))
    assert np.abs(gravity[:, 0]).min() > 1.0  # the weight is a large part of the torque throughout
    assert np.max(np.abs(tau[:, :3]) / limit[:3]) >= 0.999  # a torque limit binds
    # Below the weight's own torque no timing exists: refused, naming the joint.
    with pytest.raises(pr.InfeasibleLimitsError, match=r"joint 'joint_1' needs .* N m to hold the arm against gravity"):
        pr.retime(base, velocity=3.0, torque=[1.0, 4.0, 2.0, 1.0], robot=xz_arm)


def test_a_torque_limit_below_gravity_names_the_largest_static_torque_per_joint(xz_arm: pr.PlanarRobot) -> None:
    """The error names, per joint over its limit, the largest static torque along the whole joint path (the
    oracle: pin.rnea at rest on the plan's own sampling at 1 kHz), not the first via point over the limit; a
    limit just above the reported value is then enough: one correction."""
    base = pr.plan(xz_arm, _xz_line(), seed=0, ga_options=QUICK_GA)
    q = base.sample(_times(base))[0]
    static = np.abs(_Rnea(XZ, xz_arm.joint_names)(q, np.zeros_like(q), np.zeros_like(q))).max(axis=0)
    limits = [static[0] * 0.9, static[1] * 0.5, 50.0, 50.0]  # joints 1 and 2 below their weight, somewhere
    with pytest.raises(pr.InfeasibleLimitsError) as info:
        pr.retime(base, velocity=3.0, acceleration=20.0, torque=limits, robot=xz_arm)
    message = str(info.value)
    reported = {}
    for name, value in re.findall(r"joint '(\w+)' needs up to ([0-9.e+-]+) N m to hold the arm against gravity", message):
        reported[name] = float(value)
    assert sorted(reported) == ["joint_1", "joint_2"], message
    for k, name in enumerate(("joint_1", "joint_2")):
        assert reported[name] == pytest.approx(static[k], rel=2e-3), message  # printed to 4 digits
    assert info.value.joint == "joint_2"  # the joint the most over its limit
    assert re.search(r"joint_2' needs up to .* \((at via point \d+|between via points \d+ and \d+)\)", message)
    fixed = [static[0] * 1.01, static[1] * 1.01, 50.0, 50.0]
    plan = pr.retime(base, velocity=3.0, acceleration=20.0, torque=fixed, robot=xz_arm)
    tau = _Rnea(XZ, xz_arm.joint_names)(*plan.sample(_times(plan)))
    assert np.all(np.abs(tau[:, :2]) <= np.array(fixed[:2]) * (1 + 1e-6))


def test_torque_urdf_without_effort_limits_says_so_without_a_doubled_quote() -> None:
    urdf = planar_chain_urdf_without_effort()
    robot = pr.PlanarRobot.from_urdf(urdf)
    plan = pr.plan(robot, pr.paths.line((0.5, 0.2), (0.4, 0.4), n=4, duration=2.0), method="pinv")
    with pytest.raises(pr.InfeasibleLimitsError) as info:
        pr.retime(plan, torque="urdf", robot=robot)
    assert str(info.value) == "torque='urdf': the URDF of robot 'no_effort' gives no <limit effort> (or 0)"


def planar_chain_urdf_without_effort() -> str:
    """A 3R arm with inertias whose <limit> elements give effort 0 (URDF's way of saying none)."""
    text = pr.urdf.planar_chain_urdf([0.3, 0.25, 0.2], name="no_effort")
    return re.sub(r'effort="[^"]*"', 'effort="0"', text)


def _without_inertial(link: str) -> str:
    """The XZ arm's URDF text with ``link``'s <inertial> removed (the others keep their mass)."""
    text = XZ.read_text()
    partial = re.sub(rf'(<link name="{link}">)\s*<inertial>.*?</inertial>', r"\1", text, count=1, flags=re.S)
    assert partial != text
    return partial


def test_links_without_inertial_among_links_with_mass_are_named_once(xz_arm: pr.PlanarRobot, tmp_path: pathlib.Path) -> None:
    """A URDF that gives link_2 no <inertial> while the others have mass: the torques take it as massless
    (pin.rnea of the model without it), and a MissingInertiaWarning names it, once per robot, when torque limits
    or feed-forward torques are computed; a fully inertial arm warns nothing."""
    robot = pr.PlanarRobot.from_urdf(_without_inertial("link_2"))
    base = pr.plan(robot, _xz_line(), seed=0, ga_options=QUICK_GA)
    with pytest.warns(pr.MissingInertiaWarning, match=r"the links link_2 \(moved by joint_2\) have no <inertial>") as caught:
        plan = pr.retime(base, velocity=3.0, acceleration=20.0, torque=50.0, robot=robot)
        tau = pr.dynamics.inverse_dynamics(robot, *plan.sample(plan.times))
    assert len([w for w in caught if issubclass(w.category, pr.PlanarRedundantWarning)]) == 1
    assert caught[0].message.links == ["link_2"] and issubclass(pr.MissingInertiaWarning, UserWarning)
    # The torques are those of the arm without link_2's mass (the oracle: pin.rnea on the model read here).
    oracle = tmp_path / "partial.urdf"
    oracle.write_text(_without_inertial("link_2"))
    np.testing.assert_allclose(tau, _Rnea(oracle, robot.joint_names)(*plan.sample(plan.times)), atol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error", pr.PlanarRedundantWarning)
        pr.dynamics.inverse_dynamics(robot, *plan.sample(plan.times))  # once per robot
        pr.dynamics.inverse_dynamics(xz_arm, *plan.sample(plan.times))  # every link has mass


def test_cli_names_links_without_inertial_on_one_line(tmp_path: pathlib.Path) -> None:
    """`plan` on such a URDF (feed-forward torques in the trajectory files): one warning line on stderr, once."""
    urdf = tmp_path / "partial.urdf"
    urdf.write_text(_without_inertial("link_3"))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE.parent), os.environ.get("PYTHONPATH", "")]))
    result = subprocess.run(
        [sys.executable, "-m", "planar_redundant", "plan", "--urdf", str(urdf), "--path", "line", "--start", "0.75", "0.95",
         "--end", "0.3", "1.35", "--points", "6", "--population", "20", "--generations", "5", "--quiet",
         "--no-figures", "--no-html", "--out", "out"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if "inertial" in line]
    assert lines == [
        "planar-redundant plan: warning: robot 'planar_xz_inertial': the links link_3 (moved by joint_3) have no "
        "<inertial> while other links have mass: they are taken as massless in the torques"
    ], result.stderr


# -- exports ----------------------------------------------------------------------------------
def test_exports_carry_feed_forward_torques(arm: pr.PlanarRobot, tmp_path: pathlib.Path) -> None:
    plan = pr.retime(_paper_plan(arm, "circle"), velocity=1.5, acceleration=8.0, torque=0.2, robot=arm)
    plan.export_trajectory(tmp_path / "t.json", rate=200.0, robot=arm)
    plan.export_trajectory(tmp_path / "t.csv", rate=200.0, robot=arm)
    message = json.loads((tmp_path / "t.json").read_text())
    pts = message["points"]
    q = np.array([p["positions"] for p in pts])
    qd = np.array([p["velocities"] for p in pts])
    qdd = np.array([p["accelerations"] for p in pts])
    effort = np.array([p["effort"] for p in pts])
    np.testing.assert_allclose(effort, _Rnea(pr.model.robot.default_urdf_path(), arm.joint_names)(q, qd, qdd), atol=1e-12)
    assert np.abs(effort).max() <= 0.2 * (1 + 1e-6) and np.abs(effort).max() > 0.19
    text = (tmp_path / "t.csv").read_text().splitlines()
    header = text[0].split(",")
    assert header[-3:] == ["joint_1_tau", "joint_2_tau", "joint_3_tau"]
    rows = np.array([[float(x) for x in line.split(",")] for line in text[1:]])
    np.testing.assert_array_equal(rows[:, -3:], effort)
    # Without the robot, as before: no torques.
    plan.export_trajectory(tmp_path / "u.json", rate=200.0)
    plan.export_trajectory(tmp_path / "u.csv", rate=200.0)
    assert json.loads((tmp_path / "u.json").read_text())["points"][0]["effort"] == []
    assert not any(h.endswith("_tau") for h in (tmp_path / "u.csv").read_text().splitlines()[0].split(","))


# -- command line -----------------------------------------------------------------------------
def test_cli_max_torque_retimes_and_exports_torques(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    from planar_redundant.cli.commands import main

    fast = ["--population", "20", "--generations", "5", "--quiet", "--no-figures", "--no-html"]
    out = tmp_path / "out"
    code = main(["plan", "--path", "line", "--points", "6", *fast, "--max-velocity", "1.5", "--max-acceleration", "8",
                 "--max-torque", "0.3", "0.1", "0.03", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    plan = pr.Plan.load(out / "plan.json")
    assert plan.limits["retime_torque"] == [0.3, 0.1, 0.03]
    effort = np.array([p["effort"] for p in json.loads((out / "trajectory.json").read_text())["points"]])
    assert effort.shape[1] == 3 and np.all(np.abs(effort) <= np.array([0.3, 0.1, 0.03]) * (1 + 1e-6))
    assert "joint_3_tau" in (out / "trajectory.csv").read_text().splitlines()[0]
    # --max-torque urdf reads <limit effort>; an arm without <inertial>: one line on stderr, exit 2, nothing written.
    assert main(["plan", "--path", "line", "--points", "6", *fast, "--max-torque", "urdf", "--out", str(tmp_path / "u")]) == 0
    assert pr.Plan.load(tmp_path / "u" / "plan.json").limits["retime_torque"] == [10.0] * 3
    capsys.readouterr()
    code = main(["plan", "--urdf", str(MASSLESS_XZ), "--path", "line", "--start", "0.7", "0.35", "--end", "0.4", "0.65",
                 "--points", "5", "--max-torque", "1", "--out", str(tmp_path / "bad"), *fast])
    err = capsys.readouterr().err
    assert code == 2 and "no <inertial>" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bad").exists()


# -- figure -----------------------------------------------------------------------------------
def test_motion_figure_has_a_torque_panel_for_torque_limited_plans(arm: pr.PlanarRobot) -> None:
    import matplotlib

    matplotlib.use("Agg")
    base = _paper_plan(arm, "line")
    plan = pr.retime(base, velocity=1.5, acceleration=8.0, torque=[0.35, 0.12, 0.03], robot=arm)
    fig = pr.plots.motion_figure(arm, plan)
    assert len(fig.axes) == 4 and "torque" in fig.axes[2].get_ylabel()
    line = next(x for x in fig.axes[2].get_lines() if x.get_gid() == "torque:joint_2")
    t, tau = line.get_data()
    expected = _Rnea(pr.model.robot.default_urdf_path(), arm.joint_names)(*plan.sample(np.asarray(t)))[:, 1]
    np.testing.assert_allclose(tau, expected, atol=1e-12)
    limits = sorted(x.get_ydata()[0] for x in fig.axes[2].get_lines() if x.get_gid() == "torque_limit:joint_2")
    assert limits == [-0.12, 0.12]
    assert len(pr.plots.motion_figure(arm, base).axes) == 3  # no torque limits: the three panels as before


def test_fewer_samples_are_faster_to_compute_slightly_slower_and_still_hold_the_limits(arm: pr.PlanarRobot) -> None:
    base = _paper_plan(arm, "circle")
    fine = pr.retime(base, velocity=1.5, acceleration=8.0, torque=0.2, robot=arm)
    coarse = pr.retime(base, velocity=1.5, acceleration=8.0, torque=0.2, robot=arm, samples=300)
    assert fine.duration < coarse.duration < 1.1 * fine.duration
    q, qd, qdd = coarse.sample(_times(coarse))
    assert np.abs(_Rnea(pr.model.robot.default_urdf_path(), arm.joint_names)(q, qd, qdd)).max() <= 0.2 * (1 + 1e-6)
    assert np.abs(qdd).max() <= 8.0 * (1 + 1e-6)
    with pytest.raises(pr.InfeasibleLimitsError, match="samples=0"):
        pr.retime(base, velocity=1.0, samples=0)


def test_planar_chain_urdf_tube_inertias_follow_the_link_direction() -> None:
    """An arm about world Y (links along X) and one about an oblique axis: Pinocchio's inertia about the link's
    centre equals the tube's closed form turned onto the link direction."""
    from planar_redundant.model.urdf import planar_chain_urdf

    for axis in ((0.0, 1.0, 0.0), (0.2, -0.3, 0.9)):
        robot = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.2], axis=axis, tube_wall=0.003, density=1000.0))
        for j, length in ((1, 0.3), (2, 0.2)):
            inertia = robot.model.inertias[j]
            ro, ri = 0.02, 0.017
            m = 1000.0 * np.pi * (ro**2 - ri**2) * length
            assert inertia.mass == pytest.approx(m, rel=1e-12)
            u = inertia.lever / np.linalg.norm(inertia.lever)
            assert np.linalg.norm(inertia.lever) == pytest.approx(length / 2, rel=1e-12)
            axial, transverse = m * (ro**2 + ri**2) / 2, m * (3 * (ro**2 + ri**2) + length**2) / 12
            np.testing.assert_allclose(inertia.inertia, transverse * np.eye(3) + (axial - transverse) * np.outer(u, u), atol=1e-15)
    with pytest.raises(pr.OptionsError, match="tube_wall"):
        planar_chain_urdf([0.3], tube_wall=0.05)


# -- other arms: a slider in a vertical plane, a pause held against gravity ---------------------
def test_vertical_arm_with_a_slider_holds_torque_and_force_limits(tmp_path: pathlib.Path) -> None:
    """R-P-R about world Y with tube inertias: the slider's limit is a force [N]; checked by pin.rnea on the file."""
    from planar_redundant.model.urdf import planar_chain_urdf

    urdf = tmp_path / "rpr.urdf"
    urdf.write_text(planar_chain_urdf([0.3, 0.3, 0.2], joint_types=["revolute", "prismatic", "revolute"], axis=(0.0, 1.0, 0.0),
                                      limits=[(-3.0, 3.0), (0.0, 0.3), (-2.5, 2.5)], base_xyz=(0.0, 0.0, 0.5), tube_wall=0.002))
    robot = pr.PlanarRobot.from_urdf(urdf)
    path = pr.paths.line((0.45, 0.75), (0.2, 0.95), n=8, duration=2.0)
    base = pr.plan(robot, path, seed=0, ga_options=QUICK_GA)
    assert base.success
    limits = np.array([2.5, 4.0, 0.4])  # N m, N, N m
    plan = pr.retime(base, velocity=2.0, acceleration=10.0, torque=limits, robot=robot)
    q, qd, qdd = plan.sample(_times(plan))
    tau = _Rnea(urdf, robot.joint_names)(q, qd, qdd)
    assert np.all(np.abs(tau) <= limits * (1 + 1e-6))
    assert np.max(np.abs(tau) / limits) >= 0.999


def test_a_pause_holds_the_arm_against_gravity_within_the_limits(xz_arm: pr.PlanarRobot) -> None:
    points = np.array([[0.75, 0.95], [0.55, 1.15], [0.55, 1.15], [0.3, 1.35]])
    base = pr.plan(xz_arm, pr.paths.from_points(points, times=[0.0, 1.0, 2.5, 3.5]), seed=0, ga_options=QUICK_GA)
    plan = pr.retime(base, velocity=3.0, acceleration=20.0, torque=[6.0, 3.0, 1.5, np.inf], robot=xz_arm)
    (i,) = [k for k in range(plan.path.n - 1) if np.array_equal(plan.path.points[k], plan.path.points[k + 1])]
    assert plan.times[i + 1] - plan.times[i] == pytest.approx(1.5)
    t = _times(plan)
    q, qd, qdd = plan.sample(t)
    rnea = _Rnea(XZ, xz_arm.joint_names)
    tau = rnea(q, qd, qdd)
    assert np.all(np.abs(tau[:, :3]) <= np.array([6.0, 3.0, 1.5]) * (1 + 1e-6))
    held = (t > plan.times[i]) & (t < plan.times[i + 1])
    gravity = rnea(q[held], np.zeros_like(q[held]), np.zeros_like(q[held]))
    np.testing.assert_allclose(tau[held], gravity, atol=1e-12)  # still: exactly its weight
    assert np.abs(gravity[:, 0]).min() > 1.0


def test_retimed_motions_start_and_end_at_rest_with_zero_acceleration(arm: pr.PlanarRobot) -> None:
    """sd = 0 and q'(s) = 0 at both ends: qdd = q'' sd^2 + q' sdd = 0 there, and it grows from 0 (no step)."""
    plan = pr.retime(_paper_plan(arm, "line"), velocity=1.5, acceleration=8.0, torque=0.2, robot=arm)
    _q, qd, qdd = plan.sample(np.array([0.0, 1e-4, plan.duration - 1e-4, plan.duration]))
    assert np.abs(qd[[0, -1]]).max() == 0.0 and np.abs(qdd[[0, -1]]).max() < 1e-12
    assert np.abs(qdd[[1, 2]]).max() < 0.05 * 8.0
