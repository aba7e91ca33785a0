"""3D geometry in the arm's plane: URDF collision elements as link capsules, coal shapes and URDFs sliced by the plane."""

from __future__ import annotations

import math
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.errors import OptionsError, URDFError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.obstacles import (
    Circle,
    Polygon,
    Scene,
    arm_geometry,
    arm_half_thickness,
    from_geometry,
    from_urdf,
    urdf_link_capsules,
)
from planar_redundant.obstacles.distance import point_segment


def _signed_distance(shape, placement: pin.SE3, x: np.ndarray) -> float:
    """coal's signed distance [m] from the world point x to the placed shape (negative inside)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = 1e-12
    req.enable_signed_distance = True
    point = coal.Sphere(1e-12)
    T = coal.Transform3s(placement.rotation, placement.translation)
    return float(coal.distance(shape, T, point, coal.Transform3s(np.eye(3), np.asarray(x, float)), req, res)) + 1e-12


def _area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _placement(rng: np.random.Generator, spread: float = 0.1) -> pin.SE3:
    """A random rotation and a centre near the paper arm's plane (world z = 0)."""
    return pin.SE3(
        pin.rpy.rpyToMatrix(*rng.uniform(-np.pi, np.pi, 3)),
        np.array([*rng.uniform(-0.5, 0.5, 2), rng.uniform(-spread, spread)]),
    )


# -- the arm's collision geometry ----------------------------------------------------------------
def test_shipped_arm_capsules_are_its_visual_cylinders(paper_robot):
    """urdf/planar_3r.urdf's collision cylinders (radius 0.02 m, along each link) are read as capsules of radius
    0.02 m exactly around each link's joint-to-joint segment, carried by that link."""
    capsules = urdf_link_capsules(paper_robot)
    joints = paper_robot.joint_positions(np.zeros(3))
    assert [c.name for c in capsules] == ["link_1", "link_2", "link_3"]
    assert [(c.link, c.a_link, c.b_link) for c in capsules] == [(1, 1, 1), (2, 2, 2), (3, 3, 3)]
    for k, c in enumerate(capsules):
        assert c.radius == pytest.approx(0.02, abs=1e-15)
        np.testing.assert_allclose([c.a, c.b], joints[k : k + 2], rtol=0, atol=1e-15)
    arm = arm_geometry(paper_robot)
    assert arm.source == "urdf collision" and [(i, j) for i, j in arm.self_pairs] == [(0, 2)]
    assert arm_geometry(paper_robot, link_radius=0.0).source == "links"  # a radius asks for the link capsules


def test_shipped_arm_scene_uses_its_collision_cylinders(paper_robot):
    """By default a Scene on the shipped arm checks its 0.02 m cylinders: a 1 cm circle 5 mm above link 1 intrudes
    2.5 cm (5 mm into the segment plus the radius); stretched out, links 1 and 3 are 0.3 - 2 x 0.02 m apart."""
    scene = Scene(paper_robot, [Circle((0.2, 0.005), 0.01)])
    d = scene.distances(np.zeros(3))
    assert scene.pair_names[0] == ("link_1", "obstacle #0") and d[0] == pytest.approx(-0.025, abs=1e-15)
    assert scene.pair_names[-1] == ("link_1", "link_3") and d[-1] == pytest.approx(0.26, abs=1e-15)


def _world_axis_ends(robot: PlanarRobot, q: np.ndarray) -> np.ndarray:
    """Plane coordinates (links, 2, 2) of each collision cylinder's axis ends, from Pinocchio's placements at q."""
    gmodel = pin.buildGeomFromUrdfString(robot.model, robot.urdf_xml, pin.GeometryType.COLLISION)
    data, gdata = robot.model.createData(), gmodel.createData()
    pin.updateGeometryPlacements(robot.model, data, gmodel, gdata, robot.pin_configuration(q))
    out = []
    for obj, M in zip(gmodel.geometryObjects, gdata.oMg, strict=True):
        hl = obj.geometry.halfLength
        ends = [M.act(np.array([0.0, 0.0, s * hl])) for s in (-1, 1)]
        out.append(robot.to_plane(np.array(ends)))
    return np.array(out)


