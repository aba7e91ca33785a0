"""A global search among obstacles: a layered roadmap over every via point's self-motion manifold.

Local avoidance (null-space pushes, SLSQP, a branch choice among followed candidates)
only finds the collision-free motions near the one it starts from. This module finds
one whenever the roadmap holds one, as dynamic programming over a discretised
redundancy parameter does (Ferrentino and Chiacchio's globally optimal redundancy
resolution along a path; Hauser's roadmaps of IK samples)::

    layer i:   exact configurations q with fk(q) = p_i, inside the limits, clear by c
    edge a-b:  a at p_i, b at p_i+1, |b - a|_inf <= max_step, and the projected move
               from a to b (tip on the desired path at every sample) clear by c
    chain:     cost_i(b) = min_a cost_i-1(a) + |b - a|^2      (cost_0(a) = |a - q_init|^2)

so the chain chosen has the least D_j (eq. 10) among the roadmap's chains.

Layers. For a 3R arm of revolute joints the self-motion manifold of a via point is a
curve, parametrised by the last link's direction ``phi`` (eq. 3): ``phi`` on a grid of
``resolution`` over the full turn, both elbows, each solved in closed form (eqs. 5-7,
:mod:`planar_redundant.paths.analytic`). For any other arm (more joints, prismatic ones) the
manifold has ``n - 2`` dimensions: ``samples`` seeded random configurations per via
point plus the previous layer's nodes continued onto it (a walk along the path that
keeps their branch), each put on target by damped Newton, near-duplicates (closer than
``resolution`` in every joint) merged. Every node is polished onto its target to about
1e-15 m, inside the limits, and kept when it clears every obstacle and the arm's other
links by the clearance.

Edges. The motion between two nodes is the straight joint-space move projected back
onto the desired path (see :mod:`planar_redundant.kernels.roadmap`): the tip never
leaves the path (zero deviation), and the edge is kept only if every sample is on the
path, inside the limits, on the move's branch and clear. Edges are checked lazily, as a
lazy PRM does: a cheap check at the middle of every candidate, then the chain's edges
finely (a sample every ``sample_step`` of joint change); where one fails, every edge of
that layer pair is checked finely and the chain is searched again. The search first asks
for ``margin`` beyond the clearance (room for the executed cubic, which differs from the
projected moves between via points), then for the clearance alone.

When no chain exists, :class:`NoChain` says where: the via point none of whose
configurations is clear, or the pair of consecutive via points that no edge joins, the
nearest miss (which link, which obstacle, how close) and the resolution used.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planar_redundant import _validate as check
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.obstacles import Scene
from planar_redundant.paths.analytic import _rest_links, _wrap_into_limits
from planar_redundant.paths.path import Path
from planar_redundant.planning.roadmap_report import NoChain, no_edge, no_node

__all__ = ["NoChain", "Roadmap", "RoadmapOptions", "layers", "search"]

#: Exact: a node's tip error [m] at most.
EXACT = 1e-12


@dataclass(frozen=True)
class RoadmapOptions:
    """Resolution of the global search (:func:`search`).

    Attributes:
        resolution: Grid step of the last link's direction for 3R arms [rad]; for other arms the
            size of the cell in which samples count as duplicates [rad or m]. Finer finds narrower passages.
        samples: Random restarts per via point for arms other than 3R (their manifolds have n - 2 dimensions).
        max_step: Largest change of any joint between consecutive via points [rad or m] for an edge.
        sample_step: Largest joint change [rad or m] between the samples of an edge's fine check.
        margin: Clearance sought first beyond the scene's [m] (then none, if that leaves no chain).
        max_nodes: Nodes kept at most per via point (the clearest first).
        cost: What the chain minimises: ``"D_j"`` (sum of squared joint steps, eq. 10), ``"time"`` (sum over the
            steps of ``max_j |dq_j| / v_j``, the least time each takes at the velocity limits ``v``), or
            ``"auto"``: ``"time"`` when the plan is given velocity limits, else ``"D_j"``.
    """

    resolution: float = float(np.deg2rad(2.5))
    samples: int = 400
    max_step: float = 0.6
    sample_step: float = 0.02
    margin: float = 0.005
    max_nodes: int = 400
    cost: str = "auto"

    def __post_init__(self) -> None:
        positive = {"expected": "a positive finite value", "low": 0, "low_open": True, "finite": True}
        for name in ("resolution", "max_step", "sample_step"):
            object.__setattr__(self, name, check.real(name, getattr(self, name), **positive))
        object.__setattr__(
            self, "margin", check.real("margin", self.margin, low=0, finite=True, expected="a distance >= 0 [m]")
        )
        object.__setattr__(self, "samples", int(check.integer("samples", self.samples, 1)))
        object.__setattr__(self, "max_nodes", int(check.integer("max_nodes", self.max_nodes, 2)))
        check.choice(
            "cost",
            self.cost,
            ("auto", "D_j", "time"),
            error=lambda n, v, _: OptionsError(n, v, "'auto', 'D_j' or 'time'"),
        )
        if self.resolution > np.pi:
            raise OptionsError("resolution", self.resolution, "a grid step in (0, pi] [rad]")


@dataclass
class Roadmap:
    """The search's result: the chain and what it took.

    Attributes:
        q: (n, n_joints) the chain, one exact configuration per via point (continuous joints unwrapped from q_init).
        nodes: (n,) configurations per via point (exact, clear, inside the limits).
        sampled: (n,) exact configurations found per via point before the clearance filter.
        edges: Candidate edges (within ``max_step``); ``checked``: edges checked finely; ``rounds``: chain searches.
        clearance: The clearance the chain was searched with [m] (the scene's plus the margin, or the scene's).
        cost: The chain's D_j [rad^2].
        manifold: ``"closed form"`` (3R grid) or ``"sampled"``.
    """

    q: np.ndarray
    nodes: list[int]
    sampled: list[int]
    edges: int
    checked: int
    rounds: int
    clearance: float
    cost: float
    manifold: str
    samples_checked: int = 0
    wall_time: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)


# -- layers -----------------------------------------------------------------------------------
def _closed_form_applies(robot: PlanarRobot) -> bool:
    if robot.n_joints != 3 or "prismatic" in robot.joint_types:
        return False
    try:
        _rest_links(robot)
    except OptionsError:
        return False
    return True


def _grid_3r(robot: PlanarRobot, points: np.ndarray, resolution: float) -> list[np.ndarray]:
    """Per via point, the closed-form configurations (eqs. 5-7) for phi on the grid, both elbows (those reachable, inside the limits)."""
    rest, lengths, alpha = _rest_links(robot)
    l1, l2, l3 = lengths
    m = int(np.ceil(2 * np.pi / resolution - 1e-9))
    phi = -np.pi + 2 * np.pi * np.arange(m) / m
    w = points[:, None, :] - rest[0] - l3 * np.stack([np.cos(phi), np.sin(phi)], axis=1)[None]  # (n, m, 2)
    cos2 = (np.sum(w**2, axis=-1) - l1**2 - l2**2) / (2 * l1 * l2)
    reach = np.abs(cos2) <= 1.0
    cos2 = np.clip(cos2, -1.0, 1.0)
    out = []
    for sign in (-1.0, 1.0):  # elbow up, elbow down
        sin2 = sign * np.sqrt(1.0 - cos2**2)
        psi1 = np.arctan2(w[..., 1], w[..., 0]) - np.arctan2(l2 * sin2, l1 + l2 * cos2)
        psi = np.stack([psi1, psi1 + np.arctan2(sin2, cos2), np.broadcast_to(phi, psi1.shape)], axis=-1)
        rotation = psi - alpha
        step = np.diff(rotation, axis=-1, prepend=0.0)
        q = step * robot.axis_signs
        q = _wrap_into_limits(np.remainder(q + np.pi, 2 * np.pi) - np.pi, robot.lower, robot.upper)
        out.append(q)
    q_all = np.concatenate(out, axis=1)  # (n, 2m, 3)
    ok = np.concatenate([reach, reach], axis=1) & np.all((q_all >= robot.lower) & (q_all <= robot.upper), axis=-1)
    return [q_all[i][ok[i]] for i in range(points.shape[0])]


def _dedupe(q: np.ndarray, cell: float) -> np.ndarray:
    """Rows of ``q`` with near-duplicates (same cell of size ``cell`` in every joint) removed, first kept."""
    if q.shape[0] == 0:
        return q
    keys = np.floor(q / cell).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return q[np.sort(first)]


def layers(
    robot: PlanarRobot,
    path: Path,
    options: RoadmapOptions,
    rng: np.random.Generator,
    lower: np.ndarray,
    upper: np.ndarray,
    seeds: np.ndarray | None = None,
) -> tuple[list[np.ndarray], str]:
    """Exact configurations per via point (see the module docstring), before the clearance filter.

    Args:
        lower, upper: (n_joints,) the finite box random restarts are drawn in (e.g. the GA's).
        seeds: (n, n_joints) configurations to include per via point (e.g. a previous stage's).

    Returns:
        ``(nodes, manifold)``: n arrays (k_i, n_joints), each row on its target to :data:`EXACT` inside
        the joint limits, and ``"closed form"`` or ``"sampled"``.
    """
    from planar_redundant.kernels.roadmap import project_rows

    args = _fk_args(robot)
    lo, hi = robot.lower, robot.upper
    points = path.points
    extra = [] if seeds is None else [np.asarray(seeds, dtype=float)[i][None] for i in range(path.n)]
    if _closed_form_applies(robot):
        grid = _grid_3r(robot, points, options.resolution)
        raw = [np.vstack([g, *extra[i : i + 1]]) if extra else g for i, g in enumerate(grid)]
        manifold = "closed form"
    else:
        raw, prev = [], None
        for i in range(path.n):
            start = rng.uniform(lower, upper, (options.samples, robot.n_joints))
            # The continued ones first: merging keeps the first of each cell, so a pause (the same point
            # again) keeps every configuration of the previous via point.
            parts = ([prev] if prev is not None and prev.shape[0] else []) + [start] + extra[i : i + 1]
            raw.append(np.vstack(parts))
            q = np.ascontiguousarray(np.clip(raw[-1], lo, hi))
            err = project_rows(q, np.tile(points[i], (q.shape[0], 1)), lo, hi, 60, 1e-15, *args)
            raw[-1] = _dedupe(q[err <= EXACT], options.resolution)
            # Continued to the next via point: at most max_nodes of them (a seeded subset), so layers do not grow.
            prev = raw[-1]
            if prev.shape[0] > options.max_nodes:
                prev = prev[np.sort(rng.choice(prev.shape[0], options.max_nodes, replace=False))]
        manifold = "sampled"
    nodes = []
    for i, q in enumerate(raw):
        q = np.ascontiguousarray(np.clip(q, lo, hi))
        err = project_rows(q, np.tile(points[i], (q.shape[0], 1)), lo, hi, 8, 1e-16, *args)
        nodes.append(q[err <= EXACT])
    return nodes, manifold


def _fk_args(robot: PlanarRobot) -> tuple[np.ndarray, ...]:
    """(signs, revolute, c, d, p0): the kinematic arrays of the kernels."""
    p0 = robot.fk_unchecked(np.zeros(robot.n_joints))
    return (
        np.ascontiguousarray(robot.axis_signs, dtype=float),
        np.ascontiguousarray(robot._revolute, dtype=np.bool_),
        np.ascontiguousarray(np.stack([robot._c.real, robot._c.imag], axis=1)),
        np.ascontiguousarray(np.stack([robot._d.real, robot._d.imag], axis=1)),
        np.ascontiguousarray(p0, dtype=float),
    )


# -- the search -------------------------------------------------------------------------------
def _steps(a: np.ndarray, b: np.ndarray, continuous: np.ndarray) -> np.ndarray:
    """(len(a), len(b), n_joints) joint steps, continuous joints modulo a full turn."""
    s = b[None, :, :] - a[:, None, :]
    return np.where(continuous, np.remainder(s + np.pi, 2 * np.pi) - np.pi, s)


class _Graph:
    """Nodes, candidate edges and their checks for one clearance."""

    def __init__(
        self,
        robot: PlanarRobot,
        path: Path,
        scene: Scene,
        nodes: list[np.ndarray],
        q_init: np.ndarray,
        options: RoadmapOptions,
        velocity: np.ndarray | None = None,
    ) -> None:
        self.robot, self.path, self.scene, self.options = robot, path, scene, options
        self.velocity = velocity
        self.continuous = robot.continuous
        self.nodes = nodes
        self.q_init = q_init
        self.kin = _fk_args(robot)
        self.scene_args = scene._kernel_args[4:]
        self.pair_of: list[np.ndarray] = []
        self.cost_of: list[np.ndarray] = []
        self.span_of: list[np.ndarray] = []
        self.samples_checked = 0
        from planar_redundant.kernels.roadmap import candidate_edges

        repeated = np.all(path.points[1:] == path.points[:-1], axis=1)
        for i in range(path.n - 1):
            # A pause (a repeated via point) holds still: finish holds the joints, so only b == a.
            pairs, cost, span = candidate_edges(
                nodes[i], nodes[i + 1], self.continuous, options.max_step, bool(repeated[i])
            )
            self.pair_of.append(pairs)
            if velocity is not None:  # the least time of each step at the velocity limits
                cost = self.step_time(nodes[i][pairs[:, 0]], nodes[i + 1][pairs[:, 1]])
            self.cost_of.append(cost)
            self.span_of.append(span)

    def step_time(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(k,) ``max_j |b_j - a_j| / v_j`` [s] for rows of ``a``, ``b`` (k, n_joints)."""
        s = b - a
        s = np.where(self.continuous, np.remainder(s + np.pi, 2 * np.pi) - np.pi, s)
        return np.max(np.abs(s) / self.velocity, axis=1) if s.size else np.zeros(0)

    def targets(self, i: int, G: int) -> np.ndarray:
        u = np.arange(G + 1) / G
        return np.ascontiguousarray(self.path.point_on_segment(np.full(G + 1, i), u))

    def check(self, i: int, idx: np.ndarray, G: int, stop_below: float) -> tuple[np.ndarray, np.ndarray]:
        """Clearance along edges ``idx`` of layer pair ``i`` at G - 1 samples: (len(idx),) values and blocking pairs."""
        from planar_redundant.kernels.roadmap import edge_clearance

        if idx.size == 0 or G < 2:
            return np.full(idx.size, np.inf), np.full(idx.size, -1)
        self.samples_checked += int(idx.size) * (G - 1)
        return edge_clearance(
            self.nodes[i],
            self.nodes[i + 1],
            np.ascontiguousarray(self.pair_of[i][idx]),
            self.targets(i, G),
            self.continuous,
            self.robot.lower,
            self.robot.upper,
            stop_below,
            self.kin[4],
            *self.kin[:4],
            *self.scene_args,
        )

    def fine_G(self, i: int) -> int:
        span = self.span_of[i]
        top = float(span.max()) if span.size else 0.0
        return int(np.clip(np.ceil(top / self.options.sample_step), 2, 256))


def search(
    robot: PlanarRobot,
    path: Path,
    q_init: np.ndarray,
    scene: Scene,
    options: RoadmapOptions | None = None,
    rng: np.random.Generator | None = None,
    box: tuple[np.ndarray, np.ndarray] | None = None,
    seeds: np.ndarray | None = None,
    velocity: np.ndarray | None = None,
) -> Roadmap:
    """The least-D_j (or least-time) chain of exact, clear configurations through every via point (see the module docstring).

    Args:
        robot: The arm; path: its n via points; q_init: (n_joints,) the configuration before the first.
        scene: Obstacles, the arm's capsules and the clearance.
        options: :class:`RoadmapOptions` (defaults when None).
        rng: For the random restarts of arms other than 3R (seeded: one seed, one chain).
        box: (lower, upper) finite box for the random restarts; the joint limits (one turn for unlimited angles) by default.
        seeds: (n, n_joints) configurations to include (e.g. GA + GPS's), kept when exact.
        velocity: (n_joints,) velocity limits [rad/s or m/s]: with ``cost="auto"`` or ``"time"`` the chain
            minimises the summed least step times instead of D_j (``"time"`` without them is refused).

    Raises:
        NoChain: No chain at the clearance (with the nearest miss and a best-effort chain).
    """
    from planar_redundant.kernels.roadmap import announce_compilation

    announce_compilation()
    start = time.perf_counter()
    options = RoadmapOptions() if options is None else options
    rng = np.random.default_rng(0) if rng is None else rng
    if options.cost == "time" and velocity is None:
        raise OptionsError(
            "roadmap.cost", "time", "velocity limits (plan(..., velocity=...)) for a least-time chain, or 'D_j'"
        )
    if options.cost == "D_j":
        velocity = None
    if velocity is not None:
        velocity = check.array("velocity", velocity, (robot.n_joints,), expected="(n_joints,) positive limits")
        if np.any(velocity <= 0):
            raise OptionsError("velocity", velocity.tolist(), "positive velocity limits")
    if box is None:
        from planar_redundant.planning.run import ga_bounds

        box = ga_bounds(robot, q_init, path.points)
    sampled, manifold = layers(robot, path, options, rng, box[0], box[1], seeds)
    counts = [int(s.shape[0]) for s in sampled]
    dist = [scene.min_distance(s) if s.shape[0] else np.zeros(0) for s in sampled]
    tried: list[float] = []
    failure: NoChain | None = None
    for c in dict.fromkeys([scene.clearance + options.margin, scene.clearance]):
        tried.append(c)
        kept = []
        for s, d in zip(sampled, dist, strict=True):
            order = np.argsort(-d, kind="stable")[: options.max_nodes]
            order = np.sort(order[d[order] >= c])
            kept.append(np.ascontiguousarray(s[order]))
        try:
            result = _chain(robot, path, scene, kept, q_init, options, c, sampled, dist, manifold, velocity)
        except NoChain as exc:
            failure = exc  # the last statement is at the clearance itself
            continue
        result.sampled = counts
        result.wall_time = time.perf_counter() - start
        result.info["clearances_tried"] = tried
        return result
    assert failure is not None
    raise failure


class _EdgeChecks:
    """The lazy fine checks of the roadmap's edges: the arrays of :func:`_chain`, updated in place.

    ``value`` / ``blocking`` (E,): the least clearance [m] found on each edge and what blocks it; ``ok``: the
    edges still usable; ``fine``: those checked finely; ``layer_done`` (n - 1,): the layer pairs whose usable
    edges were all checked finely (after one of them failed).
    """

    def __init__(
        self,
        graph: _Graph,
        edge_offsets: np.ndarray,
        value: np.ndarray,
        blocking: np.ndarray,
        ok: np.ndarray,
        fine: np.ndarray,
        layer_done: np.ndarray,
        c: float,
    ) -> None:
        self.graph, self.edge_offsets, self.c = graph, edge_offsets, c
        self.value, self.blocking, self.ok, self.fine, self.layer_done = value, blocking, ok, fine, layer_done

    def refute(self, chain: list[int], offsets: np.ndarray) -> bool:
        """Check the edges of ``chain`` (global node indices, one per layer) finely; True if one fails (the
        chain is refuted, and the failed edges are no longer usable)."""
        graph, c = self.graph, self.c
        value, blocking, ok, fine = self.value, self.blocking, self.ok, self.fine
        failed = False
        for i in range(len(chain) - 1):
            lo, hi = self.edge_offsets[i], self.edge_offsets[i + 1]
            a, b = chain[i] - offsets[i], chain[i + 1] - offsets[i + 1]
            pairs = graph.pair_of[i]
            e = int(np.flatnonzero((pairs[:, 0] == a) & (pairs[:, 1] == b))[0])
            if fine[lo + e]:
                continue
            G = graph.fine_G(i)
            v, w = graph.check(i, np.array([e]), G, c)
            fine[lo + e] = True
            value[lo + e], blocking[lo + e] = (
                min(value[lo + e], v[0]),
                w[0] if v[0] < value[lo + e] else blocking[lo + e],
            )
            if v[0] < c:
                ok[lo + e] = False
                failed = True
                if not self.layer_done[i]:
                    # One edge of this layer pair failed its fine check: check them all, once.
                    idx = np.flatnonzero(ok[lo:hi] & ~fine[lo:hi])
                    v_all, w_all = graph.check(i, idx, G, c)
                    better = v_all < value[lo + idx]
                    value[lo + idx] = np.minimum(value[lo + idx], v_all)
                    blocking[lo + idx[better]] = w_all[better]
                    ok[lo + idx] = v_all >= c
                    fine[lo + idx] = True
                    self.layer_done[i] = True
        return failed


def _chain(
    robot: PlanarRobot,
    path: Path,
    scene: Scene,
    nodes: list[np.ndarray],
    q_init: np.ndarray,
    options: RoadmapOptions,
    c: float,
    sampled: list[np.ndarray],
    dist: list[np.ndarray],
    manifold: str,
    velocity: np.ndarray | None = None,
) -> Roadmap:
    from planar_redundant.kernels.roadmap import chain_dp

    n = path.n
    empty = [i for i, q in enumerate(nodes) if q.shape[0] == 0]
    if empty:
        raise no_node(robot, path, scene, sampled, dist, empty[0], c, options, manifold, q_init)
    graph = _Graph(robot, path, scene, nodes, q_init, options, velocity)
    offsets = np.concatenate([[0], np.cumsum([q.shape[0] for q in nodes])]).astype(np.int64)
    edge_offsets = np.concatenate([[0], np.cumsum([p.shape[0] for p in graph.pair_of])]).astype(np.int64)
    edge_from = np.concatenate([p[:, 0] + offsets[i] for i, p in enumerate(graph.pair_of)] or [np.zeros(0, int)])
    edge_to = np.concatenate([p[:, 1] + offsets[i + 1] for i, p in enumerate(graph.pair_of)] or [np.zeros(0, int)])
    edge_cost = np.concatenate(graph.cost_of or [np.zeros(0)])
    # Cheap check at the middle of every candidate edge; then lazily the fine one.
    value = np.full(edge_cost.size, np.inf)
    blocking = np.full(edge_cost.size, -1, dtype=np.int64)
    for i in range(n - 1):
        sl = slice(edge_offsets[i], edge_offsets[i + 1])
        value[sl], blocking[sl] = graph.check(i, np.arange(graph.pair_of[i].shape[0]), 2, -np.inf)
    ok = value >= c
    fine = np.zeros(edge_cost.size, dtype=bool)
    layer_done = np.zeros(max(n - 1, 0), dtype=bool)
    s0 = _steps(q_init[None], nodes[0], graph.continuous)[0]
    first = (
        np.sum(s0 * s0, axis=1)
        if velocity is None
        else graph.step_time(np.broadcast_to(q_init, nodes[0].shape), nodes[0])
    )
    edges = _EdgeChecks(graph, edge_offsets, value, blocking, ok, fine, layer_done, c)
    rounds = 0
    while True:
        rounds += 1
        cost, parent, dead = chain_dp(
            first, offsets, edge_from.astype(np.int64), edge_to.astype(np.int64), edge_cost, ok, edge_offsets
        )
        if dead >= 0:
            raise no_edge(
                graph,
                dead - 1,
                value,
                blocking,
                edge_offsets,
                cost,
                parent,
                offsets,
                c,
                options,
                manifold,
                sampled,
                dist,
            )
        # The cheapest chain, back-tracked from the last layer's cheapest node.
        chain = [int(offsets[n - 1] + np.argmin(cost[offsets[n - 1] : offsets[n]]))]
        for _ in range(n - 1):
            chain.append(int(parent[chain[-1]]))
        chain = chain[::-1]
        if not edges.refute(chain, offsets):
            break
    q = np.stack([nodes[i][chain[i] - offsets[i]] for i in range(n)])
    if graph.continuous.any():
        full = np.vstack([q_init[None], q])
        full[:, graph.continuous] = np.unwrap(full[:, graph.continuous], axis=0)
        q = full[1:]
    total = float(np.sum(np.diff(np.vstack([q_init[None], q]), axis=0) ** 2))
    info = {
        "fine_layers": int(layer_done.sum()),
        "edges_kept": int(ok.sum()),
        "cost": "time" if velocity is not None else "D_j",
    }
    if velocity is not None:
        info["step_time_bound"] = float(graph.step_time(np.vstack([q_init[None], q[:-1]]), q).sum())
    return Roadmap(
        q=q,
        nodes=[int(x.shape[0]) for x in nodes],
        sampled=[],
        edges=int(edge_cost.size),
        checked=int(fine.sum()),
        rounds=rounds,
        clearance=float(c),
        cost=total,
        manifold=manifold,
        samples_checked=graph.samples_checked,
        info=info,
    )
