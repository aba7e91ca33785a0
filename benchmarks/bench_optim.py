#!/usr/bin/env python
"""Benchmark: our GA, GA + GPS hybrid and GPS against pymoo and scipy (issue 3).

Every method gets the same objectives, the same box and the same budget of
objective evaluations, and is timed in the same run on the same machine:

* objectives (n = 10): sphere, Rosenbrock, Rastrigin, and a sum of norms
  (5 planar points, sum_i ||x_i - c_i||, non-smooth like the planner's summed
  position error), all vectorized over a batch of points;
* ours: ``ga`` (population 100, 2 elites, the whole budget as generations),
  ``ga`` + ``hybrid`` pattern search (3/4 of the budget to the GA, the rest to
  GPS), and ``pattern_search`` alone from a fixed random start;
* pymoo 0.6: ``GA`` (population 100, its SBX + polynomial mutation) and
  ``PatternSearch`` (Hooke-Jeeves) from the same start;
* scipy: ``differential_evolution`` (population 10 n = 100, ``vectorized=True``,
  ``updating="deferred"``, ``tol=0``, L-BFGS-B polish) with its own evaluations
  counted, so that it may overshoot the budget by its polish.

Each (objective, method) is run with ``--repeat`` seeds; the table gives the
median best value, the median evaluations and the shortest wall time (the
least disturbed by other load on the machine), and the ratio of that time to
our GA's on the same objective. Times include the objective. A last line times the
planner's shape of work with a free objective (GA 100 x 200 on 60 variables,
then a batched GPS on 20 x 3-variable problems), i.e. our overhead alone.

Benchmarks are not tests: nothing here asserts. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_optim.py [--repeat 3] [--budget 20000]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_optim.py --quick   # tiny budget (smoke test)
"""

from __future__ import annotations

import argparse
import platform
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

from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search  # noqa: E402
from planar_redundant.optim.problems import rastrigin, rosenbrock, sphere  # noqa: E402

