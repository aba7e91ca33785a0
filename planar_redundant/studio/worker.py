"""The planning worker: one process that holds the arm and plans scenes, so that the server never plans itself.

The server starts ``python -m planar_redundant.studio.worker`` in its own session and
talks to it over its stdin / stdout (the worker moves its own prints to stderr)::

    server -> worker   one JSON line per request  {"id": 7, "op": "plan", "scene": {...}, "view": true}
    worker -> server   a JSON header line         {"id": 7, "status": 200, "length": 5123}
                       then ``length`` bytes of JSON body

The first line the worker reads is its configuration (the robot to load and the scene
limits); it answers it, once warm (the compiled kernels loaded by a small plan of each
kind), with status 200. ``op`` is ``"plan"`` (the body is ``plan.json``'s content, or with
``view`` ``{"plan": ..., "view": ..., "plan_id": k}``) or ``"view3d"`` (the meshcat view of
a recent ``plan_id``). Errors have a body ``{"error": message, ...}``: 400 for a bad or
infeasible scene (with ``member``, ``via_points`` and ``obstacle`` for the editor), 404 for a
plan no longer kept, 499 when cancelled.

Cancelling: SIGINT. While a request is being worked on, SIGINT raises KeyboardInterrupt
(the planner stops its search: :class:`~planar_redundant.PlanInterrupted`) and the request
is answered 499; between requests it is ignored, so a late signal never cancels the next
one. The server sends it when a newer edit supersedes the plan in flight, and when a plan
runs past its timeout (then, if no answer comes within a grace period, it kills the
worker's process group and starts another). The worker exits at end of input, i.e. when
the server closes the pipe or dies.

:class:`PlanWorker` is the server's side.
"""

from __future__ import annotations

import collections
import contextlib
import itertools
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict
from typing import Any, BinaryIO

__all__ = ["PlanWorker", "WorkerReply", "main"]

#: Plans kept in the worker for ``view3d`` requests.
KEPT_PLANS = 8


# -- the worker process ---------------------------------------------------------------------------
class _Worker:
    def __init__(self, config: dict[str, Any]) -> None:
        from planar_redundant.studio.robots import load_robot
        from planar_redundant.studio.scene import SceneLimits
        from planar_redundant.studio.view import MeshcatView

        self.robot = load_robot(config["robot"])
        self.limits = SceneLimits(**config.get("limits", {}))
        self.meshcat = MeshcatView(self.robot)
        self.plans: collections.OrderedDict[int, Any] = collections.OrderedDict()
        self.ids = itertools.count(1)

    def warm_up(self) -> None:
        """Load the compiled kernels (numba's cache, else compile) with a short plan of each kind."""
        import numpy as np

        from planar_redundant.errors import PlanarRedundantError
        from planar_redundant.obstacles import Circle
        from planar_redundant.paths.path import line
        from planar_redundant.planning.planner import plan

        inner, outer = self.robot.reach()
        outer = min(outer, inner + 2.0) if np.isfinite(outer) else inner + 1.0
        r = inner + 0.6 * (outer - inner)
        base = self.robot.base
        a, b = base + r * np.array([np.cos(0.9), np.sin(0.9)]), base + r * np.array([np.cos(1.3), np.sin(1.3)])
        path = line(a, b, n=4, duration=1.0)
        far = base + (outer + 0.3 * (outer - inner) + 0.05) * np.array([-1.0, 0.0])
        runs: list[tuple[str, dict[str, Any]]] = [
            ("gps", {}),
            ("gps+smooth", {}),
            ("gps", {"obstacles": [Circle(far, 0.01)]}),
        ]
        for method, kwargs in runs:
            with contextlib.suppress(PlanarRedundantError):
                p = plan(self.robot, path, method, seed=0, **kwargs)
                self.view(p)

    def view(self, plan: Any) -> dict[str, Any]:
        from planar_redundant.studio.view import plane_view

        return plane_view(self.robot, plan)

    def handle(self, request: dict[str, Any]) -> tuple[int, Any]:
        op = request.get("op")
        if op == "plan":
            return self.plan(request)
        if op == "view3d":
            plan = self.plans.get(request.get("plan_id"))  # type: ignore[arg-type]
            if plan is None:
                return 404, {
                    "error": f"plan_id={request.get('plan_id')!r}: no such plan kept (the last {KEPT_PLANS} are)"
                }
            return 200, self.meshcat.view(plan)
        return 400, {"error": f"op={op!r}: expected 'plan' or 'view3d'"}

    def plan(self, request: dict[str, Any]) -> tuple[int, Any]:
        from planar_redundant.errors import CollisionError, OptionsError, PlanarRedundantError, UnreachableError
        from planar_redundant.studio.scene import Scene, SceneError

        started = time.perf_counter()
        try:
            scene = Scene.from_dict(request.get("scene"), self.limits)
            plan = scene.plan(self.robot)
            planned = time.perf_counter()
        except SceneError as exc:
            return 400, _error(exc, exc.member, exc.via_points, exc.obstacle)
        except CollisionError as exc:
            names = [o.name for o in (exc.plan.obstacles if exc.plan is not None else ())]
            if not names:
                from planar_redundant.obstacles.shapes import as_obstacles

                names = [o.name for o in as_obstacles(scene.obstacles)]
            index = names.index(exc.obstacle) if exc.obstacle in names else None
            return 400, _error(exc, "obstacles" if index is not None else "path", exc.indices, index)
        except UnreachableError as exc:
            return 400, _error(exc, "path.points", exc.indices)
        except OptionsError as exc:
            return 400, _error(exc, f"options.{exc.name}")
        except PlanarRedundantError as exc:
            return 400, _error(exc, "")
        body = plan.to_dict()
        if not request.get("view"):
            return 200, body
        plan_id = next(self.ids)
        self.plans[plan_id] = plan
        while len(self.plans) > KEPT_PLANS:
            self.plans.popitem(last=False)
        view = self.view(plan)
        # [ms]: pr.plan's call (the scene's check included), and the worker's whole answer but the JSON.
        timing = {"plan_ms": 1e3 * (planned - started), "worker_ms": 1e3 * (time.perf_counter() - started)}
        return 200, {"plan": body, "view": view, "plan_id": plan_id, "timing": timing}


