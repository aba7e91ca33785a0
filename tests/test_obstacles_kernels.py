"""The compiled scene distances equal the NumPy reference on every kind of chain and obstacle."""

from __future__ import annotations

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.obstacles import Circle, Polygon, Scene

OBSTACLES = [
    Circle((0.3, 0.2), 0.05),
    Circle((-0.2, 0.4), 0.0),  # a point obstacle
    Polygon([[0.1, 0.5], [0.3, 0.5], [0.3, 0.7], [0.1, 0.7]]),  # convex
    Polygon([[-0.5, -0.1], [-0.2, -0.1], [-0.2, 0.0], [-0.4, 0.0], [-0.4, 0.2], [-0.5, 0.2]]),  # an L: 4 triangles
]


def _arms() -> dict[str, tuple[pr.PlanarRobot, float | None]]:
    return {
        "shipped (URDF capsules)": (pr.PlanarRobot.default(), None),
        "shipped (segments)": (pr.PlanarRobot.default(), 0.0),
        "XZ plane, raised base": (
            pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.25, 0.2], axis=(0, 1, 0), base_xyz=(0.1, 0.0, 0.5))),
            0.01,
        ),
        "prismatic middle": (
            pr.PlanarRobot.from_urdf(
                planar_chain_urdf([0.3, 0.3, 0.2], joint_types=["revolute", "prismatic", "revolute"])
            ),
            0.015,
        ),
        "tip offset, 5 links": (
            pr.PlanarRobot.from_urdf(planar_chain_urdf([0.2] * 5), tip_offset=(0.05, 0.02, 0.0)),
            0.0,
        ),
    }


@pytest.mark.parametrize("name", list(_arms()))
def test_compiled_distances_equal_the_numpy_reference(name: str) -> None:
    robot, radius = _arms()[name]
    scene = Scene(robot, OBSTACLES, clearance=0.01, link_radius=radius)
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (400, robot.n_joints))
    prismatic = np.array([t == "prismatic" for t in robot.joint_types])
    q[:, prismatic] = rng.uniform(0.0, 0.3, (400, int(prismatic.sum())))
    got, want = scene.distances(q), scene.distances_reference(q)
    assert got.shape == want.shape == (400, scene.n_pairs)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
    # Both signs occur: the random configurations collide and clear.
    assert (got < 0).any() and (got > 0).any()


def test_batched_shapes_and_an_empty_scene() -> None:
    robot = pr.PlanarRobot.default()
    scene = Scene(robot, OBSTACLES, link_radius=0.0)
    q = np.zeros((2, 5, 3))
    assert scene.distances(q).shape == (2, 5, scene.n_pairs)
    assert scene.distances(np.zeros(3)).shape == (scene.n_pairs,)
    bare = Scene(robot, [], link_radius=0.0, self_collision=False)
    assert bare.empty and bare.distances(q).shape == (2, 5, 0)
    assert np.isinf(bare.min_distance(q)).all()
