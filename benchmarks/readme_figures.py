"""README and documentation figures generated from the committed results files (benchmarks/results/), never typed by hand.

Each figure is a block between ``<!-- figures:NAME -->`` and ``<!-- /figures:NAME -->`` in README.md or
in a page of docs/ (``docs/**/*.md``), wherever it lives, rebuilt here from a results file.
``python benchmarks/readme_figures.py`` rewrites the blocks (``make readme-figures``); ``--check`` exits 1
naming the blocks that differ (tests/test_readme_figures.py runs it). Every generator's block must occur
somewhere (a block moved between pages is found where it now is), and a block whose name has no generator is
an error, not silently left alone. Re-run a benchmark, then this script: the pages follow its results file.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
README = ROOT / "README.md"
DOCS = ROOT / "docs"


def documents() -> list[Path]:
    """README.md and every Markdown page of docs/, in a fixed order."""
    return [README, *sorted(p for p in DOCS.rglob("*.md") if p.is_file())]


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


def scaling() -> str:
    rows = read_table("scaling.md", "sweep")
    slopes = {r["method"]: r for r in read_table("scaling.md", "method")}  # the benchmark's own fits

    def slope(method: str, key: str) -> str:
        return slopes[method][key].split(" ")[0]

    points = sorted({int(r["n_points"]) for r in rows if r["sweep"] == "points"})
    joints = sorted({int(r["n_joints"]) for r in rows if r["sweep"] == "joints"})
    on_target = all(r["on target"] == "yes" for r in rows)
    big = {r["method"]: float(r["time [s]"]) for r in rows if r["sweep"] == "points" and r["n_points"] == str(points[-1])}
    via, jo = "slope in via points (time ~ n^s)", "slope in joints"
    return (
        f"Plan time grows as (via points)^{slope('gps', via)} with `gps` and ^{slope('pinv', via)} with `pinv` "
        f"(log-log slope over {', '.join(map(str, points))} via points), and as "
        f"(joints)^{slope('gps', jo)} with `gps` over {', '.join(map(str, joints))} links; "
        f"{'every' if on_target else '**not** every'} cell reaches E_e <= 1e-12 m per 20 via points. "
        f"{points[-1]} via points take {big['gps']:.2f} s with `gps` and {big['pinv']:.2f} s with `pinv`."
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


def motion() -> str:
    dev = {(r["case"], r["method"], r["bound [mm]"]): r for r in read_table("bench_motion.md", "case")}
    timing = {r["case"]: r for r in _second_table("bench_motion.md", "case")}
    insertion = [float(r["insertion [ms]"]) for k, r in dev.items() if k[2] == "0.1"]
    line, circle, ten = timing["paper line"], timing["paper circle"], timing["10-link line"]
    cases = (line, circle, ten)
    share = sorted(int(r["time with a limit >= 90 %"].rstrip(" %")) for r in cases)
    ms = sorted(float(r["retime [ms]"]) for r in cases)
    rv = max(float(r["max qd / v_max"]) for r in cases)
    ra = max(float(r["max qdd / a_max"]) for r in cases)
    return (
        f"1 mm the default plan needs {dev[('paper line', 'gps+smooth', '1')]['inserted']} inserted via points on the paper's line "
        f"(deviation {float(dev[('paper line', 'gps+smooth', '1')]['deviation at 1 kHz [mm]']):.2f} mm) and "
        f"{dev[('paper circle', 'gps+smooth', '1')]['inserted']} on the circle "
        f"({float(dev[('paper circle', 'gps+smooth', '1')]['deviation at 1 kHz [mm]']):.2f} mm); the paper's `gps` needs "
        f"{dev[('paper line', 'gps', '1')]['inserted']} and {dev[('paper circle', 'gps', '1')]['inserted']} (unbounded it strays "
        f"{float(dev[('paper line', 'gps', 'none')]['deviation at 1 kHz [mm]']):.1f} and "
        f"{float(dev[('paper circle', 'gps', 'none')]['deviation at 1 kHz [mm]']):.1f} mm); a\n"
        f"    0.1 mm bound costs {min(insertion):.0f}-{max(insertion):.0f} ms of insertion. Retimed under 1 rad/s and 5 rad/s^2: "
        f"the line takes {float(line['retimed [s]']):.2f} s\n"
        f"    instead of {float(line['duration before [s]']):g} s, the circle {float(circle['retimed [s]']):.2f} s, a 10-link line "
        f"{float(ten['retimed [s]']):.2f} s; max |qd| / v_max = {rv:.4f} and max |qdd| / a_max = {ra:.4f} (the benchmark's "
        f"sampling), a limit is above 90 % during {share[0]}-{share[-1]} % of the motion, and retiming a 20-point plan "
        f"takes {ms[0]:.0f}-{ms[-1]:.0f} ms (the first call of a process also imports toppra)"
    )


def d_j_formulations() -> str:
    rows = {(r["path"], r["method"], r["formulation"]): r for r in read_table("reproduce_table.md", "path")}
    traj, seq = rows[("line", "gps", "trajectory")], rows[("line", "gps", "sequential")]
    return f"D_j {float(traj['D_j [rad^2]']):.1f} against {float(seq['D_j [rad^2]']):.2f} rad^2 on the line"


def _second_table(name: str, first_column: str) -> list[dict[str, str]]:
    """The second markdown table of ``results/name`` whose header starts with ``| first_column |``."""
    text = (RESULTS / name).read_text()
    cut = text.index(f"| {first_column} |") + 1
    rest = text[cut:]
    lines = rest[rest.index(f"\n| {first_column} |") + 1 :].splitlines()
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    rows = []
    for row in lines[2:]:
        if not row.startswith("|"):
            break
        rows.append(dict(zip(head, (c.strip() for c in row.strip("|").split("|")), strict=True)))
    return rows


def reproduce_table() -> str:
    text = (RESULTS / "reproduce_table.md").read_text()
    commit = read_line("reproduce_table.md", r"git commit: (\w+); load average \(1/5/15 min\) at the end: ([\d.]+)/")
    measured = read_line("reproduce_table.md", r"Measured (\S+) on (.*?), seed (\d+)\.")
    table = text[text.index("| path | method |") :].strip()
    return (
        f"Measured {measured.group(1)} at commit {commit.group(1)} on {measured.group(2)} (a shared machine, load average "
        f"{commit.group(2)} at the time: the times are slow), seed {measured.group(3)}, by `planar-redundant reproduce "
        "--out results/` (benchmarks/results/reproduce_table.md). The GA and pattern search run compiled (numba); every "
        "(method, formulation) is planned once on a 3-point line before the table, so no row's time counts compiling or "
        "loading the kernels or importing a solver:\n\n" + table
    )


def _tables(name: str) -> list[list[dict[str, str]]]:
    """Every markdown table of ``results/name``, in order, as lists of rows."""
    out, head = [], None
    for line in [*(RESULTS / name).read_text().splitlines(), ""]:
        if line.startswith("|") and head is None:
            head, rows = [c.strip() for c in line.strip("|").split("|")], []
        elif line.startswith("|---"):
            continue
        elif line.startswith("|"):
            rows.append(dict(zip(head, (c.strip() for c in line.strip("|").split("|")), strict=True)))
        elif head is not None:
            out.append(rows)
            head = None
    return out


def speed_table() -> str:
    paper_rows, long_rows, startup, throughput = _tables("bench_speed.md")
    probe = read_line("bench_speed.md", r"load average \(1/5/15 min\) at start: ([\d.]+)/.*speed probe .*?: ([\d.]+) ms")
    end = read_line("bench_speed.md", r"load average at end: ([\d.]+)/")
    peer_n = read_line("bench_speed.md", r"pymoo: median of (\d+) run")
    ours_n = read_line("bench_speed.md", r"median of (\d+) plan")
    row = {(r["path"], r["solver"]): r for r in paper_rows}

    def ms(path: str) -> str:
        r = row[(path, "ours compiled")]
        return f"{float(r['time [s]']) * 1e3:.1f} ms median ({float(r['min [s]']) * 1e3:.1f} ms best)"

    def ratio(kind: str) -> str:
        return " / ".join(f"{row[(p, f'pymoo GA+PatternSearch ({kind})')]['ratio (solver / compiled)']}x" for p in ("line", "circle"))

    paper_goal = all(row[(p, "ours compiled")]["goal"].endswith(": met") for p in ("line", "circle"))
    longs = {r["arm"]: r for r in long_rows}
    long_text = "; ".join(
        f"{arm}: {float(r['gps [s]']):.2f} s against {float(r['pinv [s]']):.2f} s ({float(r['gps / pinv']):.2f}x)"
        for arm, r in longs.items()
    )
    long_met = [arm for arm, r in longs.items() if r["goal"].endswith(": met")]
    e_long = max(float(r["gps E_e per 20 via points [m]"]) for r in long_rows)
    first = startup[0]
    one, two = throughput[0], throughput[1]
    e_e = "/".join(f"{float(row[(p, 'ours compiled')]['E_e [m]']):.1e}" for p in ("line", "circle"))
    misses = [f"{r['path']} {r['solver'].split('(')[1].rstrip(')')}" for r in paper_rows
              if r["solver"].startswith("pymoo") and float(r["E_e [m]"]) > 1e-12]
    missed = f"; pymoo misses E_e <= 1e-12 m on the {', '.join(misses)} (seed 0)" if misses else ""
    lines = [
        f"`benchmarks/bench_speed.py` (results in `benchmarks/results/bench_speed.md`, one run on a loaded shared machine: "
        f"load average {probe.group(1)} at the start and {end.group(1)} at the end, speed probe {probe.group(2)} ms, about 2x "
        "an idle run's, so the absolute times are slow and the ratios, measured in the same run, are what carries) measures "
        f"the targets of the speed work (ours: median of {ours_n.group(1)} plans; pymoo: median of {peer_n.group(1)} warmed "
        "runs, on bench_planner's terms):",
        "",
        "| what | measured | target |",
        "|---|---|---|",
        f"| the paper's plan (`gps`, sequential, 20 via points), steady state | line {ms('line')}, circle {ms('circle')}; "
        f"E_e {e_e} m | <= 30 ms: {'met' if paper_goal else '**not met** in this run'} |",
        f"| against pymoo's GA + PatternSearch on the same fitness, same run | {ratio('trajectory')} (trajectory), "
        f"{ratio('sequential')} (sequential){missed} | >= 80x: "
        f"{'met' if all(r['goal'].endswith(': met') for r in paper_rows if r['solver'].startswith('pymoo')) else '**not met**'} |",
        f"| 2000 via points, `gps` against `pinv` | {long_text}; E_e <= {e_long:.1e} m per 20 via points | <= 2x: "
        f"met for {', '.join(long_met) or 'none'}"
        f"{'' if len(long_met) == len(longs) else ', **not** for ' + ', '.join(a for a in longs if a not in long_met)} |",
        f"| a fresh process's first plan above a steady one | {float(first['first - steady [s]']):.2f} s | <= 0.5 s: "
        f"{'met' if first['goal'].endswith(': met') else '**not met**'} |",
        f"| 100 seeds of the paper's line | {float(two['time [s]']):.2f} s on 2 processes ({float(one['time [s]']):.2f} s on 1) "
        f"| <= 3 s: {'met' if two['goal'].endswith(': met') else '**not met** in this run'} |",
    ]
    return "\n".join(lines)


def obstacles_table() -> str:
    rows = next(t for t in _tables("bench_obstacles.md") if t and "start" in t[0] and "solver" in t[0])
    probe = read_line("bench_obstacles.md", r"load average \(1/5/15 min\) at start: ([\d.]+)/.*speed probe .*?: ([\d.]+) ms")
    out = [
        f"    (one run, load average {probe.group(1)}, speed probe {probe.group(2)} ms; every row of "
        "`benchmarks/results/bench_obstacles.md`, generated by `make readme-figures`):",
        "",
        "    | path | solver | result | E_e [m] | clearance along the motion [m] | D_j (obstacle-free) [rad^2] | evaluations | time [s] |",
        "    |---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        solver = r["solver"] if r["start"] == "-" or r["start"] == "random population" else f"{r['solver']} from {r['start']}"
        result = r["result"].split(" (")[0]
        out.append(
            f"    | {r['path']} | {solver} | {result} | {float(r['E_e [m]']):.2g} | {float(r['clearance along motion [m]']):.4f} "
            f"| {float(r['D_j [rad^2]']):.3g} ({float(r['D_j free [rad^2]']):.3g}) | {r['evaluations']} | {float(r['time [s]']):.2f} |"
        )
    return "\n".join(out)


def global_table() -> str:
    """The scenes of docs/global-search.md (``bench_global.md``): ours, the local pipeline and the peer per scene, and
    how many solvable scenes each solved and impassable ones it reported."""
    rows = next(t for t in _tables("bench_global.md") if t and "scene" in t[0] and "solver" in t[0])
    probe = read_line("bench_global.md", r"load average at start: ([\d.]+)/.*speed probe at start: ([\d.]+) ms")
    solvers = ("ours gps+smooth", "ours before (local)", "networkx DP")

    def cell(r: dict[str, str]) -> str:
        t = f"{float(r['time [s]']):.2f} s"
        if r["result"] == "success":
            return f"{1e3 * float(r['clearance along the motion [m]']):.1f} mm, D_j {float(r['D_j [rad^2]']):.2f}, {t}"
        clear = r["clearance along the motion [m]"]
        seen = f" ({1e3 * float(clear):.0f} mm)" if clear != "-" else ""
        return f"{r['result']}{seen}, {t}"

    out = [
        f"(one run, load average {probe.group(1)} at start, speed probe {probe.group(2)} ms; every scene of",
        "`benchmarks/results/bench_global.md`, generated by `make readme-figures`)",
        "",
        "| scene | ours `gps+smooth` | ours before (local pipeline) | networkx DP peer |",
        "|---|---|---|---|",
    ]
    for scene in dict.fromkeys(r["scene"] for r in rows):
        by = {r["solver"]: r for r in rows if r["scene"] == scene}
        out.append(f"| {scene} | " + " | ".join(cell(by[s]) if s in by else "-" for s in solvers) + " |")
    out.append("")
    text = (RESULTS / "bench_global.md").read_text()
    for s in solvers:
        said = re.search(rf"^- {re.escape(s)}: (.*)$", text, re.M)
        if said:
            out.append(f"* {s}: {said.group(1)}")
    return "\n".join(out)


def global_growth() -> str:
    """How the global search grows (``bench_global.md``'s growth lines): whole plan, global stage in brackets."""
    text = (RESULTS / "bench_global.md").read_text()
    parts = []
    for what, unit in (("via points", ""), ("obstacles", ""), ("resolution", " deg")):
        line = re.search(rf"^Growth with {what} \([^)]*\): (.*)$", text, re.M)
        if line is None:
            continue
        cells = re.findall(r"([\d.]+): ([\d.]+) s \(global ([\d.]+) s", line.group(1))
        parts.append(f"{what} " + ", ".join(f"{k}{unit}: {float(a):.2f} s ({float(g):.3f} s)" for k, a, g in cells))
    return "Growth (`bench_global.png`; whole plan, global stage in brackets): " + "; ".join(parts)


def study_probe() -> str:
    load = read_line("bench_study.md", r"load average before: ([\d.]+)/")
    probe = read_line("bench_study.md", r"capacity probe: a pure-Python loop ran ([\d.]+)x faster on (\d+) processes")
    text = (RESULTS / "bench_study.md").read_text()
    table = text[text.index("| executor |") :].split("\n\n")[0].strip()
    return (
        f"load average {load.group(1)}, and the capacity probe found {probe.group(1)}x on {probe.group(2)} processes.\n\n"
        + table
    )


def drift_table() -> str:
    """The drift table of docs/beyond.md from ``paper_figures.md`` (``benchmarks/paper_figures.py``)."""
    rows = read_table("paper_figures.md", "method")
    head = list(rows[0])
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r[h] for h in head) + " |" for r in rows]
    return "\n".join(out)


