"""The pictures of the README and the docs that come from the paper's set-up, written with their numbers.

``python benchmarks/paper_figures.py`` runs

* ``pr.paper.reproduce(seed=0)`` (what ``make reproduce`` runs) and draws its tracking error on the paper's
  line, ``pr.plots.paper_figures(table).figures["line_tracking_error"]`` (the paper's Fig. 3c / 4c): the
  README's picture, ``results/line_tracking_error.png``;
* ``pr.drift.study()`` (the paper's circle three times in a row with pinv, gps and gps+smooth) and its
  ``plot()``: ``results/drift.png``;

and writes their numbers to ``results/paper_figures.md``: provenance, the error at every via point of the
line per plan (the figure's data, checked against ``reproduce_table.md``'s E_e), and the drift table, from
which ``benchmarks/readme_figures.py`` generates the drift table of docs/beyond.md (block ``drift-table``).
Both runs are deterministic (seed 0): a re-run at the same code gives the same numbers and pictures.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from _report import collector, load, provenance, write_report

import planar_redundant as pr

RESULTS = Path(__file__).resolve().parent / "results"


def _table_e_e(path: Path) -> dict[tuple[str, str, str], str]:
    """``(path, method, formulation) -> E_e`` cell of ``reproduce_table.md`` (the README's table, as measured)."""
    out = {}
    for line in path.read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| ") and len(cells) >= 4 and cells[0] in ("line", "circle"):
            out[(cells[0], cells[1], cells[2])] = cells[3]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RESULTS, help="directory of the results (default benchmarks/results)")
    parser.add_argument("--quick", action="store_true", help="accepted for the smoke tests: the run is already small (about 15 s)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    lines, emit = collector()
    emit("# The paper's pictures: tracking error on the line, drift on repeated circles")
    emit()
    emit("- command: `python benchmarks/paper_figures.py` (writes line_tracking_error.png, drift.png and this file)")
    for line in provenance():
        emit(line)
    emit(f"- load average (1/5/15 min) at start: {load()}")
    emit()

    robot = pr.PlanarRobot.default()
    t0 = time.perf_counter()
    table = pr.paper.reproduce(seed=0, robot=robot)
    figures = pr.plots.paper_figures(table, robot)
    figures.figures["line_tracking_error"].savefig(args.out / "line_tracking_error.png", dpi=150)
    emit(f"`pr.paper.reproduce(seed=0)` in {time.perf_counter() - t0:.1f} s; "
         "`line_tracking_error.png` is `pr.plots.paper_figures(table).figures['line_tracking_error']`.")
    emit()
    # (path, method, formulation); the closed form and pinv have no formulation ("" here, "-" in the table)
    line_plans = {(pa, m, f or "-"): p for (pa, m, f), p in table.plans.items() if pa == "line"}
    keys = list(line_plans)
    emit("Error at each via point of the paper's line [m], per plan of the table (the figure's data):")
    emit()
    emit("| via point | " + " | ".join(f"{m} ({f})" if f != "-" else m for _, m, f in keys) + " |")
    emit("|---|" + "---|" * len(keys))
    errors = np.array([line_plans[k].errors for k in keys])
    for i in range(errors.shape[1]):
        emit(f"| {i} | " + " | ".join(f"{e:.2e}" for e in errors[:, i]) + " |")
    emit()
    measured = _table_e_e(RESULTS / "reproduce_table.md")
    mismatch = [f"{m} {f}: {line_plans[(pa, m, f)].total_error:.2e} here, {measured[(pa, m, f)]} there"
                for pa, m, f in keys if (pa, m, f) in measured and f"{line_plans[(pa, m, f)].total_error:.2e}" != measured[(pa, m, f)]]
    emit("E_e of every line plan against `reproduce_table.md`: "
         + ("the same to its 3 digits." if not mismatch else "**differs**: " + "; ".join(mismatch)))
    emit()

    t0 = time.perf_counter()
    drift = pr.drift.study(robot)
    drift.plot().savefig(args.out / "drift.png", dpi=150)
    emit(f"`pr.drift.study()` in {time.perf_counter() - t0:.1f} s (the paper's circle {drift.loops} times, "
         f"{drift.points_per_loop} via points a loop); `drift.png` is its `plot()`:")
    emit()
    for line in drift.to_markdown().splitlines():
        emit(line)
    write_report("\n".join(lines) + "\n", args.out / "paper_figures.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
