"""Paths: via-point placement and times of line, circle and from_points; eq. (4); validation."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.errors import InvalidPathError
from planar_redundant.paths import Path
from planar_redundant.paths import path as paths


# -- line ----------------------------------------------------------------------------------
def test_line_spacing_times_and_duration():
    """The paper's line: 20 equally spaced points from (0.8, 0.4) to (0.1, 0.9), equal time steps."""
    path = paths.line((0.8, 0.4), (0.1, 0.9), n=20, duration=5.0)
    assert path.n == 20 and path.duration == 5.0
    np.testing.assert_array_equal(path.points[0], [0.8, 0.4])
    np.testing.assert_array_equal(path.points[-1], [0.1, 0.9])  # exactly, no rounding drift
    steps = path.step_lengths
    np.testing.assert_allclose(steps, np.hypot(0.7, 0.5) / 19, rtol=1e-13)
    np.testing.assert_allclose(path.times, np.linspace(0.0, 5.0, 20), atol=1e-15)
    assert path.length == pytest.approx(np.hypot(0.7, 0.5), rel=1e-14)
    # Every point lies on the segment.
    direction = np.array([-0.7, 0.5]) / np.hypot(0.7, 0.5)
    offsets = path.points - [0.8, 0.4]
    np.testing.assert_allclose(offsets[:, 0] * direction[1] - offsets[:, 1] * direction[0], 0.0, atol=1e-15)
    assert path.meta["kind"] == "line"


def test_line_with_two_points():
    path = paths.line((0.0, 0.0), (1.0, 0.0), n=2, duration=2.0)
    np.testing.assert_array_equal(path.points, [[0.0, 0.0], [1.0, 0.0]])
    np.testing.assert_array_equal(path.times, [0.0, 2.0])


# -- circle --------------------------------------------------------------------------------
def test_circle_placement_start_direction_and_closure():
    """Start at angle 0 (centre + (r, 0)), counter-clockwise, last point = first, equal arcs and times."""
    center, radius = np.array([-0.05, 0.76]), 0.15
    path = paths.circle(center=center, radius=radius, n=20, duration=5.0)
    assert path.n == 20 and path.duration == 5.0
    np.testing.assert_array_equal(path.points[0], center + np.array([radius, 0.0]))
    np.testing.assert_array_equal(path.points[-1], path.points[0])
    rel = path.points - center
    np.testing.assert_allclose(np.hypot(rel[:, 0], rel[:, 1]), radius, rtol=1e-14)
    angles = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    np.testing.assert_allclose(np.diff(angles), 2 * np.pi / 19, rtol=1e-12)  # ccw: increasing
    np.testing.assert_allclose(path.step_lengths, 2 * radius * np.sin(np.pi / 19), rtol=1e-12)
    np.testing.assert_allclose(path.times, np.linspace(0.0, 5.0, 20), atol=1e-15)


def test_circle_clockwise_and_start_angle():
    path = paths.circle((0.0, 0.0), 1.0, n=5, start_angle=np.pi / 2, clockwise=True)
    np.testing.assert_allclose(path.points, [[0, 1], [1, 0], [0, -1], [-1, 0], [0, 1]], atol=1e-15)


def test_circle_loops_repeat_the_start_once_per_loop():
    """loops=2 with n=5: 2 * 4 + 1 points, the start at indices 0, 4 and 8, constant time step."""
    path = paths.circle((1.0, 2.0), 0.5, n=5, duration=4.0, loops=2)
    assert path.n == 9
    for i in (4, 8):
        np.testing.assert_array_equal(path.points[i], path.points[0])
    np.testing.assert_allclose(path.points[1], [1.0, 2.5], atol=1e-15)
    np.testing.assert_allclose(path.times, np.linspace(0.0, 4.0, 9), atol=1e-15)
    assert path.meta["loops"] == 2


def test_open_circle_does_not_repeat_its_start():
    path = paths.circle((0.0, 0.0), 1.0, n=4, closed=False)
    assert path.n == 4
    np.testing.assert_allclose(path.points, [[1, 0], [0, 1], [-1, 0], [0, -1]], atol=1e-15)