def cli_speed() -> str:
    """Every row of bench_cli's table (issue 27: the user's run, before and after in one run) and the floors."""
    rows = read_table("bench_cli.md", "what the user runs")
    floors = {r["import"]: r["time [s]"] for r in read_table("bench_cli.md", "import")}
    load = read_line("bench_cli.md", r"load average before: ([\d.]+)/.*after: ([\d.]+)/.*speed probe: ([\d.]+ ms); median of (\d+)")
    head = [c for c in rows[0] if c not in ("what the user runs", "target")]
    out = [
        f"`benchmarks/bench_cli.py` (results in `benchmarks/results/bench_cli.md` / `.json`; one run, load average "
        f"{load.group(1)} at the start and {load.group(2)} at the end, speed probe {load.group(3)}; median of "
        f"{load.group(4)} fresh processes per row, the trees interleaved):",
        "",
        "| what the user runs | " + " | ".join(head) + " | target |",
        "|---|" + "---|" * len(head) + "---|",
    ]
    out += [f"| {r['what the user runs']} | " + " | ".join(r[h] for h in head) + f" | {r['target']} |" for r in rows]
    out += [
        "",
        "Floors in the same run (each imported alone in a fresh process): "
        + "; ".join(f"{name} {seconds} s" for name, seconds in floors.items()) + ".",
    ]
    out += ["", read_line("bench_cli.md", r"(Floor of .*)").group(1)]
    return "\n".join(out)


