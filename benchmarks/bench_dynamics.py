"""Dynamics: torque-limited time-optimal retiming against toppra on a fine grid, and execution in MuJoCo.

For the paper's line and circle (paper's arm with its aluminium-tube inertias, default plan, seed 0)
and a 4-link arm in a vertical plane (tests/data/planar_xz_inertial.urdf, gravity in its plane):

* ``pr.retime`` under velocity and acceleration limits, then also torque limits: the duration,
  the largest |qd| / v_max, |qdd| / a_max and |tau| / tau_max measured at 1 kHz (the torques by
  ``pin.rnea`` on a model built here from the URDF), the retiming time (median of ``--repeat``);
* the same joint path timed by toppra directly on a fine uniform grid (``--grid`` points) with
  toppra's own constraint classes (``JointTorqueConstraint`` with ``pin.rnea``), collocated and
  interpolated: their durations, the ratio of ours to the collocated one (the fine-grid optimum;
  collocation only holds the limits at its grid points, so it is slightly optimistic) and the
  limits they reach at 1 kHz;
* jerk: the largest |qdd| change between consecutive 1 ms samples, divided by 1 ms;
* ``jerk=`` (line and circle): planned with and without jerk limits (:data:`JERKS`): the duration, the
  peak jerk at 1 kHz and by third differences of q at 20 kHz, the limits reached, the largest
  acceleration step between 20 kHz samples, the deviation and the window / slow-down chosen;
* MuJoCo (``planar_redundant.motion.physics.track``): the trajectory exported at 1 kHz, retimed at 95 %
  of the motors' torque limits, run under computed-torque control clipped to the motors' limits:
  the tip's largest distance from the desired path and from the planned tip, and the largest
  torque asked for over the limits.

Usage::

    python benchmarks/bench_dynamics.py [--repeat 3] [--grid 12000] [--out benchmarks/results/bench_dynamics.md]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.interpolate import PPoly

import planar_redundant as pr
from planar_redundant.motion import physics

try:
    from benchmarks._report import ROOT, collector, load, provenance, speed_probe, write_report
except ImportError:  # run as a script from benchmarks/
    from _report import ROOT, collector, load, provenance, speed_probe, write_report  # type: ignore[no-redef]

MARGIN = 0.95


class Rnea:
    """pin.rnea on a model built from the URDF file (not the library's)."""

    def __init__(self, urdf: Path, names: list[str]) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.joints = [self.model.joints[self.model.getJointId(n)] for n in names]

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        out = np.empty_like(q)
        for k in range(q.shape[0]):
            qp, v, a = pin.neutral(self.model), np.zeros(self.model.nv), np.zeros(self.model.nv)
            for i, j in enumerate(self.joints):
                if j.nq == 2:
                    qp[j.idx_q : j.idx_q + 2] = np.cos(q[k, i]), np.sin(q[k, i])
                else:
                    qp[j.idx_q] = q[k, i]
                v[j.idx_v], a[j.idx_v] = qd[k, i], qdd[k, i]
            tau = pin.rnea(self.model, self.data, qp, v, a)
            out[k] = [tau[j.idx_v] for j in self.joints]
        return out


def cases() -> list[dict]:
    paper = pr.PlanarRobot.default()
    xz_file = ROOT / "tests" / "data" / "planar_xz_inertial.urdf"
    xz = pr.PlanarRobot.from_urdf(xz_file)
    motors = [0.35, 0.12, 0.03]
    common = {"velocity": 1.5, "acceleration": 8.0}
    return [
        {
            "name": "paper line",
            "robot": paper,
            "urdf": pr.model.robot.default_urdf_path(),
            "path": pr.paper.line_path(),
            "kw": {"weights": pr.paper.LINE_WEIGHTS, "q_init": pr.paper.Q_INIT},
            "limits": common,
            "torque": motors,
            "segment": ((0.8, 0.4), (0.1, 0.9)),
        },
        {
            "name": "paper circle",
            "robot": paper,
            "urdf": pr.model.robot.default_urdf_path(),
            "path": pr.paper.circle_path(),
            "kw": {"weights": pr.paper.CIRCLE_WEIGHTS, "q_init": pr.paper.Q_INIT},
            "limits": common,
            "torque": motors,
            "circle": ((-0.05, 0.76), 0.15),
        },
        {
            "name": "vertical 4-link line",
            "robot": xz,
            "urdf": xz_file,
            "path": pr.paths.line((0.75, 0.95), (0.3, 1.35), n=12, duration=3.0),
            "kw": {},
            "limits": {"velocity": 3.0, "acceleration": 20.0},
            "torque": [8.0, 4.0, 2.0, float("inf")],
            "segment": ((0.75, 0.95), (0.3, 1.35)),
        },
    ]


def path_distance(case: dict, tip: np.ndarray) -> np.ndarray:
    if "circle" in case:
        (cx, cy), r = case["circle"]
        return np.abs(np.linalg.norm(tip - np.array([cx, cy]), axis=1) - r)
    a, b = (np.array(p) for p in case["segment"])
    u = np.clip((tip - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return np.linalg.norm(tip - (a + u[:, None] * (b - a)), axis=1)


def joint_ppoly(motion: pr.Motion) -> PPoly:
    """The motion's joint path as SciPy's piecewise polynomial, from its values, slopes and one-sided second
    derivatives at the knots (closed-form quintic Hermite coefficients; the cubic intervals come out cubic)."""
    x, q, m = motion.knots, motion.q, motion.slopes
    h = np.diff(x)[:, None]
    q0, q1, m0, m1 = q[:-1], q[1:], m[:-1], m[1:]
    c0, c1 = motion.curvatures[:, 0], motion.curvatures[:, 1]
    a3 = (20 * (q1 - q0) - (8 * m1 + 12 * m0) * h - (3 * c0 - c1) * h**2) / (2 * h**3)
    a4 = (30 * (q0 - q1) + (14 * m1 + 16 * m0) * h + (3 * c0 - 2 * c1) * h**2) / (2 * h**4)
    a5 = (12 * (q1 - q0) - 6 * (m1 + m0) * h - (c0 - c1) * h**2) / (2 * h**5)
    return PPoly(np.stack([a5, a4, a3, c0 / 2, m0, q0]), x)


def toppra_direct(motion: pr.Motion, rnea: Rnea, v: float, a: float, tau: list[float] | None, n: int, scheme: str):
    """toppra's own constraints on an n-point uniform grid of the same joint path: (motion, seconds)."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("ERROR")
    poly = joint_ppoly(motion)

    def spline(s, order=0):
        return poly(s, order)

    class Path:
        dof = motion.n_joints
        path_interval = np.array([motion.knots[0], motion.knots[-1]])

        def __call__(self, s, order=0):
            return spline(s, order)

        def eval(self, s):
            return spline(s)

        def evald(self, s):
            return spline(s, 1)

        def evaldd(self, s):
            return spline(s, 2)

    dof = motion.n_joints
    scheme_type = getattr(constraint.DiscretizationType, scheme)
    cons = [
        constraint.JointVelocityConstraint(np.tile([-v, v], (dof, 1))),
        constraint.JointAccelerationConstraint(np.tile([-a, a], (dof, 1)), discretization_scheme=scheme_type),
    ]
    if tau is not None:
        lim = np.array([t if np.isfinite(t) else 1e9 for t in tau])
        cons.append(
            constraint.JointTorqueConstraint(
                lambda q, qd, qdd: rnea(q[None], qd[None], qdd[None])[0],
                np.stack([-lim, lim], axis=1),
                np.zeros(dof),
                discretization_scheme=scheme_type,
            )
        )
    grid = np.linspace(motion.knots[0], motion.knots[-1], n)
    start = time.perf_counter()
    instance = algo.TOPPRA(cons, Path(), gridpoints=grid, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    instance.compute_parameterization(0.0, 0.0)
    seconds = time.perf_counter() - start
    if instance.problem_data.sd_vec is None:
        return None, seconds
    sd = np.maximum(np.asarray(instance.problem_data.sd_vec), 0.0)
    return motion.retimed(grid, sd), seconds


def measured(motion: pr.Motion, rnea: Rnea, v: float, a: float, tau: list[float] | None) -> dict:
    t = np.unique(np.concatenate([np.arange(0.0, motion.duration, 1e-3), [motion.duration]]))
    q, qd, qdd = motion.sample(t)
    out = {"v": float(np.abs(qd).max() / v), "a": float(np.abs(qdd).max() / a), "tau": float("nan")}
    step = np.diff(t)
    out["jerk"] = float((np.abs(np.diff(qdd, axis=0)) / step[:, None]).max())
    if tau is not None:
        lim = np.array(tau)
        out["tau"] = float(np.nanmax(np.abs(rnea(q, qd, qdd)) / lim))
    return out


#: Jerk limits of the jerk section [rad/s^3].
JERKS = (1000.0, 200.0)


def third_difference_jerk(plan: pr.Plan, rate: float = 20_000.0, offset: float = 0.37) -> float:
    """The largest |jerk| [rad/s^3] by centred third differences of q sampled at ``rate``, offset from the grid."""
    h = 1.0 / rate
    t = np.arange(2 * h + offset * h, plan.duration - 2 * h, h)
    q = [plan.sample(t + k * h)[0] for k in (-1.5, -0.5, 0.5, 1.5)]
    return float(np.abs((q[3] - 3 * q[2] + 3 * q[1] - q[0]) / h**3).max())


def jerk_section(emit, results: dict) -> None:
    """Peak jerk and duration with and without ``jerk=``, on the paper's line and circle (1.5 rad/s, 8 rad/s^2)."""
    emit()
    emit(
        "Jerk (`jerk=`): planned with `pr.plan(..., velocity=1.5, acceleration=8, jerk=J)` (C2 joint path, via points "
        "for the 1 mm bound on it, TOPP-RA's law box-filtered and slowed uniformly until the jerk holds). Peak jerk: "
        "|qdd| change between 1 ms samples / 1 ms, and centred third differences of q at 20 kHz (offset); "
        "acceleration at t = 0 and the largest |qdd| step between 20 kHz samples; deviation by the plan's own check; "
        "retime: the retime stage's wall time."
    )
    emit()
    emit(
        "| case | jerk limit [rad/s^3] | duration [s] | peak jerk, 1 kHz [rad/s^3] | peak jerk, 20 kHz 3rd diff [rad/s^3] "
        "| max qd / v_max | max qdd / a_max | qdd jump per 50 us [rad/s^2] | deviation [mm] | window [s] | slowed x | retime [ms] |"
    )
    emit("|---|---|---|---|---|---|---|---|---|---|---|---|")
    results["jerk"] = {}
    for case in cases()[:2]:
        robot = case["robot"]
        rnea = Rnea(case["urdf"], list(robot.joint_names))
        rows = {}
        for jerk in (None, *JERKS):
            plan = pr.plan(robot, case["path"], seed=0, **case["kw"], **case["limits"], jerk=jerk)
            m = measured(plan.trajectory, rnea, 1.5, 8.0, None)
            t = np.arange(0.31 / 20_000, plan.duration, 1 / 20_000)
            step = float(np.abs(np.diff(plan.sample(t)[2], axis=0)).max())
            stage = plan.stages[-1]
            info = stage.info if jerk is not None else {}
            row = {
                "jerk": jerk,
                "duration": plan.duration,
                "peak_jerk_1khz": m["jerk"],
                "peak_jerk_20khz": third_difference_jerk(plan),
                "v": m["v"],
                "a": m["a"],
                "qdd_step_50us": step,
                "deviation_mm": plan.deviation * 1e3,
                "window": info.get("window", float("nan")),
                "scale": info.get("scale", float("nan")),
                "retime_ms": stage.wall_time * 1e3,
                "success": plan.success,
            }
            rows["none" if jerk is None else f"{jerk:g}"] = row
            emit(
                f"| {case['name']} | {'none' if jerk is None else f'{jerk:g}'} | {plan.duration:.4f} | "
                f"{row['peak_jerk_1khz']:.4g} | {row['peak_jerk_20khz']:.4g} | {m['v']:.4f} | {m['a']:.4f} | {step:.4g} | "
                f"{row['deviation_mm']:.3f} | {row['window']:.4g} | {row['scale']:.4g} | {row['retime_ms']:.0f} |"
            )
        results["jerk"][case["name"]] = rows


def figure(robot: pr.PlanarRobot, plan: pr.Plan, run: physics.Tracking, case: dict, out: Path) -> None:
    """The motion figure (velocity, acceleration, torque against their limits, deviation) and MuJoCo's tracking."""
    import matplotlib

    matplotlib.use("Agg")
    fig = pr.plots.motion_figure(robot, plan, title=f"{case['name']}: retimed under velocity, acceleration, torque")
    ax = fig.axes[3]
    ax.plot(run.t, path_distance(case, run.tip) * 1e3, color="tab:purple", lw=0.8, label="MuJoCo, computed torque")
    ax.legend(loc="best", fontsize="small")
    fig.savefig(out, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--grid", type=int, default=12000)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--quick", action="store_true", help="one repeat, a 2000-point toppra grid (smoke test)")
    args = parser.parse_args()
    if args.quick:
        args.repeat, args.grid = 1, 2000
    import mujoco
    import toppra  # noqa: F401

    lines, emit = collector()
    emit("# Dynamics: torque-limited time-optimal retiming, toppra on a fine grid, MuJoCo")
    emit()
    for line in provenance({"pinocchio": pin.__version__, "mujoco": mujoco.__version__}):
        emit(line)
    emit(f"- load average: {load()}; speed probe {speed_probe()}")
    emit()
    emit(
        f"Retiming time: median of {args.repeat}. toppra direct: the same joint path (SciPy's PPoly of its Hermite coefficients), "
        f"{args.grid} uniform grid points, toppra's JointVelocity / JointAcceleration / JointTorque constraints "
        "(pin.rnea). Limits reached: largest ratio at 1 kHz (torque by pin.rnea). Jerk: largest |qdd| change "
        "between 1 ms samples / 1 ms."
    )
    emit()
    emit(
        "| case | limits | ours [s] | toppra collocated [s] | ours / collocated | toppra interpolated [s] "
        "| ours: v / a / tau reached | collocated: v / a / tau reached | interpolated: v / a / tau reached "
        "| ours [ms] | toppra collocated [ms] | peak jerk [rad/s^3] |"
    )
    emit("|---|---|---|---|---|---|---|---|---|---|---|---|")
    results: dict[str, dict] = {}
    for case in cases():
        robot = case["robot"]
        base = pr.plan(robot, case["path"], seed=0, **case["kw"])
        # Cubic end intervals (Motion.cubic: the same knots and slopes): toppra's own solver fails on the quintic
        # rest-to-rest ends of a path-timed plan (q' ~ (s - s_0)^2), which ours times by capping sd.
        base = dataclasses.replace(base, motion=base.trajectory.cubic())
        rnea = Rnea(case["urdf"], list(robot.joint_names))
        v, a = case["limits"]["velocity"], case["limits"]["acceleration"]
        results[case["name"]] = {}
        for label, tau in (("v, a", None), ("v, a, tau", case["torque"])):
            times = []
            for _ in range(args.repeat):
                start = time.perf_counter()
                plan = pr.retime(base, velocity=v, acceleration=a, torque=tau, robot=robot)
                times.append(time.perf_counter() - start)
            ours = measured(plan.motion, rnea, v, a, tau)
            colloc, colloc_s = toppra_direct(plan.motion, rnea, v, a, tau, args.grid, "Collocation")
            interp, _ = toppra_direct(plan.motion, rnea, v, a, tau, args.grid, "Interpolation")
            mc = measured(colloc, rnea, v, a, tau) if colloc is not None else None
            mi = measured(interp, rnea, v, a, tau) if interp is not None else None

            def reached(m: dict | None) -> str:
                if m is None:
                    return "failed"
                return f"{m['v']:.4f} / {m['a']:.4f} / " + ("-" if np.isnan(m["tau"]) else f"{m['tau']:.4f}")

            ratio = plan.duration / colloc.duration if colloc is not None else float("nan")
            emit(
                f"| {case['name']} | {label} | {plan.duration:.4f} | "
                f"{colloc.duration if colloc else float('nan'):.4f} | {ratio:.4f} | "
                f"{interp.duration if interp else float('nan'):.4f} | {reached(ours)} | {reached(mc)} | {reached(mi)} | "
                f"{statistics.median(times) * 1e3:.0f} | {colloc_s * 1e3:.0f} | {ours['jerk']:.4g} |"
            )
            results[case["name"]][label] = {
                "duration": plan.duration,
                "ratio": ratio,
                "reached": ours,
                "retime_ms": statistics.median(times) * 1e3,
            }
    jerk_section(emit, results)
    emit()
    emit(
        f"MuJoCo: retimed under the limits above with {MARGIN:g} of the motors' torque limits, exported at 1 kHz "
        "with effort, run by planar_redundant.motion.physics.track (computed torque, Kp 400 / Kd 40, RK4 at 1 ms, torques "
        "clipped to the motors' limits); the tip from MuJoCo's body pose."
    )
    emit()
    emit(
        "| case | motors [N m] | duration [s] | tip from desired path, max [mm] | tip from planned tip, max [mm] "
        "| torque asked / motor limit, max | peak torques [N m] |"
    )
    emit("|---|---|---|---|---|---|---|")
    for case in cases():
        robot = case["robot"]
        motors = np.array(case["torque"])
        plan = pr.plan(
            robot, case["path"], seed=0, **case["kw"], **case["limits"], torque=(MARGIN * motors).tolist()
        )
        with tempfile.TemporaryDirectory() as tmp:
            file = Path(tmp) / "trajectory.json"
            plan.export_trajectory(file, rate=1000.0, robot=robot)
            run = physics.track(robot, file, torque=motors)
        dist = path_distance(case, run.tip).max()
        finite = np.isfinite(motors)
        asked = float((np.abs(run.tau_command[:, finite]) / motors[finite]).max())
        peaks = " / ".join(f"{x:.3g}" for x in np.abs(run.tau).max(axis=0))
        emit(
            f"| {case['name']} | {' / '.join(f'{m:g}' for m in motors)} | {plan.duration:.4f} | {dist * 1e3:.3f} | "
            f"{run.tip_error.max() * 1e3:.3f} | {asked:.4f} | {peaks} |"
        )
        if case["name"] == "paper circle" and args.out is not None:
            figure(robot, plan, run, case, args.out.with_name(args.out.stem + "_circle.png"))
        results[case["name"]]["mujoco"] = {
            "duration": plan.duration,
            "path_mm": dist * 1e3,
            "tip_mm": float(run.tip_error.max() * 1e3),
            "asked": asked,
        }
    text = "\n".join(lines) + "\n"
    write_report(text, args.out)
    if args.out is not None:
        args.out.with_suffix(".json").write_text(json.dumps(results, indent=1, default=float) + "\n")


if __name__ == "__main__":
    main()
