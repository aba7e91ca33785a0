"""Compiled kernels of the global search (numba): tip and Jacobian, projection onto a target, edge checks, the DP.

An *edge* of the roadmap joins configuration ``a`` at via point ``i`` to ``b`` at via
point ``i + 1``. Its motion is the straight joint-space move projected, sample by
sample, back onto the desired path: at fractions ``u_k = k / G`` (k = 1 .. G - 1) the
configuration ``a + u_k (b - a)`` plus the correction carried from the previous
sample is moved by damped Newton onto the desired path's point at ``u_k`` (tip
*exactly* on the path, so its deviation is nil). The edge is kept when every sample

* converges (tip within :data:`PROJECTED` of its target) inside the joint limits,
* stays near the straight move (no jump to another branch of the self-motion manifold:
  ``|q_k - lerp(u_k)|_inf <= max(|b - a|_inf, 0.05)``),
* keeps every checked pair of the scene (link-obstacle, self-collision) at least at the
  clearance (:func:`planar_redundant.kernels.obstacles.row_distances`, the same
  signed distances the Scene reports).

The joint frames follow :mod:`planar_redundant.obstacles.arm` (product of exponentials);
the tip is ``E_n p0 + t_n`` with ``p0`` the tip at ``q = 0``. The Jacobian column of a
revolute joint ``j`` is ``s_j i (tip - centre_j)``, of a prismatic one ``E_{j-1} d_j``
(as :meth:`planar_redundant.model.robot.PlanarRobot.jacobian_unchecked`, which the tests compare).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planar_redundant.kernels.obstacles import row_distances, work_size

__all__ = [
    "PROJECTED",
    "announce_compilation",
    "candidate_edges",
    "chain_dp",
    "edge_clearance",
    "project_rows",
    "tip_jacobian",
]

#: Tip error [m] up to which an edge sample counts as on the desired path.
PROJECTED = 1e-9
#: Failure codes of :func:`edge_clearance` (distances are finite otherwise).
OFF_PATH = -1e9  # a sample could not be put on the desired path inside the limits
JUMP = -2e9  # a sample left the straight move: another branch


@njit(cache=True, nogil=True)
def tip_jacobian(
    q: np.ndarray,
    signs: np.ndarray,
    revolute: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    p0: np.ndarray,
    J: np.ndarray,
    frames: np.ndarray,
) -> tuple[float, float]:
    """Tip ``(x, y)`` [m] at ``q`` (n,); its Jacobian into ``J`` (2, n); ``frames`` (n + 1, 4) scratch (E, t)."""
    n = q.shape[0]
    frames[0, 0], frames[0, 1], frames[0, 2], frames[0, 3] = 1.0, 0.0, 0.0, 0.0
    phi = 0.0
    for j in range(n):
        ecp, esp, txp, typ = frames[j, 0], frames[j, 1], frames[j, 2], frames[j, 3]
        if revolute[j]:
            phi += signs[j] * q[j]
            ec, es = math.cos(phi), math.sin(phi)
            ux, uy = ecp - ec, esp - es
            frames[j + 1, 0], frames[j + 1, 1] = ec, es
            frames[j + 1, 2] = txp + ux * c[j, 0] - uy * c[j, 1]
            frames[j + 1, 3] = typ + ux * c[j, 1] + uy * c[j, 0]
        else:
            frames[j + 1, 0], frames[j + 1, 1] = ecp, esp
            frames[j + 1, 2] = txp + q[j] * (ecp * d[j, 0] - esp * d[j, 1])
            frames[j + 1, 3] = typ + q[j] * (ecp * d[j, 1] + esp * d[j, 0])
    ec, es = frames[n, 0], frames[n, 1]
    px = ec * p0[0] - es * p0[1] + frames[n, 2]
    py = ec * p0[1] + es * p0[0] + frames[n, 3]
    for j in range(n):
        ecp, esp = frames[j, 0], frames[j, 1]
        if revolute[j]:
            # The joint's centre where link j carries it: E_j c_j + t_j.
            cx = ecp * c[j, 0] - esp * c[j, 1] + frames[j, 2]
            cy = ecp * c[j, 1] + esp * c[j, 0] + frames[j, 3]
            J[0, j] = -signs[j] * (py - cy)
            J[1, j] = signs[j] * (px - cx)
        else:
            J[0, j] = ecp * d[j, 0] - esp * d[j, 1]
            J[1, j] = ecp * d[j, 1] + esp * d[j, 0]
    return px, py


@njit(cache=True, nogil=True)
def _project(
    q: np.ndarray,
    tx: float,
    ty: float,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tol: float,
    signs: np.ndarray,
    revolute: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    p0: np.ndarray,
    J: np.ndarray,
    frames: np.ndarray,
) -> float:
    """Damped Newton ``dq = J^T (J J^T + lambda^2 I)^-1 e`` in place on ``q``, clipped into the limits; the final error [m]."""
    n = q.shape[0]
    px, py = tip_jacobian(q, signs, revolute, c, d, p0, J, frames)
    ex, ey = tx - px, ty - py
    err = math.hypot(ex, ey)
    for _ in range(iterations):
        if err <= tol:
            break
        lam2 = (1e-4 * min(1.0, err * 1e3)) ** 2
        a11, a12, a22 = lam2, 0.0, lam2
        for j in range(n):
            a11 += J[0, j] * J[0, j]
            a12 += J[0, j] * J[1, j]
            a22 += J[1, j] * J[1, j]
        det = a11 * a22 - a12 * a12
        if det <= 0.0:
            break
        y0 = (a22 * ex - a12 * ey) / det
        y1 = (a11 * ey - a12 * ex) / det
        largest = 0.0
        for j in range(n):
            largest = max(largest, abs(J[0, j] * y0 + J[1, j] * y1))
        scale = min(1.0, 0.25 / largest) if largest > 0 else 1.0
        for j in range(n):
            q[j] = min(max(q[j] + scale * (J[0, j] * y0 + J[1, j] * y1), lower[j]), upper[j])
        px, py = tip_jacobian(q, signs, revolute, c, d, p0, J, frames)
        ex, ey = tx - px, ty - py
        err = math.hypot(ex, ey)
    return err


@njit(cache=True, nogil=True)
def project_rows(
    q: np.ndarray,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    tol: float,
    signs: np.ndarray,
    revolute: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    p0: np.ndarray,
) -> np.ndarray:
    """Every row of ``q`` (B, n) projected in place onto its target ``targets`` (B, 2); (B,) errors [m]."""
    B, n = q.shape
    J = np.empty((2, n))
    frames = np.empty((n + 1, 4))
    err = np.empty(B)
    for r in range(B):
        err[r] = _project(
            q[r], targets[r, 0], targets[r, 1], lower, upper, iterations, tol, signs, revolute, c, d, p0, J, frames
        )
    return err


@njit(cache=True, nogil=True)
def edge_clearance(
    qa: np.ndarray,
    qb: np.ndarray,
    pairs: np.ndarray,
    targets: np.ndarray,
    continuous: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    stop_below: float,
    p0: np.ndarray,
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
    self_pairs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The least clearance along each edge's projected motion (see the module docstring).

    Args:
        qa: (Ka, n) configurations at via point i; qb: (Kb, n) at via point i + 1.
        pairs: (E, 2) edges (row of qa, row of qb).
        targets: (G + 1, 2) the desired path at u = k / G, k = 0 .. G (only 1 .. G - 1 are checked).
        continuous: (n,) joints whose steps are taken modulo a full turn.
        stop_below: Stop checking an edge once a sample is below this [m] (its value is then an upper bound).
        the rest: the Scene's kernel arrays (:meth:`planar_redundant.obstacles.Scene._pack`), p0 the tip at q = 0.

    Returns:
        ``(clearance, pair)``: (E,) least signed distance [m] over the samples (or :data:`OFF_PATH`,
        :data:`JUMP`), (E,) the scene pair that attains it (-1 for the failure codes).
    """
    E = pairs.shape[0]
    n = qa.shape[1]
    G = targets.shape[0] - 1
    m = a0.shape[0]
    n_pairs = m * (circles.shape[0] + n_polygons) + self_pairs.shape[0]
    out = np.empty(n_pairs)
    work = np.empty(work_size(n, m, n_polygons))
    J = np.empty((2, n))
    frames = np.empty((n + 1, 4))
    step = np.empty(n)
    q = np.empty(n)
    least = np.empty(E)
    which = np.full(E, -1, dtype=np.int64)
    for e in range(E):
        a = qa[pairs[e, 0]]
        b = qb[pairs[e, 1]]
        span = 0.0
        for j in range(n):
            s = b[j] - a[j]
            if continuous[j]:
                s = (s + math.pi) % (2 * math.pi) - math.pi
            step[j] = s
            span = max(span, abs(s))
        allowed = max(span, 0.05)
        for j in range(n):
            q[j] = a[j]
        best = np.inf
        for k in range(1, G):
            u = k / G
            # Continue from the previous sample's projection: the correction it carries keeps the branch.
            for j in range(n):
                q[j] += step[j] / G
            err = _project(
                q, targets[k, 0], targets[k, 1], lower, upper, 12, 1e-13, signs, revolute, c, d, p0, J, frames
            )
            if err > PROJECTED:
                best, which[e] = OFF_PATH, -1
                break
            off = 0.0
            for j in range(n):
                off = max(off, abs(q[j] - (a[j] + u * step[j])))
            if off > allowed:
                best, which[e] = JUMP, -1
                break
            row_distances(
                q,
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
                self_pairs,
                out,
                work,
            )
            for p in range(n_pairs):
                if out[p] < best:
                    best, which[e] = out[p], p
            if best < stop_below:
                break
        least[e] = best
    return least, which


