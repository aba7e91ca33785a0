"""Figures and playback HTML rendered in background processes, overlapped with the search (issue 27).

A command that writes figures or a playback page pays for matplotlib's or meshcat's import
(0.3-1 s on a 2-core machine) and for the rendering (about 1 s for the four figures of a plan),
after a search that keeps one core busy. :class:`OutputProcess` starts a process per output
*before* the search: it imports its libraries (and Pinocchio, to rebuild the robot) and warms
matplotlib (fonts, the Agg canvas) on the other core while this process searches. After the
search, :meth:`OutputProcess.submit` sends it the robot and the plan (pickled, length-prefixed on
its stdin) and :meth:`OutputProcess.wait` waits for its files; the figures and the HTML then
render in parallel.

Lifetime: the process is ended by the code that started it. :meth:`OutputProcess.close` (and
leaving its ``with`` block) terminates a process that is still running and waits for it, so an
error or Ctrl-C in the parent leaves no process behind; the child ignores SIGINT (a terminal's
Ctrl-C reaches the whole process group: the parent decides) and exits when its stdin closes
without a job (the parent gone or cancelled). The child writes its files atomically
(:mod:`planar_redundant._io`), into the directory the parent names.

Run as ``python -m planar_redundant.viz.background figures|html`` by :class:`OutputProcess` only.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import struct
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import IO, Any

from planar_redundant.errors import OutputError

__all__ = ["ENV", "KINDS", "BackgroundOutputError", "OutputProcess", "render", "worthwhile"]

#: ``PLANAR_REDUNDANT_BACKGROUND=1`` always renders in a background process, ``=0`` never; unset: :func:`worthwhile`.
ENV = "PLANAR_REDUNDANT_BACKGROUND"

#: What a background process renders: ``figures`` (the paper's figures, PNG; see
#: :func:`planar_redundant.viz.plots.paper_figures`) or ``html`` (:func:`planar_redundant.viz.export_html`).
KINDS = ("figures", "html")

_HEADER = struct.Struct("<Q")  # the length of the pickled job that follows [bytes]

#: The exit status of a background process that could not write its files (a full disk...): bad luck with the
#: environment, not a bug; its stderr's last line is the :class:`OutputError` as JSON, raised again by the parent.
_CANNOT_WRITE = 3


class BackgroundOutputError(RuntimeError):
    """A background output process failed: a bug, not bad input (its exit status and stderr's end are in the message)."""


def worthwhile() -> bool:
    """Whether a background process would run beside this one: a core is idle (or :data:`ENV` says so).

    The overlap pays only on a core that would otherwise idle: with every core busy (the 1-minute
    load average at or above the cores this process may use) the second process only adds its
    own imports to the work, and rendering in this process after the search is as fast or faster
    (measured in benchmarks/results/bench_cli.md on a 2-core machine at load 5-8).
    """
    forced = os.environ.get(ENV, "").strip()
    if forced in ("0", "1"):
        return forced == "1"
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # Windows: no load average
        return cores >= 2
    # Below the cores: a user's own back-to-back commands keep the 1-minute average between 1 and 2 on their
    # own, where the overlap still pays (benchmarks/results/bench_cli.md: 2.4 s against 2.8 s at load 1.3-1.9).
    return cores >= 2 and load < cores


def render(kind: str, robot: Any, plan: Any, target: Path, options: dict[str, Any]) -> list[Path]:
    """Write ``kind`` of ``plan`` into ``target`` (a directory for figures, a file for HTML), in this process."""
    if kind == "figures":
        from planar_redundant.viz import plots

        figures = plots.paper_figures([plan], robot, motion=options.get("motion", True))
        return figures.save(target, formats=tuple(options.get("formats", ("png",))))
    if kind == "html":
        from planar_redundant.viz.export import export_html

        return [export_html(robot, plan, target)]
    raise ValueError(f"kind={kind!r}: expected one of {KINDS}")


class OutputProcess:
    """One output (``kind`` in :data:`KINDS`) of one plan, rendered in a background process.

    Use::

        with OutputProcess("figures") as figures:   # started: imports matplotlib while we search
            plan = pr.plan(robot, path)
            figures.submit(robot, plan, out / "figures")
            ...                                      # other work in this process
            figures.wait()                           # the files are written, the process has exited

    Leaving the block before :meth:`wait` returned ends the process. With ``background=False``
    (see :func:`worthwhile`), or if the process cannot be started (fork refused), :meth:`wait`
    renders in this process instead.
    """

    def __init__(self, kind: str, *, background: bool = True, **options: Any) -> None:
        self._proc: subprocess.Popen[bytes] | None = None
        self._stderr: IO[bytes] | None = None
        self._inline: tuple[Any, ...] | None = None
        if kind not in KINDS:
            raise ValueError(f"kind={kind!r}: expected one of {KINDS}")
        self.kind = kind
        self.options = options
        if not background:  # rendered in this process by wait()
            return
        try:
            self._stderr = tempfile.TemporaryFile()
            # The child imports this package from where this process did (also when it is not installed).
            here = str(Path(__file__).resolve().parents[2])
            path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH", "")) if p)
            env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": path}
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "planar_redundant.viz.background", kind],
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=self._stderr,
                env=env,
            )
        except OSError:
            self._proc = None  # rendered in this process by submit()

    @property
    def pid(self) -> int | None:
        """The background process's id (None when rendering in this process)."""
        return None if self._proc is None else self._proc.pid

    def submit(self, robot: Any, plan: Any, target: Path) -> None:
        """Hand the process the robot, the plan and where to write; returns at once."""
        if self._proc is None or self._proc.stdin is None:
            self._inline = (robot, plan, Path(target))
            return
        job = pickle.dumps((robot, plan, str(target), self.options), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            self._proc.stdin.write(_HEADER.pack(len(job)) + job)
            self._proc.stdin.close()
        except BrokenPipeError:  # the process died early: wait() reports its stderr
            pass

    def wait(self, timeout: float | None = None) -> None:
        """Wait for the files; raise :class:`BackgroundOutputError` if the process failed, or the
        :class:`~planar_redundant.errors.OutputError` of a file it could not write (a full disk...)."""
        if self._inline is not None:
            robot, plan, target = self._inline
            self._inline = None
            render(self.kind, robot, plan, target, self.options)
            return
        if self._proc is None:
            return
        code = self._proc.wait(timeout)
        if code == _CANNOT_WRITE:
            error = _output_error(self._error_text())
            if error is not None:
                self.close()
                raise error
        if code != 0:
            raise BackgroundOutputError(f"the {self.kind} process exited with status {code}: {self._error_text()}")
        self.close()

    def _error_text(self) -> str:
        if self._stderr is None:
            return ""
        self._stderr.seek(0)
        text = self._stderr.read().decode("utf-8", "replace").strip()
        return text[-2000:] or "(no output)"

    def close(self) -> None:
        """End the process if it is still running (terminate, then kill after 5 s) and wait for it. Idempotent."""
        proc, self._proc = self._proc, None
        if proc is not None:
            if proc.stdin is not None and not proc.stdin.closed:
                try:
                    proc.stdin.close()
                except OSError:
                    pass
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(5)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None

    def __enter__(self) -> OutputProcess:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __del__(self) -> None:  # a process nobody waits for is still ended
        self.close()


def _warm(kind: str) -> None:
    """Import what ``kind`` renders with, and warm it, while the parent searches."""
    import pinocchio  # noqa: F401  (unpickling the robot rebuilds its model)

    if kind == "figures":
        import io

        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from planar_redundant.viz import plots  # noqa: F401

        # One small figure drawn to memory: loads the font, the Agg renderer and the text layout cache.
        fig = Figure(figsize=(1, 1))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("t [s]")
        fig.savefig(io.BytesIO(), format="png", dpi=20)
    else:
        from planar_redundant.viz import export  # noqa: F401
        from planar_redundant.viz._meshcat import pinocchio_meshcat_visualizer

        pinocchio_meshcat_visualizer()  # Pinocchio's visualizer, which loads the meshes


def _output_error(text: str) -> OutputError | None:
    """The :class:`OutputError` a background process reported on the last line of its stderr, if it did."""
    try:
        fields = json.loads(text.splitlines()[-1])
        return OutputError(fields["filename"], fields["strerror"], fields["errno"])
    except (IndexError, ValueError, KeyError, TypeError):
        return None


def _read_job(stream: IO[bytes]) -> tuple[Any, ...] | None:
    head = stream.read(_HEADER.size)
    if len(head) < _HEADER.size:
        return None  # stdin closed without a job: cancelled, or the parent is gone
    (size,) = _HEADER.unpack(head)
    data = stream.read(size)
    if len(data) < size:
        return None
    return pickle.loads(data)


def _main(argv: list[str]) -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides on Ctrl-C, and ends this process
    kind = argv[0] if argv else ""
    if kind not in KINDS:
        print(f"usage: python -m planar_redundant.viz.background {{{'|'.join(KINDS)}}}", file=sys.stderr)
        return 2
    _warm(kind)
    job = _read_job(sys.stdin.buffer)
    if job is None:
        return 0
    robot, plan, target, options = job
    try:
        render(kind, robot, plan, Path(target), options)
    except OutputError as exc:  # handed to the parent, which reports it as its own (one line, exit 2)
        print(json.dumps({"filename": exc.filename, "strerror": exc.strerror, "errno": exc.errno}), file=sys.stderr)
        return _CANNOT_WRITE
    return 0


if __name__ == "__main__":
    status = _main(sys.argv[1:])
    sys.stderr.flush()
    # No interpreter teardown (0.1-0.3 s of freeing matplotlib's and Pinocchio's modules, while the parent
    # waits): every file is written and closed by now (atomically, planar_redundant._io).
    os._exit(status)
