"""Every plan keeps its promises (planar_redundant.planning.contract), measured by oracles of this file's own.

Each broken promise of the contract issue is reproduced here: the plan either keeps the promise,
measured independently, or is not a success and says so. The oracles share no code with the
planner's checks: tip positions through Pinocchio (``robot.fk``, not the batched kernel the
planner measures with), distances by brute force to a dense set of points on the desired segment
or arc (not ``Path.distance_to_segment``'s projection), velocities by central finite differences
of the positions (not the Hermite derivative), all sampled at 20 kHz, offset from every sampling
the planner uses.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant._io import duration_message
from planar_redundant.motion.motion import Motion
from planar_redundant.planning import contract

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
#: Oracle sampling: 20 kHz, offset by a third of a sample from 0 (no planner sampling has that phase).
ORACLE_RATE = 20_000.0


def oracle_times(duration: float, rate: float = ORACLE_RATE) -> np.ndarray:
    return np.arange(1.0 / (3.0 * rate), duration, 1.0 / rate)


def brute_deviation(robot: pr.PlanarRobot, plan: pr.Plan, user: pr.Path) -> float:
    """Largest distance [m] of the tip from the user's desired path, against 2001 points per segment or arc."""
    t = oracle_times(plan.duration)
    tip = robot.fk(plan.sample(t)[0])  # Pinocchio
    arrival = plan.times[~plan.inserted] if plan.inserted is not None else plan.times
    seg = np.clip(np.searchsorted(arrival, t, side="right") - 1, 0, user.n - 2)
    u = np.linspace(0.0, 1.0, 2001)
    worst = 0.0
    for k in np.unique(seg):
        a, b = user.points[k], user.points[k + 1]
        if user.is_arc:
            c = np.asarray(user.meta["center"], dtype=float)
            a0 = np.arctan2(*(a - c)[::-1])
            a1 = np.arctan2(*(b - c)[::-1])
            sweep = np.mod(a1 - a0 + np.pi, 2 * np.pi) - np.pi  # the paper's arcs are < pi
            ang = a0 + u * sweep
            ref = c + user.meta["radius"] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        else:
            ref = a + u[:, None] * (b - a)
        pts = tip[seg == k]
        d = np.sqrt(((pts[:, None, :] - ref[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
        worst = max(worst, float(d.max()))
    return worst


def fd_velocity_peaks(plan: pr.Plan) -> np.ndarray:
    """(n_joints,) largest |qd| by central differences of the positions (h = 1e-7 s) at the oracle instants."""
    h = 1e-7
    t = oracle_times(plan.duration)
    t = t[(t > h) & (t < plan.duration - h)]
    q_plus, q_minus = plan.sample(t + h)[0], plan.sample(t - h)[0]
    return np.abs((q_plus - q_minus) / (2 * h)).max(axis=0)


# -- deviation, after every stage ------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    ("path_name", "posts", "deviation"),
    [("line", [((0.10, 0.50), 0.04)], 1e-3), ("line", [((0.10, 0.50), 0.04)], "auto")],
    ids=["line-post-1mm", "line-post-auto"],
)
def test_a_plan_among_obstacles_that_leaves_the_deviation_bound_is_not_a_success(
    paper_robot: pr.PlanarRobot, path_name: str, posts: list, deviation: float | str
) -> None:
    """`plan --path line --obstacle 0.10 0.50 0.04 --clearance 0.01 --deviation 0.001` left the line by 1.59 mm
    after the clearance insertions and said success: now a success keeps the bound (measured by the oracle),
    and a plan that does not keep it says so."""
    path = pr.paper.line_path() if path_name == "line" else pr.paper.circle_path()
    obstacles = [pr.obstacles.Circle(c, r) for c, r in posts]
    try:
        plan = pr.plan(paper_robot, path, seed=0, q_init=pr.paper.Q_INIT, obstacles=obstacles, clearance=0.01,
                       deviation=deviation)
    except pr.CollisionError as exc:  # not a success either, and it says where
        assert exc.plan is not None and not exc.plan.success
        return
    bound = 1e-3
    measured = brute_deviation(paper_robot, plan, path)
    if plan.success:
        assert measured <= bound + 1e-9
    else:
        assert measured > bound or any(v["kind"] != "deviation" for v in plan.violations)
        assert "deviation bound" in plan.message or plan.violations
    # The plan's reported deviation is the motion's, not the one measured before the clearance stage.
    assert plan.deviation == pytest.approx(measured, rel=0.02, abs=2e-6)


def test_auto_best_effort_off_the_path_is_not_a_success() -> None:
    """branching.urdf, tip_a, a 60 cm line in 2 via points left the path by decimetres with the headline ok."""
    robot = pr.PlanarRobot.from_urdf(DATA / "branching.urdf", tip="tip_a")
    path = pr.paths.line((0.3, 0.05), (-0.3, 0.05), n=2)
    plan = pr.plan(robot, path, seed=0)
    assert brute_deviation(robot, plan, path) > 1e-3  # the oracle: it does leave the path
    assert not plan.success
    assert [v["kind"] for v in plan.violations] == ["deviation"]
    assert "between via points 0 and 1" in plan.message


# -- limits honoured by default --------------------------------------------------------------------
def test_the_default_plan_holds_the_urdf_velocity_limits_by_slowing_down(paper_robot: pr.PlanarRobot) -> None:
    """The paper's line in 0.05 s asked 45 rad/s of 10 rad/s joints and said ok: now it is slowed where
    needed (a slow-down stage), its finite-difference velocities are within the limits and its tip still
    traces the line; keep_timing=True keeps the 0.05 s and is not a success, naming the joint."""
    path = pr.paths.line((0.8, 0.4), (0.1, 0.9), n=20, duration=0.05)
    plan = pr.plan(paper_robot, path, "gps", seed=0, q_init=pr.paper.Q_INIT)
    limit = np.asarray(plan.limits["velocity"])
    assert np.all(fd_velocity_peaks(plan) <= limit * (1 + 1e-6))
    assert plan.success and plan.stages[-1].method == "slow-down" and plan.duration > 0.05
    assert brute_deviation(paper_robot, plan, path) <= 1e-3 + 1e-9
    kept = pr.plan(paper_robot, path, "gps", seed=0, q_init=pr.paper.Q_INIT, keep_timing=True)
    assert kept.duration == pytest.approx(0.05) and not kept.success
    assert np.any(fd_velocity_peaks(kept) > limit)  # the oracle agrees that it breaks them
    (v,) = [v for v in kept.violations if v["kind"] == "velocity"]
    assert v["where"] in kept.joint_names and v["amount"] > 10 and "above its velocity limit 10" in kept.message


def test_a_slowed_motion_keeps_the_path_timing_where_the_limits_hold(paper_robot: pr.PlanarRobot) -> None:
    """The slow-down is local: a path whose first half is slow and second half fast keeps its first
    half's times exactly (arrival times equal the path's up to the stretch that breaks a limit)."""
    times = np.concatenate([np.linspace(0.0, 4.0, 11), 4.0 + np.linspace(0.0, 0.03, 11)[1:]])
    points = np.linspace((0.8, 0.4), (0.1, 0.9), times.size)
    path = pr.Path(points, times, "two speeds", {"kind": "line", "start": [0.8, 0.4], "end": [0.1, 0.9]})
    plan = pr.plan(paper_robot, path, "pinv", deviation=None)
    assert plan.stages[-1].method == "slow-down"
    np.testing.assert_allclose(plan.times[:8], times[:8], atol=1e-9)
    assert plan.times[-1] > times[-1] + 0.01
    assert np.all(fd_velocity_peaks(plan) <= np.asarray(plan.limits["velocity"]) * (1 + 1e-6))


def test_closed_form_peaks_equal_a_brute_force_sampling() -> None:
    """contract.peak_rates on a path-timed motion (closed form per knot interval) against 200k samples."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.05, 0.6, 12))
    t -= t[0]
    motion = Motion.through(t, rng.normal(size=(12, 4)))
    qd, t_qd, qdd, _ = contract.peak_rates(motion)
    ts = np.linspace(0.0, motion.duration, 200_001)
    _, qd_s, qdd_s = motion.sample(ts)
    # The closed form is the supremum: at least every sample, and within the sampling's resolution of it.
    assert np.all(qd >= np.abs(qd_s).max(axis=0) - 1e-12)
    np.testing.assert_allclose(qd, np.abs(qd_s).max(axis=0), rtol=1e-6)
    np.testing.assert_allclose(qdd, np.abs(qdd_s).max(axis=0), rtol=1e-3)
    at = np.abs(motion.sample(t_qd)[1][np.arange(4), np.arange(4)])
    np.testing.assert_allclose(at, qd, rtol=1e-9)


# -- metrics over the user's via points ------------------------------------------------------------
def test_the_headline_numbers_do_not_move_with_the_deviation_bound(paper_robot: pr.PlanarRobot) -> None:
    """--method gps on the line gave D_j 0.2823 / 0.2373 / 0.1106 for deviation none / 1e-3 / 1e-4: the inserted
    via points entered the sums. Now the terms are the user's 20 via points', whatever was inserted."""
    plans = [pr.plan(paper_robot, pr.paper.line_path(), "gps", seed=0, q_init=pr.paper.Q_INIT, deviation=d)
             for d in (None, 1e-3, 1e-4)]
    assert plans[0].inserted is None and plans[2].inserted.sum() > plans[1].inserted.sum() > 0
    for p in plans[1:]:
        assert p.terms == plans[0].terms
    # Independently: D_j over the user's rows of q, from its definition (eq. 10).
    user = plans[2].q[~plans[2].inserted]
    steps = np.diff(np.vstack([pr.paper.Q_INIT, user]), axis=0)
    assert plans[2].terms["D_j"] == pytest.approx(float((steps**2).sum()), rel=1e-12)


# -- exports --------------------------------------------------------------------------------------
def test_nanoseconds_are_rounded_and_carried_into_seconds() -> None:
    assert duration_message(0.9999999996) == {"sec": 1, "nanosec": 0}
    assert duration_message(2.0000000004) == {"sec": 2, "nanosec": 0}
    assert duration_message(1.25) == {"sec": 1, "nanosec": 250_000_000}
    assert duration_message(3.9999999996, ros=1) == {"secs": 4, "nsecs": 0}


def test_every_exported_value_is_the_plans_sample(paper_robot: pr.PlanarRobot, tmp_path: Path) -> None:
    """trajectory.json (ROS 2 by default, ROS 1 on request) and .csv hold Plan.sample's q, qd, qdd at their times."""
    plan = pr.plan(paper_robot, pr.paper.line_path(n=6), "pinv", deviation=None)
    for ros, (s_key, ns_key) in ((2, ("sec", "nanosec")), (1, ("secs", "nsecs"))):
        f = plan.export_trajectory(tmp_path / f"t{ros}.json", rate=333.0, ros=ros)
        doc = json.loads(f.read_text())
        assert set(doc["header"]["stamp"]) == {s_key, ns_key}
        t = np.array([p["time_from_start"][s_key] + 1e-9 * p["time_from_start"][ns_key] for p in doc["points"]])
        q, qd, qdd = plan.sample(np.minimum(t, plan.duration))
        for key, ref in (("positions", q), ("velocities", qd), ("accelerations", qdd)):
            got = np.array([p[key] for p in doc["points"]])
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-6 * max(1.0, np.abs(ref).max()))
        assert t[-1] == pytest.approx(plan.duration, abs=1e-9)
    rows = np.loadtxt(plan.export_trajectory(tmp_path / "t.csv", rate=333.0), delimiter=",", skiprows=1)
    q, qd, qdd = plan.sample(rows[:, 0])
    np.testing.assert_array_equal(rows[:, 1:], np.hstack([q, qd, qdd]))  # exact: repr floats at exact times


def test_the_approach_move_starts_at_q_init_at_rest_and_keeps_the_limits(paper_robot: pr.PlanarRobot) -> None:
    plan = pr.plan(paper_robot, pr.paper.line_path(n=6), "pinv", deviation=None, q_init=pr.paper.Q_INIT)
    t, q, qd, qdd = plan.export_samples(1000.0, approach=True)
    np.testing.assert_allclose(q[0], pr.paper.Q_INIT, atol=1e-15)
    assert np.all(qd[0] == 0) and np.all(qdd[0] == 0)
    lead = t[-1] - plan.duration
    assert lead > 0
    after = t >= lead
    np.testing.assert_allclose(q[after], plan.sample(t[after] - lead)[0], atol=1e-15)
    # Finite differences of the exported positions: within the URDF's 10 rad/s, and continuous at the join.
    v = np.abs(np.diff(q, axis=0) / np.diff(t)[:, None]).max(axis=0)
    assert np.all(v <= 10.0 * (1 + 1e-6))
    from planar_redundant.motion.approach import approach_sample

    _, qd_end, qdd_end = approach_sample(pr.paper.Q_INIT, plan.q[0], lead, np.array([lead]), np.zeros(3, bool))
    assert np.all(qd_end == 0) and np.all(qdd_end == 0)  # it joins the plan's motion, which starts at rest


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "planar_redundant", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)


def test_cli_rate_is_bounded_before_planning_and_a_low_rate_is_warned(tmp_path: Path) -> None:
    """--rate 1e9 was a 37 GiB MemoryError after the plan: now exit 2 at once, one line naming --rate, no --out."""
    result = _cli("plan", "--path", "line", "--rate", "1e9", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert result.returncode == 2 and not (tmp_path / "out").exists()
    (line,) = result.stderr.splitlines()
    assert line.startswith("planar-redundant plan: error: --rate 1e+09:") and "1,000,000" in line


def test_cli_not_a_success_exits_3_with_a_line_on_stderr_and_the_files_agree(tmp_path: Path) -> None:
    """A plan that breaks a promise: exit 3, `note:` on stdout, one `not a success` line on stderr; the trajectory
    files hold plan.json's motion re-sampled at their times."""
    out = tmp_path / "out"
    result = _cli("plan", "--path", "line", "--duration", "0.05", "--method", "pinv", "--keep-timing", "--rate",
                  "2000", "--no-figures", "--no-html", "--out", str(out), cwd=tmp_path)
    assert result.returncode == 3, result.stderr
    assert "note: not a success" in result.stdout and "above its velocity limit" in result.stdout
    assert next(ln for ln in result.stderr.splitlines() if "not a success" in ln).startswith(
        "planar-redundant plan: not a success: joint ")
    plan = pr.Plan.load(out / "plan.json")
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    n = len(plan.joint_names)
    np.testing.assert_array_equal(rows[:, 1 : 1 + 3 * n], np.hstack(plan.sample(rows[:, 0])))
    # The shipped arm has inertias: the feed-forward torques of those samples follow (<joint>_tau).
    robot = pr.PlanarRobot.default()
    np.testing.assert_array_equal(rows[:, 1 + 3 * n :], pr.dynamics.inverse_dynamics(robot, *plan.sample(rows[:, 0])))
    doc = json.loads((out / "trajectory.json").read_text())
    assert "nanosec" in doc["points"][1]["time_from_start"]


def test_cli_errors_name_cli_options(tmp_path: Path) -> None:
    """A strict deviation bound that cannot be kept names --deviation, not the Python argument."""
    result = _cli("plan", "--urdf", str(DATA / "branching.urdf"), "--tip", "tip_a", "--path", "line", "--start",
                  "0.3", "0.05", "--end", "-0.3", "0.05", "--points", "2", "--deviation", "0.001", "--no-figures",
                  "--no-html", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert result.returncode in (2, 3)
    text = result.stderr + result.stdout
    assert "deviation=" not in text and "--deviation" in text


def test_the_docs_api_snippet_prints_its_table_row() -> None:
    """The docs' Python API snippet (docs/python.md, moved from the README) plans the paper's circle with the
    default deviation bound (via points inserted) and prints E_e and D_j: they are the results table's
    `circle | gps | sequential` row (docs/results.md), which has none."""
    import re

    page = (ROOT / "docs" / "python.md").read_text()
    table = (ROOT / "docs" / "results.md").read_text()
    block = page.split("# Python API", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    code = "\n".join([line for line in block.splitlines() if line.strip()][:4])  # import, robot, path, plan
    scope: dict = {}
    exec(code, scope)
    plan = scope["plan"]
    row = next(line for line in table.splitlines() if line.startswith("| circle | gps | sequential |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert f"{plan.terms['E_e']:.2e}" == cells[3] and f"{plan.terms['D_j']:.4f}" == cells[5]
    assert plan.inserted is not None  # the bound inserted via points, which no longer move the numbers
    shown = re.search(r"E_e=(\S+) m\s+D_j=(\S+)", block)
    assert shown is not None and plan.summary().split()[2] == f"E_e={shown.group(1)}" and f"D_j={shown.group(2)}" in plan.summary()


def test_torque_limits_are_part_of_the_contract(paper_robot: pr.PlanarRobot) -> None:
    """A torque-limited plan is a success and its pin.rnea torques (a model built here) are within the limits;
    the same motion checked against limits half as high breaks them, named by joint."""
    import pinocchio as pin

    limits = [0.35, 0.12, 0.03]
    plan = pr.plan(paper_robot, pr.paper.line_path(n=8), "pinv", velocity=1.5, acceleration=8.0, torque=limits)
    assert plan.success, plan.message
    model = pin.buildModelFromUrdf(str(ROOT / "urdf" / "planar_3r.urdf"))
    data = model.createData()
    q, qd, qdd = plan.sample(oracle_times(plan.duration, 5000.0))
    tau = np.array([pin.rnea(model, data, *(np.asarray(x, dtype=float) for x in row)) for row in zip(q, qd, qdd, strict=True)])
    assert np.all(np.abs(tau) <= np.asarray(limits) * (1 + 1e-6))
    half = {**plan.limits, "velocity": plan.limits["retime_velocity"], "acceleration": plan.limits["retime_acceleration"],
            "torque": [x / 2 for x in limits]}
    found = contract.check(paper_robot, pr.paper.line_path(n=8), plan.q, plan.inserted, plan.trajectory, 1e-9, None, half)
    (v,) = [v for v in found if v.kind == "torque"]
    assert v.where in plan.joint_names and v.amount > v.limit and "above its torque limit" in v.message


def test_cli_names_a_csv_path_s_via_points_by_their_file_lines(tmp_path: Path) -> None:
    """Via point 1 of a CSV with a header, a comment and a blank line is its line 5."""
    csv = tmp_path / "pts.csv"
    csv.write_text("x,y\n# a comment\n0.5,0.2\n\n0.9,0.9\n0.3,0.5\n")
    result = _cli("plan", "--path", str(csv), "--method", "pinv", "--no-figures", "--no-html", "--out",
                  str(tmp_path / "o"), cwd=tmp_path)
    assert result.returncode == 2 and not (tmp_path / "o").exists()
    (line,) = result.stderr.splitlines()
    assert "#1 (line 5 of pts.csv)" in line


def test_velocity_above_the_urdf_limit_is_used_with_a_warning_naming_the_joints() -> None:
    """velocity= replaces the URDF's <limit velocity> (documented): above it, a warning names each joint and both."""
    import warnings

    from planar_redundant.model.urdf import planar_chain_urdf
    from planar_redundant.planning.request import VelocityAboveURDFWarning

    xml = planar_chain_urdf([0.4, 0.3, 0.3]).replace('velocity="10.0"', 'velocity="0.4"')
    arm = pr.PlanarRobot.from_urdf(xml)
    path = pr.paths.line((0.8, 0.3), (0.4, 0.7), n=6, duration=2.0)
    with pytest.warns(VelocityAboveURDFWarning, match=r"joint_1 2 > 0\.4, joint_2 2 > 0\.4, joint_3 2 > 0\.4"):
        plan = pr.plan(arm, path, seed=0, velocity=2.0, acceleration=10.0)
    assert issubclass(VelocityAboveURDFWarning, pr.PlanarRedundantWarning)
    # The limits given are the ones held (finite differences at 10 kHz), beyond the URDF's.
    t = np.arange(0.0, plan.duration, 1e-4)
    qd = np.abs(np.diff(plan.sample(t)[0], axis=0)) / 1e-4
    assert 0.4 < qd.max() <= 2.0 * (1 + 1e-3)
    with pytest.warns(VelocityAboveURDFWarning, match=r"joint_2 1 > 0\.4"):
        pr.retime(plan, velocity=[0.4, 1.0, 0.4])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pr.retime(plan, velocity=0.3)  # below the URDF's: no warning