@njit(cache=True, nogil=True)
def chain_dp(
    first_cost: np.ndarray,
    offsets: np.ndarray,
    edge_from: np.ndarray,
    edge_to: np.ndarray,
    edge_cost: np.ndarray,
    edge_ok: np.ndarray,
    edge_offsets: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Least-cost chain through the layered graph (Viterbi): one node per layer, consecutive ones joined by kept edges.

    Args:
        first_cost: (K_0,) cost of each node of layer 0.
        offsets: (L + 1,) node index ranges of the layers (nodes are numbered across layers).
        edge_from, edge_to: (E,) global node indices of each edge (from layer i to layer i + 1);
            edge_cost: (E,); edge_ok: (E,) bool; edge_offsets: (L,) edge ranges per layer pair.

    Returns:
        ``(cost, parent, dead)``: (N,) least cost to reach each node (inf if unreachable), (N,) the parent
        node on that chain (-1), and the first layer no node of which is reachable (-1 if every layer is).
    """
    N = offsets[-1]
    L = offsets.shape[0] - 1
    cost = np.full(N, np.inf)
    parent = np.full(N, -1, dtype=np.int64)
    for k in range(first_cost.shape[0]):
        cost[k] = first_cost[k]
    for i in range(L - 1):
        for e in range(edge_offsets[i], edge_offsets[i + 1]):
            if not edge_ok[e]:
                continue
            total = cost[edge_from[e]] + edge_cost[e]
            if total < cost[edge_to[e]]:
                cost[edge_to[e]] = total
                parent[edge_to[e]] = edge_from[e]
        reachable = False
        for k in range(offsets[i + 1], offsets[i + 2]):
            if cost[k] < np.inf:
                reachable = True
                break
        if not reachable:
            return cost, parent, i + 1
    return cost, parent, -1


@njit(cache=True, nogil=True)
def candidate_edges(
    qa: np.ndarray, qb: np.ndarray, continuous: np.ndarray, max_step: float, hold: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pairs (a, b) with ``|b - a|_inf <= max_step`` (continuous joints modulo a full turn); with ``hold``
    only ``b == a`` (a pause). Returns ``(pairs (E, 2), cost (E,) = |b - a|^2, span (E,) = |b - a|_inf)``."""
    Ka, n = qa.shape
    Kb = qb.shape[0]
    limit = 1e-12 if hold else max_step
    count = 0
    cap = 1024
    pairs = np.empty((cap, 2), dtype=np.int64)
    cost = np.empty(cap)
    span = np.empty(cap)
    for i in range(Ka):
        for k in range(Kb):
            top, total = 0.0, 0.0
            for j in range(n):
                s = qb[k, j] - qa[i, j]
                if continuous[j]:
                    s = (s + math.pi) % (2 * math.pi) - math.pi
                s = abs(s)
                if s > limit:
                    top = np.inf
                    break
                top = max(top, s)
                total += s * s
            if top > limit:
                continue
            if count == cap:
                cap *= 2
                p2, c2, s2 = np.empty((cap, 2), dtype=np.int64), np.empty(cap), np.empty(cap)
                p2[:count], c2[:count], s2[:count] = pairs[:count], cost[:count], span[:count]
                pairs, cost, span = p2, c2, s2
            pairs[count, 0], pairs[count, 1] = i, k
            cost[count], span[count] = total, top
            count += 1
    return pairs[:count].copy(), cost[:count].copy(), span[:count].copy()


_ANNOUNCED = False


def announce_compilation() -> None:
    """One line on stderr when these kernels have no cached machine code yet (first use after installing:
    numba compiles them at their first call, some seconds); nothing otherwise."""
    global _ANNOUNCED
    if _ANNOUNCED:
        return
    import sys

    from planar_redundant.kernels.fk import _cached

    kernels = (project_rows, edge_clearance, candidate_edges, chain_dp)
    if any(not kernel.signatures and not _cached(kernel) for kernel in kernels):
        print(
            "planar_redundant: compiling the global search's kernels (once per install; about 15 s on a quiet "
            "2-core machine) ...",
            file=sys.stderr,
            flush=True,
        )
    _ANNOUNCED = True
