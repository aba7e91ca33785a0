#!/usr/bin/env python
"""Benchmark: the compiled fast path of the planner (issue 15).

One run measures, on this machine:

* the paper's plan (``pr.plan(robot, path, "gps")``, sequential, line and circle, 20 via
  points), steady state (median of ``--repeat`` plans after a warm-up), against the
  numpy path of the same planner (``PLANAR_REDUNDANT_COMPILED=0``) and pymoo's GA +
  PatternSearch on the same fitness (bench_planner.py's peers, trajectory and sequential
  variants), with the ratios;
* a 2000-via-point line: ``gps`` against ``pinv``, and E_e per 20 via points; the same for
  10- and 20-link arms (``--long-points`` via points);
* start-up: a fresh process's first plan against its steady state, and the one-time
  compilation (numba's cache in an empty directory: what a new install pays once);
* throughput: 100 seeds of the paper's line, in one process and on 2 worker processes.

Targets (issue 15): <= 30 ms per paper plan, >= 80x pymoo, 2000 points within 2x pinv,
first plan <= 0.5 s above steady state, 100 seeds <= 3 s on 2 cores. Benchmarks are not
tests: nothing here asserts on time. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_speed.py [--repeat 10] [--out benchmarks/results/bench_speed.md]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_speed.py --quick      # tiny sizes (smoke test)
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(__file__).resolve().parent
for entry in (str(ROOT), str(BENCH)):
    if entry not in sys.path:
        sys.path.insert(0, entry)

from _report import collector, load, provenance, speed_probe, write_report  # noqa: E402
from bench_planner import FULL, QUICK, make_case, peer_sequential, peer_trajectory  # noqa: E402

import planar_redundant as pr  # noqa: E402
from planar_redundant.model.urdf import planar_chain_urdf  # noqa: E402
from planar_redundant.planning import compiled as _compiled  # noqa: E402
from planar_redundant.studies import paper  # noqa: E402

TIME_GOAL_S = 0.030
RATIO_GOAL = 80.0
LONG_RATIO_GOAL = 2.0
STARTUP_GOAL_S = 0.5
SEEDS_GOAL_S = 3.0


def _plan(robot: pr.PlanarRobot, path: pr.Path, method: str = "gps", **kw: Any) -> tuple[pr.Plan, float]:
    t = time.perf_counter()
    plan = pr.plan(robot, path, method, deviation=None, **kw)
    return plan, time.perf_counter() - t


def _numpy_path(fn: Callable[[], Any]) -> Any:
    """Run ``fn`` with the compiled path switched off (``PLANAR_REDUNDANT_COMPILED=0``)."""
    before = os.environ.get(_compiled.ENV)
    os.environ[_compiled.ENV] = "0"
    try:
        return fn()
    finally:
        if before is None:
            del os.environ[_compiled.ENV]
        else:
            os.environ[_compiled.ENV] = before


def _median_plan(robot: pr.PlanarRobot, path: pr.Path, repeat: int, **kw: Any) -> tuple[pr.Plan, float, float]:
    times, plan = [], None
    for _ in range(repeat):
        plan, t = _plan(robot, path, **kw)
        times.append(t)
    assert plan is not None
    return plan, statistics.median(times), min(times)


def _e_e(case: Any, q: np.ndarray) -> float:
    return float(case.fitness.terms(q)["E_e"])


def _arm(n_links: int) -> pr.PlanarRobot:
    """An n-link revolute arm of total length 1 m (limits +-pi)."""
    return pr.PlanarRobot.from_urdf(planar_chain_urdf([1.0 / n_links] * n_links))


_CHILD = """
import sys, time
t0 = time.perf_counter()
import planar_redundant as pr
robot = pr.PlanarRobot.default()
path = pr.paper.line_path()
t1 = time.perf_counter()
p = pr.plan(robot, path, "gps", seed=0, deviation=None)
t2 = time.perf_counter()
times = []
for _ in range({repeat}):
    s = time.perf_counter(); pr.plan(robot, path, "gps", seed=0, deviation=None); times.append(time.perf_counter() - s)
times.sort()
print(t1 - t0, t2 - t1, times[len(times) // 2], p.total_error)
"""


def _fresh_process(repeat: int, env_extra: dict[str, str] | None = None) -> tuple[float, float, float, float, str]:
    """(import [s], first plan [s], steady plan [s], E_e [m], stderr) of a new interpreter."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **(env_extra or {})}
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD.format(repeat=repeat)], capture_output=True, text=True, env=env, timeout=1200
    )
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    a, b, c, d = (float(v) for v in proc.stdout.split())
    return a, b, c, d, proc.stderr.strip()


