"""What the ``planar-redundant`` sub-commands share: the exit statuses, the command-line error, the robot
and obstacles of the shared flags, messages in the command line's words, progress, Ctrl-C and staged output.

Each sub-command is a module of this package (``plan``, ``reproduce`` ...) that imports this one and
:mod:`planar_redundant.cli.arguments` (the argparse types and the flags several sub-commands take), never
another sub-command's; :mod:`planar_redundant.cli.commands` builds the parser and dispatches.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import signal
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import planar_redundant as pr
from planar_redundant.cli import io
from planar_redundant.cli.io import deferred_signals, say
from planar_redundant.errors import InvalidPathError, OptionsError, PlanarRedundantError
from planar_redundant.progress import ProgressBar

PROG = "planar-redundant"
RUN_FILE = "run.json"


class CommandLineError(PlanarRedundantError):
    """A command-line argument that the library cannot check by itself (conflicting flags, --out)."""


#: Exit statuses (see the docstring of planar_redundant.cli.commands).
EXIT_OK, EXIT_BUG, EXIT_BAD_INPUT, EXIT_NOT_SUCCESS = 0, 1, 2, 3


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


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


def path_from_csv(
    filename: str | os.PathLike[str],
    robot: pr.PlanarRobot | None,
    duration: float,
    *,
    line_numbers: list[int] | None = None,
) -> pr.Path:
    """``--path FILE.csv`` of ``plan`` and ``study``: the via points [m] in the arm's plane coordinates, the header
    naming the plane's axes (``x,z`` for an arm in the XZ plane, see :func:`_axis_names`) or ``x,y``; with a
    third column ``t`` [s] the times are the file's, else they follow arc length over ``duration`` [s].

    ``line_numbers``, if given, receives the file's line number of each via point (for messages).
    """
    numbers: list[int] = []
    axes = _axis_names(robot) if robot is not None else ("x", "y")
    points = read_points_csv(filename, axes=axes, line_numbers=numbers)
    if line_numbers is not None:
        line_numbers.extend(numbers)
    name = Path(filename).stem or "points"
    if points.shape[1] == 3:  # x, y, t: explicit times (a pause repeats a point)
        return pr.paths.from_points(points[:, :2], times=points[:, 2], name=name)
    return pr.paths.from_points(points, duration, name=name)


def _axis_names(robot: pr.PlanarRobot) -> tuple[str, str]:
    """Names of the world axes along the plane's e1, e2 (``("x", "z")`` for an arm in the XZ plane); x, y otherwise."""
    names = []
    for e in (robot.e1, robot.e2):
        k = int(np.argmax(np.abs(e)))
        if abs(abs(float(e[k])) - 1.0) > 1e-9:
            return ("x", "y")
        names.append("xyz"[k])
    return (names[0], names[1])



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


def _vec(v: Any) -> str:
    # + 0.0 turns -0.0 into 0.0 for display
    return "(" + ", ".join(f"{x:.4g}" for x in np.asarray(v, dtype=float) + 0.0) + ")"


def _obstacles(
    args: argparse.Namespace, robot: pr.PlanarRobot, left_out: list[str] | None = None
) -> tuple[pr.obstacles.Obstacle, ...] | None:
    """The obstacles of --obstacles FILE (in order) then --obstacle X Y R; None when neither is given.

    A ``.urdf`` file holds fixed objects in 3D (:func:`pr.obstacles.from_urdf`): their collision
    geometry within ``d`` of the arm's plane counts, ``d`` the links' half-thickness (--link-radius,
    else the reach of the arm's URDF collision geometry off the plane) plus --clearance. Geometry outside
    that slab is left out with a warning (one line on stderr); ``left_out``, if given, receives its names.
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
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", pr.obstacles.MissedGeometryWarning)
                found.extend(
                    pr.obstacles.from_urdf(
                        robot,
                        filename,
                        package_dirs=[str(d) for d in args.package_dir or ()],
                        half_thickness=reach + (args.clearance or 0.0),
                    )
                )
            for w in caught:  # said again outside, where the command shows warnings (each once)
                if isinstance(w.message, pr.obstacles.MissedGeometryWarning) and left_out is not None:
                    left_out.extend(w.message.geometry)
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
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


def _by_signal(guard: io.SignalGuard) -> str:
    if guard.received is None or guard.received == getattr(signal, "SIGINT", None):
        return ""
    return f" by {signal.Signals(guard.received).name}"


def _status_interrupted() -> int:
    guard = io.SignalGuard._current
    return guard.status() if guard is not None else 130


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


def _save_interrupted(p: pr.Plan, filename: Path, command: str) -> int:
    with deferred_signals():  # written whole even if a second signal arrives
        p.save(filename)
    by = _by_signal(io.SignalGuard._current) if io.SignalGuard._current is not None else ""
    say(
        f"{PROG} {command}: interrupted{by}: the best plan so far (interrupted=true, E_e {p.total_error:.3e} m) is in {filename}",
        err=True,
    )
    return _status_interrupted()


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise CommandLineError(f"--out {str(out)!r} exists and is not a directory")


def _staged_output(
    out: Path, *, keep_on_interrupt: Sequence[str] = (), kept: list[str] | None = None, owned: Sequence[str] = ()
) -> Any:
    """A temporary directory beside ``out`` whose files are moved in when the block succeeds, replacing the
    command's previous outputs ``owned`` as a whole; see :func:`planar_redundant.cli.io.staged_output`."""
    _check_out(out)
    return io.staged_output(out, keep_on_interrupt=keep_on_interrupt, kept=kept, error=CommandLineError, owned=owned)


def _measured_on() -> dict[str, str]:
    machine = f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    return {"date": datetime.date.today().isoformat(), "machine": machine}
