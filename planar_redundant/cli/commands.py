"""``planar-redundant``: the command line, a thin layer over the public API.

Sub-commands::

    planar-redundant reproduce --out results/     # the paper: table, plans, figures, playback HTML
    planar-redundant plan --path circle --method gps --out out/
    planar-redundant plan --path line --obstacle -0.042 0.603 0.04 --clearance 0.01 --out out/   # among obstacles
    planar-redundant show out/plan.json           # live meshcat playback until Ctrl-C
    planar-redundant info my_arm.urdf             # joints, limits, plane, tip candidates, reach
    planar-redundant info --robot double_pendulum --tip-offset 0 0 0.2   # an example-robot-data model
    planar-redundant study --seeds 0:100 --workers 2 --out study/   # many seeds: statistics, CSV, JSON, figure

Exit status (also in ``--help``)::

    0    done: every file promised is in --out, and a plan met its tolerance
    2    bad input: one line on stderr naming the option (a missing URDF, an
         unreachable path, a bad number, a via point inside an obstacle), nothing written
    3    plan: the files are written but the plan is not a success (a via point
         is farther than --tolerance from its target, e.g. --method ga alone; or
         no collision-free motion was found among --obstacle(s): the best plan
         found, colliding, is written and the collision is one line on stderr)
    130  Ctrl-C (SIGINT); 143 SIGTERM; 129 SIGHUP (128 + the signal number): a
         search still writes its best plan so far, marked ``interrupted``; once the
         search is done, plan.json and run.json are kept even if the figures and
         the HTML are not finished; processes the command started are ended.
         ``show`` exits 0 on Ctrl-C, its normal way to stop
    1    a bug (traceback on stderr)

Results are written to disk before anything is printed about them, into a
temporary directory beside ``--out`` that is moved in once complete, so a failed
run leaves ``--out`` as it was. A closed stdout (``| head -1``) or a full one
(``> /dev/full``) never changes what is written or the exit status: output that
cannot be delivered is dropped (quietly for a closed pipe, with one line on
stderr for other write errors). See :mod:`planar_redundant.cli.io`.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import math
import os
import platform
import re
import signal
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

import planar_redundant as pr
from planar_redundant._io import atomic_write_text, encode
from planar_redundant._validate import is_integer
from planar_redundant.cli import io
from planar_redundant.cli.io import deferred_signals, say
from planar_redundant.errors import InvalidPathError, OptionsError, PlanarRedundantError
from planar_redundant.model.robot import PLANAR_EXAMPLE_ROBOTS
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS as GA
from planar_redundant.planning.planner import DEFAULT_PS_OPTIONS as PS
from planar_redundant.progress import ProgressBar

__all__ = ["CommandLineError", "main", "read_points_csv"]

PROG = "planar-redundant"
RUN_FILE = "run.json"
#: What ``plan`` writes first and keeps together, also when interrupted during the figures or the HTML.
PLAN_FILES = ("plan.json", RUN_FILE, "trajectory.csv", "trajectory.json")
#: The paper's method (GA + GPS, sequential GA) whose plans the HTML playback shows.
PLAYBACK_RUN = ("gps", "sequential")


class CommandLineError(PlanarRedundantError):
    """A command-line argument that the library cannot check by itself (conflicting flags, --out)."""


# -- argument types ---------------------------------------------------------------------------
def _real(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _nonnegative(text: str) -> float:
    value = _real(text) if text.strip().lower() not in ("inf", "+inf") else math.inf
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a limit >= 0 (inf for none), got {text!r}")
    return value


def _positive_limit(text: str) -> float:
    value = _real(text) if text.strip().lower() not in ("inf", "+inf") else math.inf
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a limit > 0 (inf for none), got {text!r}")
    return value


def _torque_limit(text: str) -> float | str:
    return "urdf" if text.strip().lower() == "urdf" else _nonnegative(text)


def _deviation(text: str) -> float | str | None:
    word = text.strip().lower()
    if word in ("auto", "none"):
        return None if word == "none" else "auto"
    try:
        return _positive(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected a distance > 0 [m], 'auto' or 'none', got {text!r}") from None


def _distance(text: str) -> float:
    value = _real(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a distance >= 0 [m], got {text!r}")
    return value


def _grid_step(text: str) -> float:
    value = _real(text)
    if not 0 < value <= 180:
        raise argparse.ArgumentTypeError(f"expected a grid step in (0, 180] [deg], got {text!r}")
    return value


def _positive(text: str) -> float:
    value = _real(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def _via_points(text: str) -> int:
    value = _integer(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected at least 2 via points, got {text!r}")
    return value


def _at_least(minimum: int) -> Callable[[str], int]:
    """An integer type for argparse refusing values below ``minimum`` in the option's own words."""

    def parse(text: str) -> int:
        value = _integer(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {text!r}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def _fraction(text: str) -> float:
    value = _real(text)
    if not 0.0 <= value <= 1.0:
        hint = (
            "; the paper's 'crossover rate 1.2' is most likely MATLAB's heuristic crossover ratio, not a fraction"
            if value > 1.0
            else ""
        )
        raise argparse.ArgumentTypeError(
            f"expected a fraction in [0, 1] (the share of non-elite children made by crossover), got {text!r}{hint}"
        )
    return value


#: Exit statuses (see the module docstring).
EXIT_OK, EXIT_BUG, EXIT_BAD_INPUT, EXIT_NOT_SUCCESS = 0, 1, 2, 3

EPILOG = """exit status:
  0    done: every file promised is in --out (and, for plan, the plan met --tolerance)
  2    bad input: one line on stderr naming the option; nothing written
  3    plan: files written, but the plan is not a success (a via point is farther than
       --tolerance from its target, e.g. --method ga alone); the reason is on stdout; or no
       collision-free motion found: the best plan (colliding) is written, the collision on stderr
  130  Ctrl-C; 143 SIGTERM; 129 SIGHUP: the best plan so far is written (interrupted=true),
       or, after the search, plan.json and run.json are kept; servers started are ended
  1    a bug (traceback on stderr)
results are on disk before anything is printed about them: a closed or full stdout
(| head -1, > /dev/full) changes neither the files nor the exit status."""


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line (exit 2), as every other bad input."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


# -- parser -----------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    """The ``planar-redundant`` argument parser with its sub-commands."""
    parser = _Parser(
        prog=PROG,
        description="Joint trajectories for redundant planar arms: GA + generalized pattern search (Ata & Myo).",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {pr.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="{reproduce,plan,show,info,study,studio,warm-up}", required=True)
    _reproduce_parser(sub)
    _plan_parser(sub)
    _show_parser(sub)
    _info_parser(sub)
    _warm_up_parser(sub)
    _study_parser(sub)
    _studio_parser(sub)
    return parser


def _reproduce_parser(sub: Any) -> None:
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


def _plan_parser(sub: Any) -> argparse.ArgumentParser:
    """``plan``: one path for any planar URDF (its flags in groups: path, robot, method, motion, obstacles, outputs)."""
    pl = sub.add_parser(
        "plan",
        help="plan one path for any planar URDF: plan.json, figures, playback.html",
        description="Plan the joints along a path. '--path line' and '--path circle' without numbers are the paper's "
        "paths, weights and start configuration; any number given replaces the paper's.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    robot = pl.add_argument_group("robot")
    source = robot.add_mutually_exclusive_group()
    source.add_argument(
        "--urdf", type=Path, metavar="FILE", help="planar arm URDF (default: the shipped 0.4/0.3/0.3 m 3R arm)"
    )
    _add_robot_flags(robot, source)
    path = pl.add_argument_group("path")
    path.add_argument(
        "--path",
        metavar="line|circle|FILE.csv",
        help="the paper's line or circle, or a CSV of x,y via points [m] (this or --scene is required)",
    )
    path.add_argument(
        "--scene",
        type=Path,
        metavar="FILE.json",
        help="a studio scene (path, obstacles, options; saved by `planar-redundant studio`) instead of --path: its "
        "options are used, and the method flags given here replace them",
    )
    path.add_argument("--start", nargs=2, type=_real, metavar=("X", "Y"), help="line start [m] (paper: 0.8 0.4)")
    path.add_argument("--end", nargs=2, type=_real, metavar=("X", "Y"), help="line end [m] (paper: 0.1 0.9)")
    path.add_argument("--center", nargs=2, type=_real, metavar=("X", "Y"), help="circle centre [m] (paper: -0.05 0.76)")
    path.add_argument("--radius", type=_positive, metavar="R", help="circle radius [m] (paper: 0.15)")
    path.add_argument(
        "--points", type=_via_points, metavar="N", help="number of via points for line / circle (paper: 20)"
    )
    path.add_argument(
        "--duration", type=_positive, default=5.0, metavar="S", help="time along the path [s] (default 5)"
    )
    method = pl.add_argument_group("method")
    method.add_argument(
        "--method",
        choices=pr.METHODS,
        default="gps+smooth",
        help="default gps+smooth: the paper's GA + pattern search, then the least-motion solution branch (no joint flips) "
        "and least joint motion; gps: the paper's method as it defines it",
    )
    method.add_argument(
        "--formulation",
        choices=pr.FORMULATIONS,
        default="sequential",
        help="GA stage: one GA per via point or one GA on the whole path",
    )
    method.add_argument(
        "--seed", type=_at_least(0), default=0, help="seed of the GA and restarts, an integer >= 0 (default 0)"
    )
    method.add_argument(
        "--weights",
        nargs=4,
        type=_real,
        metavar=("C1", "C2", "C3", "C4"),
        help="weights of eq. (8), summing to 1 (paper: line 0.4 0.1 0.3 0.2, circle 0.7 0.1 0.1 0.1)",
    )
    method.add_argument(
        "--q-init",
        nargs="+",
        type=_real,
        metavar="Q",
        help="configuration before the first via point, one value per joint, in degrees for revolute joints "
        "and m for sliders (plan.json stores it in rad) (paper: 60 -30 -30 deg)",
    )
    method.add_argument(
        "--tolerance",
        type=_positive,
        default=1e-9,
        metavar="M",
        help="largest per-via-point error [m] for success (default 1e-9)",
    )
    gao = pl.add_argument_group("genetic algorithm (defaults: Table 1 of the paper)")
    gao.add_argument("--population", type=_at_least(1), metavar="N", help=f"population size ({GA.population_size})")
    gao.add_argument("--generations", type=_at_least(1), metavar="N", help=f"generations ({GA.max_generations})")
    gao.add_argument(
        "--elite-count",
        type=_at_least(0),
        metavar="N",
        help=f"elite individuals, below --population ({GA.elite_count})",
    )
    gao.add_argument(
        "--crossover-fraction",
        type=_fraction,
        metavar="F",
        help=f"crossover fraction in [0, 1] ({GA.crossover_fraction}; the paper's 'crossover rate 1.2' cannot be a fraction)",
    )
    gao.add_argument(
        "--stall-generations",
        type=_at_least(1),
        metavar="N",
        help=f"stop after N generations without improvement ({GA.max_stall_generations})",
    )
    pso = pl.add_argument_group("pattern search")
    pso.add_argument("--poll-method", choices=("2N", "N+1"), help=f"poll basis ({PS.poll_method})")
    pso.add_argument(
        "--complete-poll",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"evaluate the whole poll (default: {PS.complete_poll}, as in the paper)",
    )
    pso.add_argument(
        "--mesh-tolerance",
        type=_positive,
        metavar="T",
        help=f"stop when the mesh size is below T [rad or m] ({PS.mesh_tolerance:g})",
    )
    pso.add_argument(
        "--function-tolerance",
        type=_positive,
        metavar="T",
        help=f"stop when the error decreases by less than T [m] ({PS.function_tolerance:g})",
    )
    pso.add_argument(
        "--max-iterations",
        type=_at_least(1),
        metavar="N",
        help="pattern search iteration limit per via point (default: max(2000, 1000 x joints))",
    )
    mot = pl.add_argument_group("motion (between via points, limits, timing)")
    mot.add_argument(
        "--deviation",
        type=_deviation,
        default="auto",
        metavar="M|auto|none",
        help="largest distance of the tip from the path between via points [m], kept by inserting via points; "
        "auto (default): 1 mm, best effort; none: the via points as given",
    )
    mot.add_argument(
        "--max-velocity",
        nargs="+",
        type=_nonnegative,
        metavar="V",
        help="retime to the fastest motion under these joint velocity limits [rad/s; m/s for sliders], one value or one per "
        "joint (default with --max-acceleration: the URDF's <limit velocity>)",
    )
    mot.add_argument(
        "--max-acceleration",
        nargs="+",
        type=_nonnegative,
        metavar="A",
        help="joint acceleration limits for the retiming [rad/s^2; m/s^2 for sliders], one value or one per joint",
    )
    mot.add_argument(
        "--max-torque",
        nargs="+",
        type=_torque_limit,
        metavar="T|urdf",
        help="joint torque limits for the retiming [N m; N for sliders], one value or one per joint, or urdf "
        "(the URDF's <limit effort>); needs the URDF's <inertial> elements, gravity along world -z",
    )
    mot.add_argument(
        "--max-jerk",
        nargs="+",
        type=_positive_limit,
        metavar="J",
        help="joint jerk limits [rad/s^3; m/s^3 for sliders], one value or one per joint: an acceleration-continuous "
        "motion (C2 joint path, smoothed timing law), retimed under the other limits (default: the URDF's "
        "<limit velocity>)",
    )
    mot.add_argument(
        "--keep-timing",
        action="store_true",
        help="keep the path's times exactly; by default the motion is slowed where it would break the URDF's velocity "
        "limits (a plan that breaks them with --keep-timing is not a success: exit 3)",
    )
    mot.add_argument(
        "--rate",
        type=_positive,
        default=100.0,
        metavar="HZ",
        help="sampling rate of trajectory.csv / trajectory.json [1/s] (default 100; at most 1,000,000 samples)",
    )
    mot.add_argument(
        "--ros",
        type=int,
        choices=(1, 2),
        default=2,
        help="trajectory.json's time layout: 2 (default) ROS 2's sec / nanosec, 1 ROS 1's secs / nsecs",
    )
    mot.add_argument(
        "--approach",
        action="store_true",
        help="trajectory files start with the move from --q-init (where the robot stands) to the first via point, "
        "rest to rest within the limits",
    )
    among = pl.add_argument_group("obstacles (plane coordinates [m], like the path)")
    _obstacle_flags(among)
    among.add_argument(
        "--roadmap-resolution",
        type=_grid_step,
        metavar="DEG",
        help="grid step [deg] of the global search among obstacles (3R arms: the last link's angle; others: the "
        "cell within which samples merge); default 2.5, finer finds narrower passages",
    )
    out = pl.add_argument_group("output")
    out.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output directory: plan.json, run.json, trajectory.csv, trajectory.json, figures/, playback.html",
    )
    out.add_argument("--quiet", action="store_true", help="no progress bar")
    out.add_argument(
        "--progress",
        action="store_true",
        help="progress on stderr even when it is not a terminal (whole lines, at most one a second)",
    )
    _output_flags(out)
    return pl


def _show_parser(sub: Any) -> None:
    """``show``: live meshcat playback of a plan."""
    sh = sub.add_parser(
        "show",
        help="live meshcat playback of a plan (prints the URL, runs until Ctrl-C)",
        description="Play a plan in the meshcat viewer in a loop; Ctrl-C stops it and closes the server.",
    )
    sh.add_argument("plan", type=Path, metavar="PLAN.json", help="a plan written by 'plan' or 'reproduce'")
    source = sh.add_mutually_exclusive_group()
    source.add_argument(
        "--urdf",
        type=Path,
        metavar="FILE",
        help="the arm (default: the one recorded in run.json beside the plan, with its tip, tip offset and package dirs; "
        "else the shipped arm)",
    )
    _add_robot_flags(sh, source)
    sh.add_argument("--once", action="store_true", help="play once and exit instead of looping until Ctrl-C")


def _info_parser(sub: Any) -> None:
    """``info``: what a URDF offers the planner."""
    inf = sub.add_parser(
        "info",
        help="joints, limits, plane, tip candidates and reach of a URDF",
        description="Describe a URDF (a file, or an example-robot-data model with --robot NAME): its joints and "
        "limits, whether its meshes are found, its leaf links (tip candidates), and for each usable tip the plane of "
        "motion (plane coordinates of a world point p are (p.e1, p.e2) [m]), the reach, and joints that cannot move the tip.",
    )
    source = inf.add_mutually_exclusive_group()
    source.add_argument("urdf", type=Path, nargs="?", metavar="FILE.urdf", help="the URDF file (or use --robot NAME)")
    _add_robot_flags(inf, source, tip_help="analyse this tip only (default: every leaf link)")
    _obstacle_flags(inf.add_argument_group("collision geometry and obstacles (reported, as plan would use them)"))


def _warm_up_parser(sub: Any) -> None:
    """``warm-up``: compile the numba kernels now."""
    sub.add_parser(
        "warm-up",
        help="compile the numba kernels now (once per install; make setup runs it), so no plan waits for them",
        description="Compile (or load from numba's cache) the planner's compiled kernels and say how long it took. "
        "A plan's first use of an uncompiled kernel would otherwise pay this inside the plan.",
    )


def _study_parser(sub: Any) -> None:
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


def _studio_parser(sub: Any) -> None:
    """``studio``: plan interactively in the browser (planar_redundant.studio)."""
    sd = sub.add_parser(
        "studio",
        help="plan interactively in the browser: drag the path and obstacles in the arm's plane, replanned as you drag",
        description="Serve the studio page on a local address and print it: the arm's plane as an editor (path, "
        "obstacles), the plan drawn in the plane and in meshcat, replanned after every edit. Stops on Ctrl-C, "
        "SIGTERM or SIGHUP. The JSON API (POST /api/plan, GET /api/robot) is described in the README.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    group = sd.add_argument_group("robot")
    source = group.add_mutually_exclusive_group()
    source.add_argument("--urdf", type=Path, metavar="FILE", help="planar arm URDF (default: the shipped 3R arm)")
    _add_robot_flags(group, source)
    sd.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    sd.add_argument(
        "--port", type=_at_least(0), default=8765, metavar="N", help="port (default 8765; 0: any free port)"
    )
    sd.add_argument("--no-browser", dest="browser", action="store_false", help="do not open the page in a browser")
    sd.add_argument(
        "--plan-timeout", type=_positive, default=30.0, metavar="S", help="longest one plan may take [s] (default 30)"
    )


def _output_flags(group: argparse._ActionsContainer) -> None:
    group.add_argument(
        "--no-figures", dest="figures", action="store_false", help="do not write figures/ (faster: no matplotlib)"
    )
    group.add_argument(
        "--no-html", dest="html", action="store_false", help="do not write the playback HTML (faster: no meshcat)"
    )


def _obstacle_flags(group: argparse._ActionsContainer) -> None:
    """--obstacle, --obstacles, --clearance and --link-radius, shared by plan and info."""
    group.add_argument(
        "--obstacle",
        nargs=3,
        action="append",
        type=_real,
        metavar=("X", "Y", "R"),
        help="a circular obstacle of radius R [m] centred at (X, Y) [m] (repeatable); reports name it 'obstacle #k', "
        "k its place among all obstacles (those of --obstacles files first)",
    )
    group.add_argument(
        "--obstacles",
        action="append",
        type=Path,
        metavar="FILE",
        help='obstacles from a JSON file (a list of {"type": "circle", "center": [x, y], "radius": r} or '
        '{"type": "polygon", "vertices": [[x, y], ...]}), a CSV file (header x,y,r: one circle a row; '
        "header polygon,x,y: polygon vertices, one polygon per id) or a URDF of fixed objects (their <collision> "
        "geometry sliced by the arm's plane) (repeatable, combines with --obstacle)",
    )
    group.add_argument(
        "--clearance",
        type=_distance,
        metavar="C",
        help="least distance [m] every link keeps from every obstacle and from its non-adjacent links, at every "
        "instant of the motion (default 0 with obstacles; alone: self-collision only)",
    )
    group.add_argument(
        "--link-radius",
        type=_distance,
        metavar="R",
        help="radius [m] of the capsule around each link (default: the URDF's <collision> geometry, else 0)",
    )


def _obstacles(args: argparse.Namespace, robot: pr.PlanarRobot) -> tuple[pr.obstacles.Obstacle, ...] | None:
    """The obstacles of --obstacles FILE (in order) then --obstacle X Y R; None when neither is given.

    A ``.urdf`` file holds fixed objects in 3D (:func:`pr.obstacles.from_urdf`): their collision
    geometry within ``d`` of the arm's plane counts, ``d`` the links' half-thickness (--link-radius,
    else the reach of the arm's URDF collision geometry off the plane) plus --clearance.
    """
    if not args.obstacles and not args.obstacle:
        return None
    found: list[Any] = []
    for filename in args.obstacles or ():
        if not Path(filename).exists():
            raise CommandLineError(
                f"--obstacles {str(filename)!r}: expected an existing JSON, CSV or URDF file of obstacles"
            )
        if Path(filename).suffix.lower() == ".urdf":
            reach = args.link_radius if args.link_radius is not None else pr.obstacles.arm_half_thickness(robot)
            found.extend(
                pr.obstacles.from_urdf(
                    robot,
                    filename,
                    package_dirs=[str(d) for d in args.package_dir or ()],
                    half_thickness=reach + (args.clearance or 0.0),
                )
            )
        else:
            found.extend(pr.obstacles.read(filename))
    for x, y, r in args.obstacle or ():
        try:
            found.append(pr.obstacles.Circle((x, y), r))
        except OptionsError as exc:
            raise CommandLineError(f"--obstacle {x:g} {y:g} {r:g}: expected {exc.expected}") from None
    try:
        return pr.obstacles.as_obstacles(found)
    except OptionsError as exc:  # two obstacles of one name (from two files)
        raise CommandLineError(f"--obstacles: two obstacles are named {exc.value!r}; expected {exc.expected}") from None


#: example-robot-data's planar arms, named in --robot's help.
_PLANAR_EXAMPLES = ", ".join(PLANAR_EXAMPLE_ROBOTS)


def _add_robot_flags(group: Any, source: Any, tip_help: str = "tip frame (default: the URDF's only leaf link)") -> None:
    """--robot (exclusive with the URDF in ``source``), --tip, --tip-offset and --package-dir, shared by plan, show and info."""
    source.add_argument(
        "--robot",
        metavar="NAME",
        help=f"an example-robot-data model by its loader name instead of a URDF file (planar ones: {_PLANAR_EXAMPLES})",
    )
    group.add_argument("--tip", metavar="NAME", help=tip_help)
    group.add_argument(
        "--tip-offset",
        nargs=3,
        type=_real,
        metavar=("X", "Y", "Z"),
        help="track the point (X, Y, Z) [m] fixed in the tip frame instead of the frame's origin (default 0 0 0)",
    )
    group.add_argument(
        "--package-dir",
        action="append",
        type=Path,
        metavar="DIR",
        help="directory holding the packages of package://PKG/... meshes, searched first (repeatable); then the URDF's "
        "directories, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and the installed example-robot-data",
    )


# -- main -------------------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    parser = build_parser()
    with io.guarded_streams():  # --help | head -1: quiet
        args = parser.parse_args(argv)
    command = {
        "reproduce": _reproduce,
        "plan": _plan,
        "show": _show,
        "info": _info,
        "study": _study,
        "warm-up": _warm_up,
        "studio": _studio,
    }[args.command]
    with io.guarded_streams(), io.SignalGuard() as guard:
        try:
            code = command(args)
        except PlanarRedundantError as exc:
            say(f"{PROG} {args.command}: error: {_one_line(cli_words(str(exc)))}", err=True)
            code = EXIT_BAD_INPUT
        except KeyboardInterrupt:
            say(f"{PROG} {args.command}: interrupted{_by_signal(guard)}", err=True)
            code = guard.status()
        except Exception:
            code = _internal_error(args.command)
        sys.stdout.flush()
        lost = io.lost_streams().get("stdout")
        if lost is not None and not io.is_closed_pipe(lost):
            say(
                f"{PROG} {args.command}: warning: could not write to stdout ({lost.strerror or lost})"
                + ("; the files in --out are complete" if args.command in ("plan", "reproduce") else ""),
                err=True,
            )
    return code


def _internal_error(command: str) -> int:
    traceback.print_exc()
    say(
        f"{PROG} {command}: internal error: this is a bug in planar_redundant {pr.__version__}; "
        "please report it with the command line and the traceback above",
        err=True,
    )
    return EXIT_BUG


def _by_signal(guard: io.SignalGuard) -> str:
    if guard.received is None or guard.received == getattr(signal, "SIGINT", None):
        return ""
    return f" by {signal.Signals(guard.received).name}"


def _status_interrupted() -> int:
    guard = io.SignalGuard._current
    return guard.status() if guard is not None else 130


def _bar_enabled(args: argparse.Namespace) -> bool | None:
    """``--quiet``: no bar; ``--progress``: a bar, as lines when stderr is not a terminal; else a bar on a terminal only."""
    return False if args.quiet else (True if args.progress else None)


def _progress(bar: ProgressBar) -> Callable[[dict[str, Any]], None] | None:
    """The progress bar as a planner callback that a terminal gone away (EIO, EPIPE) cannot stop;
    None when the bar is off (``--quiet``, or stderr not a terminal), so that the planner runs its
    stages without per-generation callbacks (the compiled GA then breeds many via points per call)."""
    if not bar.enabled:
        return None
    state = {"ok": True}

    def report(info: dict[str, Any]) -> None:
        if state["ok"]:
            try:
                bar(info)
            except (OSError, ValueError):
                state["ok"] = False

    return report


# -- warm-up ----------------------------------------------------------------------------------
def _warm_up(args: argparse.Namespace) -> int:
    import time

    from planar_redundant.planning import compiled as _compiled

    start = time.perf_counter()
    if not _compiled.enabled():
        say("compiled kernels off (PLANAR_REDUNDANT_COMPILED=0 or numba missing): plans use the numpy engines")
        return 0
    # The kernels load (or compile) at their first call: a small plan among obstacles calls those of the
    # GA, the pattern search, the obstacle distances and the global search.
    robot = pr.PlanarRobot.default()
    post = pr.obstacles.Circle((0.10, 0.50), 0.04)
    pr.plan(robot, pr.paper.line_path(n=4), seed=0, q_init=pr.paper.Q_INIT, obstacles=[post], clearance=0.01)
    pr.plan(robot, pr.paper.line_path(n=4), seed=0, q_init=pr.paper.Q_INIT,
            ga_options=pr.optim.GAOptions(population_size=10, max_generations=3))
    pr.plan(robot, pr.paper.line_path(n=4), "pinv", q_init=pr.paper.Q_INIT)  # the compiled resolved rates
    say(f"compiled kernels ready in {time.perf_counter() - start:.1f} s")
    return 0


# -- reproduce --------------------------------------------------------------------------------
def _reproduce(args: argparse.Namespace) -> int:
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
        with _staged_output(args.out, keep_on_interrupt=("table.md", "table.json", "plans/"), kept=kept) as tmp:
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


def _interrupted_after_search(command: str, out: Path, kept: list[str], what: str) -> int:
    """Ctrl-C (or a signal) while the figures or the HTML were written: say what was kept."""
    by = _by_signal(io.SignalGuard._current) if io.SignalGuard._current is not None else ""
    if kept:
        say(
            f"{PROG} {command}: interrupted{by} while writing the figures and HTML: kept {what} in {out}/ "
            f"({', '.join(sorted({k.split('/')[0] + ('/' if '/' in k else '') for k in kept}))}); the figures and HTML were not written",
            err=True,
        )
    else:
        say(f"{PROG} {command}: interrupted{by} before the results were written; {out} is as it was", err=True)
    return _status_interrupted()


def _plan_filename(
    p: pr.Plan, path: str | None = None, method: str | None = None, formulation: str | None = None
) -> str:
    path = p.path.name if path is None else path
    method = p.method if method is None else method
    formulation = p.formulation if formulation is None else formulation
    return "_".join(x for x in (path, method.replace("+", "-"), formulation) if x) + ".json"


# -- plan -------------------------------------------------------------------------------------
def _plan(args: argparse.Namespace) -> int:
    # The figures render in a background process started before the search, so that matplotlib's
    # import runs on an idle core while this one searches, and the figures render while this
    # process writes the plan, the trajectories and the HTML (planar_redundant.viz.background;
    # in this process when no core is idle, or PLANAR_REDUNDANT_BACKGROUND=0).
    # It is ended on any way out of this block (an error, Ctrl-C) and waited for when the files are wanted.
    with contextlib.ExitStack() as outputs:
        return _plan_with(args, outputs)


def _start_outputs(args: argparse.Namespace, outputs: contextlib.ExitStack) -> dict[str, Any]:
    """The figures' and the HTML's output processes (as asked), started before the search."""
    if not args.figures:
        return {}
    from planar_redundant.viz.background import OutputProcess, worthwhile

    # In this process after the search when no core is idle (the overlap would only add a process's imports).
    # The HTML renders in this process while the figures render in theirs: a third process on two cores
    # was slower (3.2 s against 2.5 s for the line's default outputs), the HTML costing 0.2-0.4 s.
    return {"figures": outputs.enter_context(OutputProcess("figures", background=worthwhile()))}


@contextlib.contextmanager
def _ending(background: dict[str, Any]) -> Iterator[None]:
    try:
        yield
    finally:
        for process in background.values():
            process.close()


def _plan_with(args: argparse.Namespace, outputs: contextlib.ExitStack) -> int:
    _check_out(args.out)
    robot = _load_robot(
        args.urdf, args.tip, robot=args.robot, tip_offset=args.tip_offset, package_dirs=args.package_dir, warn=True
    )
    path, default_weights = _build_path(args, robot)
    weights = args.weights if args.weights is not None else default_weights
    shipped = args.urdf is None and args.robot is None and args.tip_offset is None
    q_init = _q_init(robot, args.q_init) if args.q_init is not None else (pr.paper.Q_INIT if shipped else None)
    ga_options, ps_options = _options(args)
    obstacles = _obstacles(args, robot)
    _check_rate(args.rate, path.duration)
    options = {
        "method": args.method,
        "formulation": args.formulation,
        "weights": weights,
        "q_init": q_init,
        "seed": args.seed,
        "ga_options": ga_options,
        "ps_options": ps_options,
        "tolerance": args.tolerance,
        "deviation": args.deviation,
        "velocity": _limits(args.max_velocity, robot, "--max-velocity"),
        "acceleration": _limits(args.max_acceleration, robot, "--max-acceleration"),
        "obstacles": obstacles,
        "clearance": args.clearance,
        "link_radius": args.link_radius,
        "torque": _torque_limits(args.max_torque, robot),
        "jerk": _limits(args.max_jerk, robot, "--max-jerk"),
        "roadmap": None
        if getattr(args, "roadmap_resolution", None) is None
        else pr.roadmap.RoadmapOptions(resolution=float(np.deg2rad(args.roadmap_resolution))),
        "keep_timing": args.keep_timing,
    }
    if args.scene is not None:
        options = _scene_options(args, robot, options)
    background = _start_outputs(args, outputs)  # after the input is checked: bad input starts no process
    say(
        f"planning {path.name} ({path.n} via points, {path.duration:g} s) for {robot.name} "
        f"({robot.n_joints} joints, tip {robot.tip}) with {options.get('method', 'gps+smooth')}, seed {options.get('seed')}"
    )
    with ProgressBar(enabled=_bar_enabled(args), generations=ga_options.max_generations) as bar:
        try:
            with _flag_names():
                result = pr.plan(robot, path, progress=_progress(bar), **options)
        except pr.PlanInterrupted as stop:
            bar.close()
            code = _save_interrupted(stop.plan, args.out / "plan.json", "plan")
            _write_run(args.out / RUN_FILE, args, robot)
            return code
        except pr.CollisionError as exc:
            if exc.plan is None:  # refused before any search (a via point inside an obstacle...): exit 2
                raise
            # No collision-free motion found: the best plan, colliding, is written as a plan that is not a success.
            bar.close()
            collision, result = exc, exc.plan
        else:
            collision = None
    _warn_low_rate(args.rate, result)
    written = (
        ["plan.json", RUN_FILE, "trajectory.csv", "trajectory.json"]
        + (["figures/"] if args.figures else [])
        + (["playback.html"] if args.html else [])
    )
    kept: list[str] = []
    try:
        # Results on disk before anything is printed about them; the plan first, so that
        # Ctrl-C during the figures or the HTML keeps it.
        # (The background processes are ended before the staging directory is kept or removed.)
        with _staged_output(args.out, keep_on_interrupt=PLAN_FILES, kept=kept) as tmp, _ending(background):
            # PNG figures only (SVG doubles the rendering time; pr.plots.paper_figures(...).save(dir) writes both).
            targets = {"figures": tmp / "figures", "html": tmp / "playback.html"}
            for kind, process in background.items():
                process.submit(robot, result, targets[kind])
            with deferred_signals():  # the plan, its run record and its trajectory are kept together or not at all
                result.save(tmp / "plan.json")
                _write_run(tmp / RUN_FILE, args, robot)
                # The motion for a controller: t, q, qd, qdd per joint (CSV) and ROS's JointTrajectory layout (JSON).
                # Feed-forward torques (effort, _tau columns) when the URDF gives the arm its inertias.
                arm = robot if _has_mass(robot) else None
                with _flag_names():
                    result.export_trajectory(tmp / "trajectory.csv", rate=args.rate, approach=args.approach, robot=arm)
                    result.export_trajectory(
                        tmp / "trajectory.json", rate=args.rate, ros=args.ros, approach=args.approach, robot=arm
                    )
            if args.html:
                pr.viz.export_html(robot, result, tmp / "playback.html")
            for process in background.values():
                process.wait()
    except KeyboardInterrupt:
        return _interrupted_after_search("plan", args.out, kept, "the finished plan")
    say(result.summary())
    for stage in result.stages:
        say(_stage_line(stage))
    if result.min_clearance is not None:
        say(_clearance_line(result))
    say(_contract_line(result))
    say(f"wrote {args.out}/: {', '.join(written)}")
    if collision is not None:
        say(
            f"{PROG} plan: error: {_one_line(cli_words(str(collision)))} (the best plan found, colliding, is written; "
            f"exit status {EXIT_NOT_SUCCESS})",
            err=True,
        )
        return EXIT_NOT_SUCCESS
    if not result.success:
        reason = cli_words(result.message)
        say(f"note: not a success (exit status {EXIT_NOT_SUCCESS}): {reason}")
        say(f"{PROG} plan: not a success: {_one_line(reason)}", err=True)
        return EXIT_NOT_SUCCESS
    return EXIT_OK


def _check_rate(rate: float, duration: float) -> None:
    """--rate refused before planning when the path's own duration already gives too many samples."""
    from planar_redundant.planning.result import MAX_EXPORT_SAMPLES

    if duration * rate + 2 > MAX_EXPORT_SAMPLES:
        raise CommandLineError(
            f"--rate {rate:g}: the {duration:g} s path would give {int(duration * rate) + 1:,} samples in each "
            f"trajectory file, above {MAX_EXPORT_SAMPLES:,}; expected --rate <= {(MAX_EXPORT_SAMPLES - 2) / duration:.6g}"
        )


def _warn_low_rate(rate: float, plan: pr.Plan) -> None:
    """A warning when samples every 1 / rate seconds step over whole stretches between via points."""
    gaps = np.diff(plan.times)
    gaps = gaps[gaps > 0]
    if gaps.size and rate * float(gaps.min()) < 2.0:
        say(
            f"{PROG} plan: warning: --rate {rate:g} samples every {1e3 / rate:.3g} ms, but the motion passes via points "
            f"{float(gaps.min()) * 1e3:.3g} ms apart: the trajectory files may not show the motion between them "
            f"(raise --rate to {2.0 / float(gaps.min()):.3g} or more)",
            err=True,
        )


#: The library's words for its arguments -> the command line's (messages a CLI user reads name options).
CLI_WORDS = (
    ("method='gps'", "--method gps"),
    ("remove deviation=", "use --deviation none"),
    ("deviation=None", "--deviation none"),
    ("deviation=", "--deviation "),
    ("lower clearance=", "lower --clearance"),
    ("clearance=", "--clearance "),
    ("link_radius=", "--link-radius "),
    ("tip=", "--tip "),
    ("keep_timing=True", "--keep-timing"),
    ("velocity=", "--max-velocity "),
    ("acceleration=", "--max-acceleration "),
)


def cli_words(text: str) -> str:
    """``text`` with the library's argument names replaced by the command line's options, and the via points
    of a ``--path`` CSV named by their lines (:func:`file_lines`)."""
    for lib, cli in CLI_WORDS:
        text = text.replace(lib, cli)
    return file_lines(text.replace("  ", " ").replace(" ,", ","))


def _contract_line(plan: pr.Plan) -> str:
    """What was checked on the finished motion (planar_redundant.planning.contract), as measured."""
    from planar_redundant.planning import contract

    if plan.violations:
        kinds = ", ".join(dict.fromkeys(v["kind"] for v in plan.violations))
        return f"checked on the finished motion: broken ({kinds}); see the note"
    parts = [
        f"{int(np.sum(~plan.inserted)) if plan.inserted is not None else plan.path.n} via points within "
        f"{plan.tolerance:g} m"
    ]
    if plan.deviation is not None:
        parts.append(f"deviation {plan.deviation:.3e} m")
    n = len(plan.joint_names)
    v = np.asarray(plan.limits.get("retime_velocity", plan.limits.get("velocity", [np.inf] * n)), dtype=float)
    if np.any(np.isfinite(v)):
        peak = contract.peak_rates(plan.trajectory)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = float(np.max(np.where(np.isfinite(v), peak / v, 0.0)))
        parts.append(f"joint speeds up to {ratio:.3f} of their limits")
    if plan.inserted is not None:
        worst = float(plan.errors[plan.inserted].max())
        parts.append(f"{int(plan.inserted.sum())} via point(s) inserted, on the path within {worst:.1e} m")
    return "checked on the finished motion: ok (" + ", ".join(parts) + ")"


def _clearance_line(plan: pr.Plan) -> str:
    """The closest approach along the motion: distance [m], link, obstacle (or other link), time and segment."""
    contact = plan.min_clearance
    if contact is None or not math.isfinite(contact.distance):
        return "min clearance: nothing to check (no obstacle, no pair of non-adjacent links)"
    asked = f"; asked for {plan.clearance:g} m" if plan.clearance is not None else ""
    return f"min clearance: {contact.describe()}{asked}"


#: What the optimizers' exit flags mean, in the command line's words (see pr.optim.GA_EXIT_FLAGS).
GA_FLAG_WORDS = {
    1: "converged (best score no longer changing)",
    3: "stalled for --stall-generations",
    5: "reached the fitness limit",
    0: "ran all --generations",
    -1: "stopped early",
    -5: "ran out of time",
}
#: See pr.optim.PATTERN_SEARCH_EXIT_FLAGS.
PS_FLAG_WORDS = {
    1: "mesh below --mesh-tolerance",
    2: "step below the step tolerance",
    3: "error change below --function-tolerance",
    0: "hit --max-iterations",
}


def _limits(values: list[float] | None, robot: pr.PlanarRobot, flag: str) -> float | list[float] | None:
    """One limit for every joint, or one per joint, as typed."""
    if values is None:
        return None
    if len(values) == 1:
        return values[0]
    if len(values) != robot.n_joints:
        raise CommandLineError(
            f"{flag}: expected one value or {robot.n_joints} (one per joint: {', '.join(robot.joint_names)}), got {len(values)}"
        )
    return values


def _torque_limits(values: list[float | str] | None, robot: pr.PlanarRobot) -> float | str | list[float] | None:
    """--max-torque: ``"urdf"``, one limit, or one per joint."""
    if values is not None and "urdf" in values:
        if len(values) != 1:
            raise CommandLineError("--max-torque: expected urdf alone, or numbers")
        return "urdf"
    return _limits(values, robot, "--max-torque")  # type: ignore[arg-type]


def _has_mass(robot: pr.PlanarRobot) -> bool:
    return sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)) > 0.0


def _flag_counts(flags: Sequence[int], words: dict[int, str]) -> str:
    counts: dict[int, int] = {}
    for f in flags:
        counts[int(f)] = counts.get(int(f), 0) + 1
    return ", ".join(f"{n} {words.get(f, f'exit flag {f}')}" for f, n in sorted(counts.items(), key=lambda kv: -kv[1]))


def _stage_line(stage: pr.Stage) -> str:
    """One line per stage: evaluations, time and why it stopped, in words (not exit flags)."""
    info = stage.info or {}
    reason = stage.exit_reason
    if stage.exit_reason.startswith("interrupted"):
        return f"  {stage.method:<8} {stage.nfev:>9} evaluations  {stage.wall_time:8.3f} s  {reason}"
    if stage.method == "ga" and "exit_flags" in info:
        flags = list(info["exit_flags"])
        reason = f"one GA per via point ({len(flags)}): {_flag_counts(flags, GA_FLAG_WORDS)}"
    elif stage.method == "ga" and "exit_flag" in info:
        reason = f"one GA on the whole path: {_flag_counts([info['exit_flag']], GA_FLAG_WORDS)}"
    elif stage.method == "gps" and "exit_flags" in info:
        flags = list(np.ravel(info["exit_flags"]))
        rounds = int(info.get("restart_rounds", 0))
        reason = f"one search per via point ({len(flags)}): {_flag_counts(flags, PS_FLAG_WORDS)}"
        reason += f"; {rounds} restart round{'s' if rounds != 1 else ''} for via points off target" if rounds else ""
    return f"  {stage.method:<8} {stage.nfev:>9} evaluations  {stage.wall_time:8.3f} s  {reason}"


#: Library parameter -> the option a user of the command line typed.
FLAGS = {
    "population_size": "--population",
    "max_generations": "--generations",
    "elite_count": "--elite-count",
    "crossover_fraction": "--crossover-fraction",
    "max_stall_generations": "--stall-generations",
    "poll_method": "--poll-method",
    "complete_poll": "--complete-poll",
    "mesh_tolerance": "--mesh-tolerance",
    "function_tolerance": "--function-tolerance",
    "max_iterations": "--max-iterations",
    "seed": "--seed",
    "weights": "--weights",
    "tolerance": "--tolerance",
    "deviation": "--deviation",
    "velocity": "--max-velocity",
    "acceleration": "--max-acceleration",
    "torque": "--max-torque",
    "jerk": "--max-jerk",
    "clearance": "--clearance",
    "link_radius": "--link-radius",
    "rate": "--rate",
    "ros": "--ros",
    "approach": "--approach",
}


@contextlib.contextmanager
def _flag_names() -> Iterator[None]:
    """Re-raise an OptionsError about a parameter the user set by a flag in that flag's name."""
    try:
        yield
    except OptionsError as exc:
        flag = FLAGS.get(exc.name)
        if flag is None:
            raise
        expected = exc.expected
        for name, other in FLAGS.items():
            expected = expected.replace(name, other)
        value = (
            " ".join(f"{v:g}" for v in exc.value)
            if isinstance(exc.value, (list, tuple)) and all(isinstance(v, (int, float)) for v in exc.value)
            else f"{exc.value}"
        )
        raise CommandLineError(f"{flag} {value}: expected {expected}") from None


def _load_robot(
    urdf: Path | None,
    tip: str | None,
    *,
    robot: str | None = None,
    tip_offset: Sequence[float] | None = None,
    package_dirs: Sequence[Path] | None = None,
    warn: bool = False,
) -> pr.PlanarRobot:
    """The arm of --urdf FILE or --robot NAME (else the shipped one), with --tip, --tip-offset [m] and --package-dir.

    With ``warn``, joints that do not move the tip are named on stderr (see :func:`_idle_warning`).
    """
    dirs = []
    for d in package_dirs or ():
        if not Path(d).is_dir():
            raise CommandLineError(
                f"--package-dir {str(d)!r}: expected an existing directory (one that holds the package of package://PKG/...)"
            )
        dirs.append(str(Path(d).resolve()))
    if robot is not None:
        try:
            arm = pr.PlanarRobot.from_example_robot_data(robot, tip=tip, tip_offset=tip_offset, package_dirs=dirs)
        except pr.OptionsError as exc:
            if exc.name != "name":
                raise
            raise CommandLineError(f"--robot {robot!r}: expected {exc.expected}") from None
    elif urdf is None and tip is None and tip_offset is None and not dirs:
        arm = pr.PlanarRobot.default()
    else:
        arm = pr.PlanarRobot.from_urdf(
            _shipped_urdf() if urdf is None else urdf,
            tip=tip or ("tool0" if urdf is None else None),
            package_dirs=dirs,
            tip_offset=tip_offset,
        )
    if warn and arm.idle_joints:
        print(f"{PROG}: warning: {_idle_warning(arm)}", file=sys.stderr, flush=True)
    return arm


def _idle_warning(robot: pr.PlanarRobot) -> str:
    """Which joints cannot move the tip, and what to do about it."""
    names = ", ".join(repr(n) for n in robot.idle_joints)
    point = (
        f"the point {_vec(robot.tip_offset)} m of {robot.tip!r}"
        if np.any(robot.tip_offset != 0)
        else f"the origin of {robot.tip!r}"
    )
    useful = robot.n_joints - len(robot.idle_joints)
    return (
        f"joint {names} does not move the tip ({point} lies on its axis), so only {useful} of the {robot.n_joints} joints "
        f"move it; track a point away from the axis with --tip-offset X Y Z [m, in the frame of {robot.tip}]"
    )


def _shipped_urdf() -> Path:
    from planar_redundant.model.robot import default_urdf_path

    return default_urdf_path()


def _scene_options(args: argparse.Namespace, robot: pr.PlanarRobot, flags: dict[str, Any]) -> dict[str, Any]:
    """``plan --scene``: the scene's options and obstacles, replaced by the flags given (those not at their default).

    The scene's obstacles come first, then those of --obstacles / --obstacle.
    """
    from planar_redundant.studio.scene import read_scene

    scene = read_scene(args.scene)
    options = scene.plan_arguments(robot)
    plan_parser = _plan_parser(argparse.ArgumentParser(prog=PROG).add_subparsers())
    default = plan_parser.get_default
    given = {
        "method": args.method != default("method"),
        "formulation": args.formulation != default("formulation"),
        "weights": args.weights is not None,
        "q_init": args.q_init is not None,
        "seed": args.seed != default("seed"),
        "tolerance": args.tolerance != default("tolerance"),
        "deviation": args.deviation != default("deviation"),
        "velocity": args.max_velocity is not None,
        "acceleration": args.max_acceleration is not None,
        "clearance": args.clearance is not None,
        "link_radius": args.link_radius is not None,
        "keep_timing": bool(args.keep_timing),
        "torque": args.max_torque is not None,
        "jerk": args.max_jerk is not None,
        "roadmap": getattr(args, "roadmap_resolution", None) is not None,
    }
    for name, is_given in given.items():
        if is_given:
            options[name] = flags[name]
    ga_flags = ("population", "generations", "elite_count", "crossover_fraction", "stall_generations")
    ps_flags = ("poll_method", "complete_poll", "mesh_tolerance", "function_tolerance", "max_iterations")
    if any(getattr(args, f) is not None for f in ga_flags):
        options["ga_options"] = flags["ga_options"]
    if any(getattr(args, f) is not None for f in ps_flags):
        options["ps_options"] = flags["ps_options"]
    extra = tuple(flags["obstacles"] or ())
    if extra:
        options["obstacles"] = pr.obstacles.as_obstacles([*options.get("obstacles", ()), *extra])
    return options


def _build_path(args: argparse.Namespace, robot: pr.PlanarRobot | None = None) -> tuple[pr.Path, pr.Weights]:
    """The path of ``--path`` (or ``--scene``) and the paper's weights for it (the line's for a CSV or a scene)."""
    if (args.path is None) == (getattr(args, "scene", None) is None):
        raise CommandLineError(
            "--path and --scene: expected exactly one of them (the paper's line or circle, a CSV of via points, or a studio scene)"
        )
    given = {flag for flag in ("start", "end", "center", "radius", "points") if getattr(args, flag) is not None}
    if args.path is None:
        if given:
            raise CommandLineError(
                f"--{sorted(given)[0]} does not apply to --scene (the scene's path is planned as saved)"
            )
        from planar_redundant.studio.scene import read_scene

        return read_scene(args.scene).path, pr.paper.LINE_WEIGHTS
    allowed = {"line": {"start", "end", "points"}, "circle": {"center", "radius", "points"}}.get(args.path, set())
    extra = sorted(given - allowed)
    if extra:
        kind = args.path if args.path in ("line", "circle") else "a CSV path"
        raise CommandLineError(
            f"--{extra[0]} does not apply to {kind} (line: --start --end --points; circle: --center --radius --points)"
        )
    if args.path == "line":
        paper = pr.paper.line_path().meta
        path = pr.paths.line(
            args.start or paper["start"],
            args.end or paper["end"],
            n=args.points or 20,
            duration=args.duration,
            name="line",
        )
        return path, pr.paper.LINE_WEIGHTS
    if args.path == "circle":
        paper = pr.paper.circle_path().meta
        radius = args.radius if args.radius is not None else paper["radius"]
        path = pr.paths.circle(
            args.center or paper["center"], radius, n=args.points or 20, duration=args.duration, name="circle"
        )
        return path, pr.paper.CIRCLE_WEIGHTS
    numbers: list[int] = []
    points = read_points_csv(args.path, axes=_axis_names(robot) if robot is not None else ("x", "y"), line_numbers=numbers)
    _CSV_LINES.append((Path(args.path).name, numbers))
    name = Path(args.path).stem or "points"
    if points.shape[1] == 3:  # x, y, t: explicit times (a pause repeats a point)
        return pr.paths.from_points(points[:, :2], times=points[:, 2], name=name), pr.paper.LINE_WEIGHTS
    return pr.paths.from_points(points, args.duration, name=name), pr.paper.LINE_WEIGHTS


def _axis_names(robot: pr.PlanarRobot) -> tuple[str, str]:
    """Names of the world axes along the plane's e1, e2 (``("x", "z")`` for an arm in the XZ plane); x, y otherwise."""
    names = []
    for e in (robot.e1, robot.e2):
        k = int(np.argmax(np.abs(e)))
        if abs(abs(float(e[k])) - 1.0) > 1e-9:
            return ("x", "y")
        names.append("xyz"[k])
    return (names[0], names[1])


def read_points_csv(
    filename: str | os.PathLike[str], *, axes: Sequence[str] = ("x", "y"), line_numbers: list[int] | None = None
) -> np.ndarray:
    """``--path FILE.csv``: :func:`planar_redundant.paths.path.read_csv`, with the option named when the file is missing."""
    path = Path(filename)
    if not path.exists():
        raise InvalidPathError(
            f"--path {str(path)!r}: expected 'line', 'circle' or an existing CSV file of x,y via points"
        )
    return pr.paths.read_csv(path, axes=axes, line_numbers=line_numbers)


#: ``(file name, line number of each via point)`` of the ``--path FILE.csv`` being planned, for messages.
_CSV_LINES: list[tuple[str, list[int]]] = []
_VIA_POINTS = re.compile(r"(via points? |#)(\d+)(?:( and )(\d+))?")


def file_lines(text: str) -> str:
    """``text`` with each via point it names (``via point 3``, ``via points 3 and 4``, ``#3``) followed by its
    line in the ``--path`` CSV, when the path came from one."""
    if not _CSV_LINES:
        return text
    name, numbers = _CSV_LINES[-1]

    def line_of(k: str) -> str:
        i = int(k)
        return f"line {numbers[i]}" if 0 <= i < len(numbers) else "?"

    def named(m: re.Match[str]) -> str:
        if m.group(4) is None:
            return f"{m.group(0)} ({line_of(m.group(2))} of {name})"
        return f"{m.group(0)} ({line_of(m.group(2))} and {line_of(m.group(4))} of {name})"

    return _VIA_POINTS.sub(named, text)


def _q_init(robot: pr.PlanarRobot, values: list[float]) -> np.ndarray:
    """``--q-init`` [deg for revolute joints, m for sliders] -> joints [rad, m], checked against the limits in the user's units."""
    rotary = np.array([t != "prismatic" for t in robot.joint_types])
    units = ", ".join(f"{n} [{'deg' if r else 'm'}]" for n, r in zip(robot.joint_names, rotary, strict=True))
    if len(values) != robot.n_joints:
        raise CommandLineError(
            f"--q-init: expected {robot.n_joints} values, one per joint ({units}), got {len(values)}"
        )
    q = np.where(rotary, np.deg2rad(values), np.asarray(values, dtype=float))
    outside = np.flatnonzero((q < robot.lower - 1e-12) | (q > robot.upper + 1e-12))
    if outside.size:
        k = int(outside[0])
        lo, hi = np.rad2deg([robot.lower[k], robot.upper[k]]) if rotary[k] else (robot.lower[k], robot.upper[k])
        unit = "deg" if rotary[k] else "m"
        raise CommandLineError(
            f"--q-init: {robot.joint_names[k]} = {values[k]:g} {unit} is outside its limits [{lo:.6g}, {hi:.6g}] {unit}"
        )
    return q


def _options(args: argparse.Namespace) -> tuple[pr.optim.GAOptions, pr.optim.PatternSearchOptions]:
    """Table 1 / the planner's pattern search defaults with the flags given replaced (validated again)."""
    ga_flags = {
        "population": "population_size",
        "generations": "max_generations",
        "elite_count": "elite_count",
        "crossover_fraction": "crossover_fraction",
        "stall_generations": "max_stall_generations",
    }
    ps_flags = {
        "poll_method": "poll_method",
        "complete_poll": "complete_poll",
        "mesh_tolerance": "mesh_tolerance",
        "function_tolerance": "function_tolerance",
        "max_iterations": "max_iterations",
    }
    ga = {field: getattr(args, flag) for flag, field in ga_flags.items() if getattr(args, flag) is not None}
    ps = {field: getattr(args, flag) for flag, field in ps_flags.items() if getattr(args, flag) is not None}
    population = ga.get("population_size", GA.population_size)
    elite = ga.get("elite_count", GA.elite_count)
    if is_integer(population) and is_integer(elite) and elite >= population:
        given = "" if args.elite_count is not None else f" (the default; pass --elite-count below {population})"
        raise CommandLineError(
            f"--elite-count {elite}{given} must be below --population {population}, so that children are made"
        )
    with _flag_names():
        return replace(GA, **ga), replace(PS, **ps)


def _write_run(filename: Path, args: argparse.Namespace, robot: pr.PlanarRobot) -> None:
    """run.json: how the plan was made, and which URDF and tip ``show`` should load."""
    urdf = None if args.urdf is None else str(Path(args.urdf).resolve())
    dirs = [str(Path(d).resolve()) for d in args.package_dir or ()]
    record = {
        "format": "planar_redundant.run/1",
        "command": [PROG, *sys.argv[1:]],
        "urdf": urdf,
        "robot": args.robot,
        "tip": robot.tip,
        "tip_offset": robot.tip_offset.tolist(),
        "package_dirs": dirs,
        "version": pr.__version__,
        **_measured_on(),
    }
    atomic_write_text(filename, json.dumps(record, indent=1) + "\n")


def _save_interrupted(p: pr.Plan, filename: Path, command: str) -> int:
    with deferred_signals():  # written whole even if a second signal arrives
        p.save(filename)
    by = _by_signal(io.SignalGuard._current) if io.SignalGuard._current is not None else ""
    say(
        f"{PROG} {command}: interrupted{by}: the best plan so far (interrupted=true, E_e {p.total_error:.3e} m) is in {filename}",
        err=True,
    )
    return _status_interrupted()


# -- show -------------------------------------------------------------------------------------
def _show(args: argparse.Namespace) -> int:
    p = pr.Plan.load(args.plan)
    robot = _show_robot(args)
    if list(robot.joint_names) != list(p.joint_names):
        raise CommandLineError(
            f"the plan moves joints {p.joint_names} but {robot.name} has {robot.joint_names}; "
            "pass the plan's arm with --urdf FILE or --robot NAME"
        )
    viewer = None
    try:
        with deferred_signals():  # a signal while the server starts would lose its handle
            viewer = pr.viz.Viewer(robot, quiet=True)
        # From here the server ends with the finally block, however the command ends
        # (Ctrl-C, SIGTERM, SIGHUP, an error).
        say(f"meshcat viewer at {viewer.url}")
        viewer.show(p)
        if args.once:
            say(f"playing once ({p.path.duration:g} s)")
            viewer.play(p, loop=False)
            return EXIT_OK
        say(f"playing in a loop ({p.path.duration:g} s per pass); Ctrl-C to stop")
        try:
            playback = viewer.play(p, loop=True)  # runs in a background thread
            while not playback.wait(0.5):
                pass
            if playback.error is not None:
                raise playback.error
        except KeyboardInterrupt:
            guard = io.SignalGuard._current
            if guard is not None and guard.received not in (None, getattr(signal, "SIGINT", None)):
                raise  # SIGTERM, SIGHUP: 128 + signum, after the server is ended
            say("stopped")  # Ctrl-C is how a looping show is meant to end
    finally:
        if viewer is not None:
            with deferred_signals():
                viewer.close()
    return EXIT_OK


def _show_robot(args: argparse.Namespace) -> pr.PlanarRobot:
    """show's arm: --urdf / --robot as given, else the one run.json beside the plan records (urdf or robot, tip, tip offset, package dirs)."""
    urdf, tip, name, offset = args.urdf, args.tip, args.robot, args.tip_offset
    dirs = list(args.package_dir or ())
    run = args.plan.parent / RUN_FILE
    if urdf is None and name is None and run.is_file():
        with contextlib.suppress(OSError, ValueError, AttributeError, TypeError):
            record = json.loads(run.read_text(encoding="utf-8"))
            urdf = Path(record["urdf"]) if record.get("urdf") else None
            name = record.get("robot") or None
            tip = tip or record.get("tip")
            if offset is None and record.get("tip_offset") is not None:
                offset = [float(v) for v in record["tip_offset"]]
            dirs += [Path(d) for d in record.get("package_dirs") or () if Path(d).is_dir()]
    return _load_robot(urdf, tip, robot=name, tip_offset=offset, package_dirs=dirs)


# -- info -------------------------------------------------------------------------------------
def _info(args: argparse.Namespace) -> int:
    if (args.urdf is None) == (args.robot is None):
        raise CommandLineError(
            "expected a URDF file (info FILE.urdf) or an example-robot-data name (info --robot NAME)"
        )
    if args.robot is not None:
        from planar_redundant.model.robot import example_robot_data_urdf

        try:
            source = example_robot_data_urdf(args.robot)
        except pr.OptionsError as exc:
            raise CommandLineError(f"--robot {args.robot!r}: expected {exc.expected}") from None
    else:
        source = args.urdf
    given = []
    for d in args.package_dir or ():
        if not Path(d).is_dir():
            raise CommandLineError(
                f"--package-dir {str(d)!r}: expected an existing directory (one that holds the package of package://PKG/...)"
            )
        given.append(str(Path(d).resolve()))
    obstacles = None
    description = pr.urdf.describe_urdf(source)
    print(f"URDF    {source}" + (f" (example-robot-data's {args.robot})" if args.robot else ""))
    print(f"robot   {description['name']}")
    joints = description["joints"]
    moving = [j for j in joints if j["type"] != "fixed"]
    print(f"joints  {len(moving)} moving, {len(joints) - len(moving)} fixed")
    for j in joints:
        print("  " + _joint_line(j))
    xml, path = pr.urdf.read_urdf(source)
    meshes = pr.urdf.mesh_files(xml)
    if meshes:
        missing = pr.urdf.missing_meshes(xml, pr.urdf.package_search_dirs(xml, path, given), path)
        found = (
            "all found"
            if not missing
            else (
                f"{len(missing)} not found ({', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''}): the viewer draws cylinders; "
                "give the directory that holds the package with --package-dir DIR, or set ROS_PACKAGE_PATH"
            )
        )
        print(f"meshes  {len(meshes)} visual mesh files, {found}")
    leaves = list(description["leaves"])
    print(f"leaves  {', '.join(leaves) or '-'} (tip candidates)")
    tips = [args.tip] if args.tip else leaves
    usable = 0
    failures: list[str] = []
    for tip in tips:
        try:
            robot = pr.PlanarRobot.from_urdf(source, tip=tip, tip_offset=args.tip_offset, package_dirs=given)
        except PlanarRedundantError as exc:
            failures.append(f"tip {tip!r}: {_one_line(exc)}")
            if len(tips) > 1:
                print(f"tip {tip}: not usable: {_one_line(exc)}")
            continue
        usable += 1
        inner, outer = robot.reach()
        print(f"tip {robot.tip}: planar chain of {robot.n_joints} joints ({', '.join(robot.joint_names)})")
        if np.any(robot.tip_offset != 0):
            print(f"  point   {_vec(robot.tip_offset)} m in {robot.tip}'s frame is the tracked tip")
        print(
            f"  plane   normal {_vec(robot.normal)}, e1 {_vec(robot.e1)}, e2 {_vec(robot.e2)} (world), offset {robot.offset:.4g} m along the normal"
        )
        print(
            "          a world point p has plane coordinates (p.e1, p.e2) [m], those of paths and --start/--end/--center;"
        )
        print(
            f"          their origin is the world origin projected onto the tip's plane ({robot.offset:.4g} m along the normal)"
        )
        print(f"  base    {_vec(robot.base)} m (plane coordinates)")
        print(f"  reach   {inner:.4g} m <= r <= {outer:.4g} m around the base (joint limits ignored)")
        if robot.idle_joints:
            print(f"  warning {_idle_warning(robot)}")
        # Obstacles of a URDF are sliced by this tip's plane: read for each tip (the last one is listed).
        obstacles = _obstacles(args, robot)
        for line in _collision_lines(robot, obstacles, args.clearance, args.link_radius):
            print("  " + line)
    if obstacles:
        print(f"obstacles {len(obstacles)} (plane coordinates), clearance {args.clearance or 0:g} m")
        for o in obstacles:
            print(f"  {o.name}: {o.describe()}")
    if not usable:
        raise CommandLineError(failures[0] if failures else f"{source}: no leaf link to use as a tip")
    return 0


def _collision_lines(
    robot: pr.PlanarRobot, obstacles: Sequence[Any] | None, clearance: float | None, link_radius: float | None
) -> list[str]:
    """info: the arm's collision geometry as plan uses it (pr.obstacles.arm_geometry), and obstacles over its base."""
    try:
        arm = pr.obstacles.arm_geometry(robot, link_radius)
    except PlanarRedundantError as exc:  # info reports what it can: the rest of the arm is still described
        return [f"geometry cannot be read for collisions: {_one_line(exc)}"]
    if arm.source == "links":
        given = "--link-radius" if link_radius is not None else "default 0; --link-radius R to change it"
        source = (
            f"one capsule per link around its joint-to-joint segment, radius {arm.capsules[0].radius:g} m ({given})"
        )
    else:
        source = "the URDF's <collision> elements, each as the capsule around its outline in the plane"
    pairs = arm.self_pairs.shape[0]
    lines = [f"geometry {len(arm.capsules)} capsules for collisions: {source}"]
    lines += [" " * 9 + d for d in arm.describe()]
    lines.append(
        f"         self-collision: {pairs} pair{'s' if pairs != 1 else ''} of non-adjacent links checked"
        + (f" ({', '.join(f'{arm.names[i]}-{arm.names[j]}' for i, j in arm.self_pairs)})" if pairs else "")
    )
    if obstacles:
        scene = pr.obstacles.Scene(robot, obstacles, clearance or 0.0, link_radius, arm=arm)
        for link, name, d in scene.fixed_contacts():
            lines.append(
                f"warning {name} is {'over' if d < 0 else 'within the clearance of'} {link} ({d:.4g} m), "
                "which no joint moves: plan will refuse it"
            )
    return lines


def _joint_line(j: dict[str, Any]) -> str:
    text = f"{j['name']:<16} {j['type']:<10} {j['parent']} -> {j['child']}"
    if j["type"] == "fixed":
        return text
    text += f"  axis {_vec(j['axis'])}"
    if j["type"] == "continuous":
        return text + "  no limits"
    lo, hi = j["lower"], j["upper"]
    if lo is None or hi is None:
        return text + "  limits not given"
    if lo == hi:  # URDF's default 0, 0 (example-robot-data's double pendulum): no limits, not a locked joint
        return (
            text + f"  limits [{lo:.4g}, {hi:.4g}] {'m' if j['type'] == 'prismatic' else 'rad'}: empty, treated as none"
        )
    if j["type"] == "prismatic":
        return text + f"  [{lo:.4g}, {hi:.4g}] m"
    return text + f"  [{lo:.4g}, {hi:.4g}] rad = [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg"


def _vec(v: Any) -> str:
    # + 0.0 turns -0.0 into 0.0 for display
    return "(" + ", ".join(f"{x:.4g}" for x in np.asarray(v, dtype=float) + 0.0) + ")"


# -- study ------------------------------------------------------------------------------------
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


def _study_path(spec: str, duration: float) -> pr.Path:
    """--path of study: the paper's line or circle as they are, or a CSV of via points."""
    if spec == "line":
        return pr.paper.line_path()
    if spec == "circle":
        return pr.paper.circle_path()
    points = read_points_csv(spec)
    name = Path(spec).stem or "points"
    if points.shape[1] == 3:
        return pr.paths.from_points(points[:, :2], times=points[:, 2], name=name)
    return pr.paths.from_points(points, duration, name=name)


def _study(args: argparse.Namespace) -> int:
    import concurrent.futures as cf

    from planar_redundant.studies.study import StudyInterrupted, ignore_sigint

    _check_out(args.out)
    if args.workers < 1:
        raise CommandLineError(f"--workers {args.workers}: expected a number of processes >= 1 (1: serially)")
    robot = _load_robot(
        args.urdf, args.tip, robot=args.robot, tip_offset=args.tip_offset, package_dirs=args.package_dir, warn=True
    )
    paths = [_study_path(p, args.duration) for p in (args.path or ["line", "circle"])]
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
            with _staged_output(args.out) as tmp, deferred_signals():  # the finished records are written whole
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
        with _staged_output(args.out, keep_on_interrupt=records, kept=kept) as tmp:
            with deferred_signals():
                result.save(tmp)
            result.figure().savefig(tmp / "study.png", dpi=110)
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


# -- output -----------------------------------------------------------------------------------
def _studio(args: argparse.Namespace) -> int:
    """``studio``: serve the page until Ctrl-C (exit 0), SIGTERM or SIGHUP (128 + the signal, after the worker is ended)."""
    from planar_redundant.studio.robots import robot_spec
    from planar_redundant.studio.server import serve

    robot = _load_robot(
        args.urdf, args.tip, robot=args.robot, tip_offset=args.tip_offset, package_dirs=args.package_dir, warn=True
    )
    spec = robot_spec(args.urdf, args.robot, args.tip, args.tip_offset, args.package_dir)
    received = serve(
        robot, spec, host=args.host, port=args.port, open_browser=args.browser, plan_timeout=args.plan_timeout, say=say
    )
    if received is not None and received != getattr(signal, "SIGINT", None):
        say(f"{PROG} studio: stopped by {signal.Signals(received).name}", err=True)
        return 128 + int(received)
    say("stopped")
    return EXIT_OK


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise CommandLineError(f"--out {str(out)!r} exists and is not a directory")


def _staged_output(out: Path, *, keep_on_interrupt: Sequence[str] = (), kept: list[str] | None = None) -> Any:
    """A temporary directory beside ``out`` whose files are moved in when the block succeeds; see :func:`_cli_io.staged_output`."""
    _check_out(out)
    return io.staged_output(out, keep_on_interrupt=keep_on_interrupt, kept=kept, error=CommandLineError)


def _measured_on() -> dict[str, str]:
    machine = f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    return {"date": datetime.date.today().isoformat(), "machine": machine}


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