# -- from_points ---------------------------------------------------------------------------
def test_from_points_times_follow_arc_length():
    """Segments of length 1, 3 and 1 over 10 s: the tip passes at 0, 2, 8, 10 s."""
    path = paths.from_points([[0, 0], [1, 0], [1, 3], [0, 3]], duration=10.0)
    np.testing.assert_allclose(path.times, [0.0, 2.0, 8.0, 10.0], atol=1e-14)
    np.testing.assert_array_equal(path.points, [[0, 0], [1, 0], [1, 3], [0, 3]])


def test_from_points_keeps_explicit_times_and_allows_pauses():
    path = paths.from_points([[0, 0], [1, 1], [1, 1], [2, 0]], times=[0.0, 1.0, 1.5, 3.0])
    np.testing.assert_array_equal(path.times, [0.0, 1.0, 1.5, 3.0])
    assert path.duration == 3.0


def test_path_is_immutable_and_round_trips_through_dict():
    path = paths.line((0.8, 0.4), (0.1, 0.9), n=5)
    with pytest.raises(ValueError, match="read-only"):
        path.points[0, 0] = 1.0
    assert Path.from_dict(path.to_dict()) == path


# -- eq. (4) -------------------------------------------------------------------------------
def test_cubic_rest_to_rest_hand_values():
    """phi = 30 + 40 (3 tau^2 - 2 tau^3) deg over 5 s: ends, midpoint, quarter point."""
    t = np.array([0.0, 1.25, 2.5, 5.0])
    phi = paths.cubic_rest_to_rest(30.0, 70.0, t)
    np.testing.assert_allclose(phi, [30.0, 30.0 + 40.0 * (3 / 16 - 2 / 64), 50.0, 70.0], atol=1e-13)


def test_cubic_rest_to_rest_coefficients_and_zero_end_slopes():
    """Fitted polynomial is C0 = start, C1 = 0, C2 = 3 d / T^2, C3 = -2 d / T^3; phi' = 0 at both ends."""
    start, end, T = np.deg2rad(30), np.deg2rad(70), 5.0
    t = np.linspace(0.0, T, 50)
    c3, c2, c1, c0 = np.polyfit(t, paths.cubic_rest_to_rest(start, end, t), 3)
    d = end - start
    np.testing.assert_allclose([c0, c1, c2, c3], [start, 0.0, 3 * d / T**2, -2 * d / T**3], atol=1e-12)
    h = 1e-6
    slope_start = (paths.cubic_rest_to_rest(start, end, [0.0, h, T])[1] - start) / h
    slope_end = (end - paths.cubic_rest_to_rest(start, end, [0.0, T - h, T])[1]) / h
    assert abs(slope_start) < 1e-5 and abs(slope_end) < 1e-5


def test_cubic_rest_to_rest_shifted_times():
    """Times need not start at 0: the profile runs from times[0] to times[-1]."""
    np.testing.assert_allclose(paths.cubic_rest_to_rest(1.0, 3.0, [2.0, 3.0, 4.0]), [1.0, 2.0, 3.0])


