"""A live meshcat viewer of a plan: :class:`Viewer`, and real-time :class:`Playback`.

Playback time follows ``plan.times`` (the paper's 5 s); the joints between via
points come from :func:`planar_redundant.viz.scene.sample_motion` (the clamped
cubic spline of :mod:`planar_redundant.motion.interpolate`), sampled at the viewer's
frame rate (30 fps by default).

``play(plan)`` streams one pose per frame from Python, in real time, and returns
when the path is done. ``play(plan, loop=True)`` never ends by itself, so it runs in
a background thread and returns at once: stop it with :meth:`Playback.stop`,
:meth:`Viewer.stop` or :meth:`Viewer.close` (any other drawing call stops it too).
:meth:`Viewer.animate` instead hands the whole motion to the browser as a meshcat
animation (with play / pause / scrub controls), which is what the exported HTML does;
:meth:`Viewer.export_html` writes that page without the server (see
:mod:`planar_redundant.viz.export`).
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import time
import webbrowser
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from planar_redundant._validate import real
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.motion.interpolate import SampledMotion
from planar_redundant.planning.result import Plan
from planar_redundant.viz._meshcat import meshcat, zmq
from planar_redundant.viz.scene import (
    ROOT,
    RobotDrawing,
    SceneStyle,
    apply_camera,
    arm_length,
    build_animation,
    camera_for,
    draw_plan,
    sample_motion,
)
from planar_redundant.viz.server import COMMAND_TIMEOUT, MeshcatServer, ViewerError

__all__ = ["Playback", "Viewer", "build_animation"]


class Playback:
    """A real-time playback started by :meth:`Viewer.play`.

    Attributes:
        loop: Whether it repeats until stopped.
        frames_sent: Poses sent so far.
        loops_done: Complete passes over the path so far.
        error: The exception that ended it early, if any.
    """

    def __init__(self, loop: bool) -> None:
        self.loop = loop
        self.frames_sent = 0
        self.loops_done = 0
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stop(self, timeout: float = 5.0) -> None:
        """Ask the playback to stop and wait up to ``timeout`` seconds for its thread."""
        self._stop.set()
        self.wait(timeout)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a background playback to end; True when it has."""
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)
        return not self.running

    def __repr__(self) -> str:
        state = "running" if self.running else "stopped"
        return f"Playback({state}, loop={self.loop}, frames_sent={self.frames_sent}, loops_done={self.loops_done})"


