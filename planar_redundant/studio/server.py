"""Running the studio: bind, start the planning worker, serve with uvicorn until a signal, end everything.

:func:`serve` binds the socket itself (so the URL, port 0 included, is known before
serving), prints ``studio at http://HOST:PORT/``, starts the planning worker (a child
process in its own session), optionally opens the browser, and serves until SIGINT,
SIGTERM or SIGHUP. Then uvicorn finishes the requests in flight, the worker is ended
(its process group swept), the socket is closed, and the signal is reported to the
caller. uvicorn's own signal capture is replaced so that SIGHUP is handled too and no
signal is re-raised behind the caller's back.
"""

from __future__ import annotations

import contextlib
import signal
import socket
import sys
import threading
import webbrowser
from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any

import uvicorn

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.studio.app import create_app
from planar_redundant.studio.scene import SceneLimits
from planar_redundant.studio.worker import PlanWorker

__all__ = ["STOP_SIGNALS", "StudioError", "serve"]

#: The signals that stop the studio (Ctrl-C, kill, a closed terminal).
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


class StudioError(PlanarRedundantError, OSError):
    """The studio cannot start: the address cannot be bound, or the planning worker does not start."""


class _Server(uvicorn.Server):
    """uvicorn's server stopping on SIGINT, SIGTERM and SIGHUP, remembering the first signal and re-raising none."""

    received: int | None = None
    #: Told to cancel its plan in flight at the first stop signal, so that uvicorn's graceful shutdown
    #: sees the request answered instead of cancelling it.
    worker: PlanWorker | None = None

    @contextlib.contextmanager
    def capture_signals(self) -> Generator[None, None, None]:
        if threading.current_thread() is not threading.main_thread():  # pragma: no cover - tests serve in threads
            yield
            return
        previous = {sig: signal.signal(sig, self._stop) for sig in STOP_SIGNALS}
        try:
            yield
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)

    def _stop(self, signum: int, frame: Any) -> None:
        if self.received is None:
            self.received = signum
            if self.worker is not None:
                self.worker.stop_requests()
        elif signum == signal.SIGINT:
            self.force_exit = True  # a second Ctrl-C: stop waiting for the requests in flight
        self.should_exit = True


@dataclass
class Studio:
    """A bound, not yet serving studio: its URL, its worker and the uvicorn server (see :func:`open_studio`)."""

    url: str
    worker: PlanWorker
    server: _Server
    sock: socket.socket

    def run(self) -> int | None:
        """Serve until a stop signal (or :meth:`stop`); returns the signal number, or None."""
        self.server.run(sockets=[self.sock])
        return self.server.received

    def stop(self) -> None:
        self.server.should_exit = True

    def close(self) -> None:
        """End the worker and release the socket (safe to call twice)."""
        self.worker.close()
        with contextlib.suppress(OSError):
            self.sock.close()


def _address(host: str, port: int) -> str:
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def open_studio(
    robot: PlanarRobot,
    spec: dict[str, Any],
    *,
    host: str = "127.0.0.1",
    port: int = 0,
    plan_timeout: float = 30.0,
    limits: SceneLimits | None = None,
    warm_up: bool = True,
) -> Studio:
    """Bind ``host:port`` (0: a free port), start the worker for the arm ``spec`` describes, build the app.

    Raises:
        StudioError: The address cannot be bound.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(128)
    except OSError as exc:
        sock.close()
        raise StudioError(f"--host {host} --port {port}: cannot listen there ({exc.strerror or exc})") from None
    sock.set_inheritable(False)
    bound = sock.getsockname()[1]
    address = _address(host, bound)
    hosts = {address}
    if host in ("127.0.0.1", "::1", "localhost"):
        hosts |= {f"localhost:{bound}", _address("127.0.0.1", bound) if host != "::1" else _address("::1", bound)}
    worker = PlanWorker(spec, limits or SceneLimits(), timeout=plan_timeout, warm_up=warm_up)
    try:
        app = create_app(robot, worker, hosts)
        config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off", timeout_graceful_shutdown=5)
        server = _Server(config)
        server.worker = worker
    except BaseException:
        worker.close()
        sock.close()
        raise
    return Studio(f"http://{address}/", worker, server, sock)


def serve(
    robot: PlanarRobot,
    spec: dict[str, Any],
    *,
    host: str = "127.0.0.1",
    port: int = 0,
    open_browser: bool = True,
    plan_timeout: float = 30.0,
    say: Callable[[str], None] = print,
) -> int | None:
    """Run the studio until a stop signal; returns that signal's number (None if stopped otherwise).

    Raises:
        StudioError: The address cannot be bound, or the worker failed to start.
    """
    studio = open_studio(robot, spec, host=host, port=port, plan_timeout=plan_timeout)
    try:
        say(f"studio at {studio.url} ({robot.name}, {robot.n_joints} joints); Ctrl-C to stop")
        if open_browser:
            with contextlib.suppress(Exception):
                if not webbrowser.open(studio.url):
                    say("no browser found: open the address above")
        received = studio.run()
        if studio.worker._failure is not None:
            raise StudioError(studio.worker._failure)
        return received
    finally:
        studio.close()
        sys.stdout.flush()
