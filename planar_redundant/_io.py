"""JSON encoding and atomic file writes, shared by plans, figures, the viewer and the CLI.

Encoding (:func:`encode` / :func:`decode`): arrays become lists and floats are
written with ``repr``, which round-trips every IEEE double, so a plan loads back
bit for bit. JSON has no NaN or inf: they are written as the strings ``"nan"``,
``"inf"``, ``"-inf"``, and a string that would read as one of those, or that
starts with a backslash, gets one more leading backslash, so :func:`decode`
tells the two apart.

Writing (:func:`atomic_write_bytes` / :func:`atomic_write_text`): the data goes
to a temporary file beside its destination, is flushed to disk and renamed over
it, so a reader never sees half a file and an interrupted write leaves the
previous file as it was. A write that fails (no such directory, disk full, file
too large) raises :class:`planar_redundant.errors.OutputError` naming the file
asked for, with no temporary file left behind.

Trajectory files for controllers (:func:`trajectory_csv`, :func:`joint_trajectory_json`):
the text of a sampled motion, written by :meth:`planar_redundant.planning.result.Plan.export_trajectory`.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import pathlib
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np

from planar_redundant.errors import OutputError

__all__ = [
    "atomic_write_bytes",
    "atomic_write_chunks",
    "atomic_write_text",
    "compact_json_chunks",
    "decode",
    "encode",
    "joint_trajectory_json",
    "trajectory_csv",
]

#: Strings that stand for non-finite floats in the JSON.
_NON_FINITE = ("nan", "inf", "-inf")
_ESCAPE = "\\"


def encode(value: Any) -> Any:
    """JSON-safe copy: arrays to lists, numpy scalars to Python, non-finite floats to strings, strings escaped."""
    if isinstance(value, str):
        return _ESCAPE + value if value in _NON_FINITE or value.startswith(_ESCAPE) else value
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "biu" or (value.dtype.kind == "f" and bool(np.isfinite(value).all())):
            return value.tolist()  # already JSON-safe: the same lists as element by element, at C speed
        return encode(value.tolist())
    if isinstance(value, dict):
        return {str(k): encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [encode(v) for v in value]
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else repr(v)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def decode(value: Any) -> Any:
    """Inverse of :func:`encode` on what ``json.loads`` gives (lists stay lists)."""
    if isinstance(value, dict):
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    if isinstance(value, str):
        if value in _NON_FINITE:
            return float(value)
        return value[1:] if value.startswith(_ESCAPE) else value
    return value


def trajectory_csv(
    joint_names: Sequence[str],
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    tau: np.ndarray | None = None,
) -> str:
    """CSV text: a header ``t,<joint>,...,<joint>_vel,...,<joint>_acc,...[,<joint>_tau,...]`` then one row per sample.

    ``t`` is (m,) [s]; ``q``, ``qd``, ``qdd`` are (m, n_joints) [rad, rad/s, rad/s^2 or m, m/s, m/s^2],
    ``tau`` (m, n_joints) feed-forward torques [N m or N] or None (no ``_tau`` columns),
    written with ``repr`` so they read back bit for bit.
    """
    header = ["t", *joint_names, *(f"{j}_vel" for j in joint_names), *(f"{j}_acc" for j in joint_names)]
    blocks = [t[:, None], q, qd, qdd]
    if tau is not None:
        header += [f"{j}_tau" for j in joint_names]
        blocks.append(tau)
    rows = np.hstack(blocks)
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def duration_message(t: float, ros: int = 2) -> dict[str, int]:
    """``t`` [s] >= 0 as a ROS duration: whole seconds and nanoseconds, the nanoseconds rounded and
    carried into the seconds at 1e9 (``0.9999999996`` s is ``1 s 0 ns``, not ``0 s 1000000000 ns``).
    ROS 2's ``builtin_interfaces/Duration`` (``sec`` / ``nanosec``), or ROS 1's (``secs`` / ``nsecs``)."""
    secs = int(np.floor(t))
    nsecs = round((t - secs) * 1e9)
    if nsecs >= 1_000_000_000:
        secs, nsecs = secs + 1, nsecs - 1_000_000_000
    return {"sec": secs, "nanosec": nsecs} if ros == 2 else {"secs": secs, "nsecs": nsecs}


def joint_trajectory_json(
    joint_names: Sequence[str],
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    ros: int = 2,
    tau: np.ndarray | None = None,
) -> str:
    """JSON text in the layout of ROS's ``trajectory_msgs/JointTrajectory`` (shapes as :func:`trajectory_csv`).

    ``header`` (``stamp`` zero: start when received; ROS 1 also has ``seq``), ``joint_names`` and
    ``points``, each with ``positions``, ``velocities``, ``accelerations``, ``effort`` (the
    feed-forward torques ``tau`` [N m or N], empty when None) and
    ``time_from_start`` (:func:`duration_message`: ROS 2's ``sec`` / ``nanosec`` by default, ROS 1's
    ``secs`` / ``nsecs`` with ``ros=1``).
    """
    points = []
    for k in range(t.size):
        points.append(
            {
                "positions": q[k].tolist(),
                "velocities": qd[k].tolist(),
                "accelerations": qdd[k].tolist(),
                "effort": [] if tau is None else tau[k].tolist(),
                "time_from_start": duration_message(float(t[k]), ros),
            }
        )
    header: dict[str, object] = {"stamp": duration_message(0.0, ros), "frame_id": ""}
    if ros == 1:
        header = {"seq": 0, **header}
    message = {"header": header, "joint_names": list(joint_names), "points": points}
    return json.dumps(message, indent=1) + "\n"


def atomic_write_text(filename: str | os.PathLike[str], text: str) -> pathlib.Path:
    """Write ``text`` (UTF-8) to ``filename`` atomically: see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(filename, text.encode("utf-8"))


