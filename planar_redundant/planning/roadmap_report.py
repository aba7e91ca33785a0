"""Why the roadmap holds no chain: the statements of :class:`NoChain` (see :mod:`planar_redundant.planning.roadmap`).

Two cases, each with the nearest miss found on the way and the resolution used:

* a via point none of whose exact configurations is clear: the clearest of them, and the pair
  (link, obstacle or other link) that keeps it from the clearance;
* a pair of consecutive via points that no edge joins: the checked edge of largest clearance, or, when
  no candidate edge was left to check, the configurations of the later via point within the joint
  step of those reachable before it (removed by the clearance filter): the clearest of them.

Each statement also carries a best-effort chain (colliding) for the error's plan: the roadmap's chain
as far as it reached, then the nearest exact configuration at every further via point.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from planar_redundant.model.robot import PlanarRobot
    from planar_redundant.obstacles import Scene
    from planar_redundant.paths.path import Path
    from planar_redundant.planning.roadmap import RoadmapOptions

__all__ = ["NoChain", "no_edge", "no_node"]


class NoChain(Exception):
    """No chain in the roadmap: ``kind`` is ``"via point"`` or ``"pair"``, ``indices`` the via point(s),
    ``link`` / ``other`` / ``distance`` the nearest miss, ``message`` the whole statement."""

    def __init__(self, message: str, kind: str, indices: list[int], other: str, best_effort: np.ndarray) -> None:
        super().__init__(message)
        self.message, self.kind, self.indices, self.other, self.best_effort = message, kind, indices, other, best_effort


def _resolution_text(options: RoadmapOptions, manifold: str, robot: PlanarRobot) -> str:
    if manifold == "closed form":
        m = int(np.ceil(2 * np.pi / options.resolution - 1e-9))
        return (
            f"last-link angle grid of {np.rad2deg(options.resolution):.3g} deg ({m} angles x 2 elbows), "
            f"joint steps <= {options.max_step:g} between via points"
        )
    return (
        f"{options.samples} random restarts per via point plus the previous via point's configurations followed, "
        f"merged within {options.resolution:.3g}, joint steps <= {options.max_step:g} between via points"
    )


def _pair_text(scene: Scene, pair: int, d: float, c: float) -> tuple[str, str]:
    link, other = scene.pair_names[pair]
    self_collision = pair >= scene.n_obstacle_pairs
    verb = "touches" if self_collision else "comes within"
    return f"{link} {verb} {other} ({d:.4g} m, clearance {c:g} m)", other


def _best_effort(sampled: list[np.ndarray], q_init: np.ndarray, prefix: list[np.ndarray] | None = None) -> np.ndarray:
    """A chain for the error's plan (colliding): ``prefix`` (the roadmap's chain as far as it reached), then at every
    further via point the exact configuration nearest to the previous one, clear or not (q_init's where none was found)."""
    out = list(prefix or [])
    prev = out[-1] if out else q_init
    for s in sampled[len(out) :]:
        if s.shape[0]:
            prev = s[int(np.argmin(np.max(np.abs(s - prev), axis=1)))]
        out.append(prev)
    return np.stack(out)


def no_node(
    robot: PlanarRobot,
    path: Path,
    scene: Scene,
    sampled: list[np.ndarray],
    dist: list[np.ndarray],
    i: int,
    c: float,
    options: RoadmapOptions,
    manifold: str,
    q_init: np.ndarray,
) -> NoChain:
    res = _resolution_text(options, manifold, robot)
    raise_it = "roadmap=RoadmapOptions(resolution=...) (--roadmap-resolution) finer" + (
        "" if manifold == "closed form" else " or samples= larger"
    )
    if sampled[i].shape[0] == 0:
        message = (
            f"no collision-free motion in the roadmap: via point {i} has no exact configuration inside the "
            f"joint limits ({res}); make {raise_it}"
        )
        return NoChain(message, "via point", [i], "", _best_effort(sampled, q_init))
    k = int(np.argmax(dist[i]))
    d = scene.distances(sampled[i][k])
    pair = int(np.argmin(d))
    what, other = _pair_text(scene, pair, float(d[pair]), c)
    message = (
        f"no collision-free motion in the roadmap: none of the {sampled[i].shape[0]} exact configurations of via "
        f"point {i} on its self-motion manifold is clear ({res}); the clearest: {what}; make {raise_it}, "
        "lower clearance= or move the obstacle"
    )
    return NoChain(message, "via point", [i], other, _best_effort(sampled, q_init))


def no_edge(
    graph: Any,
    i: int,
    value: np.ndarray,
    blocking: np.ndarray,
    edge_offsets: np.ndarray,
    cost: np.ndarray,
    parent: np.ndarray,
    offsets: np.ndarray,
    c: float,
    options: RoadmapOptions,
    manifold: str,
    sampled: list[np.ndarray],
    dist: list[np.ndarray],
) -> NoChain:
    """Via points ``i`` and ``i + 1`` not connected: why, with the nearest miss.

    Either some candidate edges from the configurations reachable at ``i`` were checked and collide
    (the nearest miss is the edge of largest clearance), or none is within ``max_step``: then the
    configurations of ``i + 1`` that would be (before the clearance filter) name the obstacle that
    removed them (the clearest of them)."""
    from planar_redundant.kernels.roadmap import candidate_edges

    scene = graph.scene
    res = _resolution_text(options, manifold, graph.robot)
    lo, hi = edge_offsets[i], edge_offsets[i + 1]
    layer_cost = cost[offsets[i] : offsets[i + 1]]
    reach = np.isfinite(layer_cost)
    pairs = graph.pair_of[i]
    from_reached = reach[pairs[:, 0]] if pairs.size else np.zeros(0, dtype=bool)
    v, w = value[lo:hi], blocking[lo:hi]
    cand = np.flatnonzero(from_reached & (w >= 0))
    raise_it = "roadmap=RoadmapOptions(resolution=..., max_step=...)"
    other = ""
    reached = graph.nodes[i][reach]
    near = candidate_edges(np.ascontiguousarray(reached), sampled[i + 1], graph.continuous, options.max_step, False)[0]
    removed = np.unique(near[:, 1]) if near.size else np.zeros(0, dtype=int)
    removed = removed[dist[i + 1][removed] < c] if removed.size else removed
    if cand.size:
        k = int(cand[np.argmax(v[cand])])
        what, other = _pair_text(scene, int(w[k]), float(v[k]), c)
        why = f"every move between them within the joint step collides; the nearest miss: {what}"
    elif removed.size:
        k = int(removed[np.argmax(dist[i + 1][removed])])
        d = scene.distances(sampled[i + 1][k])
        pair = int(np.argmin(d))
        what, other = _pair_text(scene, pair, float(d[pair]), c)
        why = (
            f"the {removed.size} configuration(s) of via point {i + 1} within the joint step of those reachable at "
            f"via point {i} all collide; the clearest: {what}"
        )
    elif from_reached.any():
        why = "every projected move between them leaves the desired path, the joint limits or its branch"
    else:
        why = f"no configuration of via point {i + 1} is within {options.max_step:g} of one reachable at via point {i}"
    message = (
        f"no collision-free motion in the roadmap: via points {i} and {i + 1} cannot be connected ({res}, "
        f"{int(reach.sum())} configuration(s) reachable at via point {i}): {why}; make {raise_it} finer / larger, "
        "lower clearance= or move the obstacle"
    )
    # The chain as far as it reached (back-tracked from the cheapest node of via point i), then continued.
    k = int(offsets[i] + np.argmin(layer_cost))
    prefix = []
    for layer in range(i, -1, -1):
        prefix.append(graph.nodes[layer][k - offsets[layer]])
        k = int(parent[k])
    return NoChain(message, "pair", [i, i + 1], other, _best_effort(sampled, graph.q_init, prefix[::-1]))
