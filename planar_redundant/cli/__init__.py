"""The ``planar-redundant`` command line: ``main`` (the sub-commands) and ``io`` (staged, atomic outputs, signals)."""

from __future__ import annotations

import logging
import os
import sys

from planar_redundant.cli.commands import main

__all__ = ["main", "run"]


def run() -> None:
    """The console script and ``python -m planar_redundant``: :func:`main`, then the exit status.

    The process ends without the interpreter's teardown (0.1-0.2 s of freeing Pinocchio's, numba's and
    matplotlib's modules after the last line is printed): by then every file is written and closed
    (atomically), every process and server the command started is ended (by the code that started it),
    and the streams are flushed here. Under a profiler or a tracer (``python -m cProfile``, coverage) it
    exits normally, so that they write their data. ``main`` itself returns, for callers in a Python process.
    """
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: main already said what it could
            pass
    if sys.gettrace() is not None or sys.getprofile() is not None:
        # A profiler or coverage tool writes its data at the interpreter's exit: a normal exit.
        sys.exit(code)
    logging.shutdown()
    os._exit(code)
