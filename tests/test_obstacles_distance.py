"""Planar obstacles and signed distances: hand-computed values, validation, ear clipping, and Scene against coal."""

from __future__ import annotations

import math

import coal
import numpy as np
import pytest

from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.obstacles import ArmGeometry, Capsule, Circle, Polygon, Scene, link_capsules
from planar_redundant.obstacles.distance import pack_polygons, point_segment, segment_polygon, segment_segment

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _seg_poly(a, b, vertices) -> float:
    V, valid = pack_polygons([np.asarray(vertices, dtype=float)])
    return float(segment_polygon(np.array([a], dtype=float), np.array([b], dtype=float), V, valid)[0, 0])


# -- point - segment, segment - segment ------------------------------------------------------
@pytest.mark.parametrize(
    ("p", "a", "b", "expected"),
    [
        ((1.0, 1.0), (0.0, 0.0), (2.0, 0.0), 1.0),  # foot inside the segment
        ((5.0, 4.0), (0.0, 0.0), (2.0, 0.0), 5.0),  # beyond b: distance to b, 3-4-5
        ((-3.0, -4.0), (0.0, 0.0), (2.0, 0.0), 5.0),  # before a: distance to a
        ((1.0, 0.0), (0.0, 0.0), (2.0, 0.0), 0.0),  # on the segment
        ((3.0, 4.0), (0.0, 0.0), (0.0, 0.0), 5.0),  # degenerate segment: a point
    ],
    ids=["foot-inside", "beyond-b", "before-a", "on", "degenerate"],
)
def test_point_segment_hand_values(p, a, b, expected):
    assert point_segment(np.array(p), np.array(a), np.array(b)) == pytest.approx(expected, abs=1e-15)


def test_point_segment_broadcasts_over_points_and_segments():
    """(m, 1, 2) points against (1, s, 2) segments give an (m, s) table equal to the one-by-one values."""
    rng = np.random.default_rng(3)
    p, a, b = rng.normal(size=(5, 2)), rng.normal(size=(4, 2)), rng.normal(size=(4, 2))
    table = point_segment(p[:, None], a[None], b[None])
    one = np.array([[point_segment(pi, ai, bi) for ai, bi in zip(a, b, strict=True)] for pi in p])
    np.testing.assert_allclose(table, one, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("s1", "s2", "expected"),
    [
        (((0, 0), (2, 0)), ((0, 1), (2, 1)), 1.0),  # parallel, 1 apart
        (((0, 0), (1, 0)), ((3, 4), (3, 8)), math.hypot(2, 4)),  # endpoint to endpoint
        (((0, 0), (2, 0)), ((1, 0), (1, 1)), 0.0),  # T: an endpoint on the other segment
        (((-1, 0), (1, 0)), ((0, -1), (0, 3)), -1.0),  # crossing: minus the least endpoint distance
        (((-1, 0), (3, 0)), ((0, -0.25), (0, 2)), -0.25),  # crossing near an end
    ],
    ids=["parallel", "endpoints", "touching", "crossing", "crossing-near-end"],
)
def test_segment_segment_hand_values(s1, s2, expected):
    """Apart: the Euclidean distance; crossing: minus the distance an endpoint must move to undo it."""
    (a1, b1), (a2, b2) = (np.array(s1, dtype=float)), (np.array(s2, dtype=float))
    assert segment_segment(a1, b1, a2, b2) == pytest.approx(expected, abs=1e-15)
    assert segment_segment(a2, b2, a1, b1) == pytest.approx(expected, abs=1e-15)  # symmetric


# -- segment - convex polygon ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        ((2.0, 0.0), (2.0, 1.0), 1.0),  # apart, parallel to an edge
        ((2.0, 2.0), (3.0, 5.0), math.sqrt(2.0)),  # apart, closest to a corner
        ((1.0, 0.5), (2.0, 0.5), 0.0),  # touching an edge
        ((0.2, -1.0), (0.2, 2.0), -0.2),  # straight through, 0.2 from the left edge: moving 0.2 frees it
        ((0.3, 0.5), (0.6, 0.5), -0.5),  # inside: 0.5 to leave through the top or bottom
        ((-1.0, 0.9), (2.0, 0.9), -0.1),  # through, near the top
    ],
    ids=["apart-edge", "apart-corner", "touching", "through", "inside", "through-top"],
)
def test_segment_polygon_hand_values(a, b, expected):
    """Signed distance to the unit square: the distance apart, minus the penetration depth overlapping."""
    assert _seg_poly(a, b, UNIT_SQUARE) == pytest.approx(expected, abs=1e-15)


