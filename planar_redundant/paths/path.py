"""Cartesian paths through via points, and the paper's cubic orientation profile.

Conventions
-----------
* A :class:`Path` holds ``points`` (n, 2) [m] in the arm's plane coordinates and
  ``times`` (n,) [s], ``times[0] = 0`` and ``times[-1] = duration``.
* Times follow arc length: the paper divides the trajectory "into equal
  lengths", so the tip moves at constant speed along the polyline through the
  via points, ``t_i = duration * s_i / s_n`` with ``s_i`` the cumulative length.
* :func:`line` places ``n`` points from ``start`` to ``end`` inclusive.
* :func:`circle` starts at ``start_angle`` (default 0: the point
  ``center + (radius, 0)``), runs counter-clockwise (``clockwise=False``) and,
  by default (``closed=True``), ends on its first point, so the ``n`` points
  span ``n - 1`` equal arcs of ``2 pi / (n - 1)`` and the tip returns to where
  it started. ``loops=k`` goes round ``k`` times (``k (n - 1) + 1`` points,
  shared end points not repeated).
"""

from __future__ import annotations

import math
import os
import pathlib
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from planar_redundant._validate import boolean, integer, is_number_text, is_real, real
from planar_redundant.errors import InvalidPathError

__all__ = ["Path", "circle", "cubic_rest_to_rest", "from_points", "line", "read_csv"]


def _path_error(name: str, value: object, expected: str) -> InvalidPathError:
    """The checks of :mod:`planar_redundant._validate` report bad path arguments as InvalidPathError."""
    return InvalidPathError(f"{name}={value!r}: expected {expected}")


def _finite(value: float, name: str) -> float:
    if not is_real(value):
        raise _path_error(name, value, "a real number")
    return real(name, value, finite=True, expected="a finite number", error=_path_error)


