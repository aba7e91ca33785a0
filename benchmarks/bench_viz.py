#!/usr/bin/env python
"""Benchmark: what a plan's figures and playback HTML cost, and headless rendering (issues 5 and 11).

Part 1, the outputs of ``planar-redundant plan`` (issue 11). For the paper's line planned
with ``gps`` (seed 0), each measurement runs in a fresh Python process, as the command
pays it (imports included), and is the median of ``--repeat`` processes:

* ``figures``  ``import planar_redundant.viz.plots``, ``paper_figures([plan], robot)`` and
               ``.save(dir)`` (3 figures, PNG at 150 dpi + SVG), split into import /
               create / save;
* ``html``     ``import planar_redundant.viz`` and ``export_html(robot, plan, file)``.

Each is measured twice in the same run: as it is now, and the way it was before issue 11
(kept callable here): figures saved with one full ``savefig`` per format (the constrained
layout solved again for each) and mathtext log labels; the HTML through a private meshcat
server (start, scene, animation, ``static_html()``, end). Both write the same files.

Part 2, the paper's line and circle (issue 5): ``export_html`` in this process (warm
imports), the page's size, and headless Chromium (SwiftShader) opening it and taking a
screenshot after 6 s of virtual time (past the 5 s path), with Chromium on an empty page
as the peer. Benchmarks are not tests: nothing here asserts on time. Run::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_viz.py [--repeat 5]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_viz.py --quick      # one run each (smoke test)
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import planar_redundant as pr  # noqa: E402
from benchmarks._report import load, provenance, speed_probe  # noqa: E402

VARIANTS = ("figures", "figures-before", "html", "html-before")


def median_time(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


# -- part 1: one fresh process per measurement ----------------------------------------------------


def _legacy_save(figures, directory: Path, formats=("png", "svg"), dpi: float = 150) -> None:
    """PaperFigures.save before issue 11: one savefig per format, each solving the layout again."""
    import io

    from planar_redundant._io import atomic_write_bytes

    for name, fig in figures.figures.items():
        for fmt in formats:
            buffer = io.BytesIO()
            fig.savefig(buffer, format=fmt, dpi=dpi)
            atomic_write_bytes(directory / f"{name}.{fmt}", buffer.getvalue())


def _legacy_export(robot, plan, filename: Path) -> None:
    """export_html before issue 11: the scene built on a private meshcat server, read back with static_html()."""
    from planar_redundant._io import atomic_write_text

    with pr.viz.Viewer(robot, quiet=True) as viewer:
        viewer.animate(plan, play=True, loop=True)
        atomic_write_text(filename, viewer.static_html())


def child(variant: str, plan_file: str, out: str) -> None:
    """One measurement in this (fresh) process; prints its times [s] as JSON."""
    robot = pr.PlanarRobot.default()
    plan = pr.Plan.load(plan_file)
    out_dir = Path(out)
    t0 = time.perf_counter()
    if variant.startswith("figures"):
        import planar_redundant.viz.plots as plots

        t1 = time.perf_counter()
        figures = plots.paper_figures([plan], robot)
        if variant == "figures-before":
            from matplotlib.ticker import LogFormatterSciNotation

            for fig in figures.figures.values():
                for ax in fig.axes:
                    if ax.get_label() == "tracking_error":  # matplotlib's own (mathtext) log labels
                        ax.yaxis.set_major_formatter(LogFormatterSciNotation())
                        ax.yaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False))
        t2 = time.perf_counter()
        if variant == "figures":
            figures.save(out_dir)
        else:
            _legacy_save(figures, out_dir)
    else:
        import planar_redundant.viz  # noqa: F401  (timed: the import is part of the cost)

        t1 = t2 = time.perf_counter()
        if variant == "html":
            pr.viz.export_html(robot, plan, out_dir / "playback.html")
        else:
            _legacy_export(robot, plan, out_dir / "playback.html")
    t3 = time.perf_counter()
    print(json.dumps({"total": t3 - t0, "import": t1 - t0, "create": t2 - t1, "write": t3 - t2}))


def run_child(variant: str, plan_file: Path, out: Path) -> dict[str, float]:
    out.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, __file__, "--child", variant, str(plan_file), str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"{variant} failed: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def part1(plan: pr.Plan, tmp: Path, repeat: int) -> list[str]:
    plan_file = plan.save(tmp / "plan.json")
    runs: dict[str, list[dict[str, float]]] = {v: [] for v in VARIANTS}
    for k in range(repeat):  # interleaved, so that a change of machine speed hits every variant alike
        for variant in VARIANTS:
            runs[variant].append(run_child(variant, plan_file, tmp / f"{variant}-{k}"))
    sizes = {v: sum(f.stat().st_size for f in (tmp / f"{v}-0").iterdir()) / 1e3 for v in VARIANTS}

    def med(variant: str, key: str) -> float:
        return statistics.median(r[key] for r in runs[variant])

    lines = [
        "| output | way | import [s] | create [s] | write [s] | total [s] | files [kB] |",
        "|---|---|---|---|---|---|---|",
    ]
    for variant in VARIANTS:
        what, _, before = variant.partition("-")
        way = (
            "before (savefig per format, mathtext)"
            if what == "figures" and before
            else "before (meshcat server)"
            if before
            else "now"
        )
        lines.append(
            f"| {what} | {way} | {med(variant, 'import'):.3f} | {med(variant, 'create'):.3f} | {med(variant, 'write'):.3f} | "
            f"{med(variant, 'total'):.3f} | {sizes[variant]:.0f} |"
        )
    lines.append("")
    for what in ("figures", "html"):
        lines.append(
            f"- {what}: now / before = {med(what, 'total') / med(what + '-before', 'total'):.2f} "
            f"(write alone {med(what, 'write') / med(what + '-before', 'write'):.2f})"
        )
    return lines


# -- part 2: rendering in Chromium -------------------------------------------------------------------


def screenshot(browser: str, url: str, png: Path, budget_ms: int) -> None:
    from planar_redundant.viz.server import (
        terminate_process_group,
    )  # not at the top: part 1's processes time that import

    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        command = [
            browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
            f"--virtual-time-budget={budget_ms}", f"--screenshot={png}", "--window-size=800,600",
            "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
            f"--user-data-dir={profile}", url,
        ]  # fmt: skip
        process = subprocess.Popen(
            command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
        try:
            process.wait(timeout=180)
        finally:
            terminate_process_group(process)
    if not png.is_file():
        raise RuntimeError(f"Chromium wrote no screenshot of {url}")


def part2(robot: pr.PlanarRobot, plans: dict[str, pr.Plan], out: Path, repeat: int) -> list[str]:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    pr.viz.export_html(robot, plans["line"], out / "warm.html")  # imports and the viewer's JavaScript, once
    blank_s = None
    if browser:
        blank = out / "blank.html"
        blank.write_text("<!DOCTYPE html><html><body></body></html>", encoding="utf-8")
        blank_s = median_time(lambda: screenshot(browser, blank.as_uri(), out / "blank.png", 6000), repeat)
    lines = [
        "Chromium screenshot of an empty page: "
        + (f"{blank_s:.3f} s" if blank_s is not None else "Chromium not found"),
        "",
        "| path | export_html [s] | HTML [kB] | render [s] | render / empty page |",
        "|---|---|---|---|---|",
    ]
    for name, plan in plans.items():
        html = out / f"{name}.html"
        export_s = median_time(lambda plan=plan, html=html: pr.viz.export_html(robot, plan, html), repeat)
        size_kb = html.stat().st_size / 1e3
        render = ratio = "-"
        if browser:
            render_s = median_time(
                lambda html=html, name=name: screenshot(browser, html.as_uri(), out / f"{name}.png", 6000), repeat
            )
            render, ratio = f"{render_s:.3f}", f"{render_s / blank_s:.2f}"
        lines.append(f"| {name} | {export_s:.3f} | {size_kb:.0f} | {render} | {ratio} |")
    return lines


def main() -> None:
    if len(sys.argv) == 5 and sys.argv[1] == "--child":
        child(*sys.argv[2:])
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per measurement (median)")
    parser.add_argument("--quick", action="store_true", help="one run of each measurement (smoke test)")
    args = parser.parse_args()
    if args.quick:
        args.repeat = 1
    robot = pr.PlanarRobot.default()
    plans = {
        "line": pr.plan(
            robot, pr.paper.line_path(), "gps", weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0
        ),
        "circle": pr.plan(
            robot, pr.paper.circle_path(), "gps", weights=pr.paper.CIRCLE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0
        ),
    }
    report = ["# bench_viz", "", *provenance(), f"- load average at start: {load()}; speed probe: {speed_probe()}", ""]
    with tempfile.TemporaryDirectory(prefix="bench_viz-") as tmp:
        out = Path(tmp)
        report += ["## Figures and HTML of one plan (the line, gps), fresh process each", ""]
        report += part1(plans["line"], out / "part1", args.repeat)
        report += ["", "## Export and rendering of the paper's plans", ""]
        report += part2(robot, plans, out, args.repeat)
    report += ["", f"- load average at end: {load()}; speed probe: {speed_probe()}"]
    print("\n".join(report))


if __name__ == "__main__":
    main()