def test_segment_polygon_penetration_of_a_triangle():
    """A point-like segment at the incentre of the 3-4-5 right triangle is 1 (its inradius) from every edge."""
    tri = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])
    # Inradius (a + b - c) / 2 = 1 for legs 3, 4: the incentre (1, 1) is 1 from every side.
    assert _seg_poly((1.0, 1.0), (1.0, 1.0 + 1e-12), tri) == pytest.approx(-1.0, abs=1e-9)


# -- validation ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("vertices", "match"),
    [
        ([[0, 0], [1, 0]], r"at least 3 vertices"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], r"a simple polygon: edge 0 \(0-1\) crosses edge 2 \(2-3\)"),
        ([[0, 0], [2, 2], [2, 0], [0, 1]], r"a simple polygon: edge 0 \(0-1\) crosses edge 2 \(2-3\)"),
        ([[0, 0], [1, 1], [2, 2]], r"positive area \(these vertices are collinear\)"),
        (
            [[0, 0], [1, float("nan")], [0, 1]],
            r"(?s)vertices=.*nan.*expected a finite \(k, 2\) array of polygon vertices",
        ),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], r"distinct consecutive vertices \(vertex 1 is repeated\)"),
    ],
    ids=["two-vertices", "bow-tie", "lopsided-bow-tie", "collinear", "nan", "repeated"],
)
def test_polygon_refuses_bad_vertices(vertices, match):
    with pytest.raises(OptionsError, match=match):
        Polygon(vertices)


@pytest.mark.parametrize("radius", [-0.1, float("nan"), float("inf")], ids=["negative", "nan", "inf"])
def test_circle_refuses_bad_radius(radius):
    with pytest.raises(OptionsError, match=r"radius=.*expected a finite radius >= 0 \[m\]"):
        Circle((0.0, 0.0), radius)


def test_polygon_is_stored_counter_clockwise_and_a_closed_ring_is_accepted():
    clockwise = UNIT_SQUARE[::-1]
    poly = Polygon(np.vstack([clockwise, clockwise[:1]]))
    assert poly.convex and poly.vertices.shape == (4, 2)
    x, y = poly.vertices.T
    assert 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) == pytest.approx(1.0)


def _area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@pytest.mark.parametrize(
    "vertices",
    [
        [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]],  # L
        [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],  # U
        [
            [math.cos(t) * (1.0 if k % 2 == 0 else 0.4), math.sin(t) * (1.0 if k % 2 == 0 else 0.4)]
            for k, t in enumerate(np.linspace(0, 2 * np.pi, 10, endpoint=False))
        ],  # a 5-pointed star
    ],
    ids=["L", "U", "star"],
)
def test_ear_clipping_covers_a_non_convex_polygon_exactly(vertices):
    """The convex parts of a non-convex polygon are k - 2 counter-clockwise triangles whose areas add up to its area,
    and a point is inside the polygon exactly when it is inside one of them."""
    poly = Polygon(vertices)
    assert not poly.convex
    assert len(poly.parts) == len(vertices) - 2
    assert all(t.shape == (3, 2) and _area(t) > 0 for t in poly.parts)
    assert sum(_area(t) for t in poly.parts) == pytest.approx(_area(poly.vertices), rel=1e-12)
    # Even-odd ray casting as an independent inside test.
    rng = np.random.default_rng(0)
    lo, hi = poly.bounds()
    pts = rng.uniform(lo, hi, (400, 2))
    v = poly.vertices
    w = np.roll(v, -1, axis=0)
    straddle = (v[None, :, 1] > pts[:, None, 1]) != (w[None, :, 1] > pts[:, None, 1])
    x_cross = v[None, :, 0] + (pts[:, None, 1] - v[None, :, 1]) * (w[None, :, 0] - v[None, :, 0]) / (
        w[None, :, 1] - v[None, :, 1] + 1e-300
    )
    ray = (straddle & (x_cross > pts[:, None, 0])).sum(axis=1) % 2 == 1
    np.testing.assert_array_equal(poly.contains(pts), ray)