def _point(value: Sequence[float], name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if _is_numeric(value) else None
    if arr is None or arr.shape != (2,):
        raise InvalidPathError(f"{name}={value!r}: expected a plane point (x, y) [m]")
    if not np.all(np.isfinite(arr)):
        raise InvalidPathError(f"{name}={value!r}: expected finite coordinates")
    return arr


def _is_numeric(value: object) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def _count(n: object, minimum: int = 2) -> int:
    return integer("n", n, minimum, expected=f"an integer number of via points >= {minimum}", error=_path_error)


@dataclass(frozen=True)
class Path:
    """Via points in the arm's plane and the times the tip should pass them.

    Attributes:
        points: (n, 2) plane coordinates [m], n >= 2.
        times: (n,) strictly increasing times [s], from 0 to ``duration``.
        name: A label for tables and figures.
    """

    points: np.ndarray
    times: np.ndarray
    name: str = "path"
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise InvalidPathError(f"name={self.name!r}: expected a string label")
        if not isinstance(self.meta, dict):
            raise InvalidPathError(f"meta of type {type(self.meta).__name__}: expected a dict")
        points = np.array(self.points, dtype=float, copy=True) if _is_numeric(self.points) else None
        if points is None or points.ndim != 2 or points.shape[1] != 2:
            shape = None if points is None else points.shape
            raise InvalidPathError(f"points of shape {shape}: expected an (n, 2) array of plane coordinates [m]")
        if points.shape[0] < 2:
            raise InvalidPathError(f"{points.shape[0]} via point(s): a path needs at least 2")
        bad = np.flatnonzero(~np.all(np.isfinite(points), axis=1))
        if bad.size:
            raise InvalidPathError(f"via points {bad[:10].tolist()} contain NaN or inf: expected finite coordinates")
        times = np.array(self.times, dtype=float, copy=True) if _is_numeric(self.times) else None
        if times is None or times.shape != (points.shape[0],):
            raise InvalidPathError(
                f"times of shape {None if times is None else times.shape}: expected ({points.shape[0]},), one per via point"
            )
        if not np.all(np.isfinite(times)):
            raise InvalidPathError("times contain NaN or inf: expected finite times [s]")
        if times[0] != 0.0:
            raise InvalidPathError(f"times[0]={times[0]}: expected 0")
        steps = np.diff(times)
        if np.any(steps <= 0):
            i = int(np.argmax(steps <= 0))
            raise InvalidPathError(
                f"times[{i + 1}]={times[i + 1]} <= times[{i}]={times[i]}: expected strictly increasing times"
            )
        points.setflags(write=False)
        times.setflags(write=False)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "times", times)

    @property
    def n(self) -> int:
        """Number of via points."""
        return int(self.points.shape[0])

    @property
    def duration(self) -> float:
        """Time of the last via point [s]."""
        return float(self.times[-1])

    @property
    def step_lengths(self) -> np.ndarray:
        """Distances between successive via points, (n - 1,) [m]."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    @property
    def length(self) -> float:
        """Length of the polyline through the via points [m]."""
        return float(self.step_lengths.sum())

    # -- geometry between via points ------------------------------------------------------
    @property
    def is_arc(self) -> bool:
        """True when the via points lie on a circle (``meta["kind"] == "circle"``) and the path runs along its arcs."""
        return self.meta.get("kind") == "circle" and "center" in self.meta and "radius" in self.meta

    def _arc_angles(self, segment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Start angle and signed sweep [rad] of the arcs ``segment`` (k,): the sweep follows the direction of travel."""
        c = np.asarray(self.meta["center"], dtype=float)
        a = self.points[segment] - c
        b = self.points[segment + 1] - c
        start = np.arctan2(a[:, 1], a[:, 0])
        turn = np.arctan2(b[:, 1], b[:, 0]) - start
        if self.meta.get("clockwise", False):
            sweep = -np.mod(-turn, 2 * np.pi)
        else:
            sweep = np.mod(turn, 2 * np.pi)
        # A repeated point (a pause) is no arc at all, not a full turn.
        same = np.all(self.points[segment] == self.points[segment + 1], axis=1)
        return start, np.where(same, 0.0, sweep)

    def point_on_segment(self, segment: np.ndarray | int, u: np.ndarray | float) -> np.ndarray:
        """Points of the desired path between via points ``segment`` and ``segment + 1`` at arc-length fractions ``u`` in [0, 1].

        The straight segment for lines and point lists, the arc for a circle.

        Args:
            segment: (k,) segment indices in [0, n - 2] (or one index).
            u: (k,) fractions (or one).

        Returns:
            (k, 2) plane coordinates [m]; ``u = 0`` and ``u = 1`` give the via points exactly.
        """
        k = np.atleast_1d(np.asarray(segment, dtype=int))
        u = np.broadcast_to(np.asarray(u, dtype=float), k.shape)
        a, b = self.points[k], self.points[k + 1]
        if self.is_arc:
            c, r = np.asarray(self.meta["center"], dtype=float), float(self.meta["radius"])
            start, sweep = self._arc_angles(k)
            angle = start + u * sweep
            p = c + r * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        else:
            p = (1.0 - u)[:, None] * a + u[:, None] * b
        p = np.where((u == 0.0)[:, None], a, p)
        return np.where((u == 1.0)[:, None], b, p)

    def distance_to_segment(self, segment: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Distance [m] from points ``p`` (k, 2) to the desired path between via points ``segment`` (k,) and the next.

        For a straight segment: to the closest point of the segment. For an arc:
        ``| |p - c| - r |`` where ``p`` lies in the arc's angular sector, else
        the distance to the nearer end.
        """
        k = np.asarray(segment, dtype=int)
        p = np.asarray(p, dtype=float)
        a, b = self.points[k], self.points[k + 1]
        ends = np.minimum(np.linalg.norm(p - a, axis=1), np.linalg.norm(p - b, axis=1))
        if self.is_arc:
            c, r = np.asarray(self.meta["center"], dtype=float), float(self.meta["radius"])
            start, sweep = self._arc_angles(k)
            d = p - c
            # Angle of p measured from the arc's start in its direction of travel, in [0, 2 pi).
            rel = np.mod((np.arctan2(d[:, 1], d[:, 0]) - start) * np.where(sweep < 0, -1.0, 1.0), 2 * np.pi)
            inside = rel <= np.abs(sweep)
            return np.where(inside, np.abs(np.hypot(d[:, 0], d[:, 1]) - r), ends)
        ab = b - a
        length2 = np.sum(ab * ab, axis=1)
        w = np.where(length2 > 0, np.sum((p - a) * ab, axis=1) / np.where(length2 > 0, length2, 1.0), 0.0).clip(
            0.0, 1.0
        )
        return np.linalg.norm(p - (a + w[:, None] * ab), axis=1)

    def with_inserted(self, segment: np.ndarray, u: np.ndarray) -> tuple[Path, np.ndarray]:
        """This path with new via points on segments ``segment`` (k,) at fractions ``u`` (k,) of their length.

        An inserted point's time divides its segment's time in the same ratio
        (times follow arc length within a segment). The kind of path (and with
        it the geometry between via points) is kept.

        Returns:
            ``(path, inserted)``: the new path and a boolean (n + k,) mask of the new points.
        """
        k = np.asarray(segment, dtype=int)
        u = np.asarray(u, dtype=float)
        new_points = self.point_on_segment(k, u)
        new_times = self.times[k] + u * (self.times[k + 1] - self.times[k])
        order = np.argsort(np.concatenate([np.arange(self.n, dtype=float), k + u]), kind="stable")
        points = np.concatenate([self.points, new_points])[order]
        times = np.concatenate([self.times, new_times])[order]
        inserted = np.concatenate([np.zeros(self.n, dtype=bool), np.ones(k.size, dtype=bool)])[order]
        return Path(points, times, self.name, dict(self.meta)), inserted

    def to_dict(self) -> dict:
        """JSON-ready dict (floats are kept exactly by :mod:`json`'s repr)."""
        return {
            "name": self.name,
            "points": self.points.tolist(),
            "times": self.times.tolist(),
            "meta": dict(self.meta),
        }

    @classmethod
    def from_dict(cls, data: dict) -> Path:
        """Inverse of :meth:`to_dict`.

        Raises:
            InvalidPathError: ``data`` is not such a dict, or its points and times are not a path.
        """
        if not isinstance(data, dict) or "points" not in data or "times" not in data:
            keys = sorted(data) if isinstance(data, dict) else type(data).__name__
            raise InvalidPathError(
                f"path data {keys}: expected a dict with 'points', 'times' and optionally 'name', 'meta'"
            )
        meta = data.get("meta", {})
        if not isinstance(meta, dict):
            raise InvalidPathError(f"path meta of type {type(meta).__name__}: expected a dict")
        return cls(data["points"], data["times"], data.get("name", "path"), dict(meta))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Path):
            return NotImplemented
        return (
            self.name == other.name
            and np.array_equal(self.points, other.points)
            and np.array_equal(self.times, other.times)
        )

    __hash__ = None  # type: ignore[assignment]


def _arclength_times(points: np.ndarray, duration: float) -> np.ndarray:
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    zero = np.flatnonzero(steps <= 1e-15 * max(1.0, float(np.abs(points).max())))
    if zero.size:
        raise InvalidPathError(
            f"via points {zero[0]} and {zero[0] + 1} coincide at {points[zero[0]].tolist()}: times follow arc length, "
            "so remove duplicates or give explicit times (times=, or a third CSV column t [s]) for a pause"
        )
    s = np.concatenate([[0.0], np.cumsum(steps)])
    return duration * (s / s[-1])  # s / s[-1] ends on exactly 1.0, so times[-1] == duration


def _duration(duration: float) -> float:
    d = _finite(duration, "duration")
    if d <= 0:
        raise InvalidPathError(f"duration={duration!r}: expected a positive time [s]")
    return d


def from_points(
    points: np.ndarray | Sequence[Sequence[float]],
    duration: float = 5.0,
    *,
    times: Sequence[float] | None = None,
    name: str = "points",
) -> Path:
    """A path through arbitrary via points.

    Args:
        points: (n, 2) plane coordinates [m], n >= 2.
        duration: Total time [s] when ``times`` is omitted; times then follow arc length.
        times: Explicit (n,) strictly increasing times [s] starting at 0
            (needed when consecutive points repeat, i.e. the tip pauses).
        name: Label.
    """
    if times is not None:
        return Path(points, times, name)  # type: ignore[arg-type]
    d = _duration(duration)
    n = len(points) if _is_numeric(points) and np.ndim(points) >= 1 else 0
    probe = Path(points, np.arange(n, dtype=float), name)  # type: ignore[arg-type]  # validates the points
    return Path(probe.points, _arclength_times(probe.points, d), name)


def line(
    start: Sequence[float], end: Sequence[float], n: int = 20, duration: float = 5.0, *, name: str = "line"
) -> Path:
    """``n`` equally spaced via points from ``start`` to ``end`` inclusive [m], over ``duration`` [s]."""
    a, b = _point(start, "start"), _point(end, "end")
    n = _count(n)
    d = _duration(duration)
    # The threshold of from_points for coinciding points: shorter lines have no direction worth the name.
    if np.linalg.norm(b - a) <= 1e-15 * max(1.0, float(np.abs(a).max()), float(np.abs(b).max())):
        raise InvalidPathError(f"start={a.tolist()} equals end: expected a line of positive length")
    s = np.linspace(0.0, 1.0, n)[:, None]
    # (1 - s) a + s b, not a + s (b - a): the end points are then exactly start and end.
    return Path((1.0 - s) * a + s * b, d * s[:, 0], name, {"kind": "line", "start": a.tolist(), "end": b.tolist()})


def circle(
    center: Sequence[float],
    radius: float,
    n: int = 20,
    duration: float = 5.0,
    *,
    start_angle: float = 0.0,
    clockwise: bool = False,
    closed: bool = True,
    loops: int = 1,
    name: str = "circle",
) -> Path:
    """Via points on a circle, equally spaced in angle (so in arc length).

    Args:
        center: Centre (x, y) [m].
        radius: Radius [m], > 0 (and above 1e-15 times the centre's magnitude, where the points would all be the centre).
        n: Via points per loop (including the repeated first point when ``closed``).
        duration: Time for all loops [s].
        start_angle: Angle of the first point from the +e1 axis [rad].
        clockwise: Direction of travel.
        closed: The last point of a loop repeats its first (``n - 1`` arcs);
            otherwise ``n`` arcs of ``2 pi / n`` with the start not repeated.
        loops: Number of times round.
        name: Label.
    """
    c = _point(center, "center")
    r = _finite(radius, "radius")
    # Below the coinciding-points threshold of from_points the via points are all the centre.
    if r <= 1e-15 * max(1.0, float(np.abs(c).max())):
        raise InvalidPathError(f"radius={radius!r}: expected a positive radius [m]")
    boolean("clockwise", clockwise, error=_path_error)
    boolean("closed", closed, error=_path_error)
    n = _count(n, 3 if closed else 2)
    d = _duration(duration)
    integer("loops", loops, 1, error=_path_error)
    a0 = _finite(start_angle, "start_angle")
    arcs = n - 1 if closed else n
    count = loops * arcs + 1 if closed else loops * n
    k = np.arange(count)
    sign = -1.0 if clockwise else 1.0
    angle = a0 + sign * 2 * np.pi * k / arcs
    points = c + r * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    if closed:
        # Exactly the first point again at the end of each loop (no rounding drift).
        points[arcs::arcs] = points[0]
    times = d * (k / (count - 1))  # k / (count - 1) ends on exactly 1.0, so times[-1] == duration
    meta = {
        "kind": "circle",
        "center": c.tolist(),
        "radius": r,
        "closed": closed,
        "loops": int(loops),
        "clockwise": bool(clockwise),
        "start_angle": a0,
    }
    return Path(points, times, name, meta)


def cubic_rest_to_rest(start: float, end: float, times: np.ndarray | Sequence[float]) -> np.ndarray:
    """The paper's cubic profile, eq. (4), with zero rate at both ends.

    ``phi(t) = C0 + C1 t + C2 t^2 + C3 t^3`` with ``phi(0) = start``,
    ``phi(T) = end``, ``phi'(0) = phi'(T) = 0`` gives ``C0 = start``, ``C1 = 0``,
    ``C2 = 3 (end - start) / T^2``, ``C3 = -2 (end - start) / T^3``, i.e.
    ``phi = start + (end - start) (3 tau^2 - 2 tau^3)`` with ``tau = t / T``.

    Args:
        start, end: Values at ``times[0]`` and ``times[-1]`` (e.g. [rad]).
        times: (n,) increasing times [s].

    Returns:
        (n,) profile values.
    """
    if not _is_numeric(times):
        raise InvalidPathError(f"times={times!r}: expected (n,) finite increasing times [s], n >= 2")
    t = np.asarray(times, dtype=float)
    s0, s1 = _finite(start, "start"), _finite(end, "end")
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or t[-1] <= t[0]:
        raise InvalidPathError(f"times of shape {t.shape}: expected (n,) finite increasing times, n >= 2")
    tau = (t - t[0]) / (t[-1] - t[0])
    return s0 + (s1 - s0) * (3 * tau**2 - 2 * tau**3)


# -- CSV files -------------------------------------------------------------------------------
#: A header field: a column name, optionally with its unit, ``x``, ``X [m]``, ``t (s)``.
_HEADER_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[[^\]]*\]|\([^)]*\))?$")


