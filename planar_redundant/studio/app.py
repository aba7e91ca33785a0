"""The studio's web application (Starlette): the page, its assets and the JSON API.

API (every body JSON, every error ``{"error": "<one line>"}``)::

    GET  /api/robot                  the arm: joints (type, limits), reach, plane, and its meshcat scene
    GET  /api/status                 {"ready": bool}: the planning worker is warm
    POST /api/plan                   a scene -> the plan, as plan.json holds it
    POST /api/plan?view=1            a scene -> {"plan": ..., "view": {frames in the plane}, "plan_id": k, "timing": ...}
    POST /api/view3d                 {"plan_id": k} -> the plan's meshcat commands and per-frame transforms
    POST /api/trajectory?format=csv  a plan.json -> trajectory.csv (format=json: trajectory.json)

Status codes: 400 a bad or infeasible scene (``member``, ``via_points``, ``obstacle`` say
where, for the editor), 403 a foreign Host or Origin, 404 no such page or plan, 413 a body
over the limit, 415 a POST that is not JSON, 499 cancelled by a newer edit of the same page
(``X-Studio-Client`` header), 503 the worker is warming up, 504 the plan ran past the timeout.

Safety: the app answers only requests whose ``Host`` is the served address (and, when
given, whose ``Origin`` is that address's origin), which defeats DNS rebinding and
cross-site requests; bodies are read up to a limit; the only files served are the page's
assets (a fixed list) and meshcat's viewer script; plans run in the worker process.
"""

from __future__ import annotations

import json
import pathlib
import tempfile
from collections.abc import Iterable
from importlib import resources
from typing import Any

import anyio
import anyio.to_thread
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route
from starlette.types import ASGIApp, Receive, Scope, Send

from planar_redundant.errors import PlanarRedundantError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.planning.request import METHODS
from planar_redundant.planning.result import Plan
from planar_redundant.studio.scene import default_scene
from planar_redundant.studio.view import robot_description, robot_scene
from planar_redundant.studio.worker import PlanWorker, WorkerReply

__all__ = ["ASSETS", "MAX_BODY", "MAX_PLAN_BODY", "create_app"]

#: Largest request body for a scene [bytes].
MAX_BODY = 256 * 1024
#: Largest plan.json accepted by /api/trajectory [bytes].
MAX_PLAN_BODY = 8 * 1024 * 1024

#: The page's files: URL name -> (package file, media type).
ASSETS = {
    "studio.js": ("studio.js", "text/javascript; charset=utf-8"),
    "studio.css": ("studio.css", "text/css; charset=utf-8"),
}

_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "Cache-Control": "no-store",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
    "Content-Security-Policy": "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'",
}


def _asset(name: str) -> bytes:
    return resources.files("planar_redundant.studio").joinpath("static").joinpath(name).read_bytes()


class _Refusals:
    """ASGI middleware: refuse requests not addressed to the served host (DNS rebinding) or from a foreign origin."""

    def __init__(self, app: ASGIApp, hosts: Iterable[str]) -> None:
        self.app = app
        self.hosts = {h.lower() for h in hosts}
        self.origins = {f"http://{h}" for h in self.hosts}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        host = headers.get("host", "").lower()
        origin = headers.get("origin")
        if host not in self.hosts:
            reason = f"Host {host!r} is not the studio's address (expected {' or '.join(sorted(self.hosts))})"
        elif origin is not None and origin.lower() not in self.origins:
            reason = f"Origin {origin!r} is not the studio's (expected {' or '.join(sorted(self.origins))})"
        else:
            await self.app(scope, receive, send)
            return
        await JSONResponse({"error": f"refused: {reason}"}, status_code=403, headers=_HEADERS)(scope, receive, send)


class _BodyTooLarge(Exception):
    pass


