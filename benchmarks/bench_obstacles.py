#!/usr/bin/env python
"""Benchmark: planning among obstacles, ours against scipy SLSQP and pymoo on the same constrained problem (issue 14).

Cases: the paper's line and circle (20 via points, the paper's weights, the shipped 3R
arm, ``q_init = pr.paper.Q_INIT``), each with two circles of 4 cm radius that the
obstacle-free plans of every method hit, clearance 1 cm.

1. The obstacle-free plans (``gps+smooth``, ``gps``, ``pinv``; seed 0): the least
   clearance along their motion to each obstacle, measured here at 1 kHz
   (``Scene.distances`` on ``plan.sample``), is negative.
2. Ours among the obstacles: ``pr.plan(..., obstacles=..., clearance=0.01)`` for every
   method, success or ``CollisionError`` (then its ``.plan`` is measured), E_e, the
   clearance along the motion (measured independently at 1 kHz, and the plan's own
   ``min_clearance``), D_j against the obstacle-free plan of the same method, inserted via
   points, wall time.
3. Peers on the via-point joints (n x 3 variables) with the same constraints:
   minimise D_j of eq. (10) from ``q_init`` subject to ``fk(q_i) = t_i``,
   ``scene.distances(q_i) >= clearance`` at every via point and the joint limits:

   * scipy ``minimize(method="SLSQP")`` from ``q_init`` repeated at every via point, and
     from the obstacle-free ``pinv`` plan's via points; exact gradients of D_j and of the
     equalities (``robot.jacobian_unchecked``), forward differences of the inequalities
     (one batched ``Scene.distances`` call, the Jacobian being block-diagonal);
   * pymoo ``GA`` (feasibility first, its default) and ``ISRES`` (stochastic ranking,
     made for constrained problems), the equalities as ``|fk(q_i) - t_i| <= 1e-6``.

   The peers only see the via points: their clearance is reported at the via points and
   along the monotone cubic through them (``pr.Motion.through``), at 1 kHz.

Benchmarks are not tests: nothing here asserts on time. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_obstacles.py [--out benchmarks/results/bench_obstacles.md]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_obstacles.py --quick      # tiny budgets (smoke test)

See benchmarks/README.md for what is measured and how.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

# One BLAS thread for every solver, unless the caller says otherwise: on this shared 2-core machine a
# multithreaded OpenBLAS made scipy's SLSQP (and our smoothing stage, which uses it) up to 30x slower
# under load (40 SLSQP iterations of the line: 13.6 s against 0.47 s) and changed its iterates.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402  (after the thread settings, which BLAS reads when loaded)

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _report import collector, fmt_time, load, provenance, speed_probe, write_report  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

import planar_redundant as pr  # noqa: E402
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS, DEFAULT_PS_OPTIONS, with_options  # noqa: E402
from planar_redundant.studies import paper  # noqa: E402

#: Clearance asked for [m].
CLEARANCE = 0.01
#: Sampling rate of the independent clearance measure along a motion [1/s].
RATE = 1000.0
#: Our methods, the default first.
METHODS = ("gps+smooth", "gps", "pinv")
#: The pymoo peers' tolerance on |fk(q_i) - t_i| [m] (equalities as inequalities).
EQ_TOL = 1e-6

#: The obstacles of each case: centres [m] and radii [m] in the arm's plane.
OBSTACLES: dict[str, tuple[tuple[tuple[float, float], float], ...]] = {
    "line": (((-0.042, 0.603), 0.04), ((0.096, 0.767), 0.04)),
    "circle": (((-0.25, 0.226), 0.04), ((-0.181, 0.396), 0.04)),
}


@dataclasses.dataclass(frozen=True)
class Budget:
    """Budgets of every solver."""

    ga_pop: int | None = None  #: our GA's population (None: the planner's default, Table 1)
    ga_gens: int | None = None  #: our GA's generations (None: the default)
    ps_evals: int | None = None  #: our pattern search's evaluation cap per via point (None: the default)
    slsqp_iter: int = 1000  #: SLSQP iterations
    pymoo_pop: int = 100  #: pymoo population
    pymoo_gens: int = 500  #: pymoo generations


FULL = Budget()
QUICK = Budget(ga_pop=10, ga_gens=3, ps_evals=60, slsqp_iter=3, pymoo_pop=10, pymoo_gens=3)


@dataclasses.dataclass
class Case:
    """One path among its obstacles, with everything the solvers share."""

    name: str
    robot: pr.PlanarRobot
    path: pr.Path
    weights: pr.Weights
    obstacles: list[Any]
    scene: pr.obstacles.Scene
    q_init: np.ndarray

    @property
    def n(self) -> int:
        return self.path.n

    @property
    def nj(self) -> int:
        return self.robot.n_joints


def make_case(name: str, n: int = 20) -> Case:
    robot = pr.PlanarRobot.default()
    path = paper.line_path(n) if name == "line" else paper.circle_path(n)
    weights = paper.LINE_WEIGHTS if name == "line" else paper.CIRCLE_WEIGHTS
    obstacles = [pr.obstacles.Circle(c, r) for c, r in OBSTACLES[name]]
    scene = pr.obstacles.Scene(robot, obstacles, CLEARANCE)
    return Case(name, robot, path, weights, obstacles, scene, np.asarray(paper.Q_INIT, dtype=float))


# -- measures --------------------------------------------------------------------------------------
def d_j(q_init: np.ndarray, Q: np.ndarray) -> float:
    """D_j of eq. (10) [rad^2]: summed squared joint steps from q_init through Q (m, nj)."""
    steps = np.diff(np.vstack([q_init, Q]), axis=0)
    return float(np.sum(steps**2))


def e_e(case: Case, Q: np.ndarray) -> float:
    """E_e of eq. (9) [m] at the path's via points for Q (n, nj)."""
    return float(np.linalg.norm(case.robot.fk_unchecked(Q) - case.path.points, axis=1).sum())


