"""The meshcat server behind a viewer: started here and ended here, or attached to.

``meshcat.Visualizer()`` starts ``python -m meshcat.servers.zmqserver`` with
``subprocess.Popen(..., start_new_session=True)``: the server leads its own
process group, whose id is the server's pid. The server picks free ports itself
(ZeroMQ from 6000, HTTP from 7000, the next one when a port is busy), so a second
server next to a running one simply takes the next ports.

Ending it: SIGTERM to the process group, wait, SIGKILL if it does not go. The
leader is waited for with ``WNOWAIT`` (it stays a zombie, so its pid, and with it
the group id, cannot be reused), then the group is swept once more with SIGKILL
for any child that outlived the leader, and only then is the leader reaped. Only
the process started through the handle we keep is ever signalled; nothing is
looked up by name. A ``weakref.finalize`` (which also runs at interpreter exit)
is the safety net for a server whose viewer was never closed.

meshcat's own ``Visualizer.close()`` calls a method its window lacks, and its
ZeroMQ request socket blocks forever when no server answers; both are avoided:
sockets get send/receive timeouts, and a server we attach to is probed first.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import threading
import time
import weakref

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.viz._meshcat import meshcat, zmq

__all__ = ["MeshcatServer", "ViewerError", "group_members", "live_servers", "terminate_process_group"]

#: Seconds a server may take to answer one command before the viewer gives up.
COMMAND_TIMEOUT = 10.0

_LIVE: weakref.WeakSet[MeshcatServer] = weakref.WeakSet()
_LIVE_LOCK = threading.Lock()


class ViewerError(PlanarRedundantError, RuntimeError):
    """The meshcat server could not be started, reached or used.

    Attributes:
        zmq_url: The server's ZeroMQ address, when known.
    """

    def __init__(self, message: str, zmq_url: str | None = None) -> None:
        self.zmq_url = zmq_url
        super().__init__(f"{message} (zmq_url={zmq_url})" if zmq_url else message)


def terminate_process_group(process: subprocess.Popen, timeout: float = 5.0) -> None:
    """End ``process`` and every process of its group (it must lead its group: ``start_new_session=True``).

    Safe to call twice and on a process that has already exited.
    """
    if process.returncode is None:
        if hasattr(os, "killpg") and hasattr(os, "waitid"):
            _end_group(process, timeout)
        else:  # pragma: no cover - Windows has no process groups to signal
            process.terminate()
            try:
                process.wait(timeout)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    # Closed last: a thread draining a pipe returns once the writers are gone.
    for stream in (process.stdin, process.stdout, process.stderr):
        if stream is not None:
            with contextlib.suppress(OSError, ValueError):
                stream.close()


def _end_group(process: subprocess.Popen, timeout: float) -> None:
    pid = process.pid
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout
    killed = reaped_elsewhere = False
    while True:
        try:
            # WNOWAIT: the exited leader stays a zombie, keeping its pid (= the group id) reserved.
            exited = os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
        except ChildProcessError:  # reaped by someone else: the pid may be reused, signal nothing more
            exited = reaped_elsewhere = True
        if exited:
            break
        if not killed and time.monotonic() > deadline:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)
            killed = True
        time.sleep(0.01)
    if not reaped_elsewhere and process.returncode is None:
        # Children that ignored SIGTERM or outlived the leader; the group id is still ours.
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pid, signal.SIGKILL)
    process.wait()


def _drain(stream: io.BufferedReader) -> None:
    """Read and drop a server pipe until EOF, so that a chatty server never blocks on a full pipe."""
    with contextlib.suppress(OSError, ValueError):
        while stream.read1(65536):
            pass


def group_members(pgid: int) -> list[int]:
    """Pids whose process group is ``pgid``, read from ``/proc`` (Linux; empty elsewhere)."""
    members = []
    with contextlib.suppress(OSError):
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat", encoding="utf-8") as handle:
                    stat = handle.read()
            except OSError:
                continue
            # "pid (comm) state ppid pgrp ...": comm may contain spaces, so split after the last ")".
            fields = stat.rsplit(")", 1)[-1].split()
            if len(fields) > 2 and int(fields[2]) == pgid and fields[0] != "Z":
                members.append(int(entry))
    return members


def _set_timeouts(socket: zmq.Socket, timeout: float) -> None:
    socket.setsockopt(zmq.LINGER, 0)
    socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
    socket.setsockopt(zmq.SNDTIMEO, int(timeout * 1000))


def _probe(zmq_url: str, timeout: float) -> str:
    """Ask the server at ``zmq_url`` for its web URL, giving up after ``timeout`` seconds."""
    socket: zmq.Socket = zmq.Context.instance().socket(zmq.REQ)
    _set_timeouts(socket, timeout)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        return socket.recv().decode("utf-8")
    except zmq.Again:
        raise ViewerError(
            f"no meshcat server answered within {timeout:g} s; start one with `meshcat-server` "
            "or create the viewer without zmq_url to start a private one",
            zmq_url,
        ) from None
    except zmq.ZMQError as exc:
        raise ViewerError(f"cannot connect to a meshcat server: {exc}", zmq_url) from None
    finally:
        socket.close(linger=0)


class MeshcatServer:
    """A meshcat visualizer client and, when we started it, the server process.

    Use :meth:`start` or :meth:`attach`; :meth:`close` ends an owned server.

    Attributes:
        visualizer: The ``meshcat.Visualizer`` talking to the server.
        process: The server's ``Popen`` handle, or None when attached to someone else's server.
        zmq_url: The server's ZeroMQ address.
        web_url: Where a browser shows the scene.
    """

    def __init__(
        self, visualizer: meshcat.Visualizer, process: subprocess.Popen | None, timeout: float = COMMAND_TIMEOUT
    ) -> None:
        self.visualizer = visualizer
        self.process = process
        self.zmq_url: str = visualizer.window.zmq_url
        self.web_url: str = visualizer.window.web_url
        _set_timeouts(visualizer.window.zmq_socket, timeout)
        self._finalizer = weakref.finalize(self, _shutdown, visualizer.window, process)
        if process is not None:
            with _LIVE_LOCK:
                _LIVE.add(self)
            # meshcat logs every browser connection to the pipes it was given.
            for stream in (process.stdout, process.stderr):
                if stream is not None:
                    threading.Thread(target=_drain, args=(stream,), name="meshcat-server-pipe", daemon=True).start()

    @classmethod
    def start(cls, timeout: float = COMMAND_TIMEOUT) -> MeshcatServer:
        """Start a private meshcat server (it picks free ports) and connect to it."""
        try:
            # meshcat prints the URL itself; the viewer prints its own line instead.
            with contextlib.redirect_stdout(io.StringIO()):
                visualizer = meshcat.Visualizer()
        except RuntimeError as exc:
            raise ViewerError(f"the meshcat server did not start: {exc}") from None
        return cls(visualizer, visualizer.window.server_proc, timeout)

    @classmethod
    def attach(cls, zmq_url: str, timeout: float = COMMAND_TIMEOUT) -> MeshcatServer:
        """Connect to a running server (e.g. ``meshcat-server``'s ``tcp://127.0.0.1:6000``); it is not ours to end."""
        if not isinstance(zmq_url, str) or "://" not in zmq_url:
            raise ViewerError(f"zmq_url={zmq_url!r}: expected an address like 'tcp://127.0.0.1:6000'")
        _probe(zmq_url, timeout)
        with contextlib.redirect_stdout(io.StringIO()):
            visualizer = meshcat.Visualizer(zmq_url=zmq_url)
        return cls(visualizer, None, timeout)

    @property
    def owned(self) -> bool:
        """True when this object started the server (and :meth:`close` ends it)."""
        return self.process is not None

    @property
    def alive(self) -> bool:
        """The owned server process is running (always False for attached servers)."""
        return self.process is not None and self.process.poll() is None

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def close(self) -> None:
        """Close the connection and end the server process (and its children) if we started it."""
        self._finalizer()
        with _LIVE_LOCK:
            _LIVE.discard(self)

    def __repr__(self) -> str:
        state = "closed" if self.closed else (f"owned, pid {self.process.pid}" if self.process else "attached")
        return f"MeshcatServer({self.web_url}, {state})"


def _shutdown(window: meshcat.visualizer.ViewerWindow, process: subprocess.Popen | None) -> None:
    with contextlib.suppress(Exception):
        window.zmq_socket.close(linger=0)
    if process is not None:
        terminate_process_group(process)


def live_servers() -> list[MeshcatServer]:
    """Servers started by this process that are not closed yet."""
    with _LIVE_LOCK:
        return [s for s in _LIVE if not s.closed]
