"""planar_redundant.model.plane: the plane convention, planarity checks and the product-of-exponentials constants."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.errors import NotPlanarError
from planar_redundant.model.plane import check_planar, plane_axis, plane_basis, poe_coefficients

EYE = np.eye(3)


@pytest.mark.parametrize(
    ("axis", "e1", "e2"),
    [((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (1, 0, 0), (0, 1, 0)), ((0, 1, 0), (1, 0, 0), (0, 0, 1)), ((1, 0, 0), (0, 1, 0), (0, 0, 1))],
)
def test_plane_basis_follows_the_world_axes_table(axis, e1, e2):
    """a ~ Z -> (X, Y), a ~ Y -> (X, Z), a ~ X -> (Y, Z), whatever the sign of a; normal = e1 x e2."""
    got1, got2, normal = plane_basis(np.array(axis, dtype=float))
    np.testing.assert_array_equal(got1, e1)
    np.testing.assert_array_equal(got2, e2)
    np.testing.assert_array_equal(normal, np.cross(e1, e2))


def test_plane_basis_is_orthonormal_and_normal_to_a_tilted_axis():
    """For a generic unit axis, (e1, e2, normal) is a right-handed orthonormal frame with normal = +-a."""
    a = np.array([0.3, -0.5, 0.8])
    a /= np.linalg.norm(a)
    e1, e2, normal = plane_basis(a)
    frame = np.stack([e1, e2, normal])
    np.testing.assert_allclose(frame @ frame.T, EYE, atol=1e-15)
    assert np.linalg.det(frame) == pytest.approx(1.0)
    assert abs(normal @ a) == pytest.approx(1.0)


def test_plane_axis_is_the_first_revolute_axis():
    axes = np.array([[1.0, 0, 0], [0, 0, -1], [0, 0, 1]])
    np.testing.assert_array_equal(plane_axis(axes, np.array([False, True, True])), [0, 0, -1])


def test_plane_axis_of_crossed_sliders_is_their_cross_product():
    axes = np.array([[1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]])
    np.testing.assert_array_equal(plane_axis(axes, np.zeros(3, dtype=bool)), [0, 0, 1])


@pytest.mark.parametrize(("d", "a"), [((1, 0, 0), (0, 0, 1)), ((0, 0, 1), (0, 1, 0)), ((0, 1, 0), (0, 0, 1))])
def test_parallel_sliders_take_the_world_axis_most_perpendicular_to_them(d, a):
    """Parallel sliders along d: the first of Z, Y, X perpendicular to d, as a unit vector."""
    axes = np.array([d, d], dtype=float)
    np.testing.assert_array_equal(plane_axis(axes, np.zeros(2, dtype=bool)), a)


def test_check_planar_names_the_offending_joint():
    a = np.array([0.0, 0.0, 1.0])
    check_planar(["j1", "j2"], np.array([[0, 0, 1.0], [1.0, 0, 0]]), np.array([True, False]), a)
    with pytest.raises(NotPlanarError, match=r"j2.*revolute axes must all be parallel"):
        check_planar(["j1", "j2"], np.array([[0, 0, 1.0], [0, 1.0, 0]]), np.array([True, True]), a)
    with pytest.raises(NotPlanarError, match=r"j2.*prismatic axes must be perpendicular"):
        check_planar(["j1", "j2"], np.array([[0, 0, 1.0], [0, 0.6, 0.8]]), np.array([True, False]), a)


def test_poe_coefficients_reproduce_the_tip_of_a_2r_arm():
    """Centres (0, 0), (1, 0), tip (1.5, 0): p(q) = w0 + sum_k (cos Phi_k a_cos + sin Phi_k a_sin) is the 2R forward kinematics."""
    basis = EYE[:2]
    centers = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    axes = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    poe = poe_coefficients(basis, centers, axes, np.array([1.5, 0, 0]), np.array([True, True]), np.array([1.0, 1.0]))
    q = np.array([0.4, -1.1])
    phi = q @ poe.cumulate
    tip = poe.w0 + np.cos(phi) @ poe.a_cos + np.sin(phi) @ poe.a_sin
    expected = [np.cos(q[0]) + 0.5 * np.cos(q.sum()), np.sin(q[0]) + 0.5 * np.sin(q.sum())]
    np.testing.assert_allclose(tip, expected, atol=1e-15)
    assert poe.p0 == 1.5 + 0j
    np.testing.assert_array_equal(poe.d, [0, 0])
