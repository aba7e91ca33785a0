"""``planar-redundant warm-up``: compile (or load from numba's cache) the planner's kernels now."""

from __future__ import annotations

import argparse
from typing import Any

import planar_redundant as pr
from planar_redundant.cli.io import say


def add_parser(sub: Any) -> None:
    """``warm-up``: compile the numba kernels now."""
    sub.add_parser(
        "warm-up",
        help="compile the numba kernels now (once per install; make setup runs it), so no plan waits for them",
        description="Compile (or load from numba's cache) the planner's compiled kernels and say how long it took. "
        "A plan's first use of an uncompiled kernel would otherwise pay this inside the plan.",
    )


def run(args: argparse.Namespace) -> int:
    import time

    from planar_redundant.planning import compiled as _compiled

    start = time.perf_counter()
    if not _compiled.enabled():
        say("compiled kernels off (PLANAR_REDUNDANT_COMPILED=0 or numba missing): plans use the numpy engines")
        return 0
    # The kernels load (or compile) at their first call: a small plan among obstacles calls those of the
    # GA, the pattern search, the obstacle distances and the global search.
    robot = pr.PlanarRobot.default()
    post = pr.obstacles.Circle((0.10, 0.50), 0.04)
    pr.plan(robot, pr.paper.line_path(n=4), seed=0, q_init=pr.paper.Q_INIT, obstacles=[post], clearance=0.01)
    pr.plan(robot, pr.paper.line_path(n=4), seed=0, q_init=pr.paper.Q_INIT,
            ga_options=pr.optim.GAOptions(population_size=10, max_generations=3))
    pr.plan(robot, pr.paper.line_path(n=4), "pinv", q_init=pr.paper.Q_INIT)  # the compiled resolved rates
    say(f"compiled kernels ready in {time.perf_counter() - start:.1f} s")
    return 0
