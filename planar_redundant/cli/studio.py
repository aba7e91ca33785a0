"""``planar-redundant studio``: plan interactively in the browser (:mod:`planar_redundant.studio`)."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path
from typing import Any

from planar_redundant.cli.arguments import EPILOG, _add_robot_flags, _at_least, _positive
from planar_redundant.cli.common import EXIT_OK, PROG, _load_robot
from planar_redundant.cli.io import say


def add_parser(sub: Any) -> None:
    """``studio``: plan interactively in the browser (planar_redundant.studio)."""
    sd = sub.add_parser(
        "studio",
        help="plan interactively in the browser: drag the path and obstacles in the arm's plane, replanned as you drag",
        description="Serve the studio page on a local address and print it: the arm's plane as an editor (path, "
        "obstacles), the plan drawn in the plane and in meshcat, replanned after every edit. Stops on Ctrl-C, "
        "SIGTERM or SIGHUP. The JSON API (POST /api/plan, GET /api/robot) is described in docs/studio.md.",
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


def run(args: argparse.Namespace) -> int:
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
