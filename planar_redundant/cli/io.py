"""What the command line needs from the operating system: signals, stdout / stderr, staged output.

Three rules, so that the files a run promises never depend on how it ends:

* **Signals end the run through Python.** SIGINT, SIGTERM and SIGHUP raise
  :class:`Terminated` (a ``KeyboardInterrupt``) in the main thread, so every
  ``with`` block unwinds: a search keeps its best plan, a meshcat server is
  ended, a staging directory is removed. Only the first signal raises; later
  ones are ignored while the run unwinds (a second Ctrl-C must not leave a
  server behind; the unwinding is short). A signal that arrives inside
  :func:`deferred_signals` (starting or stopping a server, moving results into
  ``--out``) is raised when the block ends. A signal that was ignored when the
  program started (``nohup``, a background job's SIGINT) stays ignored. The exit
  status is ``128 + signum``: 130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP.
* **Output never ends the run.** Inside :func:`guarded_streams`, if stdout or
  stderr cannot be written (a closed pipe: ``| head -1``; a full disk:
  ``> /dev/full``) the stream is pointed at ``os.devnull`` and the run carries on.
  A closed pipe is what the reader asked for and stays quiet, as in the shell;
  any other write error is reported once on stderr at the end (if stderr works).
* **Results appear whole.** :func:`staged_output` writes into a hidden directory
  ``.<out>.XXXXXXXX.partial`` beside ``--out`` and moves the files in at the end.
  Inside it, a file ``.owner`` records the host and process id of the run; a
  staging directory of a process that no longer runs (killed with SIGKILL, a
  power cut) is removed by the next run into the same ``--out``.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import FrameType
from typing import Any

from planar_redundant.errors import OutputError

__all__ = [
    "OWNER_FILE",
    "SignalGuard",
    "Terminated",
    "deferred_signals",
    "guarded_streams",
    "lost_streams",
    "remove_outputs",
    "remove_stale_staging",
    "say",
    "staged_output",
]

#: Signals that end the command line through Python (those the platform has).
SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))

#: The file inside a staging directory naming its owner (never moved into ``--out``).
OWNER_FILE = ".owner"

#: A staging directory without an owner file (written by an older version) is
#: removed only when nothing has touched it for this long [s].
UNOWNED_STALE_AFTER = 600.0


# -- signals ------------------------------------------------------------------------------------
class Terminated(KeyboardInterrupt):
    """A signal (SIGINT, SIGTERM, SIGHUP) turned into an exception; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        super().__init__(signal.Signals(signum).name)