def _error(exc: Exception, member: str, via_points: Any = (), obstacle: int | None = None) -> dict[str, Any]:
    return {
        "error": " ".join(str(exc).split()),
        "type": type(exc).__name__,
        "member": member,
        "via_points": [int(i) for i in via_points],
        "obstacle": obstacle,
    }


_busy = False


def _on_sigint(signum: int, frame: Any) -> None:
    # Only while a request is being worked on: a signal meant for a request that has just
    # been answered must not cancel the next one.
    if _busy:
        raise KeyboardInterrupt


def _send(out: BinaryIO, request_id: Any, status: int, body: Any) -> None:
    # Bodies are JSON-safe already (Plan.to_dict encodes; the views hold finite floats and None).
    data = json.dumps(body, allow_nan=False, separators=(",", ":")).encode("utf-8")
    out.write(json.dumps({"id": request_id, "status": status, "length": len(data)}).encode("utf-8") + b"\n" + data)
    out.flush()


def main() -> int:
    """The worker's loop (see the module docstring)."""
    global _busy
    # The protocol owns the real stdout; anything printed by libraries goes to stderr.
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    signal.signal(signal.SIGINT, _on_sigint)
    source = sys.stdin.buffer
    line = source.readline()
    if not line:
        return 0
    config = json.loads(line)
    try:
        worker = _Worker(config)
        if config.get("warm_up", True):
            worker.warm_up()
    except Exception as exc:  # the server reports it and stops
        _send(out, 0, 500, {"error": " ".join(str(exc).split()), "type": type(exc).__name__})
        return 1
    _send(out, 0, 200, {"ready": True})
    for line in iter(source.readline, b""):
        request: dict[str, Any] = {}
        try:
            request = json.loads(line)
            _busy = True
            try:
                status, body = worker.handle(request)
            finally:
                _busy = False
        except KeyboardInterrupt:  # cancelled (PlanInterrupted included)
            status, body = 499, {"error": "cancelled"}
        except Exception as exc:  # a bug: answered, and the worker carries on
            import traceback

            traceback.print_exc()
            status, body = 500, {"error": f"internal error: {type(exc).__name__}: {' '.join(str(exc).split())}"}
        _send(out, request.get("id"), status, body)
    return 0


# -- the server's side ----------------------------------------------------------------------------
class WorkerReply:
    """A worker's answer: HTTP status and the JSON body as bytes."""

    __slots__ = ("body", "status")

    def __init__(self, status: int, body: bytes) -> None:
        self.status = status
        self.body = body

    def json(self) -> Any:
        return json.loads(self.body)

    @classmethod
    def error(cls, status: int, message: str) -> WorkerReply:
        return cls(status, json.dumps({"error": message}).encode("utf-8"))