# -- Scene against coal --------------------------------------------------------------------------
def _coal_distance(shape1, T1, shape2, T2) -> float:
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = 1e-13
    req.enable_signed_distance = True
    return float(coal.distance(shape1, T1, shape2, T2, req, res))


def _lying_capsule(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[coal.Capsule, coal.Transform3s]:
    """A coal capsule (axis along its z) lying in the world XY plane along the segment a-b."""
    d = np.array([*(b - a), 0.0])
    length = float(np.linalg.norm(d))
    z = d / length
    x = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)
    return coal.Capsule(radius, length), coal.Transform3s(R, np.array([*(0.5 * (a + b)), 0.0]))


def _scene_of_capsules(robot: PlanarRobot, capsules: list[tuple[np.ndarray, np.ndarray, float]], obstacles) -> Scene:
    """A Scene whose arm is the given capsules, fixed (carried by the base): their positions are those at any q."""
    caps = tuple(
        Capsule(f"cap{k}", 2 * k, 0, 0, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), float(r))
        for k, (a, b, r) in enumerate(capsules)
    )
    arm = ArmGeometry(caps, "test", np.zeros((0, 2), dtype=int))
    return Scene(robot, obstacles, self_collision=False, arm=arm)


def test_scene_distances_to_circles_equal_coal_capsule_to_tall_cylinder(paper_robot):
    """Random capsules in the plane (world XY for the paper's arm) against circles: Scene's distance equals coal's
    between a coal Capsule lying in the plane and a tall Cylinder along the normal, to 1e-9 when apart."""
    rng = np.random.default_rng(7)
    capsules = [(rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(0.0, 0.05)) for _ in range(6)]
    circles = [Circle(rng.uniform(-1, 1, 2), rng.uniform(0.01, 0.2), f"c{k}") for k in range(6)]
    scene = _scene_of_capsules(paper_robot, capsules, circles)
    d = scene.distances(np.zeros(paper_robot.n_joints))
    apart = 0
    for k, ((caps, obstacle), value) in enumerate(zip(scene.pair_names, d, strict=True)):
        i = int(caps[3:])
        a, b, r = capsules[i]
        circle = next(c for c in circles if c.name == obstacle)
        cap, Tc = _lying_capsule(a, b, r)
        cyl = coal.Cylinder(circle.radius, 10.0)
        Ty = coal.Transform3s(np.eye(3), np.array([*circle.center, 0.0]))
        expected = _coal_distance(cap, Tc, cyl, Ty)
        if expected > 1e-6:
            apart += 1
            assert value == pytest.approx(expected, abs=1e-9), (k, caps, obstacle)
        else:
            assert value <= 1e-6, (k, caps, obstacle)  # overlapping in coal: overlapping here
    assert apart >= 10  # the draw has enough separated pairs to mean something


def test_scene_distances_to_convex_polygons_equal_coal_capsule_to_extruded_convex(paper_robot):
    """Random capsules against random convex polygons (hulls of random points): Scene's distance equals coal's
    between the lying capsule and the polygon extruded along the normal (a coal Convex), to 1e-9 when apart."""
    rng = np.random.default_rng(11)
    capsules = [(rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2), rng.uniform(0.0, 0.05)) for _ in range(5)]
    polygons = []
    for k in range(5):
        pts = rng.uniform(-0.2, 0.2, (8, 2)) + rng.uniform(-1, 1, 2)
        polygons.append(Polygon(_hull(pts), f"p{k}"))
    scene = _scene_of_capsules(paper_robot, capsules, polygons)
    d = scene.distances(np.zeros(paper_robot.n_joints))
    apart = 0
    for (caps, obstacle), value in zip(scene.pair_names, d, strict=True):
        a, b, r = capsules[int(caps[3:])]
        poly = next(p for p in polygons if p.name == obstacle)
        prism = [np.array([x, y, z]) for x, y in poly.vertices for z in (-5.0, 5.0)]
        convex = coal.Convex.convexHull(prism, False, "")
        cap, Tc = _lying_capsule(a, b, r)
        expected = _coal_distance(cap, Tc, convex, coal.Transform3s())
        if expected > 1e-6:
            apart += 1
            assert value == pytest.approx(expected, abs=1e-9), (caps, obstacle)
        else:
            assert value <= 1e-6, (caps, obstacle)
    assert apart >= 10


