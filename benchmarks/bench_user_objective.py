#!/usr/bin/env python
"""Benchmark: optim.ga and optim.pattern_search on a user's Python objective, numpy engines vs compiled operators (issue 15).

``optim.ga`` runs its generation loop in Python either way (the objective is a Python
callable); what differs is the breeding: the numpy engine (``optim.ga_engine``, dozens
of small numpy calls per generation) or the compiled operators (``optim.ga_compiled``:
one ``ga_breed`` and one ``ga_record`` kernel call per generation, drawing in the kernel).
``PLANAR_REDUNDANT_COMPILED=0`` selects the numpy engine.

Each case runs a fixed number of generations (stall test switched off, so both engines
do the same work) on a cheap objective: Rastrigin (n = 3 and n = 30, population 100),
the paper's Table 1 GA on Rastrigin n = 3, and a free objective (zeros: the engines'
overhead alone). The table gives the shortest of ``--repeat`` runs, per run and per
generation, the objective's own share (the same calls timed alone) and the ratio numpy /
compiled. A last table gives the median best value over seeds with the default stopping
tests: the two engines draw different streams, so equal quality, not equal values, is expected.

``optim.pattern_search`` without search step and with consecutive or success polling runs
its poll on compiled kernels (``optim.ps_compiled``) around the objective, with the numpy
engine's run (the same points and values): its table times one run of each.

Benchmarks are not tests: nothing here asserts. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_user_objective.py [--repeat 15] [--out benchmarks/results/bench_user_objective.md]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_user_objective.py --quick   # tiny sizes (smoke test)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._report import collector, load, provenance, speed_probe, write_report  # noqa: E402
from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search  # noqa: E402
from planar_redundant.optim.ga_compiled import ENV, enabled  # noqa: E402
from planar_redundant.optim.problems import rastrigin  # noqa: E402
from planar_redundant.studies.paper import GA_OPTIONS as TABLE1  # noqa: E402


def free(x: np.ndarray) -> np.ndarray:
    """A free objective: the engines' own cost."""
    return np.zeros(x.shape[0])


def _engine(name: str) -> None:
    """Select the engine for the following runs (optim.ga reads the switch at every call)."""
    os.environ[ENV] = "0" if name == "numpy" else "1"


def _best_time(run: Callable[[], object], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t)
    return best


def _objective_time(fun: Callable[[np.ndarray], np.ndarray], n: int, options: GAOptions, repeat: int) -> float:
    """The objective's calls of one run timed alone: once on P rows, then G times on the P - E children."""
    resolved = options.resolve(n)
    size, elites, generations = resolved.sizes[0], resolved.elites[0], resolved.max_generations
    rng = np.random.default_rng(0)
    first, children = rng.uniform(-5.12, 5.12, (size, n)), rng.uniform(-5.12, 5.12, (size - elites, n))

    def calls() -> None:
        fun(first)
        for _ in range(generations):
            fun(children)

    return _best_time(calls, repeat)