# -- errors --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: paths.from_points([[0, 0], [np.nan, 1]]), r"via points \[1\] contain NaN or inf"),
        (lambda: paths.from_points([[0, 0], [1, np.inf]]), r"via points \[1\] contain NaN or inf"),
        (lambda: paths.from_points([[0, 0, 0], [1, 1, 1]]), r"points of shape \(2, 3\): expected an \(n, 2\) array"),
        (lambda: paths.from_points([0.0, 1.0]), r"points of shape \(2,\): expected an \(n, 2\) array"),
        (lambda: paths.from_points("abc"), r"points of shape None"),
        (lambda: paths.from_points([[0, 0]]), r"1 via point\(s\): a path needs at least 2"),
        (lambda: paths.from_points([[0, 0], [1, 1]], duration=0.0), r"duration=0.0: expected a positive time"),
        (lambda: paths.from_points([[0, 0], [1, 1]], duration=-1.0), r"duration=-1.0: expected a positive time"),
        (lambda: paths.from_points([[0, 0], [1, 1]], duration=np.nan), r"duration=nan: expected a finite number"),
        (lambda: paths.from_points([[0, 0], [1, 1], [1, 1], [2, 0]]), r"via points 1 and 2 coincide at \[1\.0, 1\.0\]"),
        (lambda: paths.from_points([[0, 0], [1, 1]], times=[0.0, 0.0]), r"times\[1\]=0.0 <= times\[0\]=0.0"),
        (lambda: paths.from_points([[0, 0], [1, 1]], times=[1.0, 2.0]), r"times\[0\]=1.0: expected 0"),
        (lambda: paths.from_points([[0, 0], [1, 1]], times=[0.0]), r"times of shape \(1,\): expected \(2,\)"),
        (lambda: paths.from_points([[0, 0], [1, 1]], times=[0.0, np.nan]), r"times contain NaN or inf"),
        (lambda: paths.line((0, 0), (0, 0)), r"equals end: expected a line of positive length"),
        (lambda: paths.line((0, np.nan), (1, 0)), r"start=\(0, nan\): expected finite coordinates"),
        (lambda: paths.line((0, 0, 0), (1, 0)), r"start=\(0, 0, 0\): expected a plane point"),
        (lambda: paths.line((0, 0), (1, 0), n=1), r"n=1: expected an integer number of via points >= 2"),
        (lambda: paths.line((0, 0), (1, 0), n=3.0), r"n=3.0: expected an integer"),
        (lambda: paths.line((0, 0), (1, 0), duration=0), r"duration=0: expected a positive time"),
        (lambda: paths.circle((0, 0), 0.0), r"radius=0.0: expected a positive radius"),
        (lambda: paths.circle((0, 0), -0.1), r"radius=-0.1: expected a positive radius"),
        (lambda: paths.circle((0, 0), np.inf), r"radius=inf: expected a finite number"),
        (lambda: paths.circle((0, 0), 1.0, duration=-5.0), r"duration=-5.0: expected a positive time"),
        (lambda: paths.circle((0, 0), 1.0, n=2), r"n=2: expected an integer number of via points >= 3"),
        (lambda: paths.circle((0, 0), 1.0, loops=0), r"loops=0: expected an integer >= 1"),
        (lambda: paths.circle((np.inf, 0), 1.0), r"center=\(inf, 0\): expected finite coordinates"),
        (lambda: paths.cubic_rest_to_rest(0.0, 1.0, [0.0]), r"times of shape \(1,\): expected \(n,\) finite increasing times"),
        (lambda: paths.cubic_rest_to_rest(0.0, np.nan, [0.0, 1.0]), r"end=nan: expected a finite number"),
    ],
    ids=[
        "nan-point", "inf-point", "shape-3-columns", "shape-1d", "not-numbers", "one-point", "zero-duration",
        "negative-duration", "nan-duration", "duplicate-consecutive", "times-not-increasing", "times-not-from-0",
        "times-wrong-length", "times-nan", "line-zero-length", "line-nan", "line-3d", "line-n1", "line-n-float",
        "line-zero-duration", "circle-zero-radius", "circle-negative-radius", "circle-inf-radius",
        "circle-negative-duration", "circle-n2", "circle-loops-0", "circle-inf-center", "cubic-one-time", "cubic-nan",
    ],
)
def test_invalid_paths_are_refused(make, match):
    with pytest.raises(InvalidPathError, match=match):
        make()


# -- read_csv --------------------------------------------------------------------------------------
def test_read_csv_takes_a_header_of_names_matching_the_columns(tmp_path) -> None:
    """x,y / X,Y,t / names with units / the plane's axis names are headers; the points are all kept."""
    cases = {
        "x,y\n0.1,0.2\n0.3,0.4\n": (("x", "y"), [[0.1, 0.2], [0.3, 0.4]]),
        "X, Y, T\n0.1,0.2,0\n0.3,0.4,1\n": (("x", "y"), [[0.1, 0.2, 0.0], [0.3, 0.4, 1.0]]),
        "x [m], y (m)\n0.1,0.2\n0.3,0.4\n": (("x", "y"), [[0.1, 0.2], [0.3, 0.4]]),
        "# an arm in the XZ plane\nx,z,t\n0.1,0.2,0\n0.3,0.4,2\n": (("x", "z"), [[0.1, 0.2, 0.0], [0.3, 0.4, 2.0]]),
        "0.1,0.2\n0.3,0.4\n": (("x", "y"), [[0.1, 0.2], [0.3, 0.4]]),
    }
    for k, (text, (axes, expected)) in enumerate(cases.items()):
        f = tmp_path / f"p{k}.csv"
        f.write_text(text)
        np.testing.assert_array_equal(paths.read_csv(f, axes=axes), expected)