def test_scene_distance_to_a_box_equals_coal(paper_robot):
    """A rectangle obstacle against a capsule equals coal's Capsule - Box distance (the box tall along the normal)."""
    a, b, r = np.array([0.2, 0.5]), np.array([0.9, 0.8]), 0.03
    rect = Polygon([[0.3, -0.2], [0.7, -0.2], [0.7, 0.1], [0.3, 0.1]], "box")
    scene = _scene_of_capsules(paper_robot, [(a, b, r)], [rect])
    cap, Tc = _lying_capsule(a, b, r)
    expected = _coal_distance(cap, Tc, coal.Box(0.4, 0.3, 10.0), coal.Transform3s(np.eye(3), np.array([0.5, -0.05, 0])))
    assert scene.distances(np.zeros(3))[0] == pytest.approx(expected, abs=1e-9)
    # Hand value: the closest points are a = (0.2, 0.5) and the box's corner (0.3, 0.1).
    assert expected == pytest.approx(math.hypot(0.1, 0.4) - r, abs=1e-9)


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise (gift wrapping; a test's own, independent of the library)."""
    pts = [tuple(p) for p in points]
    start = min(pts)
    hull, p = [], start
    while True:
        hull.append(p)
        q = pts[0] if pts[0] != p else pts[1]
        for r in pts:
            cross = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
            if cross < 0:
                q = r
        p = q
        if p == start:
            break
    return np.array(hull)


# -- self-collision ------------------------------------------------------------------------------
def test_self_collision_pairs_skip_adjacent_links():
    """A 4-link arm checks links 1-3, 1-4 and 2-4 against each other, never neighbours that share a joint."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.3, 0.3, 0.3]))
    arm = link_capsules(robot, 0.01)
    links = [c.link for c in arm.capsules]
    pairs = {(links[i], links[j]) for i, j in arm.self_pairs}
    assert pairs == {(1, 3), (1, 4), (2, 4)}
    scene = Scene(robot, [], link_radius=0.01)
    assert [p for p in scene.pair_names] == [("link_1", "link_3"), ("link_1", "link_4"), ("link_2", "link_4")]


def test_folded_arm_self_collides_and_a_straight_one_does_not():
    """Folding links 3 and 4 back across link 1 makes the 1-3 / 1-4 distances negative; stretched out, the
    1-3 distance is the 0.3 m gap of link 2 minus both radii."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.1, 0.4, 0.1]))
    scene = Scene(robot, [], link_radius=0.01)
    straight = scene.distances(np.zeros(4))
    assert straight[0] == pytest.approx(0.1 - 0.02, abs=1e-12)  # link 1 to link 3: link 2's length apart
    # Joint 3 at pi - 0.3: link 3 comes back over link 1 (crossing it for a small angle off the straight fold).
    folded = scene.distances(np.array([0.0, np.pi / 2, np.pi / 2 + 0.3, 0.0]))
    assert folded[0] < 0, scene.pair_names[0]


def test_ear_clipping_drops_flat_ears_and_keeps_the_area() -> None:
    """Three consecutive collinear vertices (through the reflex vertex (0.4, 0.15)) make no zero-area part:
    a flat triangle would count its line as inside the polygon."""
    from planar_redundant.obstacles.shapes import _signed_area

    poly = Polygon([[0.3, 0.1], [0.45, 0.1], [0.45, 0.3], [0.4, 0.15], [0.3, 0.25]])
    assert all(_signed_area(t) > 1e-9 for t in poly.parts)
    assert sum(_signed_area(t) for t in poly.parts) == pytest.approx(_signed_area(poly.vertices), abs=1e-15)
    assert poly.contains(np.array([[0.28, 0.27], [0.35, 0.15], [0.44, 0.25]])).tolist() == [False, True, True]
