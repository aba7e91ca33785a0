"""FK throughput: PlanarRobot.fk (batched numpy) against a Python loop over Pinocchio.

A batch of (100, 20) configurations of the paper's arm -- a population of 100
individuals, each with 20 via points -- is evaluated by both, in the same run:

* ``robot.fk(q)``: the planar product of exponentials, one numpy call;
* ``robot.fk_pinocchio(q)``: ``pinocchio.framesForwardKinematics`` per configuration;
* the same loop on prebuilt Pinocchio configuration vectors, reading the tip
  translation only (the least a Python caller of Pinocchio can do per configuration).

Prints configurations per second for each, their ratio, and the largest
difference between the two tip positions [m]. Usage::

    python benchmarks/bench_fk.py [--repeat 7] [--seed 0] [--urdf path/to/arm.urdf]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from planar_redundant.model.robot import PlanarRobot


def best_time(fn: Callable[[], object], repeat: int, number: int) -> float:
    """Best of ``repeat`` runs of ``number`` calls, per call [s] (min is the least noisy estimate)."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="timing repeats (best is kept)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random configurations")
    parser.add_argument("--urdf", default=None, help="robot URDF (default: the paper's arm)")
    args = parser.parse_args(argv)

    robot = PlanarRobot.default() if args.urdf is None else PlanarRobot.from_urdf(args.urdf)
    rng = np.random.default_rng(args.seed)
    q = rng.uniform(-np.pi, np.pi, (100, 20, robot.n_joints))
    n = q.shape[0] * q.shape[1]

    ours, reference = robot.fk(q), robot.fk_pinocchio(q)
    max_diff = float(np.max(np.abs(ours - reference)))

    t_ours = best_time(lambda: robot.fk(q), args.repeat, number=50)
    t_pin = best_time(lambda: robot.fk_pinocchio(q), args.repeat, number=2)
    configurations = [robot.pin_configuration(qi) for qi in q.reshape(-1, robot.n_joints)]
    model, data, tip = robot.model, robot.model.createData(), robot.model.getFrameId(robot.tip)

    def bare_loop() -> None:
        for qp in configurations:
            pin.framesForwardKinematics(model, data, qp)
            data.oMf[tip].translation  # noqa: B018 - read the tip as a caller would

    t_bare = best_time(bare_loop, args.repeat, number=2)

    print(f"robot: {robot.name} ({robot.n_joints} joints), batch {q.shape[:-1]} = {n} configurations")
    print(
        f"robot.fk (numpy, batched)          : {n / t_ours:14,.0f} configurations/s  ({t_ours * 1e6:9.1f} us per batch)"
    )
    print(
        f"Pinocchio framesForwardKinematics  : {n / t_pin:14,.0f} configurations/s  ({t_pin * 1e6:9.1f} us per batch, Python loop)"
    )
    print(
        f"  same loop, prebuilt q, no checks : {n / t_bare:14,.0f} configurations/s  ({t_bare * 1e6:9.1f} us per batch)"
    )
    print(f"ratio robot.fk / robot.fk_pinocchio: {t_pin / t_ours:14.1f} x")
    print(f"ratio robot.fk / bare loop         : {t_bare / t_ours:14.1f} x")
    print(f"max |robot.fk - Pinocchio|         : {max_diff:14.3e} m")


if __name__ == "__main__":
    main()
