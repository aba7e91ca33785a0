"""README figures generated from the committed results files (benchmarks/results/), never typed by hand.

Each figure is a block of README.md between ``<!-- figures:NAME -->`` and ``<!-- /figures:NAME -->``,
rebuilt here from a results file. ``python benchmarks/readme_figures.py`` rewrites the blocks
(``make readme-figures``); ``--check`` exits 1 naming the blocks that differ (tests/test_readme_figures.py
runs it). Re-run a benchmark, then this script: the README follows its results file.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
README = ROOT / "README.md"


def read_table(name: str, first_column: str) -> list[dict[str, str]]:
    """The first markdown table of ``results/name`` whose header starts with ``| first_column |``."""
    lines = (RESULTS / name).read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith(f"| {first_column} |"):
            head = [c.strip() for c in line.strip("|").split("|")]
            rows = []
            for row in lines[i + 2 :]:
                if not row.startswith("|"):
                    break
                rows.append(dict(zip(head, (c.strip() for c in row.strip("|").split("|")), strict=True)))
            return rows
    raise KeyError(f"{name}: no table starting with column {first_column!r}")


def read_line(name: str, pattern: str) -> re.Match[str]:
    """The first match of ``pattern`` in ``results/name``."""
    match = re.search(pattern, (RESULTS / name).read_text())
    if match is None:
        raise KeyError(f"{name}: nothing matches {pattern!r}")
    return match


def _slope(x: list[float], y: list[float]) -> float:
    """Least-squares slope of log y against log x."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scaling() -> str:
    rows = read_table("scaling.md", "sweep")

    def cells(sweep: str, method: str, key: str) -> tuple[list[float], list[float]]:
        picked = [r for r in rows if r["sweep"] == sweep and r["method"] == method]
        return [float(r[key]) for r in picked], [float(r["time [s]"]) for r in picked]

    gps_points, pinv_points, gps_joints = cells("points", "gps", "n_points"), cells("points", "pinv", "n_points"), cells("joints", "gps", "n_joints")
    on_target = all(r["on target"] == "yes" for r in rows)
    big = {r["method"]: float(r["time [s]"]) for r in rows if r["sweep"] == "points" and r["n_points"] == "2000"}
    joints = ", ".join(f"{int(n)}" for n in gps_joints[0])
    return (
        f"Plan time grows as (via points)^{_slope(*gps_points):.2f} with `gps` and ^{_slope(*pinv_points):.2f} with `pinv` "
        f"(log-log slope over {', '.join(str(int(n)) for n in gps_points[0])} via points), and as "
        f"(joints)^{_slope(*gps_joints):.2f} with `gps` over {joints} links; "
        f"{'every' if on_target else '**not** every'} cell reaches E_e <= 1e-12 m per 20 via points. "
        f"2000 via points take {big['gps']:.2f} s with `gps` and {big['pinv']:.2f} s with `pinv`."
    )


def planner_table() -> str:
    rows = read_table("bench_planner.md", "path")
    probe = read_line("bench_planner.md", r"load average \(1/5/15 min\) at start: ([\d.]+)/.*speed probe .*?: ([\d.]+) ms")
    seeds = read_line("bench_planner.md", r"seeds (\d+)\.\.(\d+)")
    n_seeds = int(seeds.group(2)) - int(seeds.group(1)) + 1
    out = [
        f"In that run (load average {probe.group(1)}, speed probe {probe.group(2)} ms; {n_seeds} seeds per solver, "
        "medians over them), every row of the results file:",
        "",
        "| path | solver | formulation | E_e [m] (median) | E_e [m] (worst) | E_e <= 1e-12 m | D_j [rad^2] | evaluations "
        "| time [s] | time / ours (sequential) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        d_j = float(r["D_j [rad^2]"])
        out.append(
            f"| {r['path']} | {r['solver']} | {r['formulation']} | {r['E_e [m] (median)']} | {r['E_e [m] (worst)']} "
            f"| {r['success']} | {d_j:.3g} | {r['evaluations']} | {r['time [s]']} | {r['ratio vs ours (seq.)']} |"
        )
    return "\n".join(out)


def study_probe() -> str:
    load = read_line("bench_study.md", r"load average before: ([\d.]+)/")
    probe = read_line("bench_study.md", r"capacity probe: a pure-Python loop ran ([\d.]+)x faster on (\d+) processes")
    return f"load average {load.group(1)}, and the capacity probe found {probe.group(1)}x on {probe.group(2)} processes."


#: block name -> generator
FIGURES: dict[str, Callable[[], str]] = {
    "scaling": scaling,
    "planner-table": planner_table,
    "study-probe": study_probe,
}


def render(text: str) -> tuple[str, list[str]]:
    """``(new_text, changed)``: README text with every block regenerated, and the names of those that changed."""
    changed = []
    for name, make in FIGURES.items():
        pattern = re.compile(rf"(<!-- figures:{re.escape(name)} -->\n)(.*?)(\n<!-- /figures:{re.escape(name)} -->)", re.S)
        match = pattern.search(text)
        if match is None:
            raise KeyError(f"README.md has no block <!-- figures:{name} --> ... <!-- /figures:{name} -->")
        body = make()
        if match.group(2) != body:
            changed.append(name)
        text = text[: match.start(2)] + body + text[match.end(2) :]
    return text, changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if a README block differs from its results file")
    args = parser.parse_args(argv)
    text = README.read_text()
    new, changed = render(text)
    if args.check:
        for name in changed:
            print(f"README.md block {name!r} differs from benchmarks/results/ (run python benchmarks/readme_figures.py)")
        return 1 if changed else 0
    if changed:
        README.write_text(new)
    print(f"README.md: {len(changed)} of {len(FIGURES)} figure blocks rewritten ({', '.join(changed) or 'none'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