@pytest.mark.parametrize(
    ("axis", "types", "rpy"),
    [
        ((0, 1, 0), ["revolute", "revolute", "revolute"], (0.0, 0.0, 0.0)),
        ((0, 0, 1), ["revolute", "prismatic", "revolute"], (0.0, 0.0, 0.0)),
        ((0, 1, 0), ["prismatic", "revolute", "prismatic"], (0.2, -0.3, 0.4)),
        ((0.2, -0.3, 0.9), ["revolute", "continuous", "prismatic"], (0.1, 0.2, 0.3)),
    ],
    ids=["y-axis", "prismatic", "y-axis-tilted-sliders", "oblique-continuous"],
)
def test_generated_arm_capsules_follow_the_cylinders_at_every_configuration(axis, types, rpy, random_q):
    """planar_chain_urdf arms in other planes and with sliders: each capsule is its link's cylinder axis (radius
    0.02 m) and, carried by its link, stays on Pinocchio's placement of that cylinder at random configurations."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.2], joint_types=types, axis=axis, base_rpy=rpy))
    arm = arm_geometry(robot)
    assert arm.source == "urdf collision"
    assert [c.link for c in arm.capsules] == [1, 2, 3]
    np.testing.assert_allclose(arm.radii, 0.02, rtol=0, atol=1e-15)
    q = random_q(robot, (12,), seed=5)
    a, b = arm.segments(robot, q)
    for i, qi in enumerate(q):
        ends = _world_axis_ends(robot, qi)
        got = np.stack([a[i], b[i]], axis=1)  # (links, 2, 2)
        # The capsule's segment is the axis, in either direction.
        same = np.abs(got - ends).max(axis=(1, 2))
        flipped = np.abs(got - ends[:, ::-1]).max(axis=(1, 2))
        assert np.all(np.minimum(same, flipped) < 1e-12), (i, same, flipped)


def test_arms_without_collision_elements_have_no_urdf_capsules():
    """No <collision> (or no URDF at all): no capsule, and arm_geometry falls back to the link segments."""
    bare = PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.3], collisions=False))
    assert "<collision" not in bare.urdf_xml and "<visual" in bare.urdf_xml
    assert urdf_link_capsules(bare) == []
    model_only = PlanarRobot.from_model(pin.buildModelFromXML(planar_chain_urdf([0.3, 0.3])))
    assert urdf_link_capsules(model_only) == []
    assert arm_geometry(model_only).source == "links"


def test_planar_chain_urdf_collisions_follow_visuals_unless_asked(tmp_path):
    """planar_chain_urdf writes a <collision> cylinder equal to each visual one (same origin and size) by default,
    none with visuals=False, and collision without visuals when asked; a non-boolean is refused."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(planar_chain_urdf([0.4, 0.3], link_radius=0.03))
    for link in root.findall("link")[1:-1]:
        (visual,), (collision,) = link.findall("visual"), link.findall("collision")
        for part in ("geometry/cylinder", "origin"):
            assert visual.find(part).attrib == collision.find(part).attrib
        assert visual.find("geometry/cylinder").get("radius") == "0.03"
    assert "<collision" not in planar_chain_urdf([0.4], visuals=False)
    only = PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3], visuals=False, collisions=True))
    assert "<visual" not in only.urdf_xml and [c.radius for c in urdf_link_capsules(only)] == [0.02, 0.02]
    with pytest.raises(OptionsError, match=r"collisions='yes': expected True or False"):
        planar_chain_urdf([0.4], collisions="yes")


def test_mesh_collision_capsules_enclose_every_projected_vertex(random_q):
    """example-robot-data's double pendulum has STL collision meshes: every vertex, placed by Pinocchio at random
    configurations and projected on the plane, lies inside its link's capsule (the capsules are conservative)."""
    robot = PlanarRobot.from_example_robot_data("double_pendulum")
    arm = arm_geometry(robot)
    assert arm.source == "urdf collision" and [c.link for c in arm.capsules] == [0, 1, 2]
    gmodel = pin.buildGeomFromUrdfString(
        robot.model, robot.urdf_xml, pin.GeometryType.COLLISION, None, robot.package_dirs
    )
    data, gdata = robot.model.createData(), gmodel.createData()
    for qi in random_q(robot, (6,), seed=2):
        pin.updateGeometryPlacements(robot.model, data, gmodel, gdata, robot.pin_configuration(qi))
        a, b = arm.segments(robot, qi)
        for k, (obj, M) in enumerate(zip(gmodel.geometryObjects, gdata.oMg, strict=True)):
            v = np.array(obj.geometry.vertices()) @ np.array(M.rotation).T + np.array(M.translation)
            d = point_segment(robot.to_plane(v), a[k], b[k])
            assert d.max() <= arm.radii[k] + 1e-12
            assert d.max() >= 0.9 * arm.radii[k]  # and the capsule is not much fatter than the mesh


