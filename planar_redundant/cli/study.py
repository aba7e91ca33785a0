"""``planar-redundant study``: the same plans over many seeds, methods and paths (serially, local processes, Dask)."""

from __future__ import annotations

import argparse
import contextlib
import io as io_bytes
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import planar_redundant as pr
from planar_redundant._io import atomic_write_bytes
from planar_redundant.cli import io
from planar_redundant.cli.arguments import _add_robot_flags, _integer, _positive
from planar_redundant.cli.common import (
    EXIT_OK,
    PROG,
    CommandLineError,
    _by_signal,
    _check_out,
    _interrupted_after_search,
    _load_robot,
    _one_line,
    _staged_output,
    _status_interrupted,
    path_from_csv,
)
from planar_redundant.cli.io import deferred_signals, say
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS as GA

#: Everything ``study`` writes into --out, replaced as a whole by a run.
STUDY_OUTPUTS = ("study.csv", "study.json", "study.md", "study.png")


def add_parser(sub: Any) -> None:
    """``study``: the same plans over many seeds, methods, paths."""
    st = sub.add_parser(
        "study",
        help="the same plans over many seeds (and methods, paths): statistics, CSV, JSON, figure",
        description="Plan every path x method x seed (serially, on N local processes or on a Dask cluster) and print "
        "per path and method the success rate and the median and interquartile range of E_e, max error, D_j and time; "
        "write study.csv (one row per plan), study.json, study.md and study.png into --out. For the paper's line and "
        "circle the paper's weights, start configuration and via points are used. A plan that fails is a row with its "
        "error; Ctrl-C writes the plans finished so far (exit 130).",
    )
    st.add_argument(
        "--seeds",
        type=_seed_list,
        default="0:100",
        metavar="A:B|N|N,M,...",
        help="seeds A to B-1, one seed N, or a comma list (default 0:100)",
    )
    st.add_argument(
        "--methods",
        type=_method_list,
        default="ga,gps,gps+smooth",
        metavar="M,M,...",
        help=f"comma list of {','.join(pr.METHODS)} (default ga,gps,gps+smooth)",
    )
    st.add_argument(
        "--formulation",
        type=_formulation_list,
        default="sequential",
        metavar="F[,F]",
        help="GA stage: sequential, trajectory or both, comma-separated (default sequential)",
    )
    st.add_argument(
        "--path",
        action="append",
        metavar="line|circle|FILE.csv",
        help="the paper's line or circle, or a CSV of x,y[,t] via points [m, s] (repeatable; default: line and circle)",
    )
    st.add_argument(
        "--duration",
        type=_positive,
        default=5.0,
        metavar="S",
        help="time along a CSV path without times [s] (default 5)",
    )
    st_robot = st.add_argument_group("robot")
    st_source = st_robot.add_mutually_exclusive_group()
    st_source.add_argument(
        "--urdf", type=Path, metavar="FILE", help="planar arm URDF (default: the shipped 0.4/0.3/0.3 m 3R arm)"
    )
    _add_robot_flags(st_robot, st_source)
    st.add_argument(
        "--tolerance",
        type=_positive,
        default=1e-9,
        metavar="M",
        help="largest per-via-point error [m] for success (default 1e-9)",
    )
    st.add_argument("--population", type=_integer, metavar="N", help=f"GA population size ({GA.population_size})")
    st.add_argument("--generations", type=_integer, metavar="N", help=f"GA generations ({GA.max_generations})")
    where = st.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=_integer, default=1, metavar="N", help="local processes (default 1: serially in this process)"
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (needs planar_redundant[dask])",
    )
    st.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output directory: study.csv, study.json, study.md, study.png",
    )
    st.add_argument("--quiet", action="store_true", help="no progress bar")


def _seed_list(text: str) -> list[int]:
    from planar_redundant.studies.study import parse_seeds

    try:
        return parse_seeds(text)
    except pr.OptionsError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: expected {exc.expected}") from None


def _method_list(text: str) -> list[str]:
    methods = [m.strip() for m in text.split(",")]
    bad = [m for m in methods if m not in pr.METHODS]
    if bad or not methods:
        raise argparse.ArgumentTypeError(
            f"{bad[0] if bad else text!r}: expected a comma list of {','.join(pr.METHODS)}"
        )
    return methods


def _formulation_list(text: str) -> list[str]:
    items = [f.strip() for f in text.split(",")]
    bad = [f for f in items if f not in pr.FORMULATIONS]
    if bad:
        raise argparse.ArgumentTypeError(
            f"{bad[0]!r}: expected {' or '.join(pr.FORMULATIONS)}, or both comma-separated"
        )
    return items


