#!/usr/bin/env python
"""Benchmark: our GA + GPS planner against pymoo and scipy fed the same fitness (issue 4).

On the paper's line and circle (20 via points, the paper's weights, q_init = Q_INIT)
this runs, with fixed seeds:

* ours        ``pr.plan(robot, path, "gps")``: the sequential formulation (the
              default) and the trajectory formulation;
* pymoo       GA (pop 100, 200 generations, a vectorized ``Problem`` with
              ``elementwise=False`` evaluating ``Fitness.trajectory`` over the 60
              variables, joint-limit bounds), then pymoo's ``PatternSearch``
              (Hooke-Jeeves) on E_e over the same 60 variables;
* scipy       ``differential_evolution`` (an initial population of 100 points,
              maxiter 200, ``vectorized=True``, ``polish=False``), then
              ``minimize(method="Powell")`` on E_e over the 60 variables;
* and, to be fair to the sequential formulation, the same two peers run the way
  our default does: one GA / DE per via point on ``Fitness.point`` (3 variables,
  chained through the previous via point's solution), then one PatternSearch /
  Powell per via point on that point's position error.

On the same terms as ours (issue 23): every peer's sequential GA / DE is warm-started
like ours (the previous via point's solution in its initial population); pymoo's GA stops
on the same stall rule as ours (best score changing by less than 1e-6 over 50
generations, at most 200; DE keeps its own convergence test, tol = 0.01); every local
search stops as soon as its accuracy goal is reached (E_e <= 1e-12 m: 5e-14 m per via
point) or it stalls, and is restarted up to ``restarts`` (3, as ours) times where the goal
is missed (per via point: from a neighbour's solution, then from a seeded random
configuration, as our pattern search's restarts). Imports and first calls are warmed
for every solver; every solver is run on the same seeds (``--seeds``), and the report
gives the median time and evaluations over them and the success rate (E_e <= 1e-12 m).

Benchmarks are not tests: nothing here asserts on time. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_planner.py [--seeds 5] [--out benchmarks/results/bench_planner.md]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_planner.py --quick      # tiny budgets (smoke test)

See benchmarks/README.md for what is measured and how.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _report import collector, fmt_time, load, provenance, speed_probe, write_report  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

import planar_redundant as pr  # noqa: E402
from planar_redundant.planning.fitness import Fitness  # noqa: E402
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS, DEFAULT_PS_OPTIONS, with_options  # noqa: E402
from planar_redundant.planning.stages import ga_bounds  # noqa: E402
from planar_redundant.studies import paper  # noqa: E402

#: E_e [m] summed over the 20 via points that issue 4 asks of ``gps``.
E_E_GOAL = 1e-12
#: Issue 4's targets for our full GA + GPS plan of one path.
TIME_GOAL_S = 0.2
RATIO_GOAL = 20.0


@dataclasses.dataclass(frozen=True)
class Budget:
    """Search budgets shared by every solver."""

    pop: int = 100  #: GA / DE population
    gens: int = 200  #: GA generations / DE iterations
    #: Evaluation cap of the peers' local refinement of the 60-variable E_e
    #: (ours needs about 20k-45k evaluations there, see the stage table).
    refine_evals_trajectory: int = 100_000
    #: The same cap per via point for the peers' sequential variant (3 variables).
    refine_evals_point: int = 5_000
    #: Peers' PatternSearch stops after this many generations without improvement.
    stall_period: int = 50
    #: The GA stall rule, ours and pymoo's: stop when the best score changes by less than this over ...
    function_tolerance: float = 1e-6
    #: ... this many generations (MATLAB's defaults, ours).
    stall_generations: int = 50
    #: Restarts of the local search where the accuracy goal is missed (ours: ``restarts=3``).
    restarts: int = 3


FULL = Budget()
QUICK = Budget(pop=10, gens=3, refine_evals_trajectory=300, refine_evals_point=60, stall_period=5, restarts=0)
#: The accuracy goal of every local search: E_e <= 1e-12 m over 20 via points, 5e-14 m per via point.
POINT_GOAL = 5e-14


@dataclasses.dataclass
class Case:
    """One path with everything the solvers share."""

    name: str
    robot: pr.PlanarRobot
    path: pr.Path
    weights: pr.Weights
    fitness: Fitness
    lower: np.ndarray  # (nj,) search box of one via point
    upper: np.ndarray

    @property
    def n(self) -> int:
        return self.path.n

    @property
    def nj(self) -> int:
        return self.robot.n_joints

    def e_e_flat(self, X: np.ndarray) -> np.ndarray:
        """E_e for flat trajectories X (m, n * nj) -> (m,)."""
        return self.fitness.terms(X.reshape(X.shape[0], self.n, self.nj))["E_e"]

    def point_error(self, i: int) -> Callable[[np.ndarray], np.ndarray]:
        """Via point i's position error for X (m, nj) -> (m,)."""
        target = self.fitness.targets[i]

        def err(X: np.ndarray) -> np.ndarray:
            return np.sqrt(np.sum((self.robot.fk_unchecked(X) - target) ** 2, axis=-1))

        return err