class PlanWorker:
    """The worker process, from the server: one request at a time, cancellable, with a timeout.

    Args:
        robot: The robot specification (see :func:`planar_redundant.studio.robots.load_robot`).
        limits: The scene limits (a :class:`~planar_redundant.studio.scene.SceneLimits`).
        timeout: Longest a request may take [s]; then it is cancelled and answered 504.
        grace: How long a cancelled request may take to stop before the worker is killed and restarted [s].
        warm_up: Run the warm-up plans when the worker starts.
    """

    def __init__(
        self, robot: dict[str, Any], limits: Any, timeout: float = 30.0, grace: float = 3.0, warm_up: bool = True
    ) -> None:
        self.config = {"robot": robot, "limits": asdict(limits), "warm_up": warm_up}
        self.timeout = float(timeout)
        self.grace = float(grace)
        self.restarts = 0
        self._lock = threading.Lock()  # one request in the worker at a time
        self._state = threading.Lock()  # guards the fields below
        self._sequence = itertools.count(1)
        self._latest: dict[str, int] = {}
        self._in_flight: tuple[int, str | None] | None = None
        self._closed = False
        self._ready = threading.Event()
        self._failure: str | None = None
        self.process: subprocess.Popen[bytes] | None = None
        self._start()

    # -- process ----------------------------------------------------------------------------------
    def _start(self) -> None:
        self._ready.clear()
        self._failure = None
        env = dict(os.environ)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "planar_redundant.studio.worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            env=env,
            start_new_session=True,  # the terminal's Ctrl-C is the server's to handle
        )
        assert self.process.stdin is not None
        self.process.stdin.write(json.dumps(self.config).encode("utf-8") + b"\n")
        self.process.stdin.flush()
        threading.Thread(
            target=self._await_ready, args=(self.process,), name="studio-worker-ready", daemon=True
        ).start()

    def _await_ready(self, process: subprocess.Popen[bytes]) -> None:
        reply = self._read(process, None)
        if reply is None:
            self._failure = f"the planning worker exited while starting (exit code {process.poll()})"
        elif reply.status != 200:
            self._failure = f"the planning worker could not start: {reply.json().get('error')}"
        self._ready.set()

    def wait_ready(self, timeout: float | None = None) -> bool:
        """Wait until the worker is warm; False on timeout. Raises RuntimeError if it failed to start."""
        if not self._ready.wait(timeout):
            return False
        if self._failure is not None:
            raise RuntimeError(self._failure)
        return True

    @property
    def ready(self) -> bool:
        return self._ready.is_set() and self._failure is None

    def close(self) -> None:
        """End the worker: close its input (it exits), then its process group if it does not go."""
        from planar_redundant.viz.server import terminate_process_group

        with self._state:
            self._closed = True
            process = self.process
        if process is None:
            return
        if self._in_flight is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(process.pid, signal.SIGINT)
        with contextlib.suppress(OSError, ValueError):
            assert process.stdin is not None
            process.stdin.close()
        try:
            process.wait(2.0)
        except subprocess.TimeoutExpired:
            pass
        terminate_process_group(process, timeout=2.0)

    def stop_requests(self) -> None:
        """Cancel the request in flight and refuse new ones (the server is stopping); safe in a signal handler."""
        self._closed = True
        process, running = self.process, self._in_flight
        if running is not None and process is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(process.pid, signal.SIGINT)

    def _restart(self) -> None:
        from planar_redundant.viz.server import terminate_process_group

        assert self.process is not None
        terminate_process_group(self.process, timeout=0.5)
        self.restarts += 1
        if not self._closed:
            self._start()

    # -- requests ---------------------------------------------------------------------------------
    def request(self, op: str, payload: dict[str, Any], client: str | None = None) -> WorkerReply:
        """Run one request; a ``"plan"`` from ``client`` cancels that client's older requests (queued or running)."""
        sequence = next(self._sequence)
        with self._state:
            if client is not None and op == "plan":
                self._latest[client] = sequence
                running = self._in_flight
                if running is not None and running[1] == client and self.process is not None:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(self.process.pid, signal.SIGINT)
        try:
            if not self.wait_ready(60.0):
                return WorkerReply.error(503, "the planning worker is still warming up; try again")
        except RuntimeError as exc:  # it could not start: say why, every time
            return WorkerReply.error(503, str(exc))
        with self._lock:
            with self._state:
                if self._closed:
                    return WorkerReply.error(503, "the studio is shutting down")
                if client is not None and self._latest.get(client, sequence) > sequence:
                    return WorkerReply.error(499, "cancelled: superseded by a newer edit")
                self._in_flight = (sequence, client)
                process = self.process
            assert process is not None and process.stdin is not None
            try:
                process.stdin.write(json.dumps({"id": sequence, "op": op, **payload}).encode("utf-8") + b"\n")
                process.stdin.flush()
                reply = self._read(process, self.timeout)
                if reply is None and process.poll() is None:  # past the timeout: cancel, then kill
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(process.pid, signal.SIGINT)
                    reply = self._read(process, self.grace)
                    if reply is None:
                        self._restart()
                    message = (
                        f"the plan took longer than {self.timeout:g} s (the studio's --plan-timeout) and was stopped"
                    )
                    return WorkerReply.error(504, message)
                if reply is None:
                    code = process.poll()
                    self._restart()
                    return WorkerReply.error(
                        500, f"the planning worker stopped unexpectedly (exit code {code}); restarted"
                    )
                return reply
            except (BrokenPipeError, OSError) as exc:
                self._restart()
                return WorkerReply.error(500, f"the planning worker could not be reached ({exc}); restarted")
            finally:
                with self._state:
                    self._in_flight = None

    @staticmethod
    def _read(process: subprocess.Popen[bytes], timeout: float | None) -> WorkerReply | None:
        """The next reply, or None at end of output or after ``timeout`` seconds without one."""
        stream = process.stdout
        assert stream is not None
        deadline = None if timeout is None else time.monotonic() + timeout
        if deadline is not None:
            # The header's first byte within the timeout; the rest follows at once.
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                ready, _, _ = select.select([stream], [], [], left)
                if ready:
                    break
        header = stream.readline()
        if not header:
            return None
        info = json.loads(header)
        body = stream.read(int(info["length"]))
        return WorkerReply(int(info["status"]), body)


if __name__ == "__main__":
    sys.exit(main())
