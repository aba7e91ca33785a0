#!/usr/bin/env python
"""Benchmark: the wall time of ``planar-redundant plan --path line`` beyond its own planning (issue 11).

Each configuration runs the real command in a fresh interpreter, as a user does
(``python -m planar_redundant plan --path line --out DIR --quiet`` plus the flags
below), and reports the median over ``--repeat`` runs of

* ``wall``      the command from start to exit;
* ``planning``  the plan's own time: the sum of its stages' ``wall_time`` in plan.json;
* ``overhead``  wall - planning: interpreter start, imports, robot loading, writing
                plan.json, figures and the HTML, ending the processes started.

Peers measured in the same run: ``python -c pass`` (the interpreter alone) and
``python -c "import planar_redundant.cli.commands"`` (what every command pays before it
starts). A second table splits one cold run into its phases, in one interpreter
(import, robot loading, planning, figures, HTML export), to show where the overhead
goes. The issue's target is an overhead <= 1.5 s with figures and HTML.
Benchmarks are not tests: nothing here asserts on time. Run::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_cli.py [--repeat 5] [--out benchmarks/results/bench_cli.md]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_cli.py --quick      # one run each (smoke test)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._report import load, provenance, speed_probe, write_report  # noqa: E402

CONFIGURATIONS = {
    "figures + HTML (default)": [],
    "--no-html": ["--no-html"],
    "--no-figures": ["--no-figures"],
    "--no-figures --no-html": ["--no-figures", "--no-html"],
}

#: One cold run split into phases, in one interpreter (printed as JSON).
PHASES = r"""
import json, sys, time
from pathlib import Path
t = {}
start = time.perf_counter()
import planar_redundant.cli.commands  # noqa: F401
import planar_redundant as pr
t["import planar_redundant.cli.commands"] = time.perf_counter() - start
s = time.perf_counter(); robot = pr.PlanarRobot.default(); t["robot loading"] = time.perf_counter() - s
s = time.perf_counter()
plan = pr.plan(robot, pr.paper.line_path(), "gps", weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0)
t["planning"] = time.perf_counter() - s
out = Path(sys.argv[1])
s = time.perf_counter(); plan.save(out / "plan.json"); t["plan.json"] = time.perf_counter() - s
s = time.perf_counter(); import planar_redundant.viz.plots; t["import plots (matplotlib)"] = time.perf_counter() - s
s = time.perf_counter(); pr.plots.paper_figures([plan], robot).save(out / "figures"); t["figures"] = time.perf_counter() - s
s = time.perf_counter(); import planar_redundant.viz; t["import viz (meshcat)"] = time.perf_counter() - s
s = time.perf_counter(); pr.viz.export_html(robot, plan, out / "playback.html"); t["HTML export"] = time.perf_counter() - s
print(json.dumps(t))
"""


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), "MPLBACKEND": "Agg"}


def timed(command: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited {proc.returncode}:\n{proc.stderr[-2000:]}")
    return wall


def run_plan(flags: list[str], tmp: Path, k: int) -> tuple[float, float]:
    """(wall, planning) seconds of one `plan --path line` run with ``flags``."""
    out = tmp / f"out{k}"
    wall = timed(
        [sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--quiet", *flags, "--out", str(out)], tmp
    )
    stages = json.loads((out / "plan.json").read_text())["stages"]
    return wall, sum(float(s["wall_time"]) for s in stages)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per configuration (median)")
    parser.add_argument("--quick", action="store_true", help="one run of each (smoke test)")
    parser.add_argument("--out", type=Path, help="also write the report (Markdown) here")
    args = parser.parse_args()
    if args.quick:
        args.repeat = 1
    lines = [
        "# `planar-redundant plan --path line`: wall time beyond planning",
        "",
        *provenance(),
        f"- load average before: {load()}; speed probe: {speed_probe()}; median of {args.repeat} run(s)",
        "",
    ]
    with tempfile.TemporaryDirectory(prefix="bench_cli-") as name:
        tmp = Path(name)
        timed(
            [sys.executable, "-c", "import planar_redundant.cli.commands, planar_redundant.viz.plots, planar_redundant.viz"], tmp
        )  # warm the disk cache
        python_s = statistics.median(timed([sys.executable, "-c", "pass"], tmp) for _ in range(args.repeat))
        import_s = statistics.median(
            timed([sys.executable, "-c", "import planar_redundant.cli.commands"], tmp) for _ in range(args.repeat)
        )
        lines += [
            f'peers: `python -c pass` {python_s:.3f} s; `python -c "import planar_redundant.cli.commands"` {import_s:.3f} s',
            "",
            "| flags | wall [s] | planning [s] | overhead [s] | overhead - interpreter [s] |",
            "|---|---|---|---|---|",
        ]
        k = 0
        for label, flags in CONFIGURATIONS.items():
            walls, plans, overheads = [], [], []
            for _ in range(args.repeat):
                wall, planning = run_plan(flags, tmp, k)
                k += 1
                walls.append(wall)
                plans.append(planning)
                overheads.append(wall - planning)
            overhead = statistics.median(overheads)
            lines.append(
                f"| {label} | {statistics.median(walls):.3f} | {statistics.median(plans):.3f} | {overhead:.3f} | {overhead - python_s:.3f} |"
            )
        phases_out = tmp / "phases"
        phases_out.mkdir()
        proc = subprocess.run(
            [sys.executable, "-c", PHASES, str(phases_out)],
            cwd=tmp,
            env=_env(),
            capture_output=True,
            text=True,
            timeout=600,
        )
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr[-2000:])
        phases = json.loads(proc.stdout.strip().splitlines()[-1])
        lines += ["", "One cold run, phase by phase (one interpreter):", "", "| phase | time [s] |", "|---|---|"]
        lines += [f"| {phase} | {seconds:.3f} |" for phase, seconds in phases.items()]
    lines += ["", f"- load average after: {load()}"]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    write_report(text, args.out)


if __name__ == "__main__":
    main()
