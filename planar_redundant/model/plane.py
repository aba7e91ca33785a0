"""The plane of a planar arm and its product-of-exponentials coefficients (pure NumPy).

From the unit joint axes in world (revolute: rotation axis; prismatic: slide
direction), :func:`plane_axis` picks the common axis ``a``, :func:`check_planar`
refuses arms that leave the plane, :func:`plane_basis` gives the in-plane unit
vectors ``e1, e2`` (convention in :mod:`planar_redundant.model.robot`), and
:func:`poe_coefficients` the constants of the tip formula

    p(q) = w_0 + sum_{k=1..n} E_k w_k + sum_pri E_{k-1} q_k d_k,   E_k = exp(i Phi_k),

in plane coordinates, points written as complex numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planar_redundant.errors import NotPlanarError

__all__ = ["PlanarPoE", "check_planar", "plane_axis", "plane_basis", "poe_coefficients"]

#: Parallel / perpendicular tolerance on unit axes (times 1e3 for the planarity tests).
_AXIS_TOL = 1e-9


def plane_axis(axes: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """The plane's normal direction ``a`` (3,), unit, from unit joint axes ``(n, 3)`` and the revolute mask ``(n,)``.

    The first revolute axis; without revolute joints, the cross product of the first
    two non-parallel slide directions, or for parallel sliders the world axis most
    perpendicular to them.
    """
    if revolute.any():
        return axes[np.argmax(revolute)]
    prismatic_axes = axes[~revolute]
    crosses = [np.cross(prismatic_axes[0], d) for d in prismatic_axes[1:]]
    crosses = [c for c in crosses if np.linalg.norm(c) > 1e-6]
    # Parallel sliders only span a line d: any plane through it will do; take the
    # world axis w most perpendicular to d, preferring Z, then Y, then X on ties
    # (a slider along X moves in world XY), made perpendicular to d:
    # a = w - (w.d) d  (= w itself when d lies in a world coordinate plane).
    if crosses:
        a = crosses[0]
    else:
        d = prismatic_axes[0]
        w = np.eye(3)[2 - int(np.argmin(np.abs(d)[::-1]))]
        a = w - (w @ d) * d
    return a / np.linalg.norm(a)


def check_planar(names: list[str], axes: np.ndarray, revolute: np.ndarray, a: np.ndarray) -> None:
    """Refuse (:class:`NotPlanarError`) a revolute axis not parallel to ``a`` or a slide not perpendicular to it."""
    for k, name in enumerate(names):
        w = axes[k]
        if revolute[k] and np.linalg.norm(np.cross(w, a)) > _AXIS_TOL * 1e3:
            expected = f"revolute axes must all be parallel (the first is {np.round(a, 6).tolist()})"
            raise NotPlanarError(name, np.round(w, 6), expected)
        if not revolute[k] and abs(w @ a) > _AXIS_TOL * 1e3:
            expected = f"prismatic axes must be perpendicular to the revolute axes {np.round(a, 6).tolist()}"
            raise NotPlanarError(name, np.round(w, 6), expected)


def plane_basis(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(e1, e2, normal)``, (3,) each: the plane normal to the unit axis ``a``, from the world axes.

    Drop the world axis along which ``a`` has its largest component (the first on
    ties), keep the other two in the order x, y, z and Gram-Schmidt them onto the
    plane; ``normal = e1 x e2`` (equal to +-a).
    """
    drop = int(np.argmax(np.abs(a)))
    keep = [i for i in range(3) if i != drop]
    e1 = np.eye(3)[keep[0]] - a[keep[0]] * a
    e1 /= np.linalg.norm(e1)
    e2 = np.eye(3)[keep[1]] - a[keep[1]] * a - (np.eye(3)[keep[1]] @ e1) * e1
    e2 /= np.linalg.norm(e2)
    return e1, e2, np.cross(e1, e2)


@dataclass(frozen=True)
class PlanarPoE:
    """The constants of the planar tip formula, for ``n`` joints.

    Attributes:
        c: Revolute centres at q = 0 in plane coordinates, complex (n,) [m]; 0 for prismatic joints.
        d: Prismatic directions in the plane, complex (n,), unit; 0 for revolute joints.
        p0: The tip at q = 0, complex [m].
        w0: ``w_0`` as (x, y) [m].
        a_cos, a_sin: ``(n, 2)``: ``E_k w_k = cos(Phi_k) a_cos[k-1] + sin(Phi_k) a_sin[k-1]`` as (x, y) [m].
        cumulate: ``(n, n)``: ``Phi = q @ cumulate`` (upper triangle of ones times the axis signs).
    """

    c: np.ndarray
    d: np.ndarray
    p0: complex
    w0: np.ndarray
    a_cos: np.ndarray
    a_sin: np.ndarray
    cumulate: np.ndarray


def poe_coefficients(
    basis: np.ndarray,
    centers: np.ndarray,
    axes: np.ndarray,
    tip: np.ndarray,
    revolute: np.ndarray,
    axis_signs: np.ndarray,
) -> PlanarPoE:
    """The tip formula's constants from world data at q = 0.

    Args:
        basis: ``(2, 3)`` rows ``e1, e2`` (world -> plane).
        centers: Joint origins ``(n, 3)`` [m]; axes: unit joint axes ``(n, 3)``; tip: tip point ``(3,)`` [m].
        revolute: ``(n,)`` mask; axis_signs: ``(n,)`` +1 / -1 (revolute) or 0.
    """
    n = centers.shape[0]
    centers2 = centers @ basis.T
    dirs2 = axes @ basis.T
    c = (centers2[:, 0] + 1j * centers2[:, 1]) * revolute  # revolute centres
    d = (dirs2[:, 0] + 1j * dirs2[:, 1]) * ~revolute  # prismatic directions
    p0_plane = tip @ basis.T
    p0 = complex(p0_plane[0], p0_plane[1])
    # Real-valued form of the tip formula for the hot loop: collecting the
    # coefficient of each E_k,  p = w_0 + sum_{k=1..n} E_k w_k + sum_pri E_{k-1} q_k d_k  with
    # w_0 = c_1, w_k = c_{k+1} - c_k (k < n), w_n = p0 - c_n  (c_k = 0 for prismatic joints).
    w = np.zeros(n + 1, dtype=complex)
    w[0] += c[0]
    w[1:-1] += c[1:] - c[:-1]
    w[-1] += p0 - c[-1]
    # E_k w_k = (cos + i sin)(wx + i wy): x = cos wx - sin wy, y = sin wx + cos wy.
    return PlanarPoE(
        c=c,
        d=d,
        p0=p0,
        w0=np.array([w[0].real, w[0].imag]),
        a_cos=np.stack([w[1:].real, w[1:].imag], axis=1),
        a_sin=np.stack([-w[1:].imag, w[1:].real], axis=1),
        cumulate=np.triu(np.ones((n, n))) * axis_signs[:, None],
    )