def _seed_plans(seeds: list[int]) -> list[float]:
    robot, path = pr.PlanarRobot.default(), paper.line_path()
    return [pr.plan(robot, path, "gps", seed=s, deviation=None).total_error for s in seeds]


def _warm_worker() -> None:
    pr.plan(pr.PlanarRobot.default(), paper.line_path(n=3), "gps", seed=0, deviation=None)


def run(args: argparse.Namespace) -> str:
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    quick = args.quick
    budget = QUICK if quick else FULL
    repeat = 2 if quick else args.repeat
    peer_repeat = 1 if quick else args.peer_repeat
    out, emit = collector()

    import numba
    import pymoo

    emit("# Speed benchmark: the compiled planner (issue 15)")
    emit()
    for line in provenance({"numba": numba.__version__, "pymoo": pymoo.__version__}):
        emit(line)
    emit(
        f"- {'QUICK (smoke test) sizes; ' if quick else ''}median of {repeat} plan(s) after a warm-up; pymoo: median of "
        f"{peer_repeat} run(s) after its own warm-up (imports and first calls outside the timing), on the same terms "
        "as in bench_planner.py (warm start, stall rule, accuracy goal, restarts)"
    )
    emit(
        f"- load average (1/5/15 min) at start: {load()}; speed probe (5000 small numpy calls, best of 3): {speed_probe()}"
    )
    emit()

    robot = pr.PlanarRobot.default()
    _plan(robot, paper.line_path(n=3))  # warm-up: loads (or compiles) the kernels

    # -- the paper's plan ------------------------------------------------------------------
    emit("## The paper's plan (gps, sequential, 20 via points)")
    emit()
    emit("| path | solver | E_e [m] | time [s] | min [s] | ratio (solver / compiled) | goal |")
    emit("|---|---|---|---|---|---|---|")
    n_paper = 5 if quick else 20
    for name in ("line", "circle"):
        case = make_case(name, n=n_paper)
        kw = {"weights": case.weights, "q_init": case.fitness.q_init, "seed": args.seed}
        if quick:
            kw["ga_options"] = pr.optim.GAOptions(population_size=20, elite_count=2, max_generations=20)
        plan, med, low = _median_plan(robot, case.path, repeat, **kw)
        emit(
            f"| {name} | ours compiled | {plan.total_error:.2e} | {med:.4f} | {low:.4f} | 1 | "
            f"<= {TIME_GOAL_S * 1e3:.0f} ms: {'met' if med <= TIME_GOAL_S else 'not met'} |"
        )
        numpy_plan, numpy_med, numpy_low = _numpy_path(
            lambda case=case, kw=kw: _median_plan(robot, case.path, max(1, repeat // 3), **kw)
        )
        emit(
            f"| {name} | ours numpy path | {numpy_plan.total_error:.2e} | {numpy_med:.4f} | {numpy_low:.4f} | {numpy_med / med:.1f} | |"
        )
        for label, runner in (
            ("pymoo GA+PatternSearch (trajectory)", peer_trajectory),
            ("pymoo GA+PatternSearch (sequential)", peer_sequential),
        ):
            # Warmed like ours (imports and first calls outside the timing), then the median of as many runs.
            runner(make_case(name, n=4), QUICK, args.seed, "pymoo")
            times, res = [], None
            for _ in range(peer_repeat):
                t = time.perf_counter()
                res = runner(case, budget, args.seed, "pymoo")
                times.append(time.perf_counter() - t)
            elapsed = statistics.median(times)
            ratio = elapsed / med
            emit(
                f"| {name} | {label} | {_e_e(case, res['q']):.2e} | {elapsed:.3f} | {min(times):.3f} | {ratio:.0f} | "
                f">= {RATIO_GOAL:.0f}x: {'met' if ratio >= RATIO_GOAL else 'not met'} |"
            )
        print(f"  [paper {name} done, load {load()}]", file=sys.stderr, flush=True)
    emit()

    # -- long paths ------------------------------------------------------------------------
    n_long = 60 if quick else args.long_points
    emit(f"## Long paths: {n_long} via points, gps vs pinv")
    emit()
    emit(
        "| arm | via points | gps [s] | pinv [s] | gps / pinv | gps E_e per 20 via points [m] | pinv E_e per 20 [m] | goal |"
    )
    emit("|---|---|---|---|---|---|---|---|")
    arms = [("paper 3R", robot, np.asarray(paper.Q_INIT, dtype=float))]
    for links in (10, 20):
        arm = _arm(links)
        arms.append((f"{links} links", arm, None))
    for label, arm, q_init in arms:
        path = paper.line_path(n=n_long if label == "paper 3R" or not quick else 20)
        kw: dict[str, Any] = {"seed": args.seed}
        if q_init is not None:
            kw["q_init"] = q_init
        if quick:
            kw["ga_options"] = pr.optim.GAOptions(population_size=20, elite_count=2, max_generations=10)
        gps_plan, gps_t = _plan(arm, path, "gps", **kw)
        pinv_plan, pinv_t = _plan(arm, path, "pinv", **({"q_init": q_init} if q_init is not None else {}))
        ratio = gps_t / pinv_t
        emit(
            f"| {label} | {path.n} | {gps_t:.3f} | {pinv_t:.3f} | {ratio:.2f} | {gps_plan.total_error * 20 / path.n:.2e} | "
            f"{pinv_plan.total_error * 20 / path.n:.2e} | <= {LONG_RATIO_GOAL:g}x: {'met' if ratio <= LONG_RATIO_GOAL else 'not met'} |"
        )
        print(f"  [long {label} done, load {load()}]", file=sys.stderr, flush=True)
    emit()

    # -- start-up ----------------------------------------------------------------------------
    emit("## Start-up (fresh process, paper line)")
    emit()
    emit("| case | import [s] | first plan [s] | steady plan [s] | first - steady [s] | goal |")
    emit("|---|---|---|---|---|---|")
    imp, first, steady, _, _ = _fresh_process(3)
    emit(
        f"| cached kernels (every run after the first) | {imp:.3f} | {first:.3f} | {steady:.4f} | {first - steady:.3f} | "
        f"<= {STARTUP_GOAL_S:g} s: {'met' if first - steady <= STARTUP_GOAL_S else 'not met'} |"
    )
    if quick:
        emit("| first use after install (compilation) | skipped in --quick | | | | |")
    else:
        with tempfile.TemporaryDirectory() as cache:
            imp, first, steady, _, notice = _fresh_process(3, {"NUMBA_CACHE_DIR": cache})
        emit(
            f"| first use after install (compilation, once) | {imp:.3f} | {first:.3f} | {steady:.4f} | {first - steady:.3f} | once per install |"
        )
        emit()
        emit(f"Notice printed while compiling: `{notice.splitlines()[0] if notice else '(none)'}`")
    emit()

    # -- throughput --------------------------------------------------------------------------
    n_seeds = 6 if quick else 100
    emit(f"## Throughput: {n_seeds} seeds of the paper's line")
    emit()
    emit("| workers | time [s] | plans per second | max E_e [m] | goal |")
    emit("|---|---|---|---|---|")
    seeds = list(range(n_seeds))
    t = time.perf_counter()
    errors = _seed_plans(seeds)
    one = time.perf_counter() - t
    emit(f"| 1 process | {one:.2f} | {n_seeds / one:.1f} | {max(errors):.1e} | |")
    with ProcessPoolExecutor(max_workers=2, initializer=_warm_worker) as pool:
        list(pool.map(_seed_plans, [[0], [1]]))  # start and warm both workers
        t = time.perf_counter()
        halves = list(pool.map(_seed_plans, [seeds[0::2], seeds[1::2]]))
        two = time.perf_counter() - t
    emit(
        f"| 2 processes | {two:.2f} | {n_seeds / two:.1f} | {max(max(h) for h in halves):.1e} | "
        f"<= {SEEDS_GOAL_S:g} s for 100: {'met' if (not quick and two <= SEEDS_GOAL_S) else ('n/a' if quick else 'not met')} |"
    )
    emit()
    emit(f"- load average at end: {load()}")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test of the script")
    parser.add_argument("--repeat", type=int, default=10, help="plans per steady-state timing (median)")
    parser.add_argument("--peer-repeat", type=int, default=3, help="pymoo runs per timing (median; default 3)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--long-points", type=int, default=2000, help="via points of the long 3R path")
    parser.add_argument("--out", type=Path, default=None, help="also write the report (Markdown) here")
    args = parser.parse_args(argv)
    write_report(run(args), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
