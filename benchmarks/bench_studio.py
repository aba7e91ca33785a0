"""Studio latency: from releasing a drag in the page to the updated drawing, in a real browser.

Starts ``planar-redundant studio`` on a free port, drives the system Chromium with
playwright (real pointer drags of the line's end handle, each a few millimetres), and reads
the page's own measure: ``performance.now()`` at the pointer release to the second animation
frame after the new plan is drawn (``window.studio.latencies``). Two scenes on the paper's arm
and line, method ``gps``: without obstacles, and with three circular obstacles (one in the
arm's way, clearance 0.01 m). The first drags after loading a scene warm it up and are not
counted. Writes ``benchmarks/results/bench_studio.json`` and ``.md``.

    python benchmarks/bench_studio.py [--drags 12] [--quick]

tests/test_studio_browser.py runs :func:`measure` too (without asserting on times).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
CHROMIUM = "/usr/bin/chromium"
#: Chromium's flags: no sandbox (root), nothing fetched from the network, a fresh profile each time.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
#: Three obstacles for the second scene: the one the paper's line plan runs its links through, two aside.
OBSTACLES = [
    {"type": "circle", "center": [-0.042, 0.603], "radius": 0.04},
    {"type": "circle", "center": [0.55, -0.35], "radius": 0.06},
    {"type": "circle", "center": [-0.5, -0.45], "radius": 0.05},
]


def launch(playwright: Any, profile: str | Path) -> Any:
    """A persistent Chromium context on the system browser, in a new empty profile directory."""
    return playwright.chromium.launch_persistent_context(
        str(profile),
        executable_path=CHROMIUM,
        headless=True,
        args=CHROMIUM_ARGS,
        viewport={"width": 1400, "height": 860},
        bypass_csp=True,  # playwright's wait_for_function evaluates strings; the page's CSP forbids that
        accept_downloads=True,
    )


def open_page(context: Any, url: str, timeout_ms: float = 600_000) -> Any:
    """Open the studio and wait for its first plan to be drawn."""
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.errors = errors  # type: ignore[attr-defined]
    page.goto(url)
    page.wait_for_function(
        "() => window.studio && window.studio.plans >= 1 && window.studio.drawn >= 1", timeout=timeout_ms
    )
    return page


def screen(page: Any, point: list[float] | tuple[float, float]) -> tuple[float, float]:
    """Page pixel coordinates of a plane point [m] (the editor's own mapping)."""
    x, y = page.evaluate("(p) => screenOf(p)", list(point))
    return float(x), float(y)


def drawn(page: Any) -> int:
    return int(page.evaluate("() => window.studio.drawn"))


def wait_drawn(page: Any, before: int, timeout_ms: float = 120_000) -> None:
    """Until the page has drawn the answer to its latest request, issued after ``before``."""
    page.wait_for_function(
        "(n) => window.studio.drawn > n && window.studio.drawn === window.studio.requested && !window.studio.dragging",
        arg=before,
        timeout=timeout_ms,
    )


def drag(
    page: Any, start: list[float] | tuple[float, float], end: list[float] | tuple[float, float], steps: int = 6
) -> None:
    """A real pointer drag from plane point ``start`` to ``end`` [m]; returns once the answer to the release is drawn."""
    before = drawn(page)
    x0, y0 = screen(page, start)
    x1, y1 = screen(page, end)
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x1, y1, steps=steps)
    page.mouse.up()
    wait_drawn(page, before)


def load_scene(page: Any, filename: str | Path) -> None:
    """Load a scene file through the page's file input; returns once its plan is drawn."""
    before = drawn(page)
    page.set_input_files("#load-scene", str(filename))
    wait_drawn(page, before)


def line_end(page: Any) -> list[float]:
    return list(page.evaluate("() => window.studio.scene.path.shape.end"))


