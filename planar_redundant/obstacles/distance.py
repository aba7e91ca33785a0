"""Signed distances between segments, points and convex polygons in the plane, batched.

A link is a capsule: the points within ``r`` of a segment. Its clearance from a
shape is the signed distance between the segment and the shape minus ``r``.
The signed distance is the Euclidean distance when the two are apart and minus
the penetration depth when they overlap, so that it is continuous and crosses
zero at contact, which is what a penalty or a constraint needs:

* segment - point ``p``: ``|p - a - u (b - a)|`` with ``u`` clipped to [0, 1]
  (never negative: a circle of radius ``R`` subtracts ``R``);
* segment - segment: the least of the four endpoint-to-segment distances, with a
  minus sign when the segments cross (then it is how far an endpoint must move
  to undo the crossing);
* segment - convex polygon: by the separating axis theorem on the polygon's edge
  normals and the segment's normal. When some axis separates them, the distance
  is the least segment-to-edge distance; otherwise the largest (negative) gap
  over the axes, minus the penetration depth.

Every function broadcasts over leading dimensions; points are (..., 2) [m].
"""

from __future__ import annotations

import numpy as np

__all__ = ["pack_polygons", "point_segment", "segment_polygon", "segment_segment"]


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] from points ``p`` to segments ``a``-``b`` (degenerate segments are points), broadcast."""
    ab = b - a
    ap = p - a
    den = np.einsum("...i,...i->...", ab, ab)
    u = np.einsum("...i,...i->...", ap, ab) / np.where(den > 0, den, 1.0)
    u = np.clip(np.where(den > 0, u, 0.0), 0.0, 1.0)
    d = ap - u[..., None] * ab
    return np.hypot(d[..., 0], d[..., 1])


def segment_segment(a1: np.ndarray, b1: np.ndarray, a2: np.ndarray, b2: np.ndarray) -> np.ndarray:
    """Signed distance [m] between segments ``a1``-``b1`` and ``a2``-``b2`` (negative when they cross)."""
    d = np.minimum(
        np.minimum(point_segment(a1, a2, b2), point_segment(b1, a2, b2)),
        np.minimum(point_segment(a2, a1, b1), point_segment(b2, a1, b1)),
    )
    e1, e2 = b1 - a1, b2 - a2
    crossing = (_cross(e1, a2 - a1) * _cross(e1, b2 - a1) < 0) & (_cross(e2, a1 - a2) * _cross(e2, b1 - a2) < 0)
    return np.where(crossing, -d, d)


def pack_polygons(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Convex counter-clockwise polygons as one padded array.

    Returns:
        ``(V, valid)``: (P, K, 2) vertices [m], each polygon padded by repeating its
        last vertex, and (P, K) whether edge ``k`` (vertex k to k + 1) is real.
    """
    if not parts:
        return np.zeros((0, 3, 2)), np.zeros((0, 3), dtype=bool)
    K = max(p.shape[0] for p in parts)
    V = np.empty((len(parts), K, 2))
    valid = np.zeros((len(parts), K), dtype=bool)
    for i, p in enumerate(parts):
        k = p.shape[0]
        V[i, :k], V[i, k:] = p, p[-1]
        valid[i, : k - 1] = True
        valid[i, K - 1] = True  # the closing edge, from the (repeated) last vertex back to vertex 0
    return V, valid


def segment_polygon(a: np.ndarray, b: np.ndarray, V: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Signed distance [m] between segments and convex polygons.

    Args:
        a, b: (S, 2) segment endpoints [m].
        V, valid: (P, K, 2) and (P, K) from :func:`pack_polygons`.

    Returns:
        (S, P) signed distances: positive apart, minus the penetration depth when overlapping.
    """
    a, b = a[:, None, None, :], b[:, None, None, :]  # (S, 1, 1, 2)
    v0 = V[None]  # (1, P, K, 2)
    v1 = np.roll(V, -1, axis=1)[None]
    # Distance when apart: least over the real edges of the segment-to-edge distance.
    d_edges = np.abs(segment_segment(a, b, v0, v1))  # (S, P, K)
    d_apart = np.where(valid[None], d_edges, np.inf).min(axis=-1)
    # SAT gaps along the edge normals (outward for counter-clockwise polygons) and the segment's normal.
    e = v1 - v0
    n_edge = np.stack([e[..., 1], -e[..., 0]], axis=-1)
    n_edge = n_edge / np.maximum(np.linalg.norm(n_edge, axis=-1, keepdims=True), 1e-300)
    s = b[..., 0, :] - a[..., 0, :]  # (S, 1, 2)
    n_seg = np.stack([-s[..., 1], s[..., 0]], axis=-1)
    seg_len = np.linalg.norm(n_seg, axis=-1, keepdims=True)
    n_seg = n_seg / np.maximum(seg_len, 1e-300)
    normals = np.concatenate(
        [np.broadcast_to(n_edge, (a.shape[0], *n_edge.shape[1:])), n_seg[:, :, None, :].repeat(V.shape[0], 1)], axis=2
    )
    axis_ok = np.concatenate(
        [
            np.broadcast_to(valid[None], (a.shape[0], *valid.shape)),
            np.broadcast_to(seg_len[:, :, None, 0] > 0, (a.shape[0], V.shape[0], 1)),
        ],
        axis=2,
    )  # (S, P, K + 1)
    proj_poly = np.einsum("spkd,pjd->spkj", normals, V)  # (S, P, K+1, K): every vertex on every axis
    pmin, pmax = proj_poly.min(axis=-1), proj_poly.max(axis=-1)
    pa = np.einsum("spkd,sd->spk", normals, a[:, 0, 0, :])
    pb = np.einsum("spkd,sd->spk", normals, b[:, 0, 0, :])
    smin, smax = np.minimum(pa, pb), np.maximum(pa, pb)
    gap = np.maximum(smin - pmax, pmin - smax)
    gap = np.where(axis_ok, gap, -np.inf).max(axis=-1)  # (S, P)
    return np.where(gap > 0, d_apart, gap)
