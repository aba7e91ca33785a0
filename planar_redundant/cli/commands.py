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
         unreachable path, a bad number, a via point inside an obstacle), or an
         output that cannot be written (a full disk, a file too large: one line
         naming the file in --out, pr.OutputError); nothing written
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

This module builds the parser and dispatches (``COMMANDS``). Each sub-command is a module of this package
(``reproduce``, ``plan``, ``show``, ``info``, ``warm_up``, ``study``, ``studio``) with ``add_parser(sub)``, its
arguments, and ``run(args)``, the command, returning the exit status; what several of them share is in
:mod:`planar_redundant.cli.common` (exit statuses, errors, robot loading, messages, progress, staged output)
and :mod:`planar_redundant.cli.arguments` (argument types, the parser class, shared flags). A sub-command's
module imports those two, never another sub-command's.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import traceback
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

import planar_redundant as pr
from planar_redundant.cli import arguments, common, info, io, plan, reproduce, show, studio, study, warm_up  # noqa: F401
from planar_redundant.cli.arguments import EPILOG, _Parser
from planar_redundant.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_BUG,
    PROG,
    CommandLineError,
    _by_signal,
    _one_line,
    cli_words,
    read_points_csv,
)
from planar_redundant.cli.io import say
from planar_redundant.errors import PlanarRedundantError, PlanarRedundantWarning

__all__ = ["CommandLineError", "main", "read_points_csv"]

#: The sub-commands, in the order of ``--help``: each module's ``add_parser(sub)`` declares its arguments,
#: its ``run(args)`` runs it and returns the exit status.
COMMANDS = {
    "reproduce": reproduce,
    "plan": plan,
    "show": show,
    "info": info,
    "warm-up": warm_up,
    "study": study,
    "studio": studio,
}


#: Where the names this module held before the sub-commands had modules of their own (issue 21) live now:
#: still importable from here (:func:`__getattr__`) for one release. ``_plan`` is ``plan.run``, ``_plan_parser``
#: ``plan.add_parser`` (and so for every sub-command).
_MOVED: dict[str, tuple[str, str]] = {
    "RUN_FILE": ("common", "RUN_FILE"),
    "EXIT_OK": ("common", "EXIT_OK"),
    "EXIT_NOT_SUCCESS": ("common", "EXIT_NOT_SUCCESS"),
    "CLI_WORDS": ("common", "CLI_WORDS"),
    "_CSV_LINES": ("common", "_CSV_LINES"),
    "_VIA_POINTS": ("common", "_VIA_POINTS"),
    "file_lines": ("common", "file_lines"),
    "_load_robot": ("common", "_load_robot"),
    "_idle_warning": ("common", "_idle_warning"),
    "_shipped_urdf": ("common", "_shipped_urdf"),
    "_vec": ("common", "_vec"),
    "_obstacles": ("common", "_obstacles"),
    "_bar_enabled": ("common", "_bar_enabled"),
    "_progress": ("common", "_progress"),
    "_status_interrupted": ("common", "_status_interrupted"),
    "_interrupted_after_search": ("common", "_interrupted_after_search"),
    "_save_interrupted": ("common", "_save_interrupted"),
    "_check_out": ("common", "_check_out"),
    "_staged_output": ("common", "_staged_output"),
    "_measured_on": ("common", "_measured_on"),
    "_real": ("arguments", "_real"),
    "_nonnegative": ("arguments", "_nonnegative"),
    "_positive_limit": ("arguments", "_positive_limit"),
    "_torque_limit": ("arguments", "_torque_limit"),
    "_deviation": ("arguments", "_deviation"),
    "_distance": ("arguments", "_distance"),
    "_grid_step": ("arguments", "_grid_step"),
    "_positive": ("arguments", "_positive"),
    "_integer": ("arguments", "_integer"),
    "_via_points": ("arguments", "_via_points"),
    "_at_least": ("arguments", "_at_least"),
    "_fraction": ("arguments", "_fraction"),
    "_output_flags": ("arguments", "_output_flags"),
    "_obstacle_flags": ("arguments", "_obstacle_flags"),
    "_PLANAR_EXAMPLES": ("arguments", "_PLANAR_EXAMPLES"),
    "_add_robot_flags": ("arguments", "_add_robot_flags"),
    "PLAYBACK_RUN": ("reproduce", "PLAYBACK_RUN"),
    "_plan_filename": ("reproduce", "_plan_filename"),
    "_reproduce_parser": ("reproduce", "add_parser"),
    "_reproduce": ("reproduce", "run"),
    "PLAN_FILES": ("plan", "PLAN_FILES"),
    "_start_outputs": ("plan", "_start_outputs"),
    "_ending": ("plan", "_ending"),
    "_plan_with": ("plan", "_plan_with"),
    "_check_rate": ("plan", "_check_rate"),
    "_warn_low_rate": ("plan", "_warn_low_rate"),
    "_contract_line": ("plan", "_contract_line"),
    "_clearance_line": ("plan", "_clearance_line"),
    "GA_FLAG_WORDS": ("plan", "GA_FLAG_WORDS"),
    "PS_FLAG_WORDS": ("plan", "PS_FLAG_WORDS"),
    "_limits": ("plan", "_limits"),
    "_torque_limits": ("plan", "_torque_limits"),
    "_has_mass": ("plan", "_has_mass"),
    "_flag_counts": ("plan", "_flag_counts"),
    "_stage_line": ("plan", "_stage_line"),
    "FLAGS": ("plan", "FLAGS"),
    "_flag_names": ("plan", "_flag_names"),
    "_scene_options": ("plan", "_scene_options"),
    "_build_path": ("plan", "_build_path"),
    "_axis_names": ("common", "_axis_names"),
    "_q_init": ("plan", "_q_init"),
    "_options": ("plan", "_options"),
    "_write_run": ("plan", "_write_run"),
    "_plan_parser": ("plan", "add_parser"),
    "_plan": ("plan", "run"),
    "_show_robot": ("show", "_show_robot"),
    "_show_parser": ("show", "add_parser"),
    "_show": ("show", "run"),
    "_collision_lines": ("info", "_collision_lines"),
    "_joint_line": ("info", "_joint_line"),
    "_info_parser": ("info", "add_parser"),
    "_info": ("info", "run"),
    "_warm_up_parser": ("warm_up", "add_parser"),
    "_warm_up": ("warm_up", "run"),
    "_seed_list": ("study", "_seed_list"),
    "_method_list": ("study", "_method_list"),
    "_formulation_list": ("study", "_formulation_list"),
    "_study_path": ("study", "_study_path"),
    "_dask_executor": ("study", "_dask_executor"),
    "_study_parser": ("study", "add_parser"),
    "_study": ("study", "run"),
    "_studio_parser": ("studio", "add_parser"),
    "_studio": ("studio", "run"),
}