@pytest.mark.parametrize(
    ("text", "axes", "message"),
    [
        ("0.5,O.2\n0.6,0.3\n0.7,0.4\n", ("x", "y"), r"line 1, field 2: 'O\.2' is not a number"),
        ("x,y\n0.5,0.2\n0,5,0.3\n", ("x", "y"), r"line 3: expected 2 columns like the first line, got 3"),
        ("a,b\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 1: header 'a,b' does not name the columns: expected x,y or"),
        ("y,x\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 1: header 'y,x' does not name the columns"),
        ("x,z\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 1: header 'x,z' does not name the columns"),
        ("x,y,t\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 2: expected 3 columns like the header, got 2"),
        ("x,0.2\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 1, field 1: 'x' is not a number"),
        ("nan,inf\n0.5,0.2\n0.6,0.3\n", ("x", "y"), r"line 1, field 1: 'nan': expected finite numbers"),
        ("\n# comment\n0.5,0.2\n0.6,O.3\n", ("x", "y"), r"line 4, field 2: 'O\.3' is not a number"),
    ],
    ids=["typo in the first line", "extra column", "unknown names", "swapped names", "other plane's names",
         "header with t, rows without", "name and number", "nan first", "typo later"],
)
def test_read_csv_refuses_a_line_that_is_neither_header_nor_numbers(tmp_path, text: str, axes: tuple[str, str], message: str) -> None:
    """A typo in a number is an error naming the line and the field, never a header that silently drops a point."""
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(InvalidPathError, match=message):
        paths.read_csv(f, axes=axes)


def test_read_csv_names_a_directory_or_a_missing_file(tmp_path) -> None:
    """A directory or a missing file is named as what it is."""
    with pytest.raises(InvalidPathError, match="is a directory"):
        paths.read_csv(tmp_path)
    with pytest.raises(InvalidPathError, match="no such CSV file"):
        paths.read_csv(tmp_path / "absent.csv")


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: paths.circle((0, 0), True), r"radius=True: expected a real number"),
        (lambda: paths.circle((0, 0), "0.5"), r"radius='0\.5': expected a real number"),
        (lambda: paths.line((0, 0), (1, 0), duration=True), r"duration=True: expected a real number"),
        (lambda: paths.cubic_rest_to_rest("0", 1.0, [0.0, 1.0]), r"start='0': expected a real number"),
        (lambda: paths.line((0, 0), (1, 0), n=np.bool_(True)), r"n=np\.True_: expected an integer number of via points >= 2"),
        (lambda: paths.circle((0, 0), 1.0, loops=2.0), r"loops=2\.0: expected an integer >= 1"),
        (lambda: paths.circle((0, 0), 1.0, closed=1), r"closed=1: expected True or False"),
    ],
    ids=["radius-bool", "radius-text", "duration-bool", "start-text", "n-numpy-bool", "loops-float", "closed-int"],
)
def test_scalar_path_arguments_are_numbers_and_booleans_are_not(make, match) -> None:
    """Booleans and numeric text are no numbers for a path (as everywhere in the package)."""
    with pytest.raises(InvalidPathError, match=match):
        make()


def test_numpy_scalars_are_numbers_for_a_path() -> None:
    """NumPy numbers give the same path as Python numbers."""
    a = paths.circle((0, 0), np.float32(0.5), n=np.int64(5), duration=np.float64(2.0), loops=np.int16(2), closed=np.True_)
    assert a == paths.circle((0, 0), 0.5, n=5, duration=2.0, loops=2, closed=True)
