"""pr.obstacles.read / write: obstacles from JSON and CSV files, and every bad line named by file, line and field."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.obstacles import Circle, Polygon
from planar_redundant.obstacles.files import ObstacleFileError

L_SHAPE = [[0.3, 0.1], [0.45, 0.1], [0.45, 0.3], [0.4, 0.3], [0.4, 0.15], [0.3, 0.15]]


def dicts(obstacles) -> list[dict]:
    """Obstacles compared through their to_dict (Polygon holds an array, which == cannot compare)."""
    return [o.to_dict() for o in obstacles]


def write_text(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- JSON ---------------------------------------------------------------------------------------
def test_write_then_read_gives_the_same_obstacles_bit_for_bit(tmp_path: Path) -> None:
    """Circles and polygons (convex or not, named or not) round-trip through write/read with every float exact."""
    obstacles = [Circle((-0.042, 0.603), 0.04), Polygon(np.array(L_SHAPE) + 1e-13, "ell"), Circle((0.1, 0.2), 0.0, "pin")]
    path = pr.obstacles.write(tmp_path / "sub" / "obstacles.json", obstacles)
    assert path == tmp_path / "sub" / "obstacles.json"
    assert [p.name for p in path.parent.iterdir()] == ["obstacles.json"]  # atomic: no temporary file left
    data = json.loads(path.read_text())
    assert data["format"] == pr.obstacles.files.FORMAT and len(data["obstacles"]) == 3
    back = pr.obstacles.read(path)
    assert dicts(back) == dicts(obstacles)
    assert back[0].name is None and back[1].name == "ell" and not back[1].convex


def test_json_may_be_a_bare_list_of_to_dict_entries(tmp_path: Path) -> None:
    """A JSON list of Circle.to_dict() / Polygon.to_dict() entries (name optional) is read in order."""
    entries = [Circle((0.5, 0.5), 0.1).to_dict(), {"type": "polygon", "vertices": L_SHAPE}]
    path = write_text(tmp_path, "list.json", json.dumps(entries))
    back = pr.obstacles.read(path)
    assert isinstance(back, tuple) and [o.kind for o in back] == ["circle", "polygon"]
    np.testing.assert_array_equal(back[1].vertices, L_SHAPE)


def test_format_is_told_by_the_content_without_an_extension(tmp_path: Path) -> None:
    """A file named without .json / .csv is read as JSON when it starts with [ or {, else as CSV."""
    as_json = write_text(tmp_path, "scene", json.dumps({"obstacles": [Circle((0, 1), 0.2).to_dict()]}))
    as_csv = write_text(tmp_path, "scene.txt", "x,y,r\n0,1,0.2\n")
    assert dicts(pr.obstacles.read(as_json)) == dicts(pr.obstacles.read(as_csv)) == [Circle((0, 1), 0.2).to_dict()]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('[\n {"type": "circle", "center": [0, 1], "radius": 0.1},\n {"type": "circle", "center": [0, 1], "radius": -1}\n]',
         r"bad\.json line 3, obstacle #1, field 'radius': -1: expected a finite radius >= 0"),
        ('[\n\n  {"type": "circle", "center": [0, 1]}]', r"bad\.json line 3, obstacle #0, field 'radius': missing"),
        ('{"obstacles": [{"type": "box", "size": 1}]}', r"bad\.json line 1, obstacle #0, field 'type': 'box': expected"),
        ('[{"type": "polygon", "vertices": [[0, 0], [1, 1]]}]', r"field 'vertices'.*at least 3 vertices"),
        ('[{"type": "polygon", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}]', r"field 'vertices'.*expected a"),
        ('[{"type": "circle", "center": [0, "nan"], "radius": 1}]', r"field 'center'.*finite"),
        ('[{"type": "circle",\n  "center": [0, 1], }]', r"bad\.json line 2, column 21: not valid JSON"),
        ('{"walls": []}', r"bad\.json: expected a JSON list of obstacles or an object"),
    ],
    ids=["radius", "missing", "type", "two-vertices", "bow-tie", "nan", "syntax", "no-list"],
)  # fmt: skip
def test_bad_json_is_refused_naming_file_line_and_field(tmp_path: Path, text: str, match: str) -> None:
    path = write_text(tmp_path, "bad.json", text)
    with pytest.raises(ObstacleFileError, match=match) as info:
        pr.obstacles.read(path)
    assert isinstance(info.value, pr.PlanarRedundantError) and info.value.filename == str(path)


# -- CSV ----------------------------------------------------------------------------------------
def test_csv_reads_circles_and_polygons_in_sections_with_comments_and_units(tmp_path: Path) -> None:
    """x,y,r rows are circles; polygon,x,y rows are vertices, one polygon per id, named 'polygon <id>'."""
    text = "# an arm's workspace\n\nx [m], y [m], r [m]\n-0.042, 0.603, 0.04\n0.5,0.2,0\n\nPolygon,X,Y\n"
    text += "".join(f"ell,{x},{y}\n" for x, y in L_SHAPE) + "2,0.6,0.6\n2,0.7,0.6\n2,0.65,0.7\n"
    path = write_text(tmp_path, "scene.csv", text)
    back = pr.obstacles.read(path)
    assert [o.kind for o in back] == ["circle", "circle", "polygon", "polygon"]
    assert back[0].center == (-0.042, 0.603) and back[0].radius == 0.04 and back[1].radius == 0.0
    assert [o.name for o in back] == [None, None, "polygon ell", "polygon 2"]
    np.testing.assert_array_equal(back[2].vertices, L_SHAPE)
    assert len(back[3].vertices) == 3


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("x,y,r\n0.1,0.2,0.1\n0.3,0.3,-1\n", r"bad\.csv line 3, field 3 \(r\): '-1': expected a finite radius >= 0"),
        ("x,y,r\n0.1,0.2,nan\n", r"bad\.csv line 2, field 3 \(r\): 'nan' is not finite"),
        ("x,y,r\n\n# c\n0.3,zero,1\n", r"bad\.csv line 4, field 2 \(y\): 'zero' is not a number"),
        ("x,y,r\n0.3,0.3\n", r"bad\.csv line 2: expected 3 columns x,y,r like the header, got 2"),
        ("0.1,0.2,0.3\n", r"bad\.csv line 1: expected a header line first"),
        ("a,b,c\n0.1,0.2,0.3\n", r"bad\.csv line 1: header 'a,b,c' does not name the columns"),
        ("polygon,x,y\nA,0,0\nA,1,0\n", r"bad\.csv lines 2-3, polygon 'A': expected at least 3 vertices"),
        ("polygon,x,y\nA,0,0\nA,1,1\nA,1,0\nA,0,1\nA,-1,0.5\n", r"bad\.csv lines 2-6, polygon 'A': expected a simple polygon"),
        ("polygon,x,y\nA,0,0\nA,1,0\nA,0,1\nB,2,2\nB,3,2\nB,2,3\nA,5,5\n", r"line 8, field 1 \(polygon\): polygon 'A' \(begun on line 2\)"),
        ("polygon,x,y\n,0,0\n", r"line 2, field 1 \(polygon\): empty"),
        ("polygon,x,y\nA,0,0\nA,1,0\nA,0,1\nx,y,r\n0,0,1\npolygon,x,y\nA,3,3\nA,4,3\nA,3,4\n", r"line 8, field 1.*'A' \(begun on line 2\)"),
    ],
    ids=["negative-radius", "nan-radius", "not-a-number", "columns", "no-header", "bad-header", "two-vertices",
         "self-intersecting", "not-consecutive", "empty-id", "same-id-twice"],
)  # fmt: skip
def test_bad_csv_is_refused_naming_file_line_and_field(tmp_path: Path, text: str, match: str) -> None:
    path = write_text(tmp_path, "bad.csv", text)
    with pytest.raises(ObstacleFileError, match=match) as info:
        pr.obstacles.read(path)
    assert info.value.line is not None


def test_two_obstacles_of_one_name_are_refused(tmp_path: Path) -> None:
    entries = [Circle((0, 1), 0.1, "post").to_dict(), Circle((1, 1), 0.1, "post").to_dict()]
    path = write_text(tmp_path, "twice.json", json.dumps(entries, indent=1))
    with pytest.raises(ObstacleFileError, match=r"a second obstacle named 'post' \(first on line 2\)"):
        pr.obstacles.read(path)


def test_missing_files_and_directories_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ObstacleFileError, match=r"nope\.csv: no such obstacle file"):
        pr.obstacles.read(tmp_path / "nope.csv")
    with pytest.raises(ObstacleFileError, match="is a directory"):
        pr.obstacles.read(tmp_path)


def test_write_refuses_what_is_not_an_obstacle_and_leaves_no_file(tmp_path: Path) -> None:
    with pytest.raises(pr.OptionsError, match=r"obstacles\[1\]"):
        pr.obstacles.write(tmp_path / "o.json", [Circle((0, 0), 1), (0.0, 0.0, 1.0)])
    with pytest.raises(pr.OptionsError, match="radius"):
        pr.obstacles.write(tmp_path / "o.json", [{"type": "circle", "center": [0, 0], "radius": -1}])
    assert list(tmp_path.iterdir()) == []


def test_read_obstacles_plan_like_the_same_obstacles_given_directly(tmp_path: Path) -> None:
    """What read returns is what pr.plan takes: the same plan from the file as from the objects."""
    robot = pr.PlanarRobot.default()
    path = pr.paths.line((0.8, 0.4), (0.1, 0.9), n=5)
    obstacles = [Circle((0.3, 0.2), 0.05), Polygon(np.array(L_SHAPE) + np.array([0.2, -0.1]), "ell")]
    file = pr.obstacles.write(tmp_path / "o.json", obstacles)
    a = pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT, obstacles=obstacles, clearance=0.01)
    b = pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT, obstacles=pr.obstacles.read(file), clearance=0.01)
    np.testing.assert_array_equal(a.q, b.q)
    assert dicts(a.obstacles) == dicts(b.obstacles)