# -- slices of coal shapes ---------------------------------------------------------------------------
def test_sphere_slice_is_the_circle_of_radius_sqrt_r2_minus_h2(paper_robot):
    """A sphere of radius 0.1 m whose centre is 0.06 m off the plane: a circle of radius 0.08 m around the foot of the
    centre; 0.1 m off, a point; 0.12 m off, nothing."""
    (c,) = from_geometry(paper_robot, coal.Sphere(0.1), pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.06])), "ball")
    assert isinstance(c, Circle) and c.name == "ball"
    assert c.center == pytest.approx((0.5, 0.2), abs=1e-15) and c.radius == pytest.approx(0.08, abs=1e-15)
    (point,) = from_geometry(paper_robot, coal.Sphere(0.1), pin.SE3(np.eye(3), np.array([0.5, 0.2, -0.1])))
    assert point.radius == pytest.approx(0.0, abs=1e-8)
    assert from_geometry(paper_robot, coal.Sphere(0.1), pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.12]))) == []


def test_box_slices_by_hand(paper_robot):
    """An axis-aligned 0.2 x 0.1 x 0.3 m box gives its 0.2 x 0.1 m rectangle; a 0.2 m cube turned 45 degrees about
    x gives a 0.2 x 0.2 sqrt(2) m rectangle (its diagonal section)."""
    (rect,) = from_geometry(paper_robot, coal.Box(0.2, 0.1, 0.3), pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.1])))
    assert isinstance(rect, Polygon) and rect.convex
    np.testing.assert_allclose(rect.bounds(), [[0.4, 0.15], [0.6, 0.25]], rtol=0, atol=1e-15)
    assert _area(rect.vertices) == pytest.approx(0.02, rel=1e-12) and len(rect.vertices) == 4
    turned = pin.SE3(pin.rpy.rpyToMatrix(math.pi / 4, 0.0, 0.0), np.array([0.5, 0.2, 0.0]))
    (diag,) = from_geometry(paper_robot, coal.Box(0.2, 0.2, 0.2), turned)
    np.testing.assert_allclose(
        diag.bounds(), [[0.4, 0.2 - 0.1 * math.sqrt(2)], [0.6, 0.2 + 0.1 * math.sqrt(2)]], atol=1e-15
    )
    assert _area(diag.vertices) == pytest.approx(0.04 * math.sqrt(2), rel=1e-12)


def test_cylinder_slices_by_hand(paper_robot):
    """A cylinder (radius 0.1 m, length 0.4 m) cut square to its axis is the exact circle; cut along its axis, 0.06 m
    from it, the 0.4 x 0.16 m rectangle (2 sqrt(0.1^2 - 0.06^2)), circumscribed within the tolerance."""
    cyl = coal.Cylinder(0.1, 0.4)
    (disc,) = from_geometry(paper_robot, cyl, pin.SE3(np.eye(3), np.array([0.3, -0.2, 0.15])))
    assert isinstance(disc, Circle) and disc.radius == 0.1 and disc.center == pytest.approx((0.3, -0.2), abs=1e-15)
    assert from_geometry(paper_robot, cyl, pin.SE3(np.eye(3), np.array([0.3, -0.2, 0.21]))) == []
    lying = pin.SE3(pin.rpy.rpyToMatrix(0.0, math.pi / 2, 0.0), np.array([0.5, 0.06, 0.0]))  # axis along world x
    along = pin.SE3(lying.rotation, np.array([0.5, 0.2, 0.06]))
    (rect,) = from_geometry(paper_robot, cyl, along, tolerance=1e-5)
    lo, hi = rect.bounds()
    half = math.sqrt(0.1**2 - 0.06**2)
    assert np.all(lo <= [0.3 + 1e-15, 0.2 - half + 1e-15]) and np.all(hi >= [0.7 - 1e-15, 0.2 + half - 1e-15])
    np.testing.assert_allclose([lo, hi], [[0.3, 0.2 - half], [0.7, 0.2 + half]], rtol=0, atol=2e-5)
    assert _area(rect.vertices) == pytest.approx(0.4 * 2 * half, rel=1e-3)


