#!/usr/bin/env python
"""Benchmark: every row of the user's-run table (issue 27), before and after, in one run.

Each row runs in fresh interpreters, as a user meets it, and reports the median over
``--repeat`` runs (the first-in-a-process rows can only be measured in a new process):

* ``plan --path line``: the real command (``python -m planar_redundant plan --path line
  --out DIR --quiet``), with its default outputs (figures, HTML) and with
  ``--no-figures --no-html``: wall time from start to exit, and the plan's own
  planning time (its stages' ``wall_time`` in plan.json);
* ``import planar_redundant``: measured inside the interpreter, and which heavy
  dependencies it loaded;
* the default plan (``gps+smooth``, deviation "auto") of the paper's line: the first in a
  fresh process and the median of warm ones, with the warm plan's stage times;
* the first ``pr.retime`` of a process (1 rad/s, 5 rad/s^2, after a plan) and the second;
* one post on the line (the README's obstacle): the warm API plan and a first
  ``--no-figures --no-html`` command;
* ``pinv`` on long lines (``--long``): time, peak memory (the child's max RSS), and the
  size and write time of plan.json;
* ``--cold``: the first default plan on an empty compilation cache (``NUMBA_CACHE_DIR``
  a new directory), and ``planar-redundant warm-up`` on one.

``--before REV`` exports that commit (``git archive``) into a temporary directory,
compiles its kernels (untimed) and measures it with the same interpreter in the same run,
interleaved with this tree, so both see the same load. Floors (numpy, pinocchio, numba,
toppra, matplotlib, meshcat, scipy.optimize imported alone) and a profile summary (what
``import planar_redundant.cli`` spends per package by ``python -X importtime``; cProfile's
top entries of the default command) are measured in the same run, for this tree.

Python's bytecode cache is on in the children (``PYTHONDONTWRITEBYTECODE`` removed), as on a
user's machine after the first run. Benchmarks are not tests: nothing asserts on time. Run::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_cli.py --before main --long --cold \\
        --out benchmarks/results/bench_cli.md          # also writes bench_cli.json
    PYTHONPATH=. .venv/bin/python benchmarks/bench_cli.py --quick      # one run of each row (smoke test)
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._report import load, provenance, speed_probe, write_report  # noqa: E402

#: Modules that ``import planar_redundant`` should not load (the issue's list, and pinocchio's own coal).
HEAVY = ("matplotlib", "meshcat", "scipy.optimize", "toppra", "numba", "coal", "pinocchio", "scipy")

POST = ["--obstacle", "-0.042", "0.603", "0.04", "--clearance", "0.01"]

IMPORT = r"""
import json, sys, time
t = time.perf_counter()
import planar_redundant
t = time.perf_counter() - t
print(json.dumps({"import [s]": t, "loaded": [m for m in json.loads(sys.argv[1]) if m in sys.modules]}))
"""

#: What one dependency costs alone (the floors under the targets).
FLOOR = r"""
import importlib, json, sys, time
t = time.perf_counter()
for name in sys.argv[1].split(","):
    importlib.import_module(name)
print(json.dumps({"import [s]": time.perf_counter() - t}))
"""

#: numba's import and its first call of a cached kernel (the typing and lowering registries numba
#: builds once per process, then the kernel's machine code loaded): paid by any process that plans.
FLOOR_NUMBA = r"""
import json, time
t = time.perf_counter()
import numpy as np
from planar_redundant.kernels import fk
n = 2
z, a, w0 = np.zeros(n), np.zeros((n, 2)), np.zeros(2)
fk.fk_rows(np.zeros((1, n)), 0, z, a, a, w0, a, False, np.zeros((1, 2)))
print(json.dumps({"import [s]": time.perf_counter() - t}))
"""

PLAN = r"""
import json, sys, time
pc = time.perf_counter
import planar_redundant as pr
robot = pr.PlanarRobot.default()
path = pr.paper.line_path()
kw = dict(weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0)
t = pc(); first = pr.plan(robot, path, **kw); t_first = pc() - t
warm, stages = [], {}
for _ in range(int(sys.argv[1])):
    t = pc(); p = pr.plan(robot, path, **kw); warm.append(pc() - t)
    for s in p.stages:
        stages.setdefault(s.method, []).append(s.wall_time)
