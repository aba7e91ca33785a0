"""The ``planar-redundant`` parser's shared parts: argument types (one message style: "expected ..., got ..."),
the parser class (usage errors on one line), the exit statuses' epilog and the flags several sub-commands take
(robot, obstacles, outputs)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from planar_redundant.cli.common import _one_line
from planar_redundant.model.robot import PLANAR_EXAMPLE_ROBOTS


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


EPILOG = """exit status:
  0    done: every file promised is in --out (and, for plan, the plan met --tolerance)
  2    bad input: one line on stderr naming the option; or a file that cannot be written
       (disk full, file too large): one line naming it; nothing written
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