@pytest.mark.parametrize(
    "shape",
    [
        coal.Box(0.2, 0.1, 0.3),
        coal.Cylinder(0.1, 0.4),
        coal.Capsule(0.05, 0.3),
        coal.Cone(0.1, 0.4),
        coal.Ellipsoid(0.1, 0.05, 0.2),
        coal.Sphere(0.12),
    ],
    ids=["box", "cylinder", "capsule", "cone", "ellipsoid", "sphere"],
)
def test_slices_contain_the_true_section_and_hug_it(paper_robot, shape):
    """At random placements, every point of the plane inside the shape (coal's signed distance < 0) is inside the
    slice, every point inside the slice is inside the shape (within the tolerance for curved cuts), the slice's
    boundary lies on the shape's surface (exactly for boxes and spheres, within twice the tolerance for curved
    cuts) and a plane that misses the shape gives []."""
    rng = np.random.default_rng(sum(map(ord, type(shape).__name__)))  # one seed per shape, the same every run
    exact = isinstance(shape, (coal.Box, coal.Sphere))
    tested = 0
    for _ in range(6):
        M = _placement(rng)
        obstacles = from_geometry(paper_robot, shape, M, "shape")
        pts = paper_robot.to_plane(M.translation) + rng.uniform(-0.3, 0.3, (150, 2))
        sd = np.array([_signed_distance(shape, M, x) for x in paper_robot.to_world(pts)])
        inside = sd < -1e-9
        if not obstacles:
            assert not inside.any()
            continue
        (o,) = obstacles
        tested += 1
        assert np.all(o.contains(pts)[inside])  # conservative: the shape's section is inside the slice
        assert np.all(sd[o.contains(pts)] <= (1e-9 if exact else 4e-4))  # and the slice is (nearly) inside the shape
        if isinstance(o, Polygon):
            boundary = o.vertices
        else:
            t = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
            boundary = np.array(o.center) + o.radius * np.stack([np.cos(t), np.sin(t)], axis=1)
        d = np.array([_signed_distance(shape, M, x) for x in paper_robot.to_world(boundary)])
        assert np.all(np.abs(d) <= (1e-9 if exact else 4e-4)), np.abs(d).max()
    assert tested >= 3
    far = pin.SE3(M.rotation, np.array([0.0, 0.0, 0.5]))
    assert from_geometry(paper_robot, shape, far) == []


def test_mesh_slices_are_exact_for_convex_meshes_and_the_hull_for_non_convex_ones(paper_robot):
    """A coal Convex prism (a hexagon extruded along z) gives its hexagon; an L-shaped prism mesh (BVHModel) the
    convex hull of its L-shaped section (the L's notch counts as obstacle)."""
    hexagon = np.array([[math.cos(t), math.sin(t)] for t in np.arange(6) * math.pi / 3]) * 0.1
    prism = [np.array([x, y, z]) for x, y in hexagon for z in (-0.05, 0.05)]
    convex = coal.Convex.convexHull(prism, False, "")
    (hexa,) = from_geometry(paper_robot, convex, pin.SE3(np.eye(3), np.array([0.4, 0.1, 0.0])))
    assert _area(hexa.vertices) == pytest.approx(_area(hexagon), rel=1e-12) and len(hexa.vertices) == 6
    np.testing.assert_allclose(
        np.sort(hexa.vertices, axis=0), np.sort(hexagon + np.array([0.4, 0.1]), axis=0), atol=1e-15
    )
    # An L (0.2 x 0.2 m with a 0.1 x 0.1 m notch) extruded from z = -0.05 to 0.05, as a triangle mesh.
    L = np.array([[0, 0], [0.2, 0], [0.2, 0.1], [0.1, 0.1], [0.1, 0.2], [0, 0.2]])
    n = len(L)
    vertices = np.array([[x, y, z] for z in (-0.05, 0.05) for x, y in L])
    sides = [[i, (i + 1) % n, n + i] for i in range(n)] + [[(i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]
    caps = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
    triangles = np.array(sides + caps + [[n + a, n + b, n + c] for a, b, c in caps])
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(triangles), len(vertices))
    mesh.addVertices(vertices)
    mesh.addTriangles(triangles)
    mesh.endModel()
    (hull,) = from_geometry(paper_robot, mesh, pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.01])), "L")
    assert _area(hull.vertices) == pytest.approx(0.04 - 0.5 * 0.1 * 0.1, rel=1e-12)  # the notch's half is filled
    assert hull.contains(np.array([[0.5 + 0.14, 0.14]]))[0]  # in the notch, inside the hull
    assert from_geometry(paper_robot, mesh, pin.SE3(np.eye(3), np.array([0.5, 0.0, 0.06]))) == []