same = all(x == y for x, y in zip(first.to_dict()["q"], p.to_dict()["q"]))
t = pc(); a = pr.retime(p, 1.0, 5.0); r1 = pc() - t
t = pc(); b = pr.retime(p, 1.0, 5.0); r2 = pc() - t
warm.sort()
print(json.dumps({
    "first plan [s]": t_first, "warm plan [s]": warm[len(warm) // 2], "first - warm [s]": t_first - warm[len(warm) // 2],
    **{f"warm {k} [s]": sorted(v)[len(v) // 2] for k, v in stages.items()},
    "first retime [s]": r1, "second retime [s]": r2, "retimed duration [s]": float(a.times[-1] - a.times[0]),
    "E_e [m]": float(max(p.errors)), "D_j": float(p.terms["D_j"]) if "D_j" in p.terms else None,
    "first == warm plan": same, "toppra imported by retime": "toppra" in sys.modules,
}))
"""

POST_API = r"""
import json, sys, time
pc = time.perf_counter
import planar_redundant as pr
robot = pr.PlanarRobot.default()
post = pr.obstacles.Circle((-0.042, 0.603), 0.04)
kw = dict(weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0, obstacles=[post], clearance=0.01)
t = pc(); pr.plan(robot, pr.paper.line_path(), **kw); first = pc() - t
t = pc(); p = pr.plan(robot, pr.paper.line_path(), **kw); warm = pc() - t
print(json.dumps({"first post plan [s]": first, "warm post plan [s]": warm, "min clearance [m]": p.min_clearance.distance}))
"""

PINV = r"""
import json, os, resource, sys, time
pc = time.perf_counter
import planar_redundant as pr
n = int(sys.argv[1])
robot = pr.PlanarRobot.default()
path = pr.paper.line_path(n=n)  # as benchmarks/bench_scaling.py: 5 s
pr.plan(robot, pr.paper.line_path(n=4), method="pinv", q_init=pr.paper.Q_INIT)  # kernels loaded, not timed
t = pc(); p = pr.plan(robot, path, method="pinv", q_init=pr.paper.Q_INIT); t_plan = pc() - t
out = sys.argv[2]
t = pc(); p.save(out); t_save = pc() - t
print(json.dumps({"plan [s]": t_plan, "save [s]": t_save, "plan.json [MB]": os.path.getsize(out) / 1e6,
                  "E_e max [m]": float(max(p.errors)),
                  "peak RSS [MB]": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

#: One default command split into phases in one interpreter, for the profile summary.
PHASES = r"""
import json, sys, time
from pathlib import Path
t = {}
pc = time.perf_counter
start = pc()
import planar_redundant.cli  # noqa: F401
import planar_redundant as pr
t["import planar_redundant.cli"] = pc() - start
s = pc(); robot = pr.PlanarRobot.default(); t["robot loading"] = pc() - s
s = pc()
plan = pr.plan(robot, pr.paper.line_path(), weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0)
t["first default plan (kernels loaded)"] = pc() - s
out = Path(sys.argv[1])
s = pc(); plan.save(out / "plan.json"); t["plan.json"] = pc() - s
s = pc(); plan.export_trajectory(out / "trajectory.csv", rate=1000.0); t["trajectory.csv (1 kHz)"] = pc() - s
s = pc(); import planar_redundant.plots; t["import plots (matplotlib)"] = pc() - s
s = pc(); pr.plots.paper_figures([plan], robot, motion=True).save(out / "figures", formats=("png",)); t["figures (PNG)"] = pc() - s
s = pc(); import planar_redundant.viz; t["import viz (meshcat)"] = pc() - s
s = pc(); pr.viz.export_html(robot, plan, out / "playback.html"); t["HTML export"] = pc() - s
print(json.dumps(t))
"""


def _env(tree: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "PYTHONPATH")}
    return {**env, "PYTHONPATH": str(tree), "MPLBACKEND": "Agg", **extra}


def run(command: list[str], tree: Path, cwd: Path, **extra: str) -> tuple[float, str]:
    """``(wall seconds, stdout)`` of one command in a fresh interpreter on ``tree``'s sources."""
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=cwd, env=_env(tree, **extra), capture_output=True, text=True, timeout=3600)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 3):
        raise RuntimeError(f"{' '.join(command)} (on {tree}) exited {proc.returncode}:\n{proc.stderr[-3000:]}")
    return wall, proc.stdout


def script(code: str, tree: Path, cwd: Path, *args: str, **extra: str) -> dict[str, Any]:
    _, out = run([sys.executable, "-c", code, *args], tree, cwd, **extra)
    return json.loads(out.strip().splitlines()[-1])


def command(flags: list[str], tree: Path, cwd: Path, **extra: str) -> dict[str, Any]:
    """Wall and planning seconds of one ``plan --path line`` command."""
    out = Path(tempfile.mkdtemp(dir=cwd)) / "out"
    wall, _ = run([sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--quiet", *flags, "--out", str(out)],
                  tree, cwd, **extra)
    stages = json.loads((out / "plan.json").read_text())["stages"]
    return {"wall [s]": wall, "planning [s]": sum(float(s["wall_time"]) for s in stages)}


def medians(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per key: the median of numbers, else the first run's value (and whether all runs agree)."""
    out: dict[str, Any] = {}
    for key in runs[0]:
        values = [r[key] for r in runs]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            out[key] = statistics.median(values)
            if len(values) > 1:
                out[key + " range"] = [min(values), max(values)]
        else:
            out[key] = values[0] if all(v == values[0] for v in values) else values
    return out


def export_tree(rev: str, into: Path) -> Path:
    """``rev``'s sources (``git archive``) in ``into``, with their kernels compiled (untimed)."""
    tree = into / f"tree-{rev.replace('/', '_')}"
    tree.mkdir()
    archive = subprocess.run(["git", "archive", rev, "planar_redundant", "urdf"], cwd=ROOT, capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    return tree


def warm(tree: Path, cwd: Path) -> None:
    """Bytecode written and numba's cache filled for ``tree``, as after ``make setup`` (untimed)."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "planar_redundant")], check=True,
                   capture_output=True)
    run([sys.executable, "-m", "planar_redundant", "warm-up"], tree, cwd)
    command(["--no-figures", "--no-html"], tree, cwd)
    command([], tree, cwd)  # the figures' and HTML's imports read from disk once
    script(PLAN, tree, cwd, "1")


# -- profile summary ---------------------------------------------------------------------------
def importtime(tree: Path, cwd: Path, module: str) -> list[tuple[str, float]]:
    """What ``import module`` spends (``python -X importtime``): the big dependencies (cumulative, at their
    first import) and this package's slowest own modules (self time)."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", f"import {module}"], cwd=cwd, env=_env(tree),
                          capture_output=True, text=True, timeout=600)
    cumulative: dict[str, float] = {}
    ours: dict[str, float] = {}
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+(\d+) \| *(\S+)", line)
        if m is None:
            continue
        self_us, cum_us, name = int(m.group(1)), int(m.group(2)), m.group(3)
        cumulative[name] = max(cumulative.get(name, 0.0), cum_us / 1e6)
        if name.startswith("planar_redundant"):
            ours[name] = self_us / 1e6
    rows = [(f"{name} (cumulative)", cumulative[name]) for name in
            ("numpy", "pinocchio", "coal", "numba", "scipy", "toppra", "matplotlib", "meshcat") if name in cumulative]
    rows.append(("planar_redundant's own modules (self time, summed)", sum(ours.values())))
    rows += [(f"{name} (self)", t) for name, t in sorted(ours.items(), key=lambda kv: -kv[1])[:6]]
    rows.append((f"total: import {module}", cumulative.get(module, float("nan"))))
    return rows


def cprofile(tree: Path, cwd: Path, flags: list[str]) -> list[tuple[str, float, float]]:
    """cProfile's top entries (cumulative) of one ``plan --path line`` command: (function, cumulative s, own s)."""
    prof = cwd / "cli.prof"
    out = Path(tempfile.mkdtemp(dir=cwd)) / "out"
    run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "planar_redundant", "plan", "--path", "line",
         "--quiet", *flags, "--out", str(out)], tree, cwd)
    import pstats

    stats = pstats.Stats(str(prof))
    rows = []
    for (filename, line, func), (_, _, tt, ct, _) in stats.stats.items():  # type: ignore[attr-defined]
        where = filename.split("site-packages/")[-1].split(str(tree) + "/")[-1]
        if where.startswith("<") or func.startswith("<"):
            continue
        rows.append((f"{where}:{line}({func})", ct, tt))
    rows.sort(key=lambda r: -r[1])
    keep = [r for r in rows if "planar_redundant" in r[0] or any(p in r[0] for p in ("matplotlib", "toppra", "numba", "meshcat", "pinocchio"))]
    return keep[:18]


# -- the table ----------------------------------------------------------------------------------
ROWS: list[tuple[str, str, str]] = [
    # key, what the user runs, target
    ("cli default", "`planar-redundant plan --path line` (defaults: figures, HTML)", "<= 1.5 s"),
    ("cli background", "the same, figures' background process forced on (`PLANAR_REDUNDANT_BACKGROUND=1`)", "<= 1.5 s"),
    ("cli quiet", "the same with `--no-figures --no-html`", "<= 0.8 s"),
    ("import", "`import planar_redundant`", "<= 0.3 s"),
    ("plan", "default plan (`gps+smooth`): first in a fresh process / warm", "first - warm <= 0.5 s / warm <= 80 ms"),
    ("retime", "first `pr.retime` in a process / the second", "<= 0.3 s / -"),
    ("post", "one post on the line: API warm / a first `--no-figures --no-html` command", "(the obstacles issue's)"),
]


def fmt(value: Any, digits: int = 3) -> str:
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per row and tree (median)")
    parser.add_argument("--warm-plans", type=int, default=15, help="warm plans per process for the warm median")
    parser.add_argument("--before", help="a git revision measured in the same run (e.g. main), or a directory holding one")
    parser.add_argument("--long", default="", help="comma-separated via-point counts for the pinv rows (e.g. 2000,20000,100000)")
    parser.add_argument("--long-before", default="", help="the via-point counts measured on --before (default: --long)")
    parser.add_argument("--cold", action="store_true", help="also the first plan and warm-up on an empty compilation cache")
    parser.add_argument("--background-row", action="store_true",
                        help="also the default command with the figures' background process forced on")
    parser.add_argument("--quick", action="store_true", help="one run of each row (smoke test)")
    parser.add_argument("--out", type=Path, help="write the report here (Markdown) and beside it the same as .json")
    args = parser.parse_args()
    if args.quick:
        args.repeat, args.warm_plans = 1, 2
    results: dict[str, Any] = {"load before": load(), "speed probe": speed_probe(), "repeat": args.repeat, "rows": {}}
    with tempfile.TemporaryDirectory(prefix="bench_cli-") as name:
        tmp = Path(name)
        trees = {"after (this tree)": ROOT}
        if args.before and Path(args.before).is_dir():  # a tree exported earlier (git archive REV | tar -x)
            trees = {f"before ({Path(args.before).name})": Path(args.before).resolve(), **trees}
        elif args.before:
            rev = subprocess.run(["git", "rev-parse", "--short", args.before], cwd=ROOT, capture_output=True, text=True,
                                 check=True).stdout.strip()
            trees = {f"before ({rev})": export_tree(args.before, tmp), **trees}
        for tree in trees.values():
            warm(tree, tmp)
        rows: dict[str, dict[str, list[dict[str, Any]]]] = {}

        def measure(key: str, make: Callable[[Path], dict[str, Any]]) -> None:
            for _ in range(args.repeat):  # interleaved: both trees see the same load
                for label, tree in trees.items():
                    rows.setdefault(key, {}).setdefault(label, []).append(make(tree))

        heavy = json.dumps(HEAVY)
        measure("import", lambda t: script(IMPORT, t, tmp, heavy))
        measure("cli quiet", lambda t: command(["--no-figures", "--no-html"], t, tmp))
        measure("cli default", lambda t: command([], t, tmp))
        if args.background_row:  # the figures' process forced on (it is used only when a core is idle)
            measure("cli background", lambda t: command([], t, tmp, PLANAR_REDUNDANT_BACKGROUND="1"))
        measure("plan", lambda t: script(PLAN, t, tmp, str(args.warm_plans)))
        measure("post", lambda t: {**script(POST_API, t, tmp),
                                   **{f"command {k}": v for k, v in command([*POST, "--no-figures", "--no-html"], t, tmp).items()}})
        for n in [int(x) for x in args.long.split(",") if x]:
            before_n = args.long_before.split(",") if args.long_before else args.long.split(",")
            for label, tree in trees.items():
                if label.startswith("before") and str(n) not in before_n:
                    continue
                rows.setdefault(f"pinv {n}", {}).setdefault(label, []).append(script(PINV, tree, tmp, str(n), str(tmp / "long.json")))
        if args.cold:  # this tree only (minutes each; the kernels compiled are the same before and after)
            for label, tree in list(trees.items())[-1:]:
                cache = Path(tempfile.mkdtemp(dir=tmp))
                rows.setdefault("cold plan", {}).setdefault(label, []).append(
                    command(["--no-figures", "--no-html"], tree, tmp, NUMBA_CACHE_DIR=str(cache)))
                cache = Path(tempfile.mkdtemp(dir=tmp))
                wall, _ = run([sys.executable, "-m", "planar_redundant", "warm-up"], tree, tmp, NUMBA_CACHE_DIR=str(cache))
                rows.setdefault("cold warm-up", {}).setdefault(label, []).append({"wall [s]": wall})
        results["rows"] = {key: {label: medians(runs) for label, runs in per.items()} for key, per in rows.items()}
        floors = {}
        for label, modules in {
            "python -c pass (interpreter)": "",
            "numpy": "numpy",
            "pinocchio (+ numpy, coal)": "pinocchio",
            "numba (+ numpy)": "numba",
            "toppra (+ numpy, scipy)": "toppra",
            "matplotlib Figure + Agg": "matplotlib.figure,matplotlib.backends.backend_agg",
            "meshcat": "meshcat",
            "scipy.optimize": "scipy.optimize",
        }.items():
            runs = []
            for _ in range(args.repeat):
                if modules:
                    runs.append(script(FLOOR, ROOT, tmp, modules)["import [s]"])
                else:  # the interpreter's own start and exit, wall
                    runs.append(run([sys.executable, "-c", "pass"], ROOT, tmp)[0])
            floors[label] = statistics.median(runs)
        floors["numba + its first cached kernel call (numba's registries)"] = statistics.median(
            script(FLOOR_NUMBA, ROOT, tmp)["import [s]"] for _ in range(args.repeat)
        )
        results["floors"] = floors
        phases_dir = Path(tempfile.mkdtemp(dir=tmp))
        results["phases"] = script(PHASES, ROOT, tmp, str(phases_dir))
        results["importtime cli"] = importtime(ROOT, tmp, "planar_redundant.cli")
        results["cprofile default"] = cprofile(ROOT, tmp, [])
    results["load after"] = load()
    results["trees"] = list(trees)
    text = report(results)
    print(text, end="")
    if args.out is not None:
        write_report(text, args.out)
        args.out.with_suffix(".json").write_text(json.dumps(results, indent=1) + "\n")


def report(r: dict[str, Any]) -> str:
    trees = r["trees"]
    rows = r["rows"]
    lines = [
        "# The user's run (issue 27): every row, before and after, in one run",
        "",
        *provenance(),
        f"- load average before: {r['load before']}, after: {r['load after']}; speed probe: {r['speed probe']}; "
        f"median of {r['repeat']} fresh process(es) per row and tree, interleaved",
        "",
        "| what the user runs | " + " | ".join(trees) + " | target |",
        "|---|" + "---|" * len(trees) + "---|",
    ]

    def cell(key: str, label: str, *fields: str, digits: int = 3) -> str:
        row = rows.get(key, {}).get(label)
        if row is None:
            return "-"
        return " / ".join(f"{row[f]:.{digits}f}" for f in fields) + " s"

    for key, what, target in ROWS:
        if key not in rows and key != "retime":
            continue
        fields = {
            "cli default": ("wall [s]",),
            "cli background": ("wall [s]",),
            "cli quiet": ("wall [s]",),
            "import": ("import [s]",),
            "plan": ("first plan [s]", "warm plan [s]"),
            "retime": ("first retime [s]", "second retime [s]"),
            "post": ("warm post plan [s]", "command wall [s]"),
        }[key]
        source = "plan" if key == "retime" else key
        lines.append(f"| {what} | " + " | ".join(cell(source, t, *fields) for t in trees) + f" | {target} |")
    for key in sorted((k for k in rows if k.startswith("pinv ")), key=lambda k: int(k.split()[1])):
        n = int(key.split()[1])
        parts = []
        for t in trees:
            row = rows[key].get(t)
            parts.append("-" if row is None else
                         f"{row['plan [s]']:.2f} s, {row['peak RSS [MB]']:.0f} MB; plan.json {row['plan.json [MB]']:.1f} MB in {row['save [s]']:.2f} s")
        lines.append(f"| {n:,} via points with `pinv`: plan, peak memory; plan.json | " + " | ".join(parts)
                     + f" | {'linear in n, < 500 MB' if n >= 100000 else 'linear in n'} |")
    if "cold plan" in rows:
        lines.append("| first `--no-figures --no-html` command on an empty compilation cache | "
                     + " | ".join(cell("cold plan", t, "wall [s]", digits=1) for t in trees) + " | <= 10 s of compilation |")
        lines.append("| `planar-redundant warm-up` on an empty compilation cache | "
                     + " | ".join(cell("cold warm-up", t, "wall [s]", digits=1) for t in trees) + " | - |")
    lines += ["", "Planning inside the commands (the plan's stages' own time, median):", "",
              "| command | " + " | ".join(trees) + " |", "|---|" + "---|" * len(trees)]
    for key in ("cli default", "cli background", "cli quiet"):
        if key in rows:
            lines.append(f"| {key} | " + " | ".join(cell(key, t, "planning [s]") for t in trees) + " |")
    lines.append("| post command | " + " | ".join(cell("post", t, "command planning [s]") for t in trees) + " |")
    lines += ["", "The default plan's warm stages (median, seconds) and results:", "",
              "| | " + " | ".join(trees) + " |", "|---|" + "---|" * len(trees)]
    plan_keys = sorted({k for t in trees for k in rows["plan"].get(t, {}) if not k.endswith(" range")})
    for k in plan_keys:
        if k.startswith(("first plan", "warm plan", "first retime", "second retime")):
            continue
        lines.append(f"| {k} | " + " | ".join(fmt(rows["plan"].get(t, {}).get(k, "-"), 4) for t in trees) + " |")
    lines.append("| `import planar_redundant` loads | " + " | ".join(
        ", ".join(rows["import"][t]["loaded"]) or "none of " + ", ".join(HEAVY) for t in trees) + " |")
    lines += ["", "## Floors (this tree's interpreter, each imported alone in a fresh process, median)", "",
              "| import | time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.3f} |" for k, v in r["floors"].items()]
    f, after = r["floors"], rows["plan"].get(trees[-1], {})
    if "warm plan [s]" in after:
        floor = (f["python -c pass (interpreter)"] + f["pinocchio (+ numpy, coal)"]
                 + f["numba + its first cached kernel call (numba's registries)"] + after["warm plan [s]"])
        lines += ["", f"Floor of `plan --no-figures --no-html` in one process: the interpreter, Pinocchio, numba with its "
                  f"first kernel and the warm plan = {floor:.3f} s (before any URDF, path, file or message)."]
    lines += ["", "## Where the time goes (this tree)", "",
              "One default command's work, phase by phase in one interpreter (figures and HTML sequential here; "
              "the command overlaps them):", "", "| phase | time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.3f} |" for k, v in r["phases"].items()]
    lines += ["", "`python -X importtime -c \"import planar_redundant.cli\"`: cumulative time of the largest top-level "
              "packages (their first import), and this package's own modules:", "", "| package | time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.3f} |" for k, v in r["importtime cli"]]
    lines += ["", "cProfile of one default `plan --path line` command (cumulative; this package and the big dependencies; "
              "the figures' process is not in it):", "", "| function | cumulative [s] | own [s] |", "|---|---|---|"]
    lines += [f"| `{f}` | {ct:.3f} | {tt:.3f} |" for f, ct, tt in r["cprofile default"]]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
