"""Obstacles in files: :func:`read` (JSON or CSV) and :func:`write` (JSON).

JSON: a list of obstacle objects as :meth:`Circle.to_dict` / :meth:`Polygon.to_dict`
write them, or an object whose ``"obstacles"`` member is that list (what :func:`write`
and a saved plan hold)::

    [{"type": "circle", "center": [-0.04, 0.6], "radius": 0.04},
     {"type": "polygon", "vertices": [[0.3, 0.1], [0.4, 0.1], [0.35, 0.2]], "name": "wedge"}]

CSV: a header names the columns of the rows below it, and another header may start
a section of the other kind. ``x,y,r`` rows are circles (centre [m], radius [m]);
``polygon,x,y`` rows are polygon vertices [m], one polygon per identifier, its
vertices on consecutive rows in order (the polygon is named ``polygon <id>``)::

    x,y,r
    -0.042,0.603,0.04
    polygon,x,y
    A,0.30,0.10
    A,0.40,0.10
    A,0.35,0.20

Blank lines and lines starting with ``#`` are skipped; header names are compared
case-insensitively and may carry a unit (``x [m]``), as in
:func:`planar_redundant.paths.path.read_csv`. Every error names the file, the line and the
field.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import re
from collections.abc import Iterable
from typing import Any

from planar_redundant._io import atomic_write_text, decode, encode
from planar_redundant._validate import is_number_text
from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.obstacles.shapes import Circle, Obstacle, Polygon, obstacle_from_dict

__all__ = ["FORMAT", "ObstacleFileError", "read", "write"]

#: The ``format`` member of the JSON files :func:`write` writes.
FORMAT = "planar_redundant.obstacles/1"

#: A header field: a name, optionally followed by a unit in brackets or parentheses.
_HEADER_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[[^\]]*\]|\([^)]*\))?$")
#: CSV headers and the kind of rows they announce.
_HEADERS = {("x", "y", "r"): "circle", ("x", "y", "radius"): "circle", ("polygon", "x", "y"): "polygon"}
_EXPECTED_HEADER = "x,y,r (circles: centre and radius [m]) or polygon,x,y (polygon vertices [m])"


class ObstacleFileError(PlanarRedundantError, ValueError):
    """An obstacle file that cannot be read: missing, not JSON / CSV, or a bad line.

    Attributes:
        filename: The file.
        line: The line concerned (from 1), or None.
        field: The field concerned (a CSV column from 1, or a JSON member's name), or None.
    """

    def __init__(
        self, message: str, filename: str | os.PathLike[str], line: int | None = None, field: Any = None
    ) -> None:
        self.filename = str(filename)
        self.line = line
        self.field = field
        super().__init__(message)


def read(filename: str | os.PathLike[str]) -> tuple[Obstacle, ...]:
    """The obstacles of a JSON or CSV file (see the module docstring), in file order.

    The format is told by the extension (``.json``, ``.csv``), else by the content (JSON
    starts with ``[`` or ``{``). Obstacles without a name keep None (``pr.plan`` names them
    ``obstacle #k`` by their place in the list it is given).

    Raises:
        ObstacleFileError: Missing or unreadable file, invalid JSON, a line or an entry that
            is not an obstacle (named by its line and field), or two obstacles with one name.
    """
    path = pathlib.Path(filename)
    if path.is_dir():
        raise ObstacleFileError(f"{path}: is a directory, expected a JSON or CSV file of obstacles", path)
    if not path.is_file():
        raise ObstacleFileError(f"{path}: no such obstacle file (JSON or CSV)", path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ObstacleFileError(f"{path}: cannot read the obstacle file ({exc})", path) from None
    suffix = path.suffix.lower()
    is_json = suffix == ".json" or (suffix != ".csv" and text.lstrip()[:1] in ("[", "{"))
    obstacles, lines = _read_json(path, text) if is_json else _read_csv(path, text)
    names = [o.name for o in obstacles]
    for k, name in enumerate(names):
        if name is not None and names.index(name) != k:
            raise ObstacleFileError(
                f"{path} line {lines[k]}: a second obstacle named {name!r} (first on line {lines[names.index(name)]}); "
                "expected distinct names (each names its obstacle in reports)",
                path,
                lines[k],
                "name",
            )
    return tuple(obstacles)


def write(filename: str | os.PathLike[str], obstacles: Iterable[Obstacle | dict[str, Any]]) -> pathlib.Path:
    """Write obstacles as JSON (``{"format": ..., "obstacles": [...]}``), atomically; :func:`read` reads it back.

    Returns:
        The path written.

    Raises:
        OptionsError: Something that is not a :class:`Circle` / :class:`Polygon` (or its dict).
    """
    if isinstance(obstacles, (Circle, Polygon, dict)):
        obstacles = [obstacles]
    items = []
    for k, item in enumerate(obstacles):
        if isinstance(item, dict):
            item = obstacle_from_dict(item)
        if not isinstance(item, (Circle, Polygon)):
            raise OptionsError(f"obstacles[{k}]", type(item).__name__, "a pr.obstacles.Circle or Polygon")
        items.append(item.to_dict())
    return atomic_write_text(filename, json.dumps({"format": FORMAT, "obstacles": encode(items)}, indent=1) + "\n")


# -- JSON ---------------------------------------------------------------------------------
def _read_json(path: pathlib.Path, text: str) -> tuple[list[Obstacle], list[int]]:
    try:
        data = decode(json.loads(text))
    except json.JSONDecodeError as exc:
        raise ObstacleFileError(
            f"{path} line {exc.lineno}, column {exc.colno}: not valid JSON ({exc.msg})", path, exc.lineno
        ) from None
    key = None
    if isinstance(data, dict) and isinstance(data.get("obstacles"), list):
        key, entries = "obstacles", data["obstacles"]
    elif isinstance(data, list):
        entries = data
    else:
        raise ObstacleFileError(
            f'{path}: expected a JSON list of obstacles or an object {{"obstacles": [...]}}, got {type(data).__name__}',
            path,
            1,
        )
    lines = _entry_lines(text, key, len(entries))
    out = []
    for k, entry in enumerate(entries):
        try:
            out.append(obstacle_from_dict(entry))
        except OptionsError as exc:
            field, value = exc.name, _value(exc.value)
            if field == "obstacle":  # a missing member or an unknown type: obstacle_from_dict says which
                missing = re.search(r"its '(\w+)' field", exc.expected)
                field = missing.group(1) if missing else "type"
                value = "missing" if missing else _value(entry.get("type") if isinstance(entry, dict) else entry)
            raise ObstacleFileError(
                f"{path} line {lines[k]}, obstacle #{k}, field {field!r}: {value}: expected {exc.expected}",
                path,
                lines[k],
                field,
            ) from None
    return out, lines


def _entry_lines(text: str, key: str | None, n: int) -> list[int]:
    """The line (from 1) where each entry of the obstacle list starts, found by decoding the list entry by entry."""
    decoder = json.JSONDecoder()
    lines = [1] * n
    try:
        if key is None:
            start = text.index("[")
        else:
            # The list that is the value of the top-level "obstacles" member: the last one decoded wins in
            # json.loads, so the last occurrence of the key at any depth is a fair guess for ordinary files.
            match = list(re.finditer(rf'"{key}"\s*:\s*\[', text))[-1]
            start = match.end() - 1
        pos = start + 1
        for k in range(n):
            while text[pos] in " \t\r\n,":
                pos += 1
            lines[k] = text.count("\n", 0, pos) + 1
            _, pos = decoder.raw_decode(text, pos)
    except (ValueError, IndexError):  # pragma: no cover - the text was decoded as a whole already
        pass
    return lines


def _value(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# -- CSV ----------------------------------------------------------------------------------
def _read_csv(path: pathlib.Path, text: str) -> tuple[list[Obstacle], list[int]]:
    """The obstacles of an obstacle CSV and the line each begins on (see :class:`_CsvReader`)."""
    reader = _CsvReader(path)
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if line and not line.startswith("#"):
            reader.line(number, line)
    reader.close()
    return reader.out, reader.lines


class _CsvReader:
    """One pass over an obstacle CSV: header lines switch the kind (``x,y,r`` circles, ``polygon,x,y``
    vertices); a polygon is the run of consecutive lines with one identifier, closed when another begins."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path = path
        self.out: list[Obstacle] = []
        self.lines: list[int] = []  # the line each obstacle begins on
        self.kind: str | None = None
        self.polygon: dict[str, Any] | None = None  # the polygon being read: id, vertices, lines
        self.finished: dict[str, int] = {}  # polygon ids already closed -> their first line

    def line(self, number: int, line: str) -> None:
        fields = [f.strip() for f in line.split(",")]
        where = f"{self.path} line {number}"
        names = [_HEADER_FIELD.match(f) for f in fields]
        if all(names) and not any(is_number_text(f) for f in fields):  # a header: names only
            self._header(where, number, line, tuple(m.group(1).lower() for m in names if m is not None))
            return
        if self.kind is None:
            raise ObstacleFileError(
                f"{where}: expected a header line first, {_EXPECTED_HEADER}; got {line!r}", self.path, number
            )
        if len(fields) != 3:
            columns = "x,y,r" if self.kind == "circle" else "polygon,x,y"
            raise ObstacleFileError(
                f"{where}: expected 3 columns {columns} like the header, got {len(fields)} in {line!r}",
                self.path,
                number,
            )
        values = self._numbers(where, number, line, fields)
        if self.kind == "circle":
            self._circle(where, number, fields, values)
        else:
            self._vertex(where, number, line, fields[0], values)

    def _header(self, where: str, number: int, line: str, given: tuple[str, ...]) -> None:
        if given not in _HEADERS:
            raise ObstacleFileError(
                f"{where}: header {line!r} does not name the columns: expected {_EXPECTED_HEADER}", self.path, number
            )
        self.close()
        self.kind = _HEADERS[given]

    def _numbers(self, where: str, number: int, line: str, fields: list[str]) -> dict[int, float]:
        """The numeric fields of a row (all three for a circle, x and y for a vertex), each finite."""
        columns = ("x", "y", "r") if self.kind == "circle" else ("polygon", "x", "y")
        values = {}
        for k in (0, 1, 2) if self.kind == "circle" else (1, 2):
            try:
                value = float(fields[k])
            except ValueError:
                value = None
            if value is None or not math.isfinite(value):
                what = "is not a number" if value is None else "is not finite"
                raise ObstacleFileError(
                    f"{where}, field {k + 1} ({columns[k]}): {fields[k]!r} {what}; expected a finite number [m] in {line!r}",
                    self.path,
                    number,
                    k + 1,
                )
            values[k] = value
        return values

    def _circle(self, where: str, number: int, fields: list[str], values: dict[int, float]) -> None:
        self.close()
        try:
            self.out.append(Circle((values[0], values[1]), values[2]))
        except OptionsError as exc:
            raise ObstacleFileError(
                f"{where}, field 3 (r): {fields[2]!r}: expected {exc.expected}", self.path, number, 3
            ) from None
        self.lines.append(number)

    def _vertex(self, where: str, number: int, line: str, ident: str, values: dict[int, float]) -> None:
        if not ident:
            raise ObstacleFileError(
                f"{where}, field 1 (polygon): empty; expected the polygon's identifier in {line!r}",
                self.path,
                number,
                1,
            )
        if self.polygon is not None and self.polygon["id"] != ident:
            self.close()
        if self.polygon is None:
            if ident in self.finished:
                raise ObstacleFileError(
                    f"{where}, field 1 (polygon): polygon {ident!r} (begun on line {self.finished[ident]}) continues "
                    "after another one; expected each polygon's vertices on consecutive lines",
                    self.path,
                    number,
                    1,
                )
            self.polygon = {"id": ident, "vertices": [], "lines": []}
        self.polygon["vertices"].append((values[1], values[2]))
        self.polygon["lines"].append(number)

    def close(self) -> None:
        """Close the polygon being read (if any): it becomes an obstacle, named by its first and last lines in errors."""
        polygon, self.polygon = self.polygon, None
        if polygon is None:
            return
        first, last = polygon["lines"][0], polygon["lines"][-1]
        try:
            self.out.append(Polygon(polygon["vertices"], f"polygon {polygon['id']}"))
        except OptionsError as exc:
            raise ObstacleFileError(
                f"{self.path} lines {first}-{last}, polygon {polygon['id']!r}: expected {exc.expected}",
                self.path,
                first,
                "vertices",
            ) from None
        self.lines.append(first)
        self.finished[polygon["id"]] = first
