"""``planar-redundant reproduce``: the paper's line and circle with every method (table, plans, figures, HTML)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import planar_redundant as pr
from planar_redundant._io import atomic_write_text, encode
from planar_redundant.cli.arguments import EPILOG, _at_least, _output_flags
from planar_redundant.cli.common import (
    EXIT_OK,
    _bar_enabled,
    _check_out,
    _interrupted_after_search,
    _measured_on,
    _progress,
    _save_interrupted,
    _staged_output,
)
from planar_redundant.cli.io import deferred_signals, say
from planar_redundant.progress import ProgressBar

#: The paper's method (GA + GPS, sequential GA) whose plans the HTML playback shows.
PLAYBACK_RUN = ("gps", "sequential")

#: Everything ``reproduce`` writes into --out, replaced as a whole by a run (see plan's PLAN_OUTPUTS).
REPRODUCE_OUTPUTS = ("table.md", "table.json", "plans/", "figures/", "line.html", "circle.html")


def add_parser(sub: Any) -> None:
    """``reproduce``: the paper's line and circle with every method."""
    rep = sub.add_parser(
        "reproduce",
        help="the paper's line and circle with every method: table, plans, figures, playback HTML",
        description="Plan the paper's line and circle with every method on the shipped arm; print the table (Markdown) "
        "and write table.md, table.json, plans/*.json, figures/ (PNG + SVG), line.html and circle.html into --out.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    rep.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output directory (created; its files are replaced only on success)",
    )
    rep.add_argument("--seed", type=_at_least(0), default=0, help="seed of every GA run, an integer >= 0 (default 0)")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.add_argument(
        "--progress",
        action="store_true",
        help="progress on stderr even when it is not a terminal (whole lines, at most one a second)",
    )
    _output_flags(rep)


def run(args: argparse.Namespace) -> int:
    _check_out(args.out)
    robot = pr.PlanarRobot.default()
    with ProgressBar(enabled=_bar_enabled(args), generations=pr.paper.GA_OPTIONS.max_generations) as bar:
        try:
            table = pr.paper.reproduce(seed=args.seed, robot=robot, progress=_progress(bar))
        except pr.PlanInterrupted as stop:
            bar.close()
            # Keep the runs that finished before Ctrl-C beside the interrupted one.
            finished = getattr(stop, "table", None)
            for (path, method, formulation), p in finished.plans.items() if finished is not None else ():
                p.save(args.out / "plans" / _plan_filename(p, path, method, formulation))
            return _save_interrupted(stop.plan, args.out / "plans" / _plan_filename(stop.plan), "reproduce")
    markdown = table.to_markdown()
    measured = _measured_on()
    names = sorted({key[0] for key in table.plans})
    written = ["table.md", "table.json", f"plans/ ({len(table.plans)} plans)"]
    kept: list[str] = []
    try:
        # The table and the plans first: they are kept if the figures or the HTML are interrupted.
        with _staged_output(
            args.out, keep_on_interrupt=("table.md", "table.json", "plans/"), kept=kept, owned=REPRODUCE_OUTPUTS
        ) as tmp:
            with deferred_signals():  # the table and its plans are kept together or not at all
                atomic_write_text(
                    tmp / "table.md",
                    f"Measured {measured['date']} on {measured['machine']}, seed {args.seed}.\n\n{markdown}\n",
                )
                atomic_write_text(
                    tmp / "table.json",
                    json.dumps({"seed": args.seed, **measured, "rows": encode(table.rows)}, indent=1) + "\n",
                )
                for (path, method, formulation), p in table.plans.items():
                    p.save(tmp / "plans" / _plan_filename(p, path, method, formulation))
            if args.figures:
                figures = pr.plots.paper_figures(table, robot)
                figures.save(tmp / "figures")
                written.append(f"figures/ ({len(figures)} figures, PNG + SVG)")
            if args.html:
                for name in names:
                    best = table.plans.get((name, *PLAYBACK_RUN))
                    if best is not None:
                        with deferred_signals():  # the export's meshcat server is always ended
                            pr.viz.export_html(robot, best, tmp / f"{name}.html")
                        written.append(f"{name}.html")
    except KeyboardInterrupt:
        return _interrupted_after_search("reproduce", args.out, kept, "the table and the plans")
    say(markdown)
    say(f"\nwrote {args.out}/: " + ", ".join(written))
    return EXIT_OK


def _plan_filename(
    p: pr.Plan, path: str | None = None, method: str | None = None, formulation: str | None = None
) -> str:
    path = p.path.name if path is None else path
    method = p.method if method is None else method
    formulation = p.formulation if formulation is None else formulation
    return "_".join(x for x in (path, method.replace("+", "-"), formulation) if x) + ".json"
