"""Seed-study throughput on the paper's line: plans per second serially, on 2 local processes and on a 2-worker Dask cluster.

    python benchmarks/bench_study.py [--seeds 16] [--method gps] [--quick] [--out benchmarks/results/bench_study.md]

Each executor runs the same study (the paper's line, one method, seeds 0..N-1, Table 1's GA
budget unless --quick) after a warm-up study of one plan per worker, so that the times
leave out process start-up and the first import of Pinocchio (reported apart, as
"start-up"). The records of every executor are compared with the serial run's (apart from
their times) and the table says whether they are identical. On a machine whose cores are
shared the speed-up stays below the number of workers; the capacity probe printed below the
table says how much parallel speed the machine offered at the time.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import math
import time
from collections.abc import Iterator
from pathlib import Path as FsPath
from typing import Any

import planar_redundant as pr
from planar_redundant.optim import GAOptions
from planar_redundant.study import ignore_sigint

try:
    from benchmarks._report import load, provenance, speed_probe, write_report
except ImportError:  # run as a script from benchmarks/
    from _report import load, provenance, speed_probe, write_report  # type: ignore[no-redef]

WORKERS = 2


def _comparable(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items() if k != "time"} for r in records]


def _burn(n: int) -> int:
    total = 0
    for i in range(n):
        total += i * i
    return total


def capacity_probe(n: int = 2_000_000, jobs: int = 8) -> float:
    """Speed-up of a pure-Python loop on WORKERS processes over one: how many cores the machine had free."""
    start = time.perf_counter()
    for _ in range(jobs):
        _burn(n)
    serial = time.perf_counter() - start
    with cf.ProcessPoolExecutor(WORKERS) as pool:
        list(pool.map(_burn, [10] * WORKERS))
        start = time.perf_counter()
        list(pool.map(_burn, [n] * jobs))
        parallel = time.perf_counter() - start
    return serial / parallel


@contextlib.contextmanager
def _executor(kind: str) -> Iterator[tuple[cf.Executor | None, str]]:
    if kind == "serial":
        yield None, "1 process"
    elif kind == "processes":
        with cf.ProcessPoolExecutor(WORKERS, initializer=ignore_sigint) as pool:
            yield pool, f"ProcessPoolExecutor({WORKERS})"
    else:
        from distributed import Client, LocalCluster

        with LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
            yield client.get_executor(), f"Dask LocalCluster, {WORKERS} workers x 1 thread"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16, help="plans per executor (seeds 0..N-1, default 16)")
    parser.add_argument("--method", default="gps", choices=pr.METHODS, help="planning method (default gps, the paper's)")
    parser.add_argument("--quick", action="store_true", help="tiny GA budget and 4 seeds (smoke test)")
    parser.add_argument("--out", type=FsPath)
    args = parser.parse_args()
    seeds = range(4 if args.quick else args.seeds)
    options: dict[str, Any] = {"ga_options": GAOptions(population_size=20, max_generations=10, elite_count=1)} if args.quick else {}
    budget = "tiny GA (population 20, 10 generations)" if args.quick else "Table 1's GA budget"
    line = pr.paper.line_path()
    robot = pr.PlanarRobot.default()
    lines = ["# Seed-study throughput: the paper's line", "", *provenance(), f"- load average before: {load()}; speed probe {speed_probe()}",
             f"- study: the paper's line, method {args.method}, sequential formulation, {budget}, seeds 0..{len(seeds) - 1}; "
             "warm-up of one plan per worker excluded (start-up column)", "",
             "| executor | workers | plans | start-up [s] | wall [s] | plans/s | speed-up | records identical to serial |",
             "|---|---|---|---|---|---|---|---|"]
    reference: list[dict[str, Any]] | None = None
    serial_rate = math.nan
    for kind in ("serial", "processes", "dask"):
        start = time.perf_counter()
        with _executor(kind) as (executor, label):
            # Warm-up: one plan per worker (imports, the worker's robot cache); seeds outside the measured ones.
            pr.study(robot, line, methods=args.method, seeds=range(1000, 1000 + (1 if executor is None else WORKERS)), executor=executor,
                     progress=False, **options)
            ready = time.perf_counter()
            result = pr.study(robot, line, methods=args.method, seeds=seeds, executor=executor, progress=False, **options)
            wall = time.perf_counter() - ready
        startup = ready - start
        rate = len(result.records) / wall
        if reference is None:
            reference, serial_rate = result.records, rate
        same = "yes" if _comparable(result.records) == _comparable(reference) else "NO"
        workers = 1 if kind == "serial" else WORKERS
        lines.append(f"| {label} | {workers} | {len(result.records)} | {startup:.2f} | {wall:.2f} | {rate:.2f} | {rate / serial_rate:.2f} | {same} |")
    lines += ["", f"- load average after: {load()}; capacity probe: a pure-Python loop ran {capacity_probe():.2f}x faster on {WORKERS} processes "
              "than on one (2.00 on an idle machine with 2 free cores; less when other jobs share them)", ""]
    text = "\n".join(lines)
    print(text, end="")
    write_report(text, args.out)


if __name__ == "__main__":
    main()
