#!/usr/bin/env python
"""Benchmark: HTML export and headless rendering of the paper's two plans (issue 5).

For the paper's line and circle planned with ``gps`` (seed 0, the paper's weights and
start), this measures, as the median of ``--repeat`` runs:

* ``export_html``        the whole export: private meshcat server start, scene,
                         animation, static HTML, atomic write, server end;
* ``viewer.export_html`` the same on a viewer that is already running (no server start);
* ``render``             headless Chromium (SwiftShader) opening the file and taking a
                         screenshot after 6 s of virtual time (past the 5 s path);

and, measured in the same run as peers for the ratios, the meshcat server's start
and end alone, headless Chromium screenshotting an empty page, and the planning of
the path itself. Benchmarks are not tests: nothing here asserts on time. Run::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_viz.py [--repeat 3]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_viz.py --quick      # one run each (smoke test)
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import planar_redundant as pr  # noqa: E402
from planar_redundant.viz.server import MeshcatServer, terminate_process_group  # noqa: E402


def median_time(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def screenshot(browser: str, url: str, png: FsPath, budget_ms: int) -> None:
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        command = [
            browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
            f"--virtual-time-budget={budget_ms}", f"--screenshot={png}", "--window-size=800,600",
            "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
            f"--user-data-dir={profile}", url,
        ]  # fmt: skip
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            process.wait(timeout=180)
        finally:
            terminate_process_group(process)
    if not png.is_file():
        raise RuntimeError(f"Chromium wrote no screenshot of {url}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement (median)")
    parser.add_argument("--quick", action="store_true", help="one run of each measurement (smoke test)")
    args = parser.parse_args()
    if args.quick:
        args.repeat = 1
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    robot = pr.PlanarRobot.default()
    cases = [("line", pr.paper.line_path(), pr.paper.LINE_WEIGHTS), ("circle", pr.paper.circle_path(), pr.paper.CIRCLE_WEIGHTS)]
    with tempfile.TemporaryDirectory(prefix="bench_viz-") as tmp:
        out = FsPath(tmp)
        # Warm up the imports (meshcat, Pinocchio's viewer), which only the first export pays.
        warm = pr.plan(robot, pr.paper.line_path(), "analytic")
        pr.viz.export_html(robot, warm, out / "warm.html")
        server_s = median_time(lambda: MeshcatServer.start().close(), args.repeat)
        blank_s = None
        if browser:
            blank = out / "blank.html"
            blank.write_text("<!DOCTYPE html><html><body></body></html>", encoding="utf-8")
            blank_s = median_time(lambda: screenshot(browser, blank.as_uri(), out / "blank.png", 6000), args.repeat)
        print(f"peers: meshcat server start + end {server_s:.3f} s"
              + (f"; Chromium screenshot of an empty page {blank_s:.3f} s" if blank_s is not None else "; Chromium not found"))
        print()
        print("| path | plan [s] | export_html [s] | viewer.export_html [s] | HTML [kB] | render [s] | export / server start | render / empty page |")
        print("|---|---|---|---|---|---|---|---|")
        for name, path, weights in cases:
            start = time.perf_counter()
            plan = pr.plan(robot, path, "gps", weights=weights, q_init=pr.paper.Q_INIT, seed=0)
            plan_s = time.perf_counter() - start
            html = out / f"{name}.html"
            export_s = median_time(lambda plan=plan, html=html: pr.viz.export_html(robot, plan, html), args.repeat)
            with pr.viz.Viewer(robot, quiet=True) as viewer:
                viewer.show(plan)
                warm_export_s = median_time(lambda plan=plan, viewer=viewer, html=html: viewer.export_html(html, plan), args.repeat)
            size_kb = html.stat().st_size / 1e3
            render = "-"
            render_ratio = "-"
            if browser:
                render_s = median_time(lambda html=html, name=name: screenshot(browser, html.as_uri(), out / f"{name}.png", 6000), args.repeat)
                render = f"{render_s:.3f}"
                render_ratio = f"{render_s / blank_s:.2f}"
            print(f"| {name} | {plan_s:.3f} | {export_s:.3f} | {warm_export_s:.3f} | {size_kb:.0f} | {render} | {export_s / server_s:.2f} | {render_ratio} |")


if __name__ == "__main__":
    main()
