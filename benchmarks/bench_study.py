"""Seed-study throughput on the paper's line: plans per second serially, on 2 local processes and on a 2-worker Dask cluster.

    python benchmarks/bench_study.py [--seeds 16] [--repeat 3] [--method gps] [--quick] [--out benchmarks/results/bench_study.md]

Each executor runs the same study (the paper's line, one method, seeds 0..N-1, Table 1's GA
budget unless --quick) --repeat times, the three executors in rotation, after a warm-up study
of one plan per worker, so that the times leave out process start-up and the first import of
Pinocchio (reported apart, as "start-up"). The records of every executor are compared with the serial run's (apart from
their times) and the table says whether they are identical. On a machine whose cores are
shared the speed-up stays below the number of workers; the capacity probe printed below the
table says how much parallel speed the machine offered at the time.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import math
import statistics
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import planar_redundant as pr
from planar_redundant.optim import GAOptions
from planar_redundant.studies.study import ignore_sigint

try:
    from benchmarks._report import load, provenance, speed_probe, write_report
except ImportError:  # run as a script from benchmarks/
    from _report import load, provenance, speed_probe, write_report  # type: ignore[no-redef]

WORKERS = 2


def _comparable(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [
        {k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items() if k != "time"}
        for r in records
    ]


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

        with (
            LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            yield client.get_executor(), f"Dask LocalCluster, {WORKERS} workers x 1 thread"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16, help="plans per measured study (seeds 0..N-1, default 16)")
    parser.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="measured studies per executor, in rotation (default 3; best and median shown)",
    )
    parser.add_argument(
        "--method", default="gps", choices=pr.METHODS, help="planning method (default gps, the paper's)"
    )
    parser.add_argument("--quick", action="store_true", help="tiny GA budget, 4 seeds, one round (smoke test)")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    seeds = range(4 if args.quick else args.seeds)
    repeat = 1 if args.quick else max(1, args.repeat)
    options: dict[str, Any] = (
        {"ga_options": GAOptions(population_size=20, max_generations=10, elite_count=1)} if args.quick else {}
    )
    budget = "tiny GA (population 20, 10 generations)" if args.quick else "Table 1's GA budget"
    line = pr.paper.line_path()
    robot = pr.PlanarRobot.default()
    lines = [
        "# Seed-study throughput: the paper's line",
        "",
        *provenance(),
        f"- load average before: {load()}; speed probe {speed_probe()}",
        f"- study: the paper's line, method {args.method}, sequential formulation, {budget}, seeds 0..{len(seeds) - 1}, "
        f"{repeat} round(s) with the executors in rotation (the load of a shared machine changes from minute to minute); "
        "warm-up of one plan per worker excluded (start-up column)",
        "",
        "| executor | workers | plans | start-up [s] | wall [s] (best) | plans/s (best) | plans/s (median) | speed-up (best) | "
        "records identical to serial |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    kinds = ("serial", "processes", "dask")
    with contextlib.ExitStack() as stack:
        executors: dict[str, tuple[cf.Executor | None, str, float]] = {}
        for kind in kinds:
            start = time.perf_counter()
            executor, label = stack.enter_context(_executor(kind))
            # Warm-up: one plan per worker (imports, the worker's robot cache); seeds outside the measured ones.
            pr.study(
                robot,
                line,
                methods=args.method,
                seeds=range(1000, 1000 + (1 if executor is None else WORKERS)),
                executor=executor,
                progress=False,
                **options,
            )
            executors[kind] = (executor, label, time.perf_counter() - start)
        walls: dict[str, list[float]] = {kind: [] for kind in kinds}
        records: dict[str, list[list[dict[str, Any]]]] = {kind: [] for kind in kinds}
        for _ in range(repeat):
            for kind in kinds:
                start = time.perf_counter()
                result = pr.study(
                    robot,
                    line,
                    methods=args.method,
                    seeds=seeds,
                    executor=executors[kind][0],
                    progress=False,
                    **options,
                )
                walls[kind].append(time.perf_counter() - start)
                records[kind].append(_comparable(result.records))
    reference = records["serial"][0]
    best_serial = len(seeds) / min(walls["serial"])
    for kind in kinds:
        _, label, startup = executors[kind]
        best, median = len(seeds) / min(walls[kind]), len(seeds) / statistics.median(walls[kind])
        same = "yes" if all(r == reference for r in records[kind]) else "NO"
        workers = 1 if kind == "serial" else WORKERS
        lines.append(
            f"| {label} | {workers} | {len(seeds)} | {startup:.2f} | {min(walls[kind]):.2f} | {best:.2f} | {median:.2f} | "
            f"{best / best_serial:.2f} | {same} |"
        )
    lines += [
        "",
        f"- load average after: {load()}; capacity probe: a pure-Python loop ran {capacity_probe():.2f}x faster on {WORKERS} processes "
        "than on one (2.00 on an idle machine with 2 free cores; less when other jobs share them)",
        "",
    ]
    text = "\n".join(lines)
    print(text, end="")
    write_report(text, args.out)


if __name__ == "__main__":
    main()
