"""Compiled signed distances of a scene (numba): the same formulas as :mod:`planar_redundant.obstacles.distance`.

One loop over configurations: the links' planar poses by the product of
exponentials (:func:`planar_redundant.obstacles.arm.link_frames`), the capsule
endpoints, then every checked pair in the Scene's order (capsule x circle,
capsule x polygon with the least over its convex parts, self-collision pairs).
:meth:`planar_redundant.obstacles.Scene.distances_reference` is the NumPy
reference these are tested against (tests/test_obstacles_kernels.py).
Compiled once per install (numba's cache, ``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["row_distances", "scene_distances", "work_size"]


@njit(cache=True, nogil=True)
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    den = abx * abx + aby * aby
    u = (apx * abx + apy * aby) / den if den > 0 else 0.0
    u = min(max(u, 0.0), 1.0)
    return math.hypot(apx - u * abx, apy - u * aby)


@njit(cache=True, nogil=True)
def _segment_segment(
    a1x: float, a1y: float, b1x: float, b1y: float, a2x: float, a2y: float, b2x: float, b2y: float
) -> float:
    d = min(
        min(_point_segment(a1x, a1y, a2x, a2y, b2x, b2y), _point_segment(b1x, b1y, a2x, a2y, b2x, b2y)),
        min(_point_segment(a2x, a2y, a1x, a1y, b1x, b1y), _point_segment(b2x, b2y, a1x, a1y, b1x, b1y)),
    )
    e1x, e1y, e2x, e2y = b1x - a1x, b1y - a1y, b2x - a2x, b2y - a2y
    c1 = (e1x * (a2y - a1y) - e1y * (a2x - a1x)) * (e1x * (b2y - a1y) - e1y * (b2x - a1x))
    c2 = (e2x * (a1y - a2y) - e2y * (a1x - a2x)) * (e2x * (b1y - a2y) - e2y * (b1x - a2x))
    return -d if (c1 < 0 and c2 < 0) else d


@njit(cache=True, nogil=True)
def _segment_polygon(ax: float, ay: float, bx: float, by: float, V: np.ndarray, k: int) -> float:
    """Signed distance between a segment and the convex counter-clockwise polygon ``V[:k]`` (SAT)."""
    gap = -np.inf
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        ex, ey = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1]
        norm = math.hypot(ex, ey)
        if norm == 0.0:
            continue
        nx, ny = ey / norm, -ex / norm
        pmin, pmax = np.inf, -np.inf
        for m in range(k):
            p = nx * V[m, 0] + ny * V[m, 1]
            pmin, pmax = min(pmin, p), max(pmax, p)
        pa, pb = nx * ax + ny * ay, nx * bx + ny * by
        gap = max(gap, max(min(pa, pb) - pmax, pmin - max(pa, pb)))
    sx, sy = bx - ax, by - ay
    slen = math.hypot(sx, sy)
    if slen > 0:
        mx, my = -sy / slen, sx / slen
        s0 = mx * ax + my * ay
        qmin, qmax = np.inf, -np.inf
        for m in range(k):
            p = mx * V[m, 0] + my * V[m, 1]
            qmin, qmax = min(qmin, p), max(qmax, p)
        gap = max(gap, max(qmin - s0, s0 - qmax))
    if gap <= 0:
        return gap
    d = np.inf
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        d = min(d, abs(_segment_segment(ax, ay, bx, by, V[i, 0], V[i, 1], V[j, 0], V[j, 1])))
    return d


@njit(cache=True, nogil=True)
def row_distances(
    q: np.ndarray,
    signs: np.ndarray,
    revolute: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    a0: np.ndarray,
    b0: np.ndarray,
    a_link: np.ndarray,
    b_link: np.ndarray,
    radii: np.ndarray,
    circles: np.ndarray,
    parts: np.ndarray,
    part_sizes: np.ndarray,
    part_owner: np.ndarray,
    n_polygons: int,
    pairs: np.ndarray,
    out: np.ndarray,
    work: np.ndarray,
) -> None:
    """One configuration ``q`` (n,): its pairs' signed distances into ``out`` (n_pairs,).

    ``work`` is scratch space of at least :func:`work_size` floats (no allocation here, so that
    other compiled loops can call this per row).
    """
    n = q.shape[0]
    m = a0.shape[0]
    C = circles.shape[0]
    P = parts.shape[0]
    S = pairs.shape[0]
    Ec, Es, tx, ty = work[0 : n + 1], work[n + 1 : 2 * n + 2], work[2 * n + 2 : 3 * n + 3], work[3 * n + 3 : 4 * n + 4]
    base = 4 * n + 4
    A = work[base : base + 2 * m].reshape((m, 2))
    Bp = work[base + 2 * m : base + 4 * m].reshape((m, 2))
    poly_d = work[base + 4 * m : base + 4 * m + m * max(n_polygons, 1)].reshape((m, max(n_polygons, 1)))
    # Link poses: E_k = exp(i Phi_k), t_k (see arm.link_frames).
    Ec[0], Es[0], tx[0], ty[0] = 1.0, 0.0, 0.0, 0.0
    phi = 0.0
    for j in range(n):
        if revolute[j]:
            phi += signs[j] * q[j]
            ec, es = math.cos(phi), math.sin(phi)
            # t += (E_prev - E) c_j
            ux, uy = Ec[j] - ec, Es[j] - es
            tx[j + 1] = tx[j] + ux * c[j, 0] - uy * c[j, 1]
            ty[j + 1] = ty[j] + ux * c[j, 1] + uy * c[j, 0]
            Ec[j + 1], Es[j + 1] = ec, es
        else:
            # t += E_prev q_j d_j
            tx[j + 1] = tx[j] + q[j] * (Ec[j] * d[j, 0] - Es[j] * d[j, 1])
            ty[j + 1] = ty[j] + q[j] * (Ec[j] * d[j, 1] + Es[j] * d[j, 0])
            Ec[j + 1], Es[j + 1] = Ec[j], Es[j]
    for i in range(m):
        k = a_link[i]
        A[i, 0] = Ec[k] * a0[i, 0] - Es[k] * a0[i, 1] + tx[k]
        A[i, 1] = Ec[k] * a0[i, 1] + Es[k] * a0[i, 0] + ty[k]
        k = b_link[i]
        Bp[i, 0] = Ec[k] * b0[i, 0] - Es[k] * b0[i, 1] + tx[k]
        Bp[i, 1] = Ec[k] * b0[i, 1] + Es[k] * b0[i, 0] + ty[k]
    col = 0
    for o in range(C):
        for i in range(m):
            dist = _point_segment(circles[o, 0], circles[o, 1], A[i, 0], A[i, 1], Bp[i, 0], Bp[i, 1])
            out[col] = dist - circles[o, 2] - radii[i]
            col += 1
    if n_polygons:
        poly_d[:, :] = np.inf
        for p in range(P):
            o = part_owner[p]
            for i in range(m):
                dist = _segment_polygon(A[i, 0], A[i, 1], Bp[i, 0], Bp[i, 1], parts[p], part_sizes[p])
                poly_d[i, o] = min(poly_d[i, o], dist)
        for o in range(n_polygons):
            for i in range(m):
                out[col] = poly_d[i, o] - radii[i]
                col += 1
    for s in range(S):
        i, j = pairs[s, 0], pairs[s, 1]
        dist = _segment_segment(A[i, 0], A[i, 1], Bp[i, 0], Bp[i, 1], A[j, 0], A[j, 1], Bp[j, 0], Bp[j, 1])
        out[col] = dist - radii[i] - radii[j]
        col += 1


@njit(cache=True, nogil=True)
def work_size(n_joints: int, n_capsules: int, n_polygons: int) -> int:
    """Floats of scratch space :func:`row_distances` needs."""
    return 4 * n_joints + 4 + 4 * n_capsules + n_capsules * max(n_polygons, 1)


@njit(cache=True, nogil=True)
def scene_distances(
    q: np.ndarray,
    signs: np.ndarray,
    revolute: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    a0: np.ndarray,
    b0: np.ndarray,
    a_link: np.ndarray,
    b_link: np.ndarray,
    radii: np.ndarray,
    circles: np.ndarray,
    parts: np.ndarray,
    part_sizes: np.ndarray,
    part_owner: np.ndarray,
    n_polygons: int,
    pairs: np.ndarray,
) -> np.ndarray:
    """(B, n_pairs) signed distances minus radii [m] for configurations ``q`` (B, n_joints).

    Args:
        signs, revolute: (n,) axis signs and revolute mask; c, d: (n, 2) revolute centres and prismatic
            directions at q = 0 (plane coordinates); a0, b0: (m, 2) capsule endpoints at q = 0;
            a_link, b_link: (m,) the links carrying them; radii: (m,); circles: (C, 3) x, y, r;
            parts: (P, K, 2) convex parts, part_sizes (P,) their vertex counts, part_owner (P,) their polygon;
            pairs: (s, 2) self-collision capsule pairs.
    """
    B, n = q.shape
    m = a0.shape[0]
    out = np.empty((B, m * (circles.shape[0] + n_polygons) + pairs.shape[0]))
    work = np.empty(work_size(n, m, n_polygons))
    for r in range(B):
        row_distances(
            q[r],
            signs,
            revolute,
            c,
            d,
            a0,
            b0,
            a_link,
            b_link,
            radii,
            circles,
            parts,
            part_sizes,
            part_owner,
            n_polygons,
            pairs,
            out[r],
            work,
        )
    return out