class SignalGuard:
    """Install the handlers of SIGINT, SIGTERM and SIGHUP for the duration of a ``with`` block.

    Attributes:
        received: The first signal received (None so far).
    """

    _current: SignalGuard | None = None

    def __init__(self) -> None:
        self.received: int | None = None
        self._previous: dict[int, Any] = {}
        self._deferring = 0
        self._pending: int | None = None

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        if self.received is not None:
            return  # already unwinding: let the clean-up finish
        if self._deferring:
            self._pending = signum
            return
        self.received = signum
        raise Terminated(signum)

    def status(self, default: int = 130) -> int:
        """The conventional exit status for the signal received: 128 + signum."""
        return 128 + self.received if self.received is not None else default

    def __enter__(self) -> SignalGuard:
        if threading.current_thread() is threading.main_thread():
            for signum in SIGNALS:
                previous = signal.getsignal(signum)
                if previous is signal.SIG_IGN:  # nohup, or a background job's SIGINT: respect it
                    continue
                self._previous[signum] = previous
                signal.signal(signum, self._handler)
        self._outer, SignalGuard._current = SignalGuard._current, self
        return self

    def __exit__(self, *exc: object) -> None:
        SignalGuard._current = self._outer
        for signum, previous in self._previous.items():
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()

    @contextlib.contextmanager
    def deferred(self) -> Iterator[None]:
        self._deferring += 1
        try:
            yield
        finally:
            self._deferring -= 1
        if not self._deferring and self._pending is not None and self.received is None:
            self.received, self._pending = self._pending, None
            raise Terminated(self.received)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT / SIGTERM / SIGHUP until the block ends (then raise :class:`Terminated`).

    For short steps that must not be cut in two: starting a server (whose handle
    would be lost), moving results into place. A no-op outside a :class:`SignalGuard`.
    """
    guard = SignalGuard._current
    if guard is None:
        yield
        return
    with guard.deferred():
        yield


# -- stdout / stderr ----------------------------------------------------------------------------
_LOST: dict[str, OSError] = {}


class _GuardedStream:
    """A text stream whose writes never raise: after the first failure, output is dropped.

    Wraps ``sys.stdout`` / ``sys.stderr`` during :func:`guarded_streams`, so that every
    print (ours, argparse's, a library's) is covered without changing the call.
    """

    def __init__(self, name: str, stream: Any) -> None:
        self._name, self._stream = name, stream

    def _lose(self, exc: BaseException) -> None:
        error = exc if isinstance(exc, OSError) else OSError(errno.EBADF, str(exc))
        _LOST.setdefault(self._name, error)
        # Point the descriptor at devnull, so that what is still in the stream's buffer
        # is flushed there at exit instead of failing again (Python's exit-time flush).
        try:
            fd = self._stream.fileno()
            devnull = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(devnull, fd)
            finally:
                os.close(devnull)
        except (OSError, ValueError, AttributeError):  # not a real file (e.g. captured by a test harness)
            pass
        with contextlib.suppress(OSError, ValueError):
            self._stream.flush()

    def write(self, text: str) -> int:
        if self._name not in _LOST:
            try:
                return self._stream.write(text)
            except (OSError, ValueError) as exc:  # BrokenPipeError, ENOSPC, EIO; ValueError: a closed file
                self._lose(exc)
        return len(text)

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        if self._name not in _LOST:
            try:
                self._stream.flush()
            except (OSError, ValueError) as exc:
                self._lose(exc)

    def __getattr__(self, attr: str) -> Any:  # isatty, fileno, encoding...
        return getattr(self._stream, attr)


@contextlib.contextmanager
def guarded_streams() -> Iterator[None]:
    """During the block, stdout and stderr cannot raise; see :func:`lost_streams` for what failed."""
    _LOST.clear()
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _GuardedStream("stdout", saved[0]), _GuardedStream("stderr", saved[1])
    try:
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        sys.stdout, sys.stderr = saved


def say(text: str = "", *, err: bool = False) -> None:
    """Print a line to stdout (stderr with ``err``) and flush it."""
    print(text, file=sys.stderr if err else sys.stdout, flush=True)


def lost_streams() -> dict[str, OSError]:
    """Streams that could not be written during the last :func:`guarded_streams`, with the error."""
    return dict(_LOST)


def is_closed_pipe(exc: BaseException) -> bool:
    """A write error meaning the reader went away (``| head``), which the shell keeps quiet about."""
    return isinstance(exc, BrokenPipeError) or (
        isinstance(exc, OSError) and exc.errno in (errno.EPIPE, errno.ECONNRESET)
    )


# -- staged output ------------------------------------------------------------------------------
def _staging_pattern(name: str) -> re.Pattern[str]:
    # tempfile.mkdtemp(prefix=".NAME.", suffix=".partial"): 8 characters of [a-z0-9_] between.
    return re.compile(rf"^\.{re.escape(name)}\.[a-z0-9_]{{8}}\.partial$")


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)  # POSIX: signal 0 checks existence only
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def remove_stale_staging(out: Path) -> list[Path]:
    """Remove staging directories of ``out`` left by runs that no longer exist; returns what was removed.

    Only directories named exactly like :func:`staged_output`'s are considered. One
    is stale when its owner file names this host and a process id that is not
    running, or (no owner file: an older version) when it was last modified more
    than :data:`UNOWNED_STALE_AFTER` seconds ago. Anything else is left alone: it may
    belong to a run in progress, here or on another host sharing the directory.
    """
    if os.name != "posix":  # os.kill(pid, 0) would end the process on Windows
        return []
    parent = out.resolve().parent
    pattern = _staging_pattern(out.name)
    removed = []
    with contextlib.suppress(OSError):
        for entry in parent.iterdir():
            if not pattern.match(entry.name) or entry.is_symlink() or not entry.is_dir():
                continue
            try:
                owner = json.loads((entry / OWNER_FILE).read_text(encoding="utf-8"))
                stale = owner.get("host") == socket.gethostname() and not _alive(int(owner["pid"]))
            except FileNotFoundError:
                stale = time.time() - entry.stat().st_mtime > UNOWNED_STALE_AFTER
            except (OSError, ValueError, KeyError, TypeError, AttributeError):
                continue  # unreadable owner file: not ours to judge
            if stale:
                shutil.rmtree(entry, ignore_errors=True)
                removed.append(entry)
    return removed


def _keep(relative: Path, keep: Sequence[str]) -> bool:
    text = relative.as_posix()
    return any(text == k or (k.endswith("/") and text.startswith(k)) for k in keep)


@contextlib.contextmanager
def staged_output(
    out: Path,
    *,
    keep_on_interrupt: Sequence[str] = (),
    kept: list[str] | None = None,
    error: type[Exception] = OSError,
    owned: Sequence[str] = (),
) -> Iterator[Path]:
    """A temporary directory beside ``out``; its files are moved into ``out`` when the block succeeds.

    On an exception inside the block the temporary directory is removed and ``out``
    is left exactly as it was. On Ctrl-C or another signal (``KeyboardInterrupt``),
    the finished files named in ``keep_on_interrupt`` (relative paths; ``"dir/"``
    for everything below ``dir``) are moved in first, and their names appended to
    ``kept``; the rest is discarded.

    ``owned`` names the command's own outputs (``"name"`` a file, ``"dir/"`` a directory): when files are
    moved in, they replace those of the previous run as a whole, so that ``out`` never mixes two runs: an
    owned directory the block wrote replaces the old one entirely (old files the new run did not write
    go), and an owned output the block did not write (``--no-html``, or an interrupted block's unfinished
    figures) is removed. Anything else in ``out`` (the user's own files) is kept.

    Args:
        out: The output directory (created when needed).
        keep_on_interrupt: Files worth keeping when the block is interrupted.
        kept: Receives the relative paths moved in by an interrupted block.
        error: Exception class (taking a message) raised when ``out`` cannot be written.
        owned: The outputs of the command, replaced as a whole.
    """
    parent = out.resolve().parent
    with deferred_signals():  # the directory exists with its owner file, or not at all
        try:
            parent.mkdir(parents=True, exist_ok=True)
            remove_stale_staging(out)
            tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=parent))
        except OSError as exc:
            raise error(f"cannot write into {str(out)!r}: {exc}") from None
        with contextlib.suppress(OSError):
            (tmp / OWNER_FILE).write_text(
                json.dumps({"host": socket.gethostname(), "pid": os.getpid()}) + "\n", encoding="utf-8"
            )
    try:
        try:
            try:
                yield tmp
            except OutputError as exc:  # a full disk, a file too large: name the file in --out, not the staging one
                raise _in_out(exc, tmp, out) from None
        except KeyboardInterrupt:
            with deferred_signals():
                moved = _move_in(tmp, out, lambda rel: _keep(rel, keep_on_interrupt), error, owned)
            if kept is not None:
                kept.extend(moved)
            raise
        with deferred_signals():  # a signal must not leave half of the files moved
            _move_in(tmp, out, lambda rel: True, error, owned)
    finally:
        with deferred_signals():
            shutil.rmtree(tmp, ignore_errors=True)


def remove_outputs(out: Path, owned: Sequence[str]) -> list[str]:
    """Remove the command's previous outputs ``owned`` (as :func:`staged_output`'s) from ``out``, for a run that
    writes into ``out`` without staging (the best plan of an interrupted search); returns what was removed.
    Symbolic links, entries of another kind than the command writes and a user's files in its directories
    are kept."""
    removed: list[str] = []
    if not _ran_here(out, owned):
        return removed
    for rel in _previous_outputs(out, owned):
        with contextlib.suppress(OSError):
            (out / rel).unlink()
            removed.append(rel)
    _prune(out, owned)
    return removed


def _in_out(exc: OutputError, tmp: Path, out: Path) -> OutputError:
    """``exc`` with its file named where it was going in ``out`` (the staging directory is never seen)."""
    try:
        relative = Path(exc.filename).relative_to(tmp)
    except ValueError:
        return exc
    return OutputError(out / relative, exc.strerror, exc.errno)


def _move_in(tmp: Path, out: Path, wanted: Any, error: type[Exception], owned: Sequence[str] = ()) -> list[str]:
    files = sorted(f for f in tmp.rglob("*") if f.is_file() and f.relative_to(tmp).as_posix() != OWNER_FILE)
    # Finished files only: atomic writes leave ".NAME.XXXX.tmp" while in progress.
    files = [
        f for f in files if wanted(f.relative_to(tmp)) and not (f.name.startswith(".") and f.name.endswith(".tmp"))
    ]
    targets = [out / f.relative_to(tmp) for f in files]
    for f, target in zip(files, targets, strict=True):  # check every target before moving any file
        folders = [out / p for p in f.relative_to(tmp).parents if p != Path(".")]
        blocking = [p for p in folders if p.exists() and not p.is_dir()] + ([target] if target.is_dir() else [])
        if blocking:
            raise error(f"cannot write {str(target)!r}: {str(blocking[0])!r} is in the way")
    try:
        if files:  # nothing moved in (an interrupted block with nothing finished): out stays as it was
            _set_aside(tmp, out, owned)
        for f, target in zip(files, targets, strict=True):
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(f, target)
    except OSError as exc:
        raise error(f"cannot move the results into {str(out)!r}: {exc}") from None
    return [f.relative_to(tmp).as_posix() for f in files]


def _ran_here(out: Path, owned: Sequence[str]) -> bool:
    """Whether ``out`` holds a previous run's record, the first of the ``owned`` outputs (``plan.json``,
    ``table.md``, ``study.csv``): only then are a ``figures/`` or ``playback.html`` there taken for that run's.
    A directory the user keeps their own ``figures/`` or page in, never written by this command, keeps them."""
    record = out / owned[0] if owned else None
    return record is not None and record.is_file() and not record.is_symlink()


#: Where :func:`_set_aside` puts the previous run's outputs, inside the staging directory (removed with it).
_SET_ASIDE = ".previous"


def _set_aside(tmp: Path, out: Path, owned: Sequence[str]) -> None:
    """Move the previous run's outputs named in ``owned`` out of ``out`` into the staging directory, which is
    removed at the end: by renames (the staging directory is beside ``out``), so nothing is copied. Of an owned
    directory, only the files this toolkit names so (:data:`OWN_FILES`) go: a user's file in it stays."""
    if not _ran_here(out, owned):
        return
    aside = tmp / _SET_ASIDE
    for rel in _previous_outputs(out, owned):
        target = aside / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(out / rel, target)
    _prune(out, owned)