def test_geometry_objects_bring_their_placement_and_name(paper_robot):
    """A pin.GeometryObject is sliced at its placement under its name; an explicit placement and name override them."""
    obj = pin.GeometryObject("crate", 0, pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.0])), coal.Box(0.2, 0.1, 0.3))
    (rect,) = from_geometry(paper_robot, obj)
    assert rect.name == "crate"
    np.testing.assert_allclose(rect.bounds(), [[0.4, 0.15], [0.6, 0.25]], atol=1e-15)
    (moved,) = from_geometry(paper_robot, obj, np.eye(4), name="other")
    assert moved.name == "other"
    np.testing.assert_allclose(moved.bounds(), [[-0.1, -0.05], [0.1, 0.05]], atol=1e-15)


def test_arm_in_another_plane_slices_in_its_own_plane():
    """For an arm turning about world y through y = 0.25 m (tip offset), a sphere centred at y = 0.3 m gives the circle
    of radius sqrt(0.1^2 - 0.05^2) in the arm's (x, z) plane coordinates."""
    robot = PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3], axis=(0, 1, 0), base_xyz=(0.0, 0.25, 0.0)))
    assert abs(robot.normal @ [0, 1, 0]) == pytest.approx(1.0) and robot.offset * robot.normal[1] == pytest.approx(0.25)
    (c,) = from_geometry(robot, coal.Sphere(0.1), pin.SE3(np.eye(3), np.array([0.2, 0.3, -0.1])))
    assert c.radius == pytest.approx(math.sqrt(0.1**2 - 0.05**2), abs=1e-15)
    np.testing.assert_allclose(c.center, robot.to_plane([0.2, 0.3, -0.1]), atol=1e-15)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda r: from_geometry(r, coal.Halfspace(np.array([0, 0, 1.0]), 0.0)),
            r"shape='Halfspace': expected a coal Box",
        ),
        (lambda r: from_geometry(r, coal.Sphere(0.1), np.eye(3)), r"(?s)placement=.*expected a pin.SE3"),
        (lambda r: from_geometry(r, coal.Sphere(0.1), 2 * np.eye(4)), r"(?s)placement=.*expected a rigid placement"),
        (
            lambda r: from_geometry(r, coal.Cone(0.1, 0.2), tolerance=0.0),
            r"tolerance=0.0: expected a finite distance > 0",
        ),
        (
            lambda r: from_geometry(r, coal.Sphere(0.1), half_thickness=-0.01),
            r"half_thickness=-0.01: expected a finite distance >= 0",
        ),
        (lambda r: from_geometry("arm", coal.Sphere(0.1)), r"robot='str': expected a PlanarRobot"),
    ],
    ids=["halfspace", "placement-shape", "placement-scaled", "tolerance", "half-thickness", "robot"],
)
def test_from_geometry_refuses_bad_input(paper_robot, call, match):
    with pytest.raises(OptionsError, match=match):
        call(paper_robot)


# -- URDFs of fixed obstacles ------------------------------------------------------------------------
OBSTACLES_URDF = """<?xml version="1.0"?>
<robot name="cell">
  <link name="world"/>
  <link name="table">
    <collision><origin xyz="0.5 0.3 0.0" rpy="0 0 0"/><geometry><box size="0.2 0.1 0.5"/></geometry></collision>
  </link>
  <link name="post">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="1.0"/></geometry></collision>
  </link>
  <link name="ball">
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <link name="lamp">
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="world_table" type="fixed"><parent link="world"/><child link="table"/></joint>
  <joint name="world_post" type="fixed">
    <parent link="world"/><child link="post"/><origin xyz="-0.4 0.2 0.3" rpy="0 0 0.7"/>
  </joint>
  <joint name="post_ball" type="fixed"><parent link="post"/><child link="ball"/><origin xyz="0.3 0 -0.36"/></joint>
  <joint name="post_lamp" type="fixed"><parent link="post"/><child link="lamp"/><origin xyz="0 0 0.5"/></joint>
</robot>
"""