N = 10
TARGETS = np.random.default_rng(2024).uniform(-3.0, 3.0, (N // 2, 2))


def sum_of_norms(x: np.ndarray) -> np.ndarray:
    points = x.reshape(*x.shape[:-1], N // 2, 2)
    return np.linalg.norm(points - TARGETS, axis=-1).sum(axis=-1)


#: name -> (objective (k, n) -> (k,), half width of the box)
PROBLEMS: dict[str, tuple[Callable[[np.ndarray], np.ndarray], float]] = {
    "sphere": (sphere, 5.12),
    "rosenbrock": (rosenbrock, 2.048),
    "rastrigin": (rastrigin, 5.12),
    "sum_of_norms": (sum_of_norms, 5.0),
}

POPULATION = 100


class Counted:
    """Wrap a batched objective and count the points it evaluates."""

    def __init__(self, fun: Callable[[np.ndarray], np.ndarray]) -> None:
        self.fun = fun
        self.count = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        self.count += x.shape[0] if x.ndim > 1 else 1
        return self.fun(x)


def _generations(budget: int) -> int:
    # P + G (P - E) evaluations for P = 100, E = 2.
    return max(1, (budget - POPULATION) // (POPULATION - 2))


def run_ours_ga(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    generations = _generations(budget)
    options = GAOptions(
        population_size=POPULATION, elite_count=2, max_generations=generations, max_stall_generations=generations
    )
    res = ga(fun, lower, upper, options, seed=seed)
    return res.fun, res.nfev


def run_ours_hybrid(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    generations = _generations(3 * budget // 4)
    options = GAOptions(
        population_size=POPULATION, elite_count=2, max_generations=generations, max_stall_generations=generations
    )
    spent = POPULATION + generations * (POPULATION - 2)
    refine = PatternSearchOptions(
        complete_poll=True,
        mesh_tolerance=1e-12,
        step_tolerance=1e-12,
        function_tolerance=1e-15,
        max_iterations=budget,
        max_function_evaluations=max(1, budget - spent),
    )
    res = ga(fun, lower, upper, options, seed=seed, hybrid=refine)
    return res.fun, res.nfev


def run_ours_gps(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    options = PatternSearchOptions(
        mesh_tolerance=1e-12,
        step_tolerance=1e-12,
        function_tolerance=1e-15,
        max_iterations=budget,
        max_function_evaluations=budget,
    )
    res = pattern_search(fun, x0, lower, upper, options, seed=seed)
    return res.fun, res.nfev


def _pymoo_problem(fun: Callable, lower: np.ndarray, upper: np.ndarray) -> Any:
    from pymoo.core.problem import Problem

    class Batched(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=lower.shape[0], n_obj=1, xl=lower, xu=upper, elementwise=False)

        def _evaluate(self, x: np.ndarray, out: dict, *args: Any, **kwargs: Any) -> None:
            out["F"] = fun(x)

    return Batched()


def run_pymoo_ga(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.optimize import minimize

    counted = Counted(fun)
    res = minimize(
        _pymoo_problem(counted, lower, upper), GA(pop_size=POPULATION), ("n_evals", budget), seed=seed, verbose=False
    )
    return float(np.min(res.F)), counted.count


def run_pymoo_pattern(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    from pymoo.algorithms.soo.nonconvex.pattern import PatternSearch
    from pymoo.optimize import minimize

    counted = Counted(fun)
    algorithm = PatternSearch(x0=x0.copy())
    res = minimize(_pymoo_problem(counted, lower, upper), algorithm, ("n_evals", budget), seed=seed, verbose=False)
    return float(np.min(res.F)), counted.count


def run_scipy_de(
    fun: Callable, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray, budget: int, seed: int
) -> tuple[float, int]:
    from scipy.optimize import differential_evolution

    popsize = POPULATION // lower.shape[0]  # scipy's population is popsize * n
    maxiter = max(1, budget // (popsize * lower.shape[0]) - 1)
    counted = Counted(fun)
    # vectorized=True hands the objective (n, S) arrays, the polish single (n,) points.
    res = differential_evolution(
        lambda x: counted(np.atleast_2d(np.asarray(x).T)),
        list(zip(lower, upper, strict=True)),
        popsize=popsize,
        maxiter=maxiter,
        tol=0.0,
        atol=0.0,
        polish=True,
        updating="deferred",
        vectorized=True,
        rng=seed,
    )
    return float(res.fun), counted.count


METHODS: dict[str, Callable[..., tuple[float, int]]] = {
    "ours GA": run_ours_ga,
    "ours GA+GPS": run_ours_hybrid,
    "ours GPS": run_ours_gps,
    "pymoo GA": run_pymoo_ga,
    "pymoo PatternSearch": run_pymoo_pattern,
    "scipy DE (+L-BFGS-B)": run_scipy_de,
}


def planner_shape_overhead(repeat: int) -> tuple[float, float]:
    """Shortest seconds of GA 100 x 200 on 60 variables and of a batched GPS on 20 x 3 variables, free objectives."""
    lower, upper = -np.pi * np.ones(60), np.pi * np.ones(60)
    options = GAOptions(population_size=100, elite_count=2, max_generations=200, max_stall_generations=200)
    targets = np.random.default_rng(0).uniform(-1.0, 1.0, (20, 3))
    ps_options = PatternSearchOptions(complete_poll=True)
    ga_times, ps_times = [], []
    for seed in range(repeat):
        start = time.perf_counter()
        ga(lambda x: np.zeros(x.shape[0]), lower, upper, options, seed=seed)
        ga_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        # sum of |.| per problem: cheap, and it makes the search run its full course.
        pattern_search(
            lambda x: np.abs(x - targets[:, None, :]).sum(axis=-1),
            np.zeros((20, 3)),
            -np.pi * np.ones(3),
            np.pi * np.ones(3),
            ps_options,
        )
        ps_times.append(time.perf_counter() - start)
    return min(ga_times), min(ps_times)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="seeds per (objective, method); medians are reported")
    parser.add_argument("--budget", type=int, default=20_000, help="objective evaluations per run")
    parser.add_argument("--quick", action="store_true", help="budget 2000 and one seed (smoke test)")
    args = parser.parse_args(argv)
    budget, repeat = (2_000, 1) if args.quick else (args.budget, args.repeat)
    warnings.filterwarnings("ignore")

    import pymoo
    import scipy

    print(
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, pymoo {pymoo.__version__}"
    )
    print(f"n = {N}, budget = {budget} evaluations, {repeat} seed(s): median best f and nfev, shortest time\n")
    header = f"| {'objective':<12} | {'method':<22} | {'best f':>10} | {'nfev':>7} | {'time [s]':>8} | {'time / ours GA':>14} |"
    print(header)
    print("|" + "|".join("-" * (len(cell) + 0) for cell in header.split("|")[1:-1]) + "|")
    for name, (fun, half_width) in PROBLEMS.items():
        lower, upper = -half_width * np.ones(N), half_width * np.ones(N)
        x0 = np.random.default_rng(7).uniform(lower, upper)
        reference = None
        for method, run in METHODS.items():
            values, evaluations, times = [], [], []
            for seed in range(repeat):
                start = time.perf_counter()
                value, nfev = run(fun, lower, upper, x0, budget, seed)
                times.append(time.perf_counter() - start)
                values.append(value)
                evaluations.append(nfev)
            elapsed = min(times)
            reference = elapsed if reference is None else reference
            print(
                f"| {name:<12} | {method:<22} | {statistics.median(values):>10.3g} | {int(statistics.median(evaluations)):>7} "
                f"| {elapsed:>8.3f} | {elapsed / reference:>14.2f} |"
            )
    ga_time, ps_time = planner_shape_overhead(max(repeat, 5))
    print(
        f"\nplanner shape, free objectives: GA 100 x 200 on 60 variables {ga_time * 1e3:.1f} ms, "
        f"batched GPS 20 x 3 variables {ps_time * 1e3:.1f} ms, total {(ga_time + ps_time) * 1e3:.1f} ms"
    )


if __name__ == "__main__":
    main()