def read_csv(
    filename: str | os.PathLike[str], *, axes: Sequence[str] = ("x", "y"), line_numbers: list[int] | None = None
) -> np.ndarray:
    """Via points from a CSV file: columns ``x,y`` [m] or ``x,y,t`` [m, m, s].

    Blank lines and lines starting with ``#`` are skipped. The first other line
    may be a header: names only, one per column, matching the columns, i.e.
    ``x,y`` / ``x,y,t`` or the plane's own axis names ``axes`` (``x,z``, ``y,z``
    for arms moving in the world XZ or YZ plane) followed by ``t``; names are
    compared case-insensitively and may carry a unit (``x [m]``, ``t (s)``).
    Any other line must be numbers, so a typo in the first point (``0.5,O.2``)
    is an error, not a header. With a third column the times are explicit
    (strictly increasing from 0, so a repeated point is a pause).

    Args:
        filename: The CSV file.
        axes: Names of the plane's two coordinates accepted in a header besides ``x, y``.
        line_numbers: If given, filled with the file's line number (from 1) of each via point, in order.

    Returns:
        (n, 2) plane coordinates [m], or (n, 3) with the times [s] last; n >= 2.

    Raises:
        InvalidPathError: Missing or unreadable file, a line that is neither the
            header nor two (three) finite numbers, named by its number and field, or
            times that do not start at 0 or do not increase, named by their line.
    """
    path = pathlib.Path(filename)
    if path.is_dir():
        raise InvalidPathError(f"{path}: is a directory, expected a CSV file of x,y via points")
    if not path.is_file():
        raise InvalidPathError(f"{path}: no such CSV file")
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidPathError(f"{path}: cannot read the CSV file ({exc})") from None
    plane = [str(a).lower() for a in axes]
    headers = {("x", "y"), ("x", "y", "t"), (*plane,), (*plane, "t")}
    expected_header = " or ".join(sorted({",".join(h) for h in headers}, key=lambda h: (len(h), h)))
    points: list[list[float]] = []
    numbers: list[int] = []  # the line of each via point
    columns: int | None = None
    first = True
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        where = f"{path} line {number}"
        if first:
            first = False
            names = [_HEADER_FIELD.match(f) for f in fields]
            if all(names) and not any(is_number_text(f) for f in fields):  # a line of names only: a header, or a wrong one
                given = tuple(m.group(1).lower() for m in names if m is not None)
                if given not in headers:
                    raise InvalidPathError(
                        f"{where}: header {line!r} does not name the columns: expected {expected_header}"
                    )
                columns = len(given)
                continue
        values = []
        for k, f in enumerate(fields, start=1):
            try:
                values.append(float(f))
            except ValueError:
                raise InvalidPathError(
                    f"{where}, field {k}: {f!r} is not a number; expected two numbers x,y [m] (or three: x,y,t [s]) in {line!r}"
                ) from None
        if len(values) not in (2, 3) or (columns is not None and len(values) != columns):
            expected = (
                f"{columns} columns like the {'header' if not points else 'first line'}"
                if columns
                else "two columns x,y or three x,y,t"
            )
            raise InvalidPathError(f"{where}: expected {expected}, got {len(values)} in {line!r}")
        columns = len(values)
        bad = [k for k, v in enumerate(values, start=1) if not math.isfinite(v)]
        if bad:
            raise InvalidPathError(
                f"{where}, field {bad[0]}: {fields[bad[0] - 1]!r}: expected finite numbers, got {line!r}"
            )
        points.append(values)
        numbers.append(number)
    if len(points) < 2:
        raise InvalidPathError(f"{path}: {len(points)} via point(s), a path needs at least 2 lines of x,y")
    if columns == 3:
        _check_csv_times(path, [p[2] for p in points], numbers)
    if line_numbers is not None:
        line_numbers.extend(numbers)
    return np.array(points, dtype=float)


def _check_csv_times(path: pathlib.Path, times: list[float], numbers: list[int]) -> None:
    """The t column (s) starts at 0 and strictly increases: else an error naming the file and the line (what
    :class:`Path` would say with indices only)."""
    if times[0] != 0.0:
        raise InvalidPathError(
            f"{path} line {numbers[0]}: t={times[0]!r} s at the first via point: expected 0 (the times start at 0)"
        )
    for k in range(1, len(times)):
        if times[k] <= times[k - 1]:
            raise InvalidPathError(
                f"{path} line {numbers[k]}: t={times[k]!r} s is not after t={times[k - 1]!r} s of line "
                f"{numbers[k - 1]}: expected strictly increasing times (a pause repeats a point at a later time)"
            )