def test_from_urdf_slices_every_collision_element_at_its_fixed_placement(paper_robot, tmp_path):
    """A URDF of fixed joints: the table box gives its rectangle, the post (placed by a fixed joint) its circle,
    the ball hung from the post (by a chain of fixed joints, 0.06 m off the plane) the circle of radius 0.08 m,
    and the lamp, 0.8 m up, nothing; names are Pinocchio's geometry names."""
    path = tmp_path / "cell.urdf"
    path.write_text(OBSTACLES_URDF)
    with pytest.warns(pr.obstacles.MissedGeometryWarning, match=r"cell\.urdf: the arm's plane does not cut the collision "
                      r"geometry 'lamp_0': left out of the obstacles") as caught:
        obstacles = from_urdf(paper_robot, path)
    assert [w.message.geometry for w in caught] == [["lamp_0"]]
    assert issubclass(pr.obstacles.MissedGeometryWarning, pr.PlanarRedundantWarning)
    assert [o.name for o in obstacles] == ["table_0", "post_0", "ball_0"]
    table, post, ball = obstacles
    np.testing.assert_allclose(table.bounds(), [[0.4, 0.25], [0.6, 0.35]], atol=1e-15)
    assert isinstance(post, Circle) and post.radius == pytest.approx(0.05) and post.center == pytest.approx((-0.4, 0.2))
    c, s = math.cos(0.7), math.sin(0.7)
    assert ball.center == pytest.approx((-0.4 + 0.3 * c, 0.2 + 0.3 * s), abs=1e-15)
    assert ball.radius == pytest.approx(0.08, abs=1e-12)
    # The XML text gives the same (and the same warning); a slab reaching the lamp (0.8 m up, radius 0.1) warns nothing.
    with pytest.warns(pr.obstacles.MissedGeometryWarning, match=r"'lamp_0'"):
        assert [o.to_dict() for o in from_urdf(paper_robot, OBSTACLES_URDF)] == [o.to_dict() for o in obstacles]
    with warnings.catch_warnings():
        warnings.simplefilter("error", pr.PlanarRedundantWarning)
        assert [o.name for o in from_urdf(paper_robot, path, half_thickness=0.75)][-1] == "lamp_0"


def test_from_urdf_refuses_a_urdf_without_collision_geometry_or_with_a_missing_mesh(paper_robot, tmp_path):
    with pytest.raises(URDFError, match=r"no <collision> element"):
        from_urdf(paper_robot, planar_chain_urdf([0.3], collisions=False))
    missing = OBSTACLES_URDF.replace('<box size="0.2 0.1 0.5"/>', '<mesh filename="nowhere/crate.stl"/>')
    with pytest.raises(URDFError, match=r"cannot read its <collision> geometry"):
        from_urdf(paper_robot, missing)
    with pytest.raises(URDFError, match=r"URDF file not found"):
        from_urdf(paper_robot, tmp_path / "absent.urdf")


def test_from_urdf_reads_meshes_beside_the_file_with_their_scale(paper_robot, tmp_path):
    """A mesh named relative to the URDF file is found beside it, and its scale counts: a 0.1 m cube scaled
    (2, 1, 1) at x = 0.5 m slices to the rectangle [0.4, 0.6] x [-0.05, 0.05] m."""
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((0.1, 0.1, 0.1)).export(tmp_path / "meshes" / "cube.stl")
    xml = """<robot name="crate">
      <link name="world"/>
      <link name="crate">
        <collision><origin xyz="0.5 0 0"/><geometry><mesh filename="meshes/cube.stl" scale="2 1 1"/></geometry></collision>
      </link>
      <joint name="fix" type="fixed"><parent link="world"/><child link="crate"/></joint>
    </robot>"""
    (tmp_path / "crate.urdf").write_text(xml)
    (crate,) = from_urdf(paper_robot, tmp_path / "crate.urdf")
    assert crate.name == "crate_0" and len(crate.vertices) == 4
    np.testing.assert_allclose(crate.bounds(), [[0.4, -0.05], [0.6, 0.05]], rtol=0, atol=1e-8)  # STL: float32