def along(case: Case, sample: Callable[[np.ndarray], np.ndarray], duration: float) -> dict[str, Any]:
    """The clearance along a motion at RATE (and its end): least over all pairs, per obstacle, and the closest pair."""
    t = np.append(np.arange(0.0, duration, 1.0 / RATE), duration)
    d = case.scene.distances(sample(t))  # (len(t), n_pairs)
    per_pair = d.min(axis=0)
    k = int(np.argmin(per_pair))
    per_obstacle = {
        o.name: float(min(per_pair[j] for j, (_, other) in enumerate(case.scene.pair_names) if other == o.name))
        for o in case.scene.obstacles
    }
    link, other = case.scene.pair_names[k]
    at = float(t[int(np.argmin(d[:, k]))])
    return {
        "min": float(per_pair[k]),
        "per_obstacle": per_obstacle,
        "pair": f"{link} / {other} at {at:.3f} s",
        "samples": t.size,
    }


def along_plan(case: Case, plan: pr.Plan) -> dict[str, Any]:
    return along(case, lambda t: plan.sample(t)[0], plan.duration)


def along_cubic(case: Case, Q: np.ndarray) -> dict[str, Any]:
    """Along the monotone cubic through Q at the path's times (what a peer's via points give a controller)."""
    motion = pr.Motion.through(case.path.times, Q)
    return along(case, lambda t: motion.sample(t)[0], motion.duration)


def original(plan: pr.Plan) -> np.ndarray:
    """The plan's joints at the path's own via points (without the ones it inserted), (n, nj)."""
    q = np.asarray(plan.q, dtype=float)
    return q if plan.inserted is None else q[~np.asarray(plan.inserted, dtype=bool)]


# -- ours ------------------------------------------------------------------------------------------
def ours(case: Case, method: str, budget: Budget, seed: int, obstacles: bool) -> dict[str, Any]:
    kwargs: dict[str, Any] = {}
    if budget.ga_pop is not None and method != "pinv":
        kwargs["ga_options"] = with_options(
            DEFAULT_GA_OPTIONS, population_size=budget.ga_pop, max_generations=budget.ga_gens, elite_count=1
        )
        kwargs["ps_options"] = dataclasses.replace(
            DEFAULT_PS_OPTIONS, max_iterations=50, max_function_evaluations=budget.ps_evals
        )
        kwargs["restarts"] = 0
    if obstacles:
        kwargs.update(obstacles=case.obstacles, clearance=CLEARANCE)
    error = ""
    t0 = time.perf_counter()
    try:
        plan = pr.plan(case.robot, case.path, method, weights=case.weights, seed=seed, q_init=case.q_init, **kwargs)
    except pr.CollisionError as exc:
        if exc.plan is None:
            raise
        plan, error = exc.plan, str(exc)
    elapsed = time.perf_counter() - t0
    return {"plan": plan, "time": elapsed, "error": error}


