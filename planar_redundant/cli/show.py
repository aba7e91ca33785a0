"""``planar-redundant show``: live meshcat playback of a plan, until Ctrl-C."""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
from pathlib import Path
from typing import Any

import planar_redundant as pr
from planar_redundant.cli import io
from planar_redundant.cli.arguments import _add_robot_flags
from planar_redundant.cli.common import EXIT_OK, RUN_FILE, CommandLineError, _load_robot
from planar_redundant.cli.io import deferred_signals, say


def add_parser(sub: Any) -> None:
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


def run(args: argparse.Namespace) -> int:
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
            say(f"playing once ({p.duration:g} s)")  # the plan's own timing (retimed: not the path's)
            viewer.play(p, loop=False)
            return EXIT_OK
        say(f"playing in a loop ({p.duration:g} s per pass); Ctrl-C to stop")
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