def __getattr__(name: str) -> Any:
    """``commands._plan``, ``from planar_redundant.cli.commands import _load_robot`` ...: the moved name (see ``_MOVED``)."""
    if name not in _MOVED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, attribute = _MOVED[name]
    return getattr(sys.modules[f"planar_redundant.cli.{module}"], attribute)  # every one is imported above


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
    for command in COMMANDS.values():
        command.add_parser(sub)
    return parser


# -- main -------------------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    parser = build_parser()
    with io.guarded_streams():  # --help | head -1: quiet
        args = parser.parse_args(argv)
    command = COMMANDS[args.command].run
    with io.guarded_streams(), io.SignalGuard() as guard, _warnings_on_one_line(args.command):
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


@contextlib.contextmanager
def _warnings_on_one_line(command: str) -> Iterator[None]:
    """The library's warnings (:class:`planar_redundant.errors.PlanarRedundantWarning`) as one line on stderr,
    ``planar-redundant plan: warning: ...``, each once, like the command's own; other warnings as Python shows them."""
    with warnings.catch_warnings():
        shown = warnings.showwarning
        warnings.simplefilter("default", PlanarRedundantWarning)

        def show(message: Any, category: type[Warning], *rest: Any, **kwargs: Any) -> None:
            if issubclass(category, PlanarRedundantWarning):
                say(f"{PROG} {command}: warning: {_one_line(cli_words(str(message)))}", err=True)
            else:
                shown(message, category, *rest, **kwargs)

        warnings.showwarning = show
        yield


def _internal_error(command: str) -> int:
    traceback.print_exc()
    say(
        f"{PROG} {command}: internal error: this is a bug in planar_redundant {pr.__version__}; "
        "please report it with the command line and the traceback above",
        err=True,
    )
    return EXIT_BUG


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