def make_case(name: str, n: int = 20) -> Case:
    robot = pr.PlanarRobot.default()
    path = paper.line_path(n) if name == "line" else paper.circle_path(n)
    weights = paper.weights_for(path)
    fitness = Fitness(robot, path.points, np.asarray(paper.Q_INIT, dtype=float), weights)
    lower, upper = ga_bounds(robot, fitness.q_init, path.points)
    return Case(name, robot, path, weights, fitness, lower, upper)


# -- solvers: each returns {"q": (n, nj), "stages": [(name, nfev, seconds)]} ---------------------------
def ours(case: Case, budget: Budget, seed: int, formulation: str) -> dict[str, Any]:
    ga_options = ps_options = None
    if budget != FULL:
        ga_options = with_options(
            DEFAULT_GA_OPTIONS, population_size=budget.pop, max_generations=budget.gens, elite_count=1
        )
        ps_options = dataclasses.replace(
            DEFAULT_PS_OPTIONS, max_iterations=50, max_function_evaluations=budget.refine_evals_point
        )
    p = pr.plan(
        case.robot,
        case.path,
        "gps",
        formulation=formulation,
        weights=case.weights,
        q_init=case.fitness.q_init,
        seed=seed,
        ga_options=ga_options,
        ps_options=ps_options,
        restarts=budget.restarts,
        deviation=None,  # the paper's 20 via points, as the peers get them
    )
    return {"q": p.q, "stages": [(s.method, s.nfev, s.wall_time, s.nit, s.exit_reason) for s in p.stages], "plan": p}