def test_grazing_planes_give_the_touching_face_edge_or_point(paper_robot):
    """A plane on a box's face gives the face; along a box's edge or a cylinder's side line, a rectangle of no
    width around that segment (it still blocks the arm); through a cone's apex a circle of radius 0; just beyond
    the cylinder, nothing."""
    (face,) = from_geometry(paper_robot, coal.Box(0.2, 0.2, 0.2), pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.1])))
    np.testing.assert_allclose(face.bounds(), [[0.4, 0.1], [0.6, 0.3]], atol=1e-15)
    edge_on = pin.SE3(pin.rpy.rpyToMatrix(math.pi / 4, 0, 0), np.array([0.5, 0.2, 0.1 * math.sqrt(2)]))
    (edge,) = from_geometry(paper_robot, coal.Box(0.2, 0.2, 0.2), edge_on)
    lo, hi = edge.bounds()
    np.testing.assert_allclose([lo[0], hi[0]], [0.4, 0.6], atol=1e-15)
    assert hi[1] - lo[1] < 1e-8 and lo[1] <= 0.2 <= hi[1]
    lying = pin.rpy.rpyToMatrix(0.0, math.pi / 2, 0.0)  # axis along world x
    (side,) = from_geometry(paper_robot, coal.Cylinder(0.1, 0.4), pin.SE3(lying, np.array([0.5, 0.2, 0.1])))
    lo, hi = side.bounds()
    np.testing.assert_allclose([lo[0], hi[0]], [0.3, 0.7], atol=1e-15)
    assert hi[1] - lo[1] < 1e-8 and lo[1] <= 0.2 <= hi[1]
    assert from_geometry(paper_robot, coal.Cylinder(0.1, 0.4), pin.SE3(lying, np.array([0.5, 0.2, 0.1 + 1e-12]))) == []
    (apex,) = from_geometry(paper_robot, coal.Cone(0.1, 0.4), pin.SE3(np.eye(3), np.array([0.5, 0.2, -0.2])))
    assert isinstance(apex, Circle) and apex.radius == pytest.approx(0.0, abs=1e-15)


def test_swept_sphere_radius_inflates_the_slice(paper_robot):
    """A 0.2 m box with coal's swept-sphere radius 0.05 m slices (through its centre) to the rounded square of
    half-side 0.15 m: the polygon contains it and its corners are the rounded ones, not the square's."""
    box = coal.Box(0.2, 0.2, 0.2)
    box.setSweptSphereRadius(0.05)
    (rounded,) = from_geometry(paper_robot, box, pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.0])))
    lo, hi = rounded.bounds()
    assert np.all(lo <= [0.35, 0.05]) and np.all(hi >= [0.65, 0.35])
    np.testing.assert_allclose([lo, hi], [[0.35, 0.05], [0.65, 0.35]], atol=2e-4)
    assert not rounded.contains(np.array([[0.649, 0.349]]))[0]  # the square's corner is cut off
    assert rounded.contains(np.array([[0.5 + 0.1 + 0.05 / math.sqrt(2) - 1e-6, 0.3 + 0.05 / math.sqrt(2) - 1e-6]]))[0]


# -- slabs: obstacles where the links' solid reaches ------------------------------------------------
def test_arm_half_thickness_is_how_far_the_collision_geometry_reaches_off_the_plane(paper_robot):
    """The shipped arm's cylinders of radius 0.02 m centred on the plane reach 0.02 m off it; an arm without collision
    geometry 0; the double pendulum's meshes as far as their vertices go (checked on the vertices)."""
    assert arm_half_thickness(paper_robot) == pytest.approx(0.02, abs=1e-15)
    assert arm_half_thickness(PlanarRobot.from_urdf(planar_chain_urdf([0.3], collisions=False))) == 0.0
    robot = PlanarRobot.from_example_robot_data("double_pendulum")
    gmodel = pin.buildGeomFromUrdfString(
        robot.model, robot.urdf_xml, pin.GeometryType.COLLISION, None, robot.package_dirs
    )
    data, gdata = robot.model.createData(), gmodel.createData()
    pin.updateGeometryPlacements(robot.model, data, gmodel, gdata, robot.pin_configuration(np.zeros(2)))
    reach = max(
        float(
            np.abs(
                (np.array(obj.geometry.vertices()) @ np.array(M.rotation).T + M.translation) @ robot.normal
                - robot.offset
            ).max()
        )
        for obj, M in zip(gmodel.geometryObjects, gdata.oMg, strict=True)
    )
    assert arm_half_thickness(robot) == pytest.approx(reach, rel=1e-12)


