#!/usr/bin/env python
"""Benchmark: how plan time grows with the number of via points and of joints (issue 8).

Two sweeps, each with fixed seeds:

* via points: the paper's line (0.8, 0.4) -> (0.1, 0.9) with 20, 200 and 2000
  via points, on the paper's 3R arm, the paper's line weights and q_init = Q_INIT;
* joints: 3, 5, 10 and 20 revolute links of equal length summing to 1.0 m
  (URDFs generated with ``planar_chain_urdf``, limits +-pi), on the same line
  with 20 via points (its farthest point, 0.906 m from the base, is inside the
  1.0 m reach), from the planner's default q_init for a URDF arm, the neutral
  configuration (q = 0: the arm stretched along +x, a singular Jacobian);

for the methods ``gps`` (GA + pattern search, default sequential formulation),
``pinv`` (damped pseudo-inverse resolved rate) and ``gps+smooth``. It prints a
table, fits the log-log slope of time against via points per method (issue 8
expects <= 1: no faster than linear) and draws a log-log plot.

Benchmarks are not tests: nothing here asserts on time. Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_scaling.py [--out benchmarks/results/scaling.md] [--plot benchmarks/results/scaling.png]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_scaling.py --quick    # tiny budgets and sizes (smoke test)
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _report import collector, load, provenance, speed_probe, write_report  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

import planar_redundant as pr  # noqa: E402
from planar_redundant.model.urdf import planar_chain_urdf  # noqa: E402
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS, DEFAULT_PS_OPTIONS, with_options  # noqa: E402
from planar_redundant.studies import paper  # noqa: E402

START, END = (0.8, 0.4), (0.1, 0.9)
#: E_e [m] issue 4 asks of gps on the paper's 20 via points; here also the bar per 20 via points.
E_E_GOAL_PER_20 = 1e-12


@dataclasses.dataclass(frozen=True)
class Config:
    points: tuple[int, ...] = (20, 200, 2000)
    joints: tuple[int, ...] = (3, 5, 10, 20)
    joints_points: int = 20  #: via points of the joints sweep
    methods: tuple[str, ...] = ("pinv", "gps", "gps+smooth")
    quick: bool = False


FULL = Config()
QUICK = Config(points=(5, 10, 20), joints=(3, 5), joints_points=5, methods=("pinv", "gps", "gps+smooth"), quick=True)


def chain_robot(n_joints: int) -> pr.PlanarRobot:
    """n equal revolute links summing to 1.0 m, limits +-pi, about world +Z."""
    xml = planar_chain_urdf([1.0 / n_joints] * n_joints, name=f"planar_{n_joints}r", visuals=False)
    return pr.PlanarRobot.from_urdf(xml)


def options(cfg: Config) -> dict[str, Any]:
    if not cfg.quick:
        return {}
    return {
        "ga_options": with_options(DEFAULT_GA_OPTIONS, population_size=10, max_generations=3, elite_count=1),
        "ps_options": dataclasses.replace(DEFAULT_PS_OPTIONS, max_iterations=50, max_function_evaluations=100),
        "restarts": 0,
    }


def measure(
    robot: pr.PlanarRobot, path: pr.Path, method: str, q_init: np.ndarray | None, cfg: Config, seed: int, repeat: int
) -> dict[str, Any]:
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        p = pr.plan(robot, path, method, weights=paper.LINE_WEIGHTS, q_init=q_init, seed=seed, **options(cfg))
        runs.append((time.perf_counter() - t, p))
    times = [t for t, _ in runs]
    plan = sorted(runs, key=lambda r: r[0])[(len(runs) - 1) // 2][1]  # the median run (its stages)
    return {
        "time": statistics.median(times),
        "times": times,
        "E_e": float(plan.terms["E_e"]),
        "max_err": float(plan.errors.max()),
        "D_j": float(plan.terms["D_j"]),
        "success": bool(plan.success),
        "stages": ", ".join(f"{s.method} {s.wall_time:.3f}" for s in plan.stages),
        "load": f"{os.getloadavg()[0]:.2f}",
    }


def slope(xs: list[float], ys: list[float]) -> float:
    """Least-squares slope of log y against log x."""
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def plot(rows: list[dict[str, Any]], cfg: Config, fits: dict[str, float], where: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for method in cfg.methods:
        pts = [r for r in rows if r["sweep"] == "points" and r["method"] == method]
        if pts:
            ax1.loglog(
                [r["n_points"] for r in pts],
                [r["time"] for r in pts],
                "o-",
                label=f"{method} (slope {fits[method]:.2f})",
            )
        jts = [r for r in rows if r["sweep"] == "joints" and r["method"] == method]
        if jts:
            ax2.loglog([r["n_joints"] for r in jts], [r["time"] for r in jts], "o-", label=method)
    pts = [r["n_points"] for r in rows if r["sweep"] == "points"]
    if pts:
        # Guide: linear growth through the gps point with the fewest via points.
        base = min(
            (r for r in rows if r["sweep"] == "points" and r["method"] == "gps"),
            key=lambda r: r["n_points"],
            default=None,
        )
        if base is not None:
            xs = np.array(sorted(set(pts)), dtype=float)
            ax1.loglog(xs, base["time"] * xs / xs[0], "k:", lw=1, label="linear (slope 1)")
    ax1.set(xlabel="via points", ylabel="plan time [s]", title="3R arm, paper's line")
    ax2.set(xlabel="joints", ylabel="plan time [s]", title=f"equal links, 1 m in total, {cfg.joints_points} via points")
    ax2.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax2.set_xticks(list(cfg.joints), [str(j) for j in cfg.joints])
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    where.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(where, dpi=90)
    plt.close(fig)


def run(args: argparse.Namespace) -> str:
    cfg = QUICK if args.quick else FULL
    methods = tuple(m for m in cfg.methods if m in args.methods)
    cfg = dataclasses.replace(cfg, methods=methods)
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    out, emit = collector()

    emit("# Scaling benchmark: plan time against via points and joints")
    emit()
    for line in provenance():
        emit(line)
    emit(
        f"- {'QUICK (smoke test: tiny budgets, the numbers mean nothing); ' if cfg.quick else ''}GA/GPS options: the planner's defaults "
        f"(Table 1: population 100, 200 generations, per via point); seed {args.seed}; median of {args.repeat} run(s)"
    )
    emit(
        f"- load average (1/5/15 min) at start: {load()}; speed probe (5000 small numpy calls, best of 3): {speed_probe()}"
    )
    emit()

    robot3 = pr.PlanarRobot.default()
    # Warm-up (not timed).
    for method in methods:
        pr.plan(
            robot3,
            paper.line_path(5),
            method,
            weights=paper.LINE_WEIGHTS,
            q_init=paper.Q_INIT,
            seed=0,
            **options(QUICK),
        )

    rows: list[dict[str, Any]] = []
    started = time.perf_counter()
    for n in cfg.points:
        path = paper.line_path(n)
        for method in methods:
            r = measure(robot3, path, method, np.asarray(paper.Q_INIT), cfg, args.seed, args.repeat)
            rows.append({"sweep": "points", "n_points": n, "n_joints": 3, "method": method, **r})
            print(
                f"  [{n} points x 3 joints / {method}: {r['time']:.3f} s, E_e {r['E_e']:.2e}, load {load()}]",
                file=sys.stderr,
                flush=True,
            )
    for nj in cfg.joints:
        robot = chain_robot(nj)
        path = pr.paths.line(START, END, n=cfg.joints_points, name="line")
        for method in methods:  # warm-up on this robot (not timed)
            pr.plan(robot, pr.paths.line(START, END, n=3), method, weights=paper.LINE_WEIGHTS, seed=0, **options(QUICK))
        for method in methods:
            r = measure(robot, path, method, None, cfg, args.seed, args.repeat)
            rows.append({"sweep": "joints", "n_points": cfg.joints_points, "n_joints": nj, "method": method, **r})
            print(
                f"  [{cfg.joints_points} points x {nj} joints / {method}: {r['time']:.3f} s, E_e {r['E_e']:.2e}, load {load()}]",
                file=sys.stderr,
                flush=True,
            )
    total = time.perf_counter() - started

    emit("## Results")
    emit()
    emit(
        'E_e is summed over all via points; "on target" means E_e <= 1e-12 m per 20 via points (issue 4\'s bar, scaled '
        "with the number of via points) and is the plan's own `success` otherwise (every via point within 1e-9 m)."
    )
    emit()
    emit(
        "| sweep | n_points | n_joints | method | time [s] | time per via point [ms] | E_e [m] | max error [m] | D_j [rad^2] "
        "| on target | stages [s] | load after |"
    )
    emit("|" + "---|" * 12)
    for r in rows:
        bar = E_E_GOAL_PER_20 * r["n_points"] / 20
        on = "yes" if r["E_e"] <= bar else ("no (success)" if r["success"] else "NO")
        emit(
            f"| {r['sweep']} | {r['n_points']} | {r['n_joints']} | {r['method']} | {r['time']:.3f} | {1e3 * r['time'] / r['n_points']:.2f} "
            f"| {r['E_e']:.2e} | {r['max_err']:.2e} | {r['D_j']:.4g} | {on} | {r['stages']} | {r['load']} |"
        )
    emit()
    fits: dict[str, float] = {}
    emit("## Log-log slopes")
    emit()
    emit("| method | slope in via points (time ~ n^s) | slope in joints |")
    emit("|---|---|---|")
    for method in methods:
        p = [r for r in rows if r["sweep"] == "points" and r["method"] == method]
        j = [r for r in rows if r["sweep"] == "joints" and r["method"] == method]
        fits[method] = slope([r["n_points"] for r in p], [r["time"] for r in p]) if len(p) > 1 else float("nan")
        fj = slope([r["n_joints"] for r in j], [r["time"] for r in j]) if len(j) > 1 else float("nan")
        verdict = (
            "no faster than linear"
            if fits[method] <= 1.0
            else ("about linear" if fits[method] <= 1.1 else "FASTER than linear")
        )
        emit(f"| {method} | {fits[method]:.2f} ({verdict}) | {fj:.2f} |")
    emit()
    misses = [r for r in rows if r["E_e"] > E_E_GOAL_PER_20 * r["n_points"] / 20]
    if misses:
        emit(
            "Not on target (E_e above 1e-12 m per 20 via points): "
            + "; ".join(
                f"{r['method']} at {r['n_points']} points x {r['n_joints']} joints (E_e {r['E_e']:.2e} m, max error {r['max_err']:.2e} m)"
                for r in misses
            )
        )
        emit()
    emit(f"- measured in {total:.0f} s; load average (1/5/15 min) at end: {load()}; speed probe: {speed_probe()}")
    if args.plot is not None:
        plot(rows, cfg, fits, args.plot)
        emit(f"- plot: {args.plot.name}")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--quick", action="store_true", help="tiny budgets and sizes (smoke test); the numbers mean nothing"
    )
    parser.add_argument("--repeat", type=int, default=1, metavar="N", help="median of N runs per cell (default 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--methods", nargs="+", choices=FULL.methods, default=list(FULL.methods))
    parser.add_argument("--out", type=Path, help="also write the report (Markdown) to this file")
    parser.add_argument("--plot", type=Path, help="write the log-log plot (PNG) to this file")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    write_report(run(args), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