#: What this toolkit writes inside an owned directory (their names): ``figures/`` the paper figures of
#: :func:`planar_redundant.viz.plots.paper_figures` (``<path>_<method>_configuration.png`` ...), ``plans/``
#: the plan files of ``reproduce``. Other files there are the user's.
OWN_FILES = {
    "figures/": re.compile(r"[\w.+-]+_(configuration|joint_angles|motion|tracking_error)\.(png|svg|pdf)"),
    "plans/": re.compile(r"[\w.+-]+\.json"),
}


def _previous_outputs(out: Path, owned: Sequence[str]) -> list[str]:
    """The relative paths in ``out`` of an earlier run's outputs: the owned files, and in the owned directories
    the files named as this toolkit names them; none reached through a symbolic link."""
    found = []
    for name in owned:
        old = out / name.rstrip("/")
        if old.is_symlink():
            # The user's link (figures/ -> elsewhere): kept, and written through as before; removing the
            # files of the directory it points to is not ours to do.
            continue
        if not name.endswith("/"):
            # Absent, or a user's directory named like the file: kept; a page is ours when it is a meshcat page.
            if old.is_file() and (not name.endswith(".html") or _is_playback(old)):
                found.append(name)
            continue
        if old.is_dir():
            pattern = OWN_FILES.get(name)
            for f in sorted(old.iterdir()):
                if f.is_file() and not f.is_symlink() and (pattern is None or pattern.fullmatch(f.name)):
                    found.append(f"{name}{f.name}")
    return found


def _is_playback(page: Path) -> bool:
    """Whether ``page`` is a playback page of this toolkit (meshcat's pane near its start), not a page of the user's."""
    try:
        with page.open("rb") as handle:
            return b'id="meshcat-pane"' in handle.read(4096)
    except OSError:
        return False


def _prune(out: Path, owned: Sequence[str]) -> None:
    """Remove owned directories left empty (an earlier run's figures, set aside, and none of the user's)."""
    for name in owned:
        folder = out / name.rstrip("/")
        if name.endswith("/") and folder.is_dir() and not folder.is_symlink():
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty
