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
* MuJoCo (``planar_redundant.motion.physics.track``): the trajectory exported at 1 kHz, retimed at 95 %
  of the motors' torque limits, run under computed-torque control clipped to the motors' limits:
  the tip's largest distance from the desired path and from the planned tip, and the largest
  torque asked for over the limits.

Usage::

    python benchmarks/bench_dynamics.py [--repeat 3] [--grid 12000] [--out benchmarks/results/bench_dynamics.md]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicHermiteSpline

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


def toppra_direct(motion: pr.Motion, rnea: Rnea, v: float, a: float, tau: list[float] | None, n: int, scheme: str):
    """toppra's own constraints on an n-point uniform grid of the same joint cubic: (motion, seconds)."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("ERROR")
    spline = CubicHermiteSpline(motion.knots, motion.q, motion.slopes)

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
        f"Retiming time: median of {args.repeat}. toppra direct: the same joint cubic (SciPy's Hermite spline), "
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