def _pymoo_problem(f: Callable[[np.ndarray], np.ndarray], xl: np.ndarray, xu: np.ndarray) -> Any:
    from pymoo.core.problem import Problem

    class Vectorized(Problem):
        """One call of ``f`` per population (``elementwise=False``)."""

        def __init__(self) -> None:
            super().__init__(n_var=len(xl), n_obj=1, xl=xl, xu=xu, elementwise=False)
            self.nfev = 0

        def _evaluate(self, x: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            self.nfev += x.shape[0]
            out["F"] = f(x)

    return Vectorized()


def _initial(xl: np.ndarray, xu: np.ndarray, budget: Budget, seed: int, warm: np.ndarray | None) -> np.ndarray:
    """The initial population of every GA / DE: ``pop`` seeded uniform points, the warm start (if any) first."""
    init = np.random.default_rng(seed).uniform(xl, xu, (budget.pop, len(xl)))
    if warm is not None:
        init[0] = np.clip(warm, xl, xu)
    return init


def _pymoo_ga(
    f: Callable, xl: np.ndarray, xu: np.ndarray, budget: Budget, seed: int, warm: np.ndarray | None = None
) -> tuple[np.ndarray, int]:
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.optimize import minimize
    from pymoo.termination.default import DefaultSingleObjectiveTermination

    problem = _pymoo_problem(f, xl, xu)
    # Ours' stall rule: the best score changing by less than function_tolerance over stall_generations.
    termination = DefaultSingleObjectiveTermination(
        xtol=0.0, cvtol=0.0, ftol=budget.function_tolerance, period=budget.stall_generations, n_max_gen=budget.gens,
        n_max_evals=10**12,
    )
    algorithm = GA(pop_size=budget.pop, sampling=_initial(xl, xu, budget, seed, warm))
    res = minimize(problem, algorithm, termination, seed=seed)
    return np.asarray(res.X, dtype=float), problem.nfev


def _seeded_pattern_search() -> type:
    """pymoo's PatternSearch, seeded.

    pymoo 0.6.2's ``PatternSearch._next`` calls ``exploration_move`` without the
    algorithm's ``random_state``, so the order in which it explores the variables
    comes from a fresh unseeded generator and ``minimize(..., seed=...)`` does not
    make it repeatable. This subclass is the same ``_next`` passing ``random_state``.
    """
    from pymoo.algorithms.soo.nonconvex.pattern import PatternSearch, calc_sign, exploration_move, pattern_move
    from pymoo.core.population import Population
    from pymoo.core.replacement import is_better

    class SeededPatternSearch(PatternSearch):
        def _next(self) -> Any:
            has_improved = is_better(self._explr, self._center)
            if not has_improved:
                self.n_not_improved += 1
                self._rho = self.init_rho**self.n_not_improved
                self._explr = yield from exploration_move(
                    self.problem, self._center, self._sign, self._delta, self._rho, random_state=self.random_state
                )
            else:
                self._direction = self._explr.X - self._center.X
                self._center = self._explr
                self._trial = yield pattern_move(self.problem, self._center, self._direction, self.step_size)
                self._sign = calc_sign(self._direction)
                self._explr = yield from exploration_move(
                    self.problem, self._trial, self._sign, self._delta, self._rho, random_state=self.random_state
                )
            self.pop = Population.create(self._center, self._explr)

    return SeededPatternSearch


def _pymoo_ps(
    f: Callable, x0: np.ndarray, xl: np.ndarray, xu: np.ndarray, cap: int, budget: Budget, seed: int, goal: float
) -> tuple[np.ndarray, int]:
    from pymoo.optimize import minimize
    from pymoo.termination.collection import TerminationCollection
    from pymoo.termination.default import DefaultSingleObjectiveTermination
    from pymoo.termination.fmin import MinimumFunctionValueTermination

    problem = _pymoo_problem(f, xl, xu)
    # Stop at the accuracy goal, or when no improvement at all for `stall_period` iterations, or at the cap.
    termination = TerminationCollection(
        MinimumFunctionValueTermination(goal),
        DefaultSingleObjectiveTermination(xtol=0.0, cvtol=0.0, ftol=0.0, period=budget.stall_period, n_max_gen=10**9,
                                          n_max_evals=cap),
    )
    res = minimize(problem, _seeded_pattern_search()(x0=x0), termination, seed=seed)
    return np.asarray(res.X, dtype=float), problem.nfev


def _scipy_de(
    f: Callable, xl: np.ndarray, xu: np.ndarray, budget: Budget, seed: int, warm: np.ndarray | None = None
) -> tuple[np.ndarray, int]:
    from scipy.optimize import differential_evolution

    count = [0]

    def vec(x: np.ndarray) -> np.ndarray:  # scipy passes (N, S): S candidates as columns
        X = np.atleast_2d(np.asarray(x).T)
        count[0] += X.shape[0]
        return f(X)

    # An explicit initial population of exactly `pop` points (popsize * N would be 120 for N = 60), warm start first.
    init = _initial(xl, xu, budget, seed, warm)
    res = differential_evolution(
        vec,
        list(zip(xl, xu, strict=True)),
        maxiter=budget.gens,
        init=init,
        vectorized=True,
        updating="deferred",
        polish=False,
        seed=seed,
    )
    return np.asarray(res.x, dtype=float), count[0]


def _scipy_powell(
    f: Callable, x0: np.ndarray, xl: np.ndarray, xu: np.ndarray, cap: int, goal: float
) -> tuple[np.ndarray, int]:
    from scipy.optimize import Bounds, minimize

    def scalar(x: np.ndarray) -> float:
        return float(f(x[None, :])[0])

    def at_goal(intermediate_result: Any) -> None:
        if intermediate_result.fun <= goal:
            raise StopIteration  # scipy >= 1.11: stop, returning the current point

    res = minimize(
        scalar,
        np.clip(x0, xl, xu),
        method="Powell",
        bounds=Bounds(xl, xu),
        options={"xtol": 1e-12, "ftol": 1e-15, "maxfev": cap},
        callback=at_goal,
    )
    return np.asarray(res.x, dtype=float), int(res.nfev)


def _local(library: str, f: Callable, x0: np.ndarray, xl: np.ndarray, xu: np.ndarray, cap: int, budget: Budget,
           seed: int, goal: float) -> tuple[np.ndarray, int]:
    if library == "pymoo":
        return _pymoo_ps(f, x0, xl, xu, cap, budget, seed, goal)
    return _scipy_powell(f, x0, xl, xu, cap, goal)


def peer_trajectory(case: Case, budget: Budget, seed: int, library: str) -> dict[str, Any]:
    xl, xu = np.tile(case.lower, case.n), np.tile(case.upper, case.n)
    t0 = time.perf_counter()
    if library == "pymoo":
        x, nfev_ga = _pymoo_ga(case.fitness.trajectory, xl, xu, budget, seed)
    else:
        x, nfev_ga = _scipy_de(case.fitness.trajectory, xl, xu, budget, seed)
    t1 = time.perf_counter()
    goal = POINT_GOAL * case.n
    x, nfev_ref = _local(library, case.e_e_flat, x, xl, xu, budget.refine_evals_trajectory, budget, seed, goal)
    # Restarts while the goal is missed: the local search again from its best point (a fresh mesh / fresh directions).
    for k in range(budget.restarts):
        if float(case.e_e_flat(x[None])[0]) <= goal:
            break
        x, more = _local(library, case.e_e_flat, x, xl, xu, budget.refine_evals_trajectory, budget, seed + 1000 * (k + 1), goal)
        nfev_ref += more
    t2 = time.perf_counter()
    names = ("GA", "PatternSearch") if library == "pymoo" else ("DE", "Powell")
    return {
        "q": x.reshape(case.n, case.nj),
        "stages": [(names[0], nfev_ga, t1 - t0, None, ""), (names[1], nfev_ref, t2 - t1, None, "")],
    }


def peer_sequential(case: Case, budget: Budget, seed: int, library: str) -> dict[str, Any]:
    """Our default's formulation with the peer's solvers: one GA per via point (warm-started with the previous
    via point's solution, as ours), then one local search per point, restarted where it misses the goal (as ours)."""
    q = np.empty((case.n, case.nj))
    q_prev, p_prev, a_prev = case.fitness.q_init, None, None
    nfev_ga = nfev_ref = 0
    t0 = time.perf_counter()
    for i in range(case.n):
        share = case.fitness.point(i, q_prev, p_prev, a_prev)
        if library == "pymoo":
            x, k = _pymoo_ga(share, case.lower, case.upper, budget, seed + i, warm=q_prev)
        else:
            x, k = _scipy_de(share, case.lower, case.upper, budget, seed + i, warm=q_prev)
        q[i], nfev_ga = x, nfev_ga + k
        p_prev = case.robot.fk_unchecked(x)
        a_prev = float(np.abs(x - q_prev).sum())
        q_prev = x
    t1 = time.perf_counter()
    rng = np.random.default_rng(seed)
    for i in range(case.n):
        err = case.point_error(i)
        x, k = _local(library, err, q[i], case.lower, case.upper, budget.refine_evals_point, budget, seed + i, POINT_GOAL)
        nfev_ref += k
        # Restarts (ours: gps.py): from the neighbours' solutions, then from seeded random configurations.
        starts = [q[j] for j in (i - 1, i + 1) if 0 <= j < case.n]
        for r in range(budget.restarts):
            if float(err(x[None])[0]) <= POINT_GOAL:
                break
            start = starts[r] if r < len(starts) else rng.uniform(case.lower, case.upper)
            y, k = _local(library, err, start, case.lower, case.upper, budget.refine_evals_point, budget,
                          seed + i + 1000 * (r + 1), POINT_GOAL)
            nfev_ref += k
            if float(err(y[None])[0]) < float(err(x[None])[0]):
                x = y
        q[i] = x
    t2 = time.perf_counter()
    names = ("GA x n", "PatternSearch x n") if library == "pymoo" else ("DE x n", "Powell x n")
    return {"q": q, "stages": [(names[0], nfev_ga, t1 - t0, None, ""), (names[1], nfev_ref, t2 - t1, None, "")]}


#: (label, formulation, runner)
SOLVERS: tuple[tuple[str, str, Callable[..., dict[str, Any]]], ...] = (
    ("ours gps", "sequential", lambda c, b, s: ours(c, b, s, "sequential")),
    ("ours gps", "trajectory", lambda c, b, s: ours(c, b, s, "trajectory")),
    ("pymoo GA+PatternSearch", "trajectory", lambda c, b, s: peer_trajectory(c, b, s, "pymoo")),
    ("scipy DE+Powell", "trajectory", lambda c, b, s: peer_trajectory(c, b, s, "scipy")),
    ("pymoo GA+PatternSearch", "sequential", lambda c, b, s: peer_sequential(c, b, s, "pymoo")),
    ("scipy DE+Powell", "sequential", lambda c, b, s: peer_sequential(c, b, s, "scipy")),
)


# -- provenance ------------------------------------------------------------------------------------
# -- run and report --------------------------------------------------------------------------------
def run(args: argparse.Namespace) -> str:
    budget = QUICK if args.quick else FULL
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    out, emit = collector()

    emit("# Planner benchmark: ours (GA + GPS) vs pymoo GA + PatternSearch vs scipy DE + Powell")
    emit()
    import pymoo
    import scipy

    for line in provenance({"scipy": scipy.__version__, "pymoo": pymoo.__version__}):
        emit(line)
    emit(
        f"- budget: {'QUICK (smoke test) ' if args.quick else ''}{budget}; seeds {args.seed}..{args.seed + args.seeds - 1}; "
        f"median of {args.repeat} run(s) per seed"
    )
    emit(
        f"- load average (1/5/15 min) at start: {load()}; speed probe (5000 small numpy calls, best of 3): {speed_probe()}"
    )
    emit()

    # Warm-up (not timed): imports, caches and first-call costs of every solver.
    warm = make_case("line", n=4)
    for _, _, runner in SOLVERS:
        runner(warm, QUICK, 0)

    rows: list[dict[str, Any]] = []
    seeds = list(range(args.seed, args.seed + args.seeds))
    for name in args.paths:
        case = make_case(name)
        for label, formulation, runner in SOLVERS:
            if formulation == "sequential" and not label.startswith("ours") and args.no_sequential_peers:
                continue
            per_seed = []
            for seed in seeds:
                runs = []
                for _ in range(args.repeat):
                    t = time.perf_counter()
                    res = runner(case, budget, seed)
                    res["time"] = time.perf_counter() - t
                    runs.append(res)
                med = sorted(runs, key=lambda r: r["time"])[(len(runs) - 1) // 2]
                terms = case.fitness.terms(med["q"])
                errors = np.linalg.norm(case.robot.fk_unchecked(med["q"]) - case.path.points, axis=1)
                per_seed.append({**med, "seed": seed, "E_e": float(terms["E_e"]), "max_err": float(errors.max()),
                                 "D_j": float(terms["D_j"]), "F": float(terms["F"]),
                                 "nfev": sum(st[1] for st in med["stages"])})
            first = per_seed[0]
            ok = [r for r in per_seed if r["E_e"] <= E_E_GOAL]
            rows.append(
                {
                    "path": name,
                    "solver": label,
                    "formulation": formulation,
                    "E_e": statistics.median(r["E_e"] for r in per_seed),
                    "E_e_worst": max(r["E_e"] for r in per_seed),
                    "max_err": max(r["max_err"] for r in per_seed),
                    "D_j": statistics.median(r["D_j"] for r in per_seed),
                    "F": statistics.median(r["F"] for r in per_seed),
                    "time": statistics.median(r["time"] for r in per_seed),
                    "time_ok": statistics.median(r["time"] for r in ok) if ok else float("nan"),
                    "times": [r["time"] for r in per_seed],
                    "stages": first["stages"],
                    "nfev": int(statistics.median(r["nfev"] for r in per_seed)),
                    "success": len(ok),
                    "load": load(),
                }
            )
            print(
                f"  [{name} / {label} / {formulation}: {fmt_time(rows[-1]['time'])} s, E_e {rows[-1]['E_e']:.2e}, "
                f"{len(ok)}/{len(seeds)} on goal, load {load()}]",
                file=sys.stderr,
                flush=True,
            )

    def ref(path: str, formulation: str) -> dict[str, Any]:
        return next(
            r for r in rows if r["path"] == path and r["solver"] == "ours gps" and r["formulation"] == formulation
        )

    emit("## Results")
    emit()
    emit(
        f"Over seeds {seeds[0]}..{seeds[-1]} ({len(seeds)}), one run each{'' if args.repeat == 1 else f' (median of {args.repeat})'}: "
        "the median E_e, D_j, evaluations and time, the worst E_e, and how many seeds reach E_e <= 1e-12 m "
        "(every local search stops there, so the time of a successful seed is its time to that accuracy). "
        "Ratios are peer median time / ours: against our default (`gps`, sequential) and against ours with the "
        "same formulation."
    )
    emit()
    emit(
        "| path | solver | formulation | E_e [m] (median) | E_e [m] (worst) | success | D_j [rad^2] | evaluations | time [s] "
        "| time on success [s] | ratio vs ours (seq.) | ratio vs ours (same form.) | load after |"
    )
    emit("|" + "---|" * 13)
    for r in rows:
        ours_seq, ours_same = ref(r["path"], "sequential"), ref(r["path"], r["formulation"])
        emit(
            f"| {r['path']} | {r['solver']} | {r['formulation']} | {r['E_e']:.2e} | {r['E_e_worst']:.2e} "
            f"| {r['success']}/{len(seeds)} | {r['D_j']:.4f} | {r['nfev']} | {fmt_time(r['time'])} "
            f"| {'-' if r['success'] == 0 else fmt_time(r['time_ok'])} | {r['time'] / ours_seq['time']:.1f} "
            f"| {r['time'] / ours_same['time']:.1f} | {r['load'].split('/')[0]} |"
        )
    emit()
    emit(f"## Stages (seed {seeds[0]})")
    emit()
    emit("| path | solver | formulation | stage | evaluations | iterations | time [s] | exit |")
    emit("|" + "---|" * 8)
    for r in rows:
        for stage, nfev, secs, nit, why in r["stages"]:
            emit(
                f"| {r['path']} | {r['solver']} | {r['formulation']} | {stage} | {nfev} | {'-' if nit is None else nit} | {secs:.3f} | {why or '-'} |"
            )
    emit()
    emit("## Against the targets of issue 4")
    emit()
    for name in args.paths:
        o = ref(name, "sequential")
        emit(
            f"- {name}: ours (sequential) {o['time']:.3f} s (target <= {TIME_GOAL_S} s: {'met' if o['time'] <= TIME_GOAL_S else 'NOT met'}), "
            f"E_e {o['E_e']:.2e} m ({'<=' if o['E_e'] <= E_E_GOAL else '>'} 1e-12)."
        )
        for r in rows:
            if r["path"] == name and r["solver"].startswith("pymoo"):
                ratio = r["time"] / o["time"]
                emit(
                    f"  - vs pymoo GA+PatternSearch ({r['formulation']}): {ratio:.1f}x faster (target >= {RATIO_GOAL:.0f}x: "
                    f"{'met' if ratio >= RATIO_GOAL else 'NOT met'}); pymoo reached E_e {r['E_e']:.2e} m, "
                    f"{'so ours is equal or lower' if o['E_e'] <= r['E_e'] else 'LOWER than ours'}."
                )
    emit()
    emit(f"- load average (1/5/15 min) at end: {load()}; speed probe: {speed_probe()}")
    emit(
        "- wall times of every seed [s]: "
        + "; ".join(
            f"{r['path']}/{r['solver']}/{r['formulation']}: " + ", ".join(f"{t:.3f}" for t in r["times"]) for r in rows
        )
    )
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="tiny budgets (smoke test); the numbers mean nothing")
    parser.add_argument("--repeat", type=int, default=1, metavar="N", help="median of N runs per seed (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="first seed of every solver (default 0)")
    parser.add_argument("--seeds", type=int, default=5, metavar="N", help="seeds seed .. seed + N - 1 (default 5)")
    parser.add_argument("--paths", nargs="+", choices=("line", "circle"), default=["line", "circle"])
    parser.add_argument(
        "--no-sequential-peers", action="store_true", help="skip the peers' one-GA-per-via-point variant"
    )
    parser.add_argument("--out", type=Path, help="also write the report (Markdown) to this file")
    args = parser.parse_args(argv)
    if args.repeat < 1 or args.seeds < 1:
        parser.error("--repeat and --seeds must be >= 1")
    write_report(run(args), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