def _study_path(spec: str, duration: float, robot: pr.PlanarRobot | None = None) -> pr.Path:
    """--path of study: the paper's line or circle as they are, or a CSV of via points read as ``plan`` reads
    it (:func:`planar_redundant.cli.common.path_from_csv`: a header may name the arm's plane axes)."""
    if spec == "line":
        return pr.paper.line_path()
    if spec == "circle":
        return pr.paper.circle_path()
    return path_from_csv(spec, robot, duration)


def run(args: argparse.Namespace) -> int:
    import concurrent.futures as cf

    from planar_redundant.studies.study import StudyInterrupted, ignore_sigint

    _check_out(args.out)
    if args.workers < 1:
        raise CommandLineError(f"--workers {args.workers}: expected a number of processes >= 1 (1: serially)")
    robot = _load_robot(
        args.urdf, args.tip, robot=args.robot, tip_offset=args.tip_offset, package_dirs=args.package_dir, warn=True
    )
    paths = [_study_path(p, args.duration, robot) for p in (args.path or ["line", "circle"])]
    ga = {
        k: v for k, v in (("population_size", args.population), ("max_generations", args.generations)) if v is not None
    }
    options: dict[str, Any] = {"formulation": args.formulation, "tolerance": args.tolerance}
    if ga:
        options["ga_options"] = replace(GA, **ga)
    n = (
        len(paths)
        * len(args.seeds)
        * sum(len(args.formulation) if m in ("ga", "gps", "gps+smooth") else 1 for m in args.methods)
    )
    with contextlib.ExitStack() as stack:
        executor: Any = None
        where = "serially"
        if args.scheduler is not None:
            executor = stack.enter_context(_dask_executor(args.scheduler))
            where = f"on the Dask cluster at {args.scheduler}"
        elif args.workers > 1:
            executor = stack.enter_context(cf.ProcessPoolExecutor(args.workers, initializer=ignore_sigint))
            where = f"on {args.workers} local processes"
        say(
            f"study: {n} plans ({len(paths)} path(s) x {len(args.methods)} method(s) x {len(args.seeds)} seed(s)) for {robot.name} {where}"
        )
        try:
            result = pr.study(
                robot,
                paths,
                methods=args.methods,
                seeds=args.seeds,
                executor=executor,
                progress=False if args.quiet else None,
                **options,
            )
        except StudyInterrupted as stop:
            # The finished records are written whole; an earlier study's figure goes (it is another study's).
            with _staged_output(args.out, owned=STUDY_OUTPUTS) as tmp, deferred_signals():
                stop.study.save(tmp)
            by = _by_signal(io.SignalGuard._current) if io.SignalGuard._current is not None else ""
            say(
                f"{PROG} study: interrupted{by}: the {len(stop.study.records)} of {n} plans finished so far are in {args.out}/study.csv",
                err=True,
            )
            return _status_interrupted()
    records = ("study.csv", "study.json", "study.md")
    kept: list[str] = []
    try:
        # The records first: they are kept if the figure is interrupted.
        with _staged_output(args.out, keep_on_interrupt=records, kept=kept, owned=STUDY_OUTPUTS) as tmp:
            with deferred_signals():
                result.save(tmp)
            png = io_bytes.BytesIO()
            result.figure().savefig(png, format="png", dpi=110)
            atomic_write_bytes(tmp / "study.png", png.getvalue())  # a write error names the file (OutputError)
    except KeyboardInterrupt:
        return _interrupted_after_search("study", args.out, kept, "the records")
    raised = sum(bool(r["error"]) for r in result.records)
    say(result.to_markdown())
    say(
        f"\nwrote {args.out}/: study.csv ({len(result.records)} plans), study.json, study.md, study.png "
        f"({result.meta['wall_time']:.1f} s, {len(result.records) / max(result.meta['wall_time'], 1e-9):.2f} plans/s)"
    )
    if raised:
        say(f"note: {raised} plan(s) raised an error; see the error column of study.csv")
    return EXIT_OK


@contextlib.contextmanager
def _dask_executor(address: str) -> Iterator[Any]:
    """A concurrent.futures executor on the Dask scheduler at ``address``; the client is closed on exit."""
    try:
        from distributed import Client
    except ImportError:
        raise CommandLineError("--scheduler needs Dask: pip install 'planar_redundant[dask]'") from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError, ValueError) as exc:
        raise CommandLineError(
            f"--scheduler {address!r}: cannot connect to a Dask scheduler there ({type(exc).__name__}: {_one_line(exc)})"
        ) from None
    try:
        yield client.get_executor()
    finally:
        client.close()