def run(args: argparse.Namespace) -> str:
    quick = args.quick
    repeat = 2 if quick else args.repeat
    generations = 20 if quick else args.generations
    out, emit = collector()
    saved = os.environ.get(ENV)
    import numba

    emit(
        "# User objective benchmark: optim.ga and optim.pattern_search, numpy engines vs compiled operators (issue 15)"
    )
    emit()
    for line in provenance({"numba": numba.__version__}):
        emit(line)
    emit(f"- {'QUICK (smoke test) sizes; ' if quick else ''}shortest of {repeat} run(s) after a warm-up")
    emit(
        f"- load average (1/5/15 min) at start: {load()}; speed probe (5000 small numpy calls, best of 3): {speed_probe()}"
    )
    emit(f"- compiled operators available: {enabled()}")
    emit()

    fixed = {"max_generations": generations, "max_stall_generations": 10**6}
    cases: list[tuple[str, Callable[[np.ndarray], np.ndarray], int, GAOptions]] = [
        ("Rastrigin n=3, P=100", rastrigin, 3, GAOptions(population_size=100, **fixed)),
        ("Rastrigin n=30, P=100", rastrigin, 30, GAOptions(population_size=100, **fixed)),
        ("Rastrigin n=3, Table 1", rastrigin, 3, GAOptions(**{**_table1_fields(), **fixed})),
        ("free n=3, P=100", free, 3, GAOptions(population_size=100, **fixed)),
        ("free n=30, P=100", free, 30, GAOptions(population_size=100, **fixed)),
    ]
    if quick:
        cases = cases[:2]
    emit(f"## Fixed work: {generations} generations (stall test off)")
    emit()
    emit(
        "| case | objective alone [ms] | numpy engine [ms] | compiled operators [ms] | "
        "numpy / generation [us] | compiled / generation [us] | ratio numpy / compiled |"
    )
    emit("|---|---|---|---|---|---|---|")
    for name, fun, n, options in cases:
        lower, upper = -5.12 * np.ones(n), 5.12 * np.ones(n)
        times = {}
        for engine in ("numpy", "compiled"):
            _engine(engine)
            ga(fun, lower, upper, options, seed=0)  # warm-up (loads the kernels)
            times[engine] = _best_time(
                lambda fun=fun, lower=lower, upper=upper, options=options: ga(fun, lower, upper, options, seed=0),
                repeat,
            )
        alone = _objective_time(fun, n, options, repeat)
        emit(
            f"| {name} | {alone * 1e3:.2f} | {times['numpy'] * 1e3:.2f} | {times['compiled'] * 1e3:.2f} | "
            f"{times['numpy'] / generations * 1e6:.1f} | {times['compiled'] / generations * 1e6:.1f} | "
            f"{times['numpy'] / times['compiled']:.2f} |"
        )
    emit()

    emit("## Pattern search (no search step, consecutive polling): the same run on both, timed")
    emit()
    emit("| case | iterations | numpy engine [ms] | compiled poll [ms] | ratio numpy / compiled |")
    emit("|---|---|---|---|---|")
    start = np.random.default_rng(0)
    ps_cases: list[tuple[str, np.ndarray, PatternSearchOptions]] = [
        ("Rastrigin n=3, one problem", start.uniform(-1, 1, 3), PatternSearchOptions()),
        (
            "Rastrigin n=3, one problem, complete poll",
            start.uniform(-1, 1, 3),
            PatternSearchOptions(complete_poll=True),
        ),
        ("Rastrigin n=30, one problem", start.uniform(-1, 1, 30), PatternSearchOptions()),
        ("Rastrigin n=3, 20 problems batched", start.uniform(-1, 1, (20, 3)), PatternSearchOptions()),
        ("Rastrigin n=3, 1000 problems batched", start.uniform(-1, 1, (1000, 3)), PatternSearchOptions()),
    ]
    if quick:
        ps_cases = ps_cases[:2]
    for name, x0, ps_options in ps_cases:
        n = x0.shape[-1]
        lower, upper = -5.12 * np.ones(n), 5.12 * np.ones(n)
        times, iterations = {}, 0
        for engine in ("numpy", "compiled"):
            _engine(engine)
            res = pattern_search(rastrigin, x0, lower, upper, ps_options)  # warm-up
            iterations = int(np.max(res.nit))
            times[engine] = _best_time(
                lambda x0=x0, lower=lower, upper=upper, o=ps_options: pattern_search(rastrigin, x0, lower, upper, o),
                repeat,
            )
        emit(
            f"| {name} | {iterations} | {times['numpy'] * 1e3:.2f} | {times['compiled'] * 1e3:.2f} | "
            f"{times['numpy'] / times['compiled']:.2f} |"
        )
    emit()

    seeds = 2 if quick else args.seeds
    emit(f"## Default stopping tests: median over {seeds} seeds (population 100, 2 elites, 200 generations at most)")
    emit()
    emit("| case | engine | median best f | median generations | median time [ms] |")
    emit("|---|---|---|---|---|")
    options = GAOptions(population_size=100, elite_count=2, max_generations=40 if quick else 200)
    for n in (3, 30):
        lower, upper = -5.12 * np.ones(n), 5.12 * np.ones(n)
        for engine in ("numpy", "compiled"):
            _engine(engine)
            best, nit, wall = [], [], []
            for seed in range(seeds):
                t = time.perf_counter()
                res = ga(rastrigin, lower, upper, options, seed=seed)
                wall.append(time.perf_counter() - t)
                best.append(res.fun)
                nit.append(res.nit)
            emit(
                f"| Rastrigin n={n} | {engine} | {statistics.median(best):.3g} | {statistics.median(nit):.0f} | "
                f"{statistics.median(wall) * 1e3:.2f} |"
            )
    if saved is None:
        os.environ.pop(ENV, None)
    else:
        os.environ[ENV] = saved
    emit()
    return "\n".join(out) + "\n"


def _table1_fields() -> dict[str, object]:
    """The paper's Table 1 GA options as keyword arguments (to override the stopping fields)."""
    from dataclasses import fields

    return {f.name: getattr(TABLE1, f.name) for f in fields(TABLE1)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test of the script")
    parser.add_argument("--repeat", type=int, default=15, help="runs per timing (the shortest is reported)")
    parser.add_argument("--generations", type=int, default=200, help="generations of the fixed-work runs")
    parser.add_argument("--seeds", type=int, default=9, help="seeds of the quality table")
    parser.add_argument("--out", type=Path, default=None, help="also write the report (Markdown) here")
    args = parser.parse_args(argv)
    write_report(run(args), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
