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


def _point_segment_xy(px, py, ax, ay, bx, by):
    # Components, not (..., 2) arrays: the last axis of 2 makes einsum and reductions slow.
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    den = abx * abx + aby * aby
    u = np.clip((apx * abx + apy * aby) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    return np.hypot(apx - u * abx, apy - u * aby)


def point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] from points ``p`` to segments ``a``-``b`` (degenerate segments are points), broadcast."""
    return _point_segment_xy(p[..., 0], p[..., 1], a[..., 0], a[..., 1], b[..., 0], b[..., 1])


def segment_segment(a1: np.ndarray, b1: np.ndarray, a2: np.ndarray, b2: np.ndarray) -> np.ndarray:
    """Signed distance [m] between segments ``a1``-``b1`` and ``a2``-``b2`` (negative when they cross)."""
    a1x, a1y, b1x, b1y = a1[..., 0], a1[..., 1], b1[..., 0], b1[..., 1]
    a2x, a2y, b2x, b2y = a2[..., 0], a2[..., 1], b2[..., 0], b2[..., 1]
    d = np.minimum(
        np.minimum(_point_segment_xy(a1x, a1y, a2x, a2y, b2x, b2y), _point_segment_xy(b1x, b1y, a2x, a2y, b2x, b2y)),
        np.minimum(_point_segment_xy(a2x, a2y, a1x, a1y, b1x, b1y), _point_segment_xy(b2x, b2y, a1x, a1y, b1x, b1y)),
    )
    e1x, e1y, e2x, e2y = b1x - a1x, b1y - a1y, b2x - a2x, b2y - a2y
    c1 = (e1x * (a2y - a1y) - e1y * (a2x - a1x)) * (e1x * (b2y - a1y) - e1y * (b2x - a1x))
    c2 = (e2x * (a1y - a2y) - e2y * (a1x - a2x)) * (e2x * (b1y - a2y) - e2y * (b1x - a2x))
    return np.where((c1 < 0) & (c2 < 0), -d, d)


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
    ax, ay = a[:, 0, None, None], a[:, 1, None, None]  # (S, 1, 1)
    bx, by = b[:, 0, None, None], b[:, 1, None, None]
    vx, vy = V[None, :, :, 0], V[None, :, :, 1]  # (1, P, K)
    wx, wy = np.roll(vx, -1, axis=2), np.roll(vy, -1, axis=2)
    # Distance when apart: least over the real edges of the segment-to-edge distance.
    d_edges = np.abs(
        segment_segment(
            np.stack(np.broadcast_arrays(ax, ay), -1),
            np.stack(np.broadcast_arrays(bx, by), -1),
            np.stack((vx, vy), -1),
            np.stack((wx, wy), -1),
        )
    )  # (S, P, K)
    d_apart = np.where(valid[None], d_edges, np.inf).min(axis=-1)
    # SAT gaps along the polygon's outward edge normals (counter-clockwise: (ey, -ex)).
    ex, ey = wx - vx, wy - vy
    norm = np.maximum(np.hypot(ex, ey), 1e-300)
    nx, ny = ey / norm, -ex / norm  # (1, P, K)
    proj = nx[..., None] * V[None, :, None, :, 0] + ny[..., None] * V[None, :, None, :, 1]  # (1, P, K, K)
    pmin, pmax = proj.min(axis=-1), proj.max(axis=-1)  # (1, P, K)
    pa, pb = nx * ax + ny * ay, nx * bx + ny * by  # (S, P, K)
    gap = np.maximum(np.minimum(pa, pb) - pmax, pmin - np.maximum(pa, pb))
    gap = np.where(valid[None], gap, -np.inf).max(axis=-1)  # (S, P)
    # ... and along the segment's normal (none for a point).
    sx, sy = (bx - ax)[..., 0, 0], (by - ay)[..., 0, 0]  # (S,)
    slen = np.hypot(sx, sy)
    mx, my = -sy / np.maximum(slen, 1e-300), sx / np.maximum(slen, 1e-300)
    q = mx[:, None, None] * V[None, :, :, 0] + my[:, None, None] * V[None, :, :, 1]  # (S, P, K)
    s0 = (mx * a[:, 0] + my * a[:, 1])[:, None]  # (S, 1): both endpoints project to the same value
    seg_gap = np.maximum(q.min(axis=-1) - s0, s0 - q.max(axis=-1))
    gap = np.where((slen > 0)[:, None], np.maximum(gap, seg_gap), gap)
    return np.where(gap > 0, d_apart, gap)