async def _body(request: Request, limit: int) -> bytes:
    """The request body, refusing more than ``limit`` bytes (declared or streamed)."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise _BodyTooLarge
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise _BodyTooLarge
        chunks.append(chunk)
    return b"".join(chunks)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": " ".join(message.split())}, status_code=status, headers=_HEADERS)


async def _json_body(request: Request, limit: int) -> Any:
    content_type = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if content_type != "application/json":
        return _error(415, f"Content-Type {content_type or 'missing'!r}: expected application/json")
    try:
        raw = await _body(request, limit)
    except _BodyTooLarge:
        return _error(413, f"request body over {limit} bytes (the studio's limit)")
    try:
        return json.loads(raw)
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        return _error(400, f"request body is not valid JSON ({exc})")


def _reply(reply: WorkerReply) -> Response:
    return Response(reply.body, status_code=reply.status, media_type="application/json", headers=_HEADERS)


def create_app(robot: PlanarRobot, worker: PlanWorker, hosts: Iterable[str]) -> ASGIApp:
    """The studio's ASGI application for ``robot``, planning through ``worker``, answering only ``hosts`` (``"host:port"``)."""
    description = robot_description(robot)
    description["meshcat"] = robot_scene(robot)
    description["methods"] = list(METHODS)
    description["default_scene"] = default_scene(robot)
    page = _asset("index.html")
    assets = {name: (_asset(file), media) for name, (file, media) in ASSETS.items()}

    async def index(request: Request) -> Response:
        return Response(page, media_type="text/html; charset=utf-8", headers=_HEADERS)

    async def asset(request: Request) -> Response:
        name = request.path_params["name"]
        if name == "meshcat.js":
            from planar_redundant.viz.static import viewer_javascript

            return Response(viewer_javascript(), media_type="text/javascript; charset=utf-8", headers=_HEADERS)
        if name not in assets:
            return _error(404, f"no such asset: {name!r}")
        data, media = assets[name]
        return Response(data, media_type=media, headers=_HEADERS)

    async def get_robot(request: Request) -> Response:
        return JSONResponse(description, headers=_HEADERS)

    async def status(request: Request) -> Response:
        return JSONResponse({"ready": worker.ready, "restarts": worker.restarts}, headers=_HEADERS)

    async def post_plan(request: Request) -> Response:
        scene = await _json_body(request, MAX_BODY)
        if isinstance(scene, Response):
            return scene
        payload = {"scene": scene, "view": request.query_params.get("view") in ("1", "true")}
        client = request.headers.get("x-studio-client")
        reply = await anyio.to_thread.run_sync(worker.request, "plan", payload, client, abandon_on_cancel=True)
        return _reply(reply)

    async def post_view3d(request: Request) -> Response:
        data = await _json_body(request, 4096)
        if isinstance(data, Response):
            return data
        if not isinstance(data, dict) or not isinstance(data.get("plan_id"), int):
            return _error(400, 'expected {"plan_id": k}, k from a POST /api/plan?view=1 answer')
        client = request.headers.get("x-studio-client")
        reply = await anyio.to_thread.run_sync(
            worker.request, "view3d", {"plan_id": data["plan_id"]}, client, abandon_on_cancel=True
        )
        return _reply(reply)

    async def post_trajectory(request: Request) -> Response:
        kind = request.query_params.get("format", "csv")
        if kind not in ("csv", "json"):
            return _error(400, f"format={kind!r}: expected 'csv' or 'json'")
        rate = request.query_params.get("rate", "100")
        data = await _json_body(request, MAX_PLAN_BODY)
        if isinstance(data, Response):
            return data

        def export() -> str:
            plan = Plan.from_dict(data)
            try:
                value = float(rate)
            except ValueError:
                value = float("nan")
            with tempfile.TemporaryDirectory(prefix="studio-") as tmp:
                target = pathlib.Path(tmp) / f"trajectory.{kind}"
                plan.export_trajectory(target, rate=value)  # the same writer as `plan`'s trajectory files
                return target.read_text(encoding="utf-8")

        try:
            text = await anyio.to_thread.run_sync(export)
        except PlanarRedundantError as exc:
            return _error(400, str(exc))
        media = "text/csv; charset=utf-8" if kind == "csv" else "application/json"
        headers = {**_HEADERS, "Content-Disposition": f'attachment; filename="trajectory.{kind}"'}
        return Response(text, media_type=media, headers=headers)

    async def favicon(request: Request) -> Response:
        return Response(status_code=204, headers=_HEADERS)

    async def not_found(request: Request, exc: Exception) -> Response:
        return _error(404, f"no such page: {request.url.path}")

    async def not_allowed(request: Request, exc: Exception) -> Response:
        return _error(405, f"{request.method} is not allowed on {request.url.path}")

    app = Starlette(
        routes=[
            Route("/", index),
            Route("/favicon.ico", favicon),
            Route("/assets/{name}", asset),
            Route("/api/robot", get_robot),
            Route("/api/status", status),
            Route("/api/plan", post_plan, methods=["POST"]),
            Route("/api/view3d", post_view3d, methods=["POST"]),
            Route("/api/trajectory", post_trajectory, methods=["POST"]),
        ],
        exception_handlers={404: not_found, 405: not_allowed},
    )
    return _Refusals(app, hosts)