def atomic_write_bytes(filename: str | os.PathLike[str], data: bytes) -> pathlib.Path:
    """Write ``data`` to ``filename`` atomically: :func:`atomic_write_chunks` with one chunk."""
    return atomic_write_chunks(filename, (data,))


def compact_json_chunks(value: dict[str, Any]) -> Iterator[bytes]:
    """``json.dumps(value, separators=(",", ":"), allow_nan=False)`` as UTF-8, a top-level (and a nested dict's)
    value at a time, each released from ``value`` (which is emptied) once encoded; a callable value is called
    when its turn comes. The same bytes, without the whole text, its bytes and all of ``value`` in memory at
    once (a 100,000-point plan: 43 MB of text, 115 MB of Python lists)."""
    yield b"{"
    for k, key in enumerate(list(value)):
        item = value.pop(key)
        if callable(item):  # made when written (the large entries of a plan: Plan._json_items)
            item = item()
        head = ("," if k else "") + json.dumps(key) + ":"
        if isinstance(item, dict) and item:
            yield head.encode("utf-8")
            yield from compact_json_chunks(item)
        else:
            yield (head + json.dumps(item, separators=(",", ":"), allow_nan=False)).encode("utf-8")
        del item
    yield b"}"


def atomic_write_chunks(filename: str | os.PathLike[str], chunks: Iterable[bytes]) -> pathlib.Path:
    """Write ``chunks`` (in order) to ``filename`` via a temporary file in the same directory and ``os.replace``.

    The temporary file is flushed to disk before the rename and the directory
    after it, so ``filename`` holds either its previous content or all of
    ``data``, even across a crash; on any error (Ctrl-C included) the temporary
    file is removed and ``filename`` is left untouched (also when making a chunk fails). The file gets the mode
    of the file it replaces, or the usual ``0o666 & ~umask`` for a new file
    (not ``mkstemp``'s private 0o600). Returns the path written.

    Raises:
        OutputError: The file cannot be written (no such or no writable directory, disk full, file too
            large...): its message names ``filename`` and the operating system's reason (an ``OSError`` too).
    """
    path = pathlib.Path(filename)
    with _writing(path):
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):  # a file where a directory should be: say which
            blocking = next((p for p in (path.parent, *path.parent.parents) if p.exists() and not p.is_dir()), None)
            if blocking is None:
                raise
            raise NotADirectoryError(errno.ENOTDIR, f"{str(blocking)!r} is not a directory") from None
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    handle = os.fdopen(fd, "wb")
    try:
        for chunk in chunks:  # made outside _writing: an error making a chunk is not a write error
            with _writing(path):
                handle.write(chunk)
        with _writing(path):
            handle.flush()
            os.fsync(handle.fileno())
        with contextlib.suppress(OSError):
            os.fchmod(handle.fileno(), _mode_for(path))
        with _writing(path):
            handle.close()  # a network file system may report a failed write only here
            os.replace(tmp, path)
    except BaseException:
        # After a failed write, close's flush of the rest of the buffer fails again: the first error is the
        # one to report (close still releases the descriptor).
        with contextlib.suppress(OSError):
            handle.close()
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_directory(path.parent)
    return path


@contextlib.contextmanager
def _writing(path: pathlib.Path) -> Iterator[None]:
    """An ``OSError`` in the block becomes an :class:`OutputError` naming ``path`` (not the temporary file)."""
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError.from_os_error(path, exc) from exc


def _mode_for(path: pathlib.Path) -> int:
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0o022)  # reading the umask means setting it: put it straight back
        os.umask(umask)
        return 0o666 & ~umask


def _fsync_directory(directory: pathlib.Path) -> None:
    """Make the rename durable (POSIX); a no-op where directories cannot be opened."""
    with contextlib.suppress(OSError, AttributeError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