# -- peers -----------------------------------------------------------------------------------------
class Problem:
    """The via-point problem: x = (q_1 .. q_n) flat (n * nj,), min D_j s.t. fk(q_i) = t_i, d(q_i) >= c, limits."""

    def __init__(self, case: Case, obstacles: bool = True) -> None:
        self.case = case
        self.robot, self.n, self.nj = case.robot, case.n, case.nj
        self.targets = case.path.points
        self.obstacles = obstacles
        self.n_pairs = case.scene.n_pairs if obstacles else 0
        self.nfev = 0  # objective evaluations (configurations sets of n via points)

    def Q(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=float).reshape(-1, self.n, self.nj)

    # D_j and its exact gradient: dD/dq_i = 2 (q_i - q_{i-1}) - 2 (q_{i+1} - q_i) (the last term absent for i = n).
    def objective(self, x: np.ndarray) -> float:
        self.nfev += 1
        return d_j(self.case.q_init, self.Q(x)[0])

    def objective_grad(self, x: np.ndarray) -> np.ndarray:
        steps = np.diff(np.vstack([self.case.q_init, self.Q(x)[0]]), axis=0)  # (n, nj), step i into q_i
        g = 2.0 * steps
        g[:-1] -= 2.0 * steps[1:]
        return g.ravel()

    # fk(q_i) - t_i = 0, (2n,), and its block-diagonal Jacobian from the planar Jacobians (2 x nj each).
    def equalities(self, x: np.ndarray) -> np.ndarray:
        return (self.robot.fk_unchecked(self.Q(x)[0]) - self.targets).ravel()

    def equalities_jac(self, x: np.ndarray) -> np.ndarray:
        J = self.robot.jacobian_unchecked(self.Q(x)[0])  # (n, 2, nj)
        out = np.zeros((self.n, 2, self.n, self.nj))
        out[np.arange(self.n), :, np.arange(self.n), :] = J
        return out.reshape(2 * self.n, self.n * self.nj)

    # d(q_i) - c >= 0, (n * n_pairs,); forward differences, block-diagonal: via point i's distances move with q_i only,
    # so one batched call of n * (nj + 1) configurations gives the whole Jacobian.
    def inequalities(self, x: np.ndarray) -> np.ndarray:
        return (self.case.scene.distances(self.Q(x)[0]) - CLEARANCE).ravel()

    def inequalities_jac(self, x: np.ndarray, h: float = 1e-8) -> np.ndarray:
        Q = self.Q(x)[0]
        trial = np.repeat(Q[:, None, :], self.nj + 1, axis=1)  # (n, nj + 1, nj)
        trial[:, 1:, :] += h * np.eye(self.nj)
        d = self.case.scene.distances(trial)  # (n, nj + 1, pairs)
        block = ((d[:, 1:, :] - d[:, :1, :]) / h).transpose(0, 2, 1)  # (n, pairs, nj)
        out = np.zeros((self.n, self.n_pairs, self.n, self.nj))
        out[np.arange(self.n), :, np.arange(self.n), :] = block
        return out.reshape(self.n * self.n_pairs, self.n * self.nj)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.tile(self.robot.lower, self.n), np.tile(self.robot.upper, self.n)


def slsqp(case: Case, x0: np.ndarray, budget: Budget, obstacles: bool = True) -> dict[str, Any]:
    from scipy.optimize import Bounds, minimize

    problem = Problem(case, obstacles)
    lo, hi = problem.bounds()
    constraints = [{"type": "eq", "fun": problem.equalities, "jac": problem.equalities_jac}]
    if obstacles:
        constraints.append({"type": "ineq", "fun": problem.inequalities, "jac": problem.inequalities_jac})
    t0 = time.perf_counter()
    res = minimize(
        problem.objective,
        np.clip(np.asarray(x0, dtype=float).ravel(), lo, hi),
        jac=problem.objective_grad,
        method="SLSQP",
        bounds=Bounds(lo, hi),
        constraints=constraints,
        options={"maxiter": budget.slsqp_iter, "ftol": 1e-12},
    )
    elapsed = time.perf_counter() - t0
    return {
        "Q": problem.Q(res.x)[0],
        "time": elapsed,
        "nfev": int(res.nfev),
        "nit": int(res.nit),
        "exit": f"{res.status}: {res.message}",
    }