class Viewer:
    """Watch plans of one robot in meshcat.

    Example::

        with pr.viz.Viewer(robot) as viewer:      # prints the URL to open
            viewer.show(plan)
            viewer.play(plan)                     # 5 s, real time

    Args:
        robot: The arm.
        zmq_url: Attach to a running meshcat server (e.g. ``"tcp://127.0.0.1:6000"``
            from ``meshcat-server``) instead of starting a private one. The viewer
            never ends a server it did not start.
        open: Open the viewer's URL in the default web browser.
        style: Colours and sizes; :class:`SceneStyle` defaults.
        fps: Frame rate of playback and animations [1/s].
        quiet: Do not print the URL.
        timeout: Seconds to wait for the server to answer a command (and, with
            ``zmq_url``, for the first answer from the server there).

    Raises:
        ViewerError: The server does not start, or nothing answers at ``zmq_url``.
    """

    def __init__(
        self,
        robot: PlanarRobot,
        zmq_url: str | None = None,
        open: bool = False,
        *,
        style: SceneStyle | None = None,
        fps: float = 30.0,
        quiet: bool = False,
        timeout: float = COMMAND_TIMEOUT,
    ) -> None:
        fps = real("fps", fps, low=0.0, low_open=True, finite=True, expected="a frame rate > 0 [1/s]")
        self.robot = robot
        self.style = style if style is not None else SceneStyle()
        self.fps = float(fps)
        self.drawing = RobotDrawing(robot, self.style)
        self._lock = threading.RLock()
        self._playback: Playback | None = None
        self._plan: Plan | None = None
        self._motion: SampledMotion | None = None
        self._animated = False
        self.server = MeshcatServer.attach(zmq_url, timeout) if zmq_url is not None else MeshcatServer.start(timeout)
        try:
            self._vis = self.server.visualizer
            self._root = self._vis[ROOT]
            with self._talking():
                self.drawing.load(self._root)
            self.show()
        except BaseException:
            self.server.close()
            raise
        if not quiet:
            where = f"server pid {self.server.process.pid}" if self.server.process is not None else "attached server"
            print(f"meshcat viewer: {self.url} ({where})", flush=True)
        if open:
            webbrowser.open(self.url, new=2)

    # -- properties ----------------------------------------------------------------------
    @property
    def url(self) -> str:
        """The web address that shows the scene."""
        return self.server.web_url

    @property
    def zmq_url(self) -> str:
        return self.server.zmq_url

    @property
    def closed(self) -> bool:
        return self.server.closed

    @property
    def motion(self) -> SampledMotion | None:
        """The sampled motion of the plan on show (None before :meth:`show` with a plan)."""
        return self._motion

    @contextlib.contextmanager
    def _talking(self) -> Iterator[None]:
        if self.closed:
            raise ViewerError("the viewer is closed", self.server.zmq_url)
        with self._lock:
            try:
                yield
            except zmq.Again:
                raise ViewerError("the meshcat server did not answer in time", self.server.zmq_url) from None
            except zmq.ZMQError as exc:
                raise ViewerError(f"lost the meshcat server: {exc}", self.server.zmq_url) from None

    # -- drawing -------------------------------------------------------------------------
    def show(self, plan: Plan | None = None, q: np.ndarray | None = None) -> Viewer:
        """Draw ``plan``'s desired path, via points and traced path, and the robot at ``q``.

        Args:
            plan: The plan; without one, the paths are removed and the view frames the reach.
            q: (n_joints,) pose to show [rad or m]; the plan's first via point (or the
                robot's neutral configuration) by default.
        """
        self.stop()
        with self._talking():
            if self._animated:
                self._clear_animation()
            if plan is None:
                self._plan = self._motion = None
                self._root["paths"].delete()
                self._root["obstacles"].delete()
                q = self.robot.neutral() if q is None else q
                outer = self.robot.reach()[1]
                radius = outer if np.isfinite(outer) else arm_length(self.robot)  # an unlimited slider reaches anywhere
                angles = np.linspace(0, 2 * np.pi, 65)
                disk = self.robot.base + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
                apply_camera(self._vis, camera_for(self.robot, disk, self.style), self.style)
            else:
                motion = sample_motion(self.robot, plan, self.fps)
                self._plan, self._motion = plan, motion
                draw_plan(self._vis, self.robot, plan, motion, self.style)
                q = plan.q[0] if q is None else q
            self.drawing.display(self._root, self._pose(q))
        return self

    def _pose(self, q: np.ndarray | None) -> np.ndarray:
        pose = np.asarray(q, dtype=float) if q is not None else None
        if pose is None or pose.shape != (self.robot.n_joints,) or not np.all(np.isfinite(pose)):
            raise OptionsError(
                "q", q, f"({self.robot.n_joints},) finite joint values for {self.robot.joint_names} [rad or m]"
            )
        return pose

    def display(self, q: np.ndarray) -> None:
        """Place the robot at ``q`` (n_joints,) [rad or m] (stops a running playback)."""
        self.stop()
        with self._talking():
            self.drawing.display(self._root, self._pose(q))

    def _ensure_shown(self, plan: Plan | None) -> SampledMotion:
        if plan is not None and plan is not self._plan:
            self.show(plan)
        if self._motion is None:
            raise ViewerError("no plan to play: pass one, or show(plan) first")
        return self._motion

    # -- real-time playback ----------------------------------------------------------------
    def play(
        self, plan: Plan | None = None, *, loop: bool = False, speed: float = 1.0, block: bool | None = None
    ) -> Playback:
        """Play ``plan`` (or the plan on show) in real time.

        Args:
            plan: The plan; shown first if it is not on show.
            loop: Repeat until stopped.
            speed: Playback rate (2.0 plays twice as fast).
            block: Return only when done; defaults to ``not loop`` (a loop would never
                return: it runs in a background thread that :meth:`stop` or :meth:`close` ends).

        Returns:
            The :class:`Playback` (already finished when it blocked).
        """
        speed = real("speed", speed, low=0.0, low_open=True, finite=True, expected="a playback rate > 0")
        motion = self._ensure_shown(plan)
        self.stop()
        playback = Playback(loop)
        if block is None:
            block = not loop
        if block:
            self._run(playback, motion, speed)
            if playback.error is not None:
                raise playback.error
            return playback
        playback._thread = threading.Thread(
            target=self._run, args=(playback, motion, speed), name="planar_redundant-playback", daemon=True
        )
        self._playback = playback
        playback._thread.start()
        return playback

    def _run(self, playback: Playback, motion: SampledMotion, speed: float) -> None:
        t = (motion.times - motion.times[0]) / speed
        m = len(t)
        try:
            while not playback._stop.is_set():
                start = time.perf_counter()
                k = 0
                while True:
                    with self._talking():
                        self.drawing.display(self._root, motion.q[k])
                    playback.frames_sent += 1
                    if k == m - 1:
                        break
                    delay = start + t[k + 1] - time.perf_counter()
                    if delay > 0 and playback._stop.wait(delay):
                        return
                    if playback._stop.is_set():
                        return
                    # Keep real time: when sending fell behind, skip to the newest frame that is due.
                    due = int(np.searchsorted(t, time.perf_counter() - start, side="right")) - 1
                    k = min(m - 1, max(k + 1, due))
                playback.loops_done += 1
                if not playback.loop:
                    return
        except BaseException as exc:  # reported through the handle (and re-raised when blocking)
            playback.error = exc

    def stop(self) -> None:
        """Stop a background playback, if one runs."""
        playback, self._playback = self._playback, None
        if playback is not None:
            playback.stop()

    # -- browser-side animation, static export ------------------------------------------------
    def animate(self, plan: Plan | None = None, *, play: bool = True, loop: bool = True) -> None:
        """Give the browser the whole motion as a meshcat animation (meshcat's Animations panel).

        Args:
            plan: The plan; shown first if it is not on show.
            play: Start playing as soon as a browser shows the scene.
            loop: Repeat forever; otherwise play once and hold the last pose.
        """
        motion = self._ensure_shown(plan)
        self.stop()
        animation = build_animation(self.drawing, self._root, motion)
        with self._talking():
            self._vis.set_animation(animation, play=play, repetitions=math.inf if loop else 1)
            self._animated = True

    def _clear_animation(self) -> None:
        self._vis.set_animation(meshcat.animation.Animation(), play=False, repetitions=1)
        self._animated = False

    def static_html(self) -> str:
        """The current scene as one self-contained HTML page (meshcat's static export)."""
        with self._talking():
            return self.server.visualizer.static_html()

    def export_html(self, filename: str | os.PathLike[str], plan: Plan | None = None, *, loop: bool = True) -> Path:
        """Write ``plan`` (or the plan on show) as an HTML file that plays by itself, offline.

        The page is built in this process with the viewer's robot, style and frame
        rate (see :func:`planar_redundant.viz.export_html`); the live scene is not touched.
        """
        from planar_redundant.viz.export import export_html

        if plan is None:
            plan = self._plan
        if plan is None:
            raise ViewerError("no plan to export: pass one, or show(plan) first")
        return export_html(self.robot, plan, filename, loop=loop, fps=self.fps, style=self.style)

    # -- lifetime --------------------------------------------------------------------------
    def close(self) -> None:
        """Stop playback, disconnect, and end the meshcat server if this viewer started it. Idempotent."""
        self.stop()
        with self._lock:
            self.server.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Viewer({self.robot.name!r}, {self.server!r}, drawing={self.drawing.kind!r})"
