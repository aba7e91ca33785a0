"""Executable motion: via points inserted for a deviation bound, retimed duration under limits, retiming time.

For the paper's line and circle (paper's arm, seed 0) and a 10-link arm on a line, the
default plan (``gps+smooth``) and the paper's ``gps``:

* via points inserted to keep the tip within 1 mm (and 0.1 mm) of the desired path,
  the deviation measured at 1 kHz, and the time the insertion took;
* ``pr.retime`` under 1 rad/s and 5 rad/s^2 per joint: the new duration, the largest
  |qd| / v_max and |qdd| / a_max measured at 1 kHz on ``Plan.sample``, the share of the
  time some limit is above 90 % (how close to time-optimal), and the retiming time
  (median of ``--repeat``; the first call, which imports toppra, is reported apart).

Usage::

    python benchmarks/bench_motion.py [--repeat 5] [--quick] [--out benchmarks/results/bench_motion.md]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.optim import GAOptions

try:
    from benchmarks._report import load, provenance, speed_probe, write_report
except ImportError:  # run as a script from benchmarks/
    from _report import load, provenance, speed_probe, write_report  # type: ignore[no-redef]

VELOCITY, ACCELERATION = 1.0, 5.0


def cases(quick: bool) -> list[tuple[str, pr.PlanarRobot, pr.Path, dict]]:
    paper = pr.PlanarRobot.default()
    ten = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.1] * 10))
    out = [
        ("paper line", paper, pr.paper.line_path(), {"weights": pr.paper.LINE_WEIGHTS, "q_init": pr.paper.Q_INIT}),
        (
            "paper circle",
            paper,
            pr.paper.circle_path(),
            {"weights": pr.paper.CIRCLE_WEIGHTS, "q_init": pr.paper.Q_INIT},
        ),
    ]
    if not quick:
        out.append(("10-link line", ten, pr.paths.line((0.7, 0.2), (0.1, 0.6), 20), {}))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="small GA budget, two cases (smoke test)")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    ga = GAOptions(population_size=30, max_generations=30, elite_count=2) if args.quick else None
    repeat = 1 if args.quick else args.repeat

    lines = [
        "# Executable motion: deviation bound and time-optimal retiming",
        "",
        *provenance(),
        f"- load average: {load()}; speed probe {speed_probe()}",
        "",
    ]
    lines += [
        "| case | method | bound [mm] | via points | inserted | deviation at 1 kHz [mm] | insertion [ms] |",
        "|---|---|---|---|---|---|---|",
    ]
    retime_rows = []
    first_call = None
    for name, robot, path, kw in cases(args.quick):
        for method in ("gps+smooth", "gps"):
            base = pr.plan(robot, path, method, seed=0, ga_options=ga, deviation=None, **kw)
            for bound in (1e-3, 1e-4):
                p = pr.plan(robot, path, method, seed=0, ga_options=ga, deviation=bound, **kw)
                stage = next(s for s in p.stages if s.method == "deviation")
                inserted = 0 if p.inserted is None else int(p.inserted.sum())
                lines.append(
                    f"| {name} | {method} | {bound * 1e3:g} | {p.path.n} | {inserted} | {p.deviation * 1e3:.3f} | {stage.wall_time * 1e3:.1f} |"
                )
            unbounded = base.deviation
            lines.append(f"| {name} | {method} | none | {base.path.n} | 0 | {unbounded * 1e3:.3f} | - |")
            if method != "gps+smooth":
                continue
            p = pr.plan(robot, path, method, seed=0, ga_options=ga, **kw)
            if first_call is None:
                start = time.perf_counter()
                pr.retime(p, velocity=VELOCITY, acceleration=ACCELERATION)
                first_call = time.perf_counter() - start
            times = []
            for _ in range(repeat):
                start = time.perf_counter()
                r = pr.retime(p, velocity=VELOCITY, acceleration=ACCELERATION)
                times.append(time.perf_counter() - start)
            t = np.append(np.arange(0.0, r.duration, 1e-3), r.duration)
            _, qd, qdd = r.sample(t)
            usage = np.max(np.maximum(np.abs(qd) / VELOCITY, np.abs(qdd) / ACCELERATION), axis=1)
            retime_rows.append(
                f"| {name} | {p.path.n} | {p.duration:.3f} | {r.duration:.3f} | {np.abs(qd).max() / VELOCITY:.4f} | "
                f"{np.abs(qdd).max() / ACCELERATION:.4f} | {np.mean(usage >= 0.9) * 100:.0f} % | "
                f"{r.stages[-1].info['scale']:.4f} | {statistics.median(times) * 1e3:.1f} |"
            )
    lines += [
        "",
        f"Retiming under {VELOCITY:g} rad/s and {ACCELERATION:g} rad/s^2 per joint (default plan, 1 mm bound); "
        f"first call in the process (imports toppra): {first_call * 1e3:.0f} ms.",
        "",
        "| case | via points | duration before [s] | retimed [s] | max qd / v_max | max qdd / a_max "
        "| time with a limit >= 90 % | correction k | retime [ms] |",
        "|---|---|---|---|---|---|---|---|---|",
        *retime_rows,
    ]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    write_report(text, args.out)


if __name__ == "__main__":
    main()