def test_half_thickness_projects_the_part_of_the_shape_within_the_slab(paper_robot):
    """A sphere (R = 0.1 m) 0.06 m off the plane: within 0.02 m of the plane its largest section has radius
    sqrt(0.1^2 - 0.04^2); within 0.07 m, the full 0.1 m. A 0.2 m cube turned 45 degrees about x, centred 0.1 m
    off the plane: its slice is 2 (0.1 sqrt(2) - 0.1) wide, its part within 0.05 m projects 2 (0.1 sqrt(2) - 0.05)
    wide. A sphere 0.13 m off is missed by the plane but not by a 0.04 m slab."""
    ball = pin.SE3(np.eye(3), np.array([0.5, 0.2, 0.06]))
    (c,) = from_geometry(paper_robot, coal.Sphere(0.1), ball, half_thickness=0.02)
    assert c.radius == pytest.approx(math.sqrt(0.1**2 - 0.04**2), abs=1e-15)
    (full,) = from_geometry(paper_robot, coal.Sphere(0.1), ball, half_thickness=0.07)
    assert full.radius == 0.1
    far = pin.SE3(np.eye(3), np.array([0.5, 0.2, -0.13]))
    assert from_geometry(paper_robot, coal.Sphere(0.1), far, half_thickness=0.02) == []
    (edge,) = from_geometry(paper_robot, coal.Sphere(0.1), far, half_thickness=0.04)
    assert edge.radius == pytest.approx(math.sqrt(0.1**2 - 0.09**2), abs=1e-15)
    cube = pin.SE3(pin.rpy.rpyToMatrix(math.pi / 4, 0, 0), np.array([0.5, 0.2, 0.1]))
    (thin,) = from_geometry(paper_robot, coal.Box(0.2, 0.2, 0.2), cube)
    (thick,) = from_geometry(paper_robot, coal.Box(0.2, 0.2, 0.2), cube, half_thickness=0.05)
    for poly, half in ((thin, 0.1 * math.sqrt(2) - 0.1), (thick, 0.1 * math.sqrt(2) - 0.05)):
        np.testing.assert_allclose(poly.bounds(), [[0.4, 0.2 - half], [0.6, 0.2 + half]], atol=1e-15)
    # A cylinder square to the plane, its end 0.03 m beyond it: missed by the plane, not by a 0.03 m slab.
    post = pin.SE3(np.eye(3), np.array([0.0, 0.5, 0.23]))
    assert from_geometry(paper_robot, coal.Cylinder(0.05, 0.4), post) == []
    (top,) = from_geometry(paper_robot, coal.Cylinder(0.05, 0.4), post, half_thickness=0.03)
    assert top.radius == 0.05 and top.center == pytest.approx((0.0, 0.5))


def _hits_the_slab(shape, placement: pin.SE3, robot: PlanarRobot, x: np.ndarray, d: float) -> float:
    """coal's distance [m] between the shape and the thin segment of the slab's normal through plane point x."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = 1e-12
    req.enable_signed_distance = True
    needle = coal.Capsule(1e-12, 2 * d)  # along its z: make z the plane's normal
    R = np.stack([robot.e1, robot.e2, robot.normal], axis=1)
    T = coal.Transform3s(R, robot.to_world(x))
    Ts = coal.Transform3s(placement.rotation, placement.translation)
    return float(coal.distance(shape, Ts, needle, T, req, res))


@pytest.mark.parametrize(
    "shape",
    [coal.Box(0.2, 0.1, 0.3), coal.Cylinder(0.1, 0.4), coal.Cone(0.1, 0.4), coal.Sphere(0.12)],
    ids=["box", "cylinder", "cone", "sphere"],
)
def test_slab_projections_contain_every_point_whose_normal_segment_meets_the_shape(paper_robot, shape):
    """With half_thickness d, a plane point whose normal segment of half-length d meets the shape (coal) is inside the
    obstacle, and every point of the obstacle is (nearly) such a point: the projection of the slab's part."""
    rng = np.random.default_rng(sum(map(ord, type(shape).__name__)) + 1)
    d = 0.03
    exact = isinstance(shape, (coal.Box, coal.Sphere))
    for _ in range(4):
        M = _placement(rng, spread=0.15)
        obstacles = from_geometry(paper_robot, shape, M, half_thickness=d)
        pts = paper_robot.to_plane(M.translation) + rng.uniform(-0.3, 0.3, (120, 2))
        dist = np.array([_hits_the_slab(shape, M, paper_robot, x, d) for x in pts])
        if not obstacles:
            assert np.all(dist > -1e-9)
            continue
        (o,) = obstacles
        inside = o.contains(pts)
        assert np.all(inside[dist < -1e-9])
        assert np.all(dist[inside] <= (1e-9 if exact else 4e-4))