#: The limits of each case of benchmarks/bench_dynamics.py (its cases()), as the table names them.
DYNAMICS_LIMITS = {
    ("paper line", "v, a"): "1.5 rad/s, 8 rad/s^2",
    ("paper line", "v, a, tau"): "+ 0.35 / 0.12 / 0.03 N m",
    ("paper circle", "v, a"): "1.5 rad/s, 8 rad/s^2",
    ("paper circle", "v, a, tau"): "+ 0.35 / 0.12 / 0.03 N m",
    ("vertical 4-link line", "v, a"): "3 rad/s, 20 rad/s^2",
    ("vertical 4-link line", "v, a, tau"): "+ 8 / 4 / 2 N m",
}


def dynamics() -> str:
    """Durations under velocity / acceleration / torque limits against toppra, the MuJoCo tip error and the
    peak jerk, per case (``bench_dynamics.md``'s first and MuJoCo tables)."""
    tables = _tables("bench_dynamics.md")
    (timing,) = [t for t in tables if t and "ours / collocated" in t[0]]
    (mujoco,) = [t for t in tables if t and "tip from desired path, max [mm]" in t[0]]
    tip = {r["case"]: r["tip from desired path, max [mm]"] for r in mujoco}
    grid = read_line("bench_dynamics.md", r"(\d+) uniform grid points").group(1)
    rows = [
        f"| case | limits | ours [s] | toppra collocated, {int(grid):,} points [s] | ours / collocated "
        "| toppra interpolated [s] | MuJoCo tip from path, max [mm] | peak jerk [rad/s^3] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in timing:
        limits = DYNAMICS_LIMITS.get((r["case"], r["limits"]), r["limits"])
        mj = tip.get(r["case"], "") if "tau" in r["limits"] else ""
        rows.append(
            f"| {r['case']} | {limits} | {r['ours [s]']} | {r['toppra collocated [s]']} | {r['ours / collocated']} "
            f"| {r['toppra interpolated [s]']} | {mj} | {float(r['peak jerk [rad/s^3]']):.2g} |"
        )
    return "\n".join(rows)


def jerk() -> str:
    """Durations and peak jerks with and without ``jerk=`` (``bench_dynamics.md``'s jerk table)."""
    (table,) = [t for t in _tables("bench_dynamics.md") if t and "jerk limit [rad/s^3]" in t[0]]
    rows = [
        "| case | jerk limit [rad/s^3] | duration [s] | peak jerk at 1 kHz [rad/s^3] | peak jerk, 20 kHz [rad/s^3] "
        "| largest qdd step in 50 us [rad/s^2] |",
        "|---|---|---|---|---|---|",
    ]
    for r in table:
        rows.append(
            f"| {r['case']} | {r['jerk limit [rad/s^3]']} | {float(r['duration [s]']):.3f} "
            f"| {float(r['peak jerk, 1 kHz [rad/s^3]']):.3g} | {float(r['peak jerk, 20 kHz 3rd diff [rad/s^3]']):.3g} "
            f"| {float(r['qdd jump per 50 us [rad/s^2]']):.3g} |"
        )
    return "\n".join(rows)


#: block name -> generator
FIGURES: dict[str, Callable[[], str]] = {
    "scaling": scaling,
    "planner-table": planner_table,
    "study-probe": study_probe,
    "motion": motion,
    "reproduce-table": reproduce_table,
    "d-j-formulations": d_j_formulations,
    "speed-table": speed_table,
    "obstacles-table": obstacles_table,
    "global-table": global_table,
    "global-growth": global_growth,
    "drift-table": drift_table,
    "cli-speed": cli_speed,
    "jerk": jerk,
    "dynamics": dynamics,
}


def _block(name: str) -> re.Pattern[str]:
    # A block on lines of its own (markers alone on their lines) or inline (markers within a paragraph).
    return re.compile(rf"((?<!`)<!-- figures:{re.escape(name)} -->\n?)(.*?)(\n? *<!-- /figures:{re.escape(name)} -->)", re.S)


def render(text: str, bodies: dict[str, str] | None = None) -> tuple[str, list[str]]:
    """``(new_text, changed)``: ``text`` with every figure block it holds regenerated, and the names of those that changed.

    ``bodies`` (name -> block text) saves regenerating a figure for every document; a block whose
    name has no generator is a ``KeyError``.
    """
    # A marker quoted in a code span (`<!-- figures:NAME -->`, as docs/architecture.md does) is no block.
    unknown = sorted(set(re.findall(r"(?<!`)<!-- figures:([\w-]+) -->", text)) - set(FIGURES))
    if unknown:
        raise KeyError(f"figure block(s) {unknown} have no generator in benchmarks/readme_figures.py (known: {sorted(FIGURES)})")
    changed = []
    for name, make in FIGURES.items():
        pattern = _block(name)
        if pattern.search(text) is None:
            continue
        body = bodies[name] if bodies is not None else make()
        # Every occurrence (a figure may be shown on two pages), from the end so that offsets hold.
        for match in reversed(list(pattern.finditer(text))):
            if match.group(2) != body:
                if name not in changed:
                    changed.append(name)
                text = text[: match.start(2)] + body + text[match.end(2) :]
    return text, changed


def render_all(files: list[Path] | None = None) -> tuple[dict[Path, str], list[str]]:
    """``({document: new_text}, changed)`` over README.md and docs/ (or ``files``): every figure regenerated
    where its block lives; ``changed`` names ``"<document>: <block>"``. A generator whose block is in no
    document is a ``KeyError`` naming it (a block lost in a move is not silently skipped)."""
    files = documents() if files is None else files
    bodies = {name: make() for name, make in FIGURES.items()}
    texts, changed, found = {}, [], set()
    for path in files:
        text = path.read_text()
        found |= {name for name in FIGURES if _block(name).search(text)}
        new, names = render(text, bodies)
        texts[path] = new
        changed += [f"{_shown(path)}: {name}" for name in names]
    missing = [name for name in FIGURES if name not in found]
    if missing:
        raise KeyError(f"no block <!-- figures:NAME --> ... <!-- /figures:NAME --> for {missing} in README.md or docs/")
    return texts, changed


def _shown(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if a figure block differs from its results file")
    args = parser.parse_args(argv)
    texts, changed = render_all()
    if args.check:
        for where in changed:
            print(f"block {where!r} differs from benchmarks/results/ (run python benchmarks/readme_figures.py)")
        return 1 if changed else 0
    for path, new in texts.items():
        if new != path.read_text():
            path.write_text(new)
    print(f"{len(changed)} figure block(s) rewritten in README.md and docs/ ({', '.join(changed) or 'none'}); {len(FIGURES)} figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