def _seeded_isres() -> type:
    """pymoo's ISRES, seeded.

    pymoo 0.6.2's ``SRES._advance`` calls ``self.survival.do`` without the algorithm's
    ``random_state``, so the stochastic ranking draws from a fresh unseeded generator
    (``default_random_state``) and ``minimize(..., seed=...)`` does not repeat. This
    subclass is the same ``_advance`` passing ``random_state``.
    """
    from pymoo.algorithms.soo.nonconvex.isres import ISRES
    from pymoo.core.population import Population

    class SeededISRES(ISRES):
        def _advance(self, infills: Any = None, **kwargs: Any) -> None:
            if len(infills) < self.pop_size:
                infills = Population.merge(infills, self.pop)
            self.pop = self.survival.do(self.problem, infills, n_survive=self.pop_size, random_state=self.random_state)

    return SeededISRES


def pymoo_peer(case: Case, algorithm: str, budget: Budget, seed: int, obstacles: bool = True) -> dict[str, Any]:
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.optimize import minimize

    base = Problem(case, obstacles)
    lo, hi = base.bounds()
    n, nj = case.n, case.nj
    n_ieq = n + n * base.n_pairs
    count = [0]

    class Constrained(PymooProblem):
        """min D_j; G = (|fk(q_i) - t_i| - EQ_TOL, clearance - d(q_i)) <= 0, vectorised over the population."""

        def __init__(self) -> None:
            super().__init__(n_var=n * nj, n_obj=1, n_ieq_constr=n_ieq, xl=lo, xu=hi, elementwise=False)

        def _evaluate(self, x: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            count[0] += x.shape[0]
            Q = x.reshape(-1, n, nj)
            steps = np.diff(np.concatenate([np.broadcast_to(case.q_init, (Q.shape[0], 1, nj)), Q], axis=1), axis=1)
            out["F"] = np.sum(steps**2, axis=(1, 2))
            err = np.linalg.norm(case.robot.fk_unchecked(Q) - case.path.points, axis=-1) - EQ_TOL  # (pop, n)
            parts = [err]
            if obstacles:
                parts.append((CLEARANCE - case.scene.distances(Q)).reshape(Q.shape[0], -1))
            out["G"] = np.concatenate(parts, axis=1)

    if algorithm == "GA":
        from pymoo.algorithms.soo.nonconvex.ga import GA

        algo: Any = GA(pop_size=budget.pymoo_pop)
    else:
        algo = _seeded_isres()(n_offsprings=budget.pymoo_pop, rule=1.0 / 7.0, gamma=0.85, alpha=0.2)
    t0 = time.perf_counter()
    res = minimize(Constrained(), algo, ("n_gen", budget.pymoo_gens), seed=seed)
    elapsed = time.perf_counter() - t0
    # pymoo returns the least-violation individual when none is feasible (res.X None only without a population).
    X = res.X if res.X is not None else res.pop.get("X")[0]
    feasible = res.F is not None and bool(np.all(np.asarray(res.CV) <= 0))
    return {
        "Q": np.asarray(X, dtype=float).reshape(n, nj),
        "time": elapsed,
        "nfev": count[0],
        "nit": budget.pymoo_gens,  # (the generations it was given: at least ours' evaluations / population)
        "exit": "feasible"
        if feasible
        else f"no feasible point found (least CV {float(np.min(res.pop.get('CV'))):.3g})",
    }


# -- run and report --------------------------------------------------------------------------------
def run(args: argparse.Namespace) -> str:
    budget = QUICK if args.quick else FULL
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    out, emit = collector()

    def note(text: str) -> None:
        print(f"  [{text}; load {load()}]", file=sys.stderr, flush=True)

    import pymoo
    import scipy

    emit("# Obstacles benchmark: ours among obstacles vs scipy SLSQP and pymoo on the same constrained problem")
    emit()
    for line in provenance({"scipy": scipy.__version__, "pymoo": pymoo.__version__}):
        emit(line)
    emit(
        f"- budget: {'QUICK (smoke test; the numbers mean nothing) ' if args.quick else ''}{budget}; seed {args.seed}; "
        f"median of {args.repeat} run(s) per solver (times), clearance {CLEARANCE} m, clearance measured at "
        f"{RATE:g} Hz along every motion"
    )
    emit(
        "- BLAS threads: "
        + ", ".join(f"{v}={os.environ.get(v)}" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"))
        + " (the script sets 1 where the environment does not say)"
    )
    emit(
        f"- load average (1/5/15 min) at start: {load()}; speed probe (5000 small numpy calls, best of 3): {speed_probe()}"
    )
    emit()

    # Warm-up (not timed): imports, caches and first calls of every solver, on a 4-via-point line.
    warm = make_case("line", n=4)
    for method in METHODS:
        ours(warm, method, QUICK, 0, False)
        ours(warm, method, QUICK, 0, True)
    slsqp(warm, np.tile(warm.q_init, warm.n), QUICK)
    for algorithm in ("GA", "ISRES"):
        pymoo_peer(warm, algorithm, QUICK, 0)

    def timed(fn: Callable[[], dict[str, Any]]) -> dict[str, Any]:
        runs = [fn() for _ in range(args.repeat)]
        res = sorted(runs, key=lambda r: r["time"])[(len(runs) - 1) // 2]
        res["times"] = [r["time"] for r in runs]
        res["time"] = statistics.median(res["times"])
        return res

    free_rows: list[dict[str, Any]] = []
    rows: list[dict[str, Any]] = []
    for name in args.paths:
        case = make_case(name)
        free: dict[str, dict[str, Any]] = {}
        for method in METHODS:
            res = timed(lambda m=method, c=case: ours(c, m, budget, args.seed, False))
            plan = res["plan"]
            free[method] = res
            meas = along_plan(case, plan)
            free_rows.append(
                {
                    "path": name,
                    "method": method,
                    "E_e": e_e(case, original(plan)),
                    "D_j": d_j(case.q_init, original(plan)),
                    "inserted": 0 if plan.inserted is None else int(np.sum(plan.inserted)),
                    "via": float(case.scene.min_distance(original(plan)).min()),
                    "along": meas,
                    "time": res["time"],
                }
            )
            note(f"{name} / {method} without obstacles: {fmt_time(res['time'])} s, clearance {meas['min']:.4f} m")

        # Ours among the obstacles.
        reference: dict[str, float] = {}
        among: dict[str, dict[str, Any]] = {}
        for method in METHODS:
            res = timed(lambda m=method, c=case: ours(c, m, budget, args.seed, True))
            among[method] = res
            plan = res["plan"]
            Q = original(plan)
            meas = along_plan(case, plan)
            rows.append(
                {
                    "path": name,
                    "solver": f"ours {method}",
                    "start": "-",
                    "result": "success"
                    if not res["error"] and plan.success
                    else ("CollisionError" if res["error"] else "failed"),
                    "detail": res["error"] or plan.message,
                    "E_e": e_e(case, Q),
                    "via": float(case.scene.min_distance(Q).min()),
                    "via_all": float(case.scene.min_distance(np.asarray(plan.q)).min()),
                    "along": meas,
                    "own": plan.min_clearance.describe() if plan.min_clearance is not None else "-",
                    "D_j": d_j(case.q_init, Q),
                    "D_j_free": d_j(case.q_init, original(free[method]["plan"])),
                    "D_j_plan": float(plan.terms["D_j"]),
                    "inserted": 0 if plan.inserted is None else int(np.sum(plan.inserted)),
                    "evals": plan.nfev,
                    "time": res["time"],
                    "times": res["times"],
                }
            )
            reference[method] = res["time"]
            note(
                f"{name} / ours {method}: {fmt_time(res['time'])} s, {rows[-1]['result']}, clearance {meas['min']:.4f} m"
            )

        # Peers: SLSQP from two starts, pymoo GA and ISRES; each also without the obstacles for its D_j reference.
        pinv_free = original(free["pinv"]["plan"])
        # Starts of SLSQP and the time it took to get them (added to SLSQP's): q_init everywhere, the obstacle-free pinv
        # plan, and, as a check of local optimality rather than a competitor, our gps+smooth plan among the obstacles.
        starts = {
            "q_init at every via point": (np.tile(case.q_init, (case.n, 1)), 0.0),
            "obstacle-free pinv": (pinv_free, free["pinv"]["time"]),
            "ours gps+smooth among obstacles": (original(among["gps+smooth"]["plan"]), among["gps+smooth"]["time"]),
        }
        peers: list[tuple[str, str, Callable[[bool], dict[str, Any]], float]] = [
            ("scipy SLSQP", label, lambda obs, x0=x0, c=case: slsqp(c, x0, budget, obs), extra)
            for label, (x0, extra) in starts.items()
        ]
        # pymoo gets at least as many evaluations as the hungriest of ours on this path (issue 23: it had
        # 50,000 against our 245,000-270,000): its generations are raised to match.
        ours_evals = max(int(among[m]["plan"].nfev) for m in METHODS)
        peer_budget = budget if args.quick else dataclasses.replace(
            budget, pymoo_gens=max(budget.pymoo_gens, -(-ours_evals // budget.pymoo_pop))
        )
        peers += [
            (f"pymoo {a}", "random population",
             lambda obs, a=a, c=case, b=peer_budget: pymoo_peer(c, a, b, args.seed, obs), 0.0)
            for a in ("GA", "ISRES")
        ]
        for solver, start, fn, extra in peers:
            res = timed(lambda fn=fn: fn(True))
            ref = fn(False)  # the same solver without the inequalities: its obstacle-free D_j (not timed)
            Q = res["Q"]
            meas = along_cubic(case, Q)
            err = np.linalg.norm(case.robot.fk_unchecked(Q) - case.path.points, axis=1)
            via = float(case.scene.min_distance(Q).min())
            ok = bool(err.max() <= 1e-9 and via >= CLEARANCE - 1e-9 and np.all(case.robot.within_limits(Q)))
            rows.append(
                {
                    "path": name,
                    "solver": solver,
                    "start": start,
                    "result": ("feasible at via points" if ok else "infeasible") + f" ({res['exit']})",
                    "detail": res["exit"],
                    "E_e": float(err.sum()),
                    "via": via,
                    "via_all": via,
                    "along": meas,
                    "own": "-",
                    "D_j": d_j(case.q_init, Q),
                    "D_j_free": d_j(case.q_init, ref["Q"]),
                    "D_j_plan": d_j(case.q_init, Q),
                    "inserted": 0,
                    "evals": res["nfev"],
                    "time": res["time"] + extra,
                    "times": [t + extra for t in res["times"]],
                    "extra": extra,
                    "ratio": (res["time"] + extra) / reference["gps+smooth"],
                    "ratio_pinv": (res["time"] + extra) / reference["pinv"],
                }
            )
            note(f"{name} / {solver} from {start}: {fmt_time(rows[-1]['time'])} s, {rows[-1]['result']}")
        for r in rows:
            if r["path"] == name and "ratio" not in r:
                r["ratio"] = r["time"] / reference["gps+smooth"]
                r["ratio_pinv"] = r["time"] / reference["pinv"]

    emit("## 1. Without obstacles: the plans pass through the obstacles")
    emit()
    emit(
        "The plans made without obstacles (seed 0), with the obstacles placed afterwards: the least signed distance "
        f"[m] of any link to each obstacle along the motion ({RATE:g} Hz), negative = a link passes through it "
        "(-0.04 m: through its centre)."
    )
    emit()
    names = {name: [o.name for o in make_case(name).scene.obstacles] for name in args.paths}
    emit(
        "| path | method | E_e [m] | D_j [rad^2] | inserted | at via points [m] | obstacle #0 [m] | obstacle #1 [m] "
        "| obstacles hit | closest pair | time [s] |"
    )
    emit("|" + "---|" * 11)
    missed: list[str] = []
    for r in free_rows:
        per = r["along"]["per_obstacle"]
        hit = [o for o in names[r["path"]] if per[o] < 0]
        missed += [f"{r['path']} / {r['method']} misses {o} ({per[o]:+.4f} m)" for o in names[r["path"]] if per[o] >= 0]
        emit(
            f"| {r['path']} | {r['method']} | {r['E_e']:.2e} | {r['D_j']:.4f} | {r['inserted']} | {r['via']:.4f} | "
            + " | ".join(f"{per[o]:.4f}" for o in names[r["path"]][:2])
            + f" | {len(hit)} of {len(per)} | {r['along']['pair']} | {fmt_time(r['time'])} |"
        )
    emit()
    emit(
        "Every obstacle-free plan hits "
        + ("every obstacle." if not missed else "at least one obstacle; " + "; ".join(missed) + ".")
        if all(r["along"]["min"] < 0 for r in free_rows)
        else "Not every obstacle-free plan hits an obstacle: "
        + "; ".join(
            f"{r['path']} / {r['method']} ({r['along']['min']:+.4f} m)" for r in free_rows if r["along"]["min"] >= 0
        )
        + "."
    )
    emit()
    emit("## 2. Among the obstacles: ours and the peers")
    emit()
    emit(
        "E_e and D_j (eq. 10, from q_init) at the path's 20 via points (our plans' inserted via points left out, so every row "
        "compares the same quantity; `D_j plan` is the plan's own over all its via points). Clearance [m] at those via points and "
        f"along the motion at {RATE:g} Hz: ours `plan.sample`, the peers the monotone cubic through their via points "
        "(`pr.Motion.through`). `D_j free`: the same solver without the obstacles (ours: the obstacle-free plan of the same "
        "method; peers: the same solver and start without the clearance constraints). Time ratios: solver time / ours "
        "`gps+smooth` (the default, which also minimises joint motion with exact tracking) and / ours `pinv`."
    )
    emit()
    emit(
        "| path | solver | start | result | E_e [m] | clearance at via points [m] | clearance along motion [m] | closest pair "
        "| D_j [rad^2] | D_j free [rad^2] | D_j / free | D_j plan [rad^2] | inserted | evaluations | time [s] "
        "| time / ours gps+smooth | time / ours pinv |"
    )
    emit("|" + "---|" * 17)
    for r in rows:
        emit(
            f"| {r['path']} | {r['solver']} | {r['start']} | {r['result']} | {r['E_e']:.2e} | {r['via']:.4f} | "
            f"{r['along']['min']:.4f} | {r['along']['pair']} | {r['D_j']:.4f} | {r['D_j_free']:.4f} | "
            f"{r['D_j'] / r['D_j_free']:.2f} | {r['D_j_plan']:.4f} | {r['inserted']} | {r['evals']} | {fmt_time(r['time'])} | "
            f"{r['ratio']:.2f} | {r['ratio_pinv']:.2f} |"
        )
    emit()
    emit("## Notes")
    emit()
    for r in rows:
        if r["solver"].startswith("ours"):
            emit(
                f"- {r['path']} / {r['solver']}: the plan's own `min_clearance`: {r['own']}; "
                f"least clearance over all its via points (inserted ones too) {r['via_all']:.4f} m"
                + (f"; {r['detail']}" if r["detail"] else "")
            )
    for r in rows:
        if r.get("extra"):
            emit(
                f"- {r['path']} / {r['solver']} from {r['start']}: its time includes the plan "
                f"that gives its start ({r['extra']:.3f} s)"
            )
    emit()
    emit(f"- load average (1/5/15 min) at end: {load()}; speed probe: {speed_probe()}")
    emit(
        "- wall times of every repeat [s]: "
        + "; ".join(
            f"{r['path']}/{r['solver']}{'' if r['start'] == '-' else ' (' + r['start'] + ')'}: "
            + ", ".join(f"{t:.3f}" for t in r["times"])
            for r in rows
        )
    )
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="tiny budgets (smoke test); the numbers mean nothing")
    parser.add_argument("--repeat", type=int, default=1, metavar="N", help="median of N runs per solver (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every solver (default 0)")
    parser.add_argument("--paths", nargs="+", choices=("line", "circle"), default=["line", "circle"])
    parser.add_argument("--out", type=Path, help="also write the report (Markdown) to this file")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    write_report(run(args), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