def measure(
    page: Any, drags: int, warm: int = 2, step: float = 0.01, planning: list[float] | None = None
) -> list[float]:
    """Latencies [ms] of ``drags`` drags of the line's end (after ``warm`` uncounted ones), alternating +-``step`` [m].

    ``planning`` receives each drawn plan's ``pr.plan`` call time, measured in the worker [ms].
    """
    latencies = []
    for k in range(warm + drags):
        end = line_end(page)
        target = [end[0] + (step if k % 2 == 0 else -step), end[1]]
        count = int(page.evaluate("() => window.studio.latencies.length"))
        drag(page, end, target)
        page.wait_for_function("(n) => window.studio.latencies.length > n", arg=count)
        if k >= warm:
            latencies.append(float(page.evaluate("() => window.studio.latencies[window.studio.latencies.length - 1]")))
            if planning is not None:
                planning.append(float(page.evaluate("() => window.studio.plan.timing.plan_ms")))
    return latencies


def scene_with_obstacles(page: Any, clearance: float = 0.01) -> dict[str, Any]:
    scene = page.evaluate("() => sceneDocument()")
    scene["obstacles"] = OBSTACLES
    scene["options"]["clearance"] = clearance
    return scene


def start_studio() -> tuple[subprocess.Popen[str], str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "planar_redundant", "studio", "--no-browser", "--port", "0"],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    return proc, line.split("studio at ", 1)[1].split()[0]


def summary(values: list[float]) -> dict[str, float]:
    ordered = sorted(values)
    return {
        "n": len(values),
        "median_ms": statistics.median(values),
        "p90_ms": ordered[min(len(ordered) - 1, round(0.9 * (len(ordered) - 1)))],
        "max_ms": max(values),
        "min_ms": min(values),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--drags", type=int, default=12, help="counted drags per scene (default 12)")
    parser.add_argument("--quick", action="store_true", help="3 drags per scene, results not written")
    parser.add_argument("--out", type=Path, default=RESULTS / "bench_studio.json")
    args = parser.parse_args()
    drags = 3 if args.quick else args.drags
    from playwright.sync_api import sync_playwright

    proc, url = start_studio()
    rows = {}
    try:
        with sync_playwright() as pw, tempfile.TemporaryDirectory(prefix="studio-profile-") as profile:
            context = launch(pw, profile)
            try:
                page = open_page(context, url)
                planning: list[float] = []
                rows["line, no obstacles"] = summary(measure(page, drags, planning=planning))
                rows["line, no obstacles"]["plan_median_ms"] = statistics.median(planning)
                with tempfile.TemporaryDirectory() as tmp:
                    scene = Path(tmp) / "scene.json"
                    scene.write_text(json.dumps(scene_with_obstacles(page)))
                    load_scene(page, scene)
                planning = []
                rows["line, 3 obstacles, clearance 0.01 m"] = summary(measure(page, drags, planning=planning))
                rows["line, 3 obstacles, clearance 0.01 m"]["plan_median_ms"] = statistics.median(planning)
            finally:
                context.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(30)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    record = {
        "what": "drag release to updated drawing in the studio page [ms], the paper's arm and line, method gps, warm",
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, load average {load:.1f}",
        "browser": CHROMIUM + " (headless, SwiftShader)",
        "targets_ms": {"line, no obstacles": 150, "line, 3 obstacles, clearance 0.01 m": 1000},
        "rows": rows,
    }
    lines = [
        "| scene | drags | median [ms] | p90 [ms] | max [ms] | of which pr.plan, median [ms] | target [ms] |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, row in rows.items():
        target = record["targets_ms"][name]
        lines.append(
            f"| {name} | {row['n']} | {row['median_ms']:.0f} | {row['p90_ms']:.0f} | {row['max_ms']:.0f} "
            f"| {row['plan_median_ms']:.0f} | {target} |"
        )
    table = "\n".join(lines)
    print(table)
    print(f"\n{record['date']}, {record['machine']}")
    if not args.quick:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(record, indent=1) + "\n")
        args.out.with_suffix(".md").write_text(
            f"Studio latency, {record['date']}, {record['machine']}, {record['browser']}.\n\n{table}\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
