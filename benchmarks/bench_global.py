#!/usr/bin/env python
"""Benchmark: the global search among obstacles (issue 24) against the local pipeline and a networkx DP peer.

Scenes: the paper's arm (shipped URDF, 2 cm capsules, ``q_init = pr.paper.Q_INIT``, the paper's
weights, seed 0) on the paper's line and circle (20 via points), and a 5R arm (0.3 / 0.25 / 0.2 /
0.15 / 0.1 m, 2 cm capsules) on a line, among single posts, pairs of posts, an L-shaped polygon
(+ a coal box sliced by the plane), and impassable gaps (posts whose surfaces are 1.5 cm from the
path, inside the last link's 2 cm capsule, at a via point or between two).

Solvers, each on the same scene, clearance and 20 via points:

* ``ours gps+smooth`` / ``ours gps``: ``pr.plan`` (global stage, pattern search, smoothing; then the
  deviation bound and the clearance check of the finish);
* ``ours before (local)``: the pipeline before this issue (GA, GPS, null-space clearing, branch
  choice, smoothing), ``planner._LOCAL``;
* ``networkx DP``: a peer written against networkx's API: the same kind of layered graph
  (closed-form configurations on the same 2.5 deg grid for 3R, 400 seeded random restarts by
  NumPy damped Newton for 5R), every candidate edge (joint step <= 0.6 rad) checked along the
  *straight joint-space move* every 0.02 rad by the NumPy reference distances
  (``Scene.distances_reference``), all batched, then ``networkx.shortest_path`` (Dijkstra) from a
  source at ``q_init`` to a sink after the last via point, weights ``|b - a|^2`` (D_j). Its chain is
  measured as it is (the monotone cubic through it, no via points inserted).

Every motion is measured here at 10 kHz: clearance by ``Scene.distances_reference``, the tip's
deviation from the desired path, E_e and D_j over the 20 user via points. Times are the median of
``--repeat`` runs after an untimed warm-up (numba kernels loaded).

Then how the global search grows (ours, ``gps+smooth``): with the number of via points (line, one
post), the number of obstacles (line, 1-8 small posts away from the path), and the grid resolution.

Run from the checkout::

    PYTHONPATH=. .venv/bin/python benchmarks/bench_global.py --out benchmarks/results/bench_global.md --plot benchmarks/results/bench_global.png
    PYTHONPATH=. .venv/bin/python benchmarks/bench_global.py --quick      # smoke test
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import _report  # noqa: E402

import planar_redundant as pr  # noqa: E402
from planar_redundant.obstacles import Circle, Polygon, Scene  # noqa: E402
from planar_redundant.paths import ik  # noqa: E402
from planar_redundant.planning import planner  # noqa: E402

RATE = 10_000.0
CLEARANCE = 0.01


def arm5() -> pr.PlanarRobot:
    return pr.PlanarRobot.from_urdf(pr.urdf.planar_chain_urdf([0.3, 0.25, 0.2, 0.15, 0.1]))


def gap(path: pr.Path, segment: int, u: float, half_gap: float, radius: float = 0.02) -> list[Circle]:
    a, b = path.points[segment], path.points[segment + 1]
    centre = path.point_on_segment(segment, u)[0]
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    return [
        Circle(tuple(centre + s * (half_gap + radius) * normal), radius, f"post_{k}") for s, k in ((1, "l"), (-1, "r"))
    ]


def scenes(quick: bool) -> list[dict[str, Any]]:
    import coal
    import pinocchio as pin

    paper = pr.PlanarRobot.default()
    five = arm5()
    line, circle = pr.paper.line_path(), pr.paper.circle_path()
    line5 = pr.paths.line((0.7, 0.3), (0.1, 0.7), n=20, duration=5.0)
    ell = Polygon([[-0.08, 0.56], [0.0, 0.56], [0.0, 0.6], [-0.04, 0.6], [-0.04, 0.66], [-0.08, 0.66]], name="ell")
    box = pr.obstacles.from_geometry(
        paper, coal.Box(0.05, 0.05, 0.5), pin.SE3(np.eye(3), np.array([0.096, 0.767, 0.0])), name="box"
    )
    ell5 = Polygon([[0.3, 0.0], [0.45, 0.0], [0.45, 0.05], [0.35, 0.05], [0.35, 0.2], [0.3, 0.2]], name="ell")
    q0 = pr.paper.Q_INIT
    rows = [
        ("3R line, post (issue)", paper, line, [Circle((0.10, 0.50), 0.04)], CLEARANCE, q0),
        (
            "3R circle, 2 posts (issue)",
            paper,
            circle,
            [Circle((0.10, 0.50), 0.04), Circle((-0.15, 0.50), 0.04)],
            CLEARANCE,
            q0,
        ),
        ("3R line, L-shape + box (README)", paper, line, [ell, *box], 0.005, q0),
        ("3R line, 2 posts", paper, line, [Circle((-0.042, 0.603), 0.04), Circle((0.096, 0.767), 0.04)], CLEARANCE, q0),
        (
            "3R circle, 2 posts",
            paper,
            circle,
            [Circle((-0.25, 0.226), 0.04), Circle((-0.181, 0.396), 0.04)],
            CLEARANCE,
            q0,
        ),
        ("3R line, gap at via point 10 (impassable)", paper, line, gap(line, 10, 0.0, 0.015), 0.002, q0),
        ("3R line, gap in segment 9-10 (impassable)", paper, line, gap(line, 9, 0.5, 0.015), 0.0005, q0),
        ("5R line, post", five, line5, [Circle((0.517, 0.107), 0.04)], CLEARANCE, None),
        ("5R line, 2 posts", five, line5, [Circle((0.517, 0.107), 0.04), Circle((0.25, 0.45), 0.04)], CLEARANCE, None),
        ("5R line, L-shape", five, line5, [ell5], CLEARANCE, None),
        ("5R line, gap at via point 10 (impassable)", five, line5, gap(line5, 10, 0.0, 0.015), 0.002, None),
    ]
    if quick:
        rows = [rows[0], rows[5], rows[7]]
    return [dict(zip(("name", "robot", "path", "obstacles", "clearance", "q_init"), r, strict=True)) for r in rows]


# -- measuring --------------------------------------------------------------------------------
def measure(
    robot: pr.PlanarRobot,
    path: pr.Path,
    q: np.ndarray,
    motion: pr.Motion,
    scene: Scene,
    q_init: np.ndarray,
    user_path: pr.Path,
) -> dict[str, float]:
    """Clearance (NumPy reference) and deviation from ``path`` (the motion's, with any inserted via points)
    at 10 kHz; E_e and D_j over the user's via points ``q`` of ``user_path``."""
    t = np.append(np.arange(0.0, motion.duration, 1.0 / RATE), motion.duration)
    qs = motion.positions(t)
    clearance = float(scene.distances_reference(qs).min())
    tip = robot.fk_unchecked(qs)
    seg = np.clip(np.searchsorted(motion.arrival_times, t, side="right") - 1, 0, motion.knots.size - 2)
    deviation = float(path.distance_to_segment(seg, tip).max())
    user = q
    e_e = float(np.linalg.norm(robot.fk(user) - user_path.points, axis=1).sum())
    d_j = float(np.sum(np.diff(np.vstack([q_init[None], user]), axis=0) ** 2))
    inside = bool(np.all((qs >= robot.lower - 1e-12) & (qs <= robot.upper + 1e-12)))
    return {"clearance": clearance, "deviation": deviation, "E_e": e_e, "D_j": d_j, "inside": inside}


def run_ours(scene_spec: dict[str, Any], method: str, local: bool = False) -> dict[str, Any]:
    robot, path, obstacles, c, q_init = (scene_spec[k] for k in ("robot", "path", "obstacles", "clearance", "q_init"))
    saved = dict(planner._AMONG_OBSTACLES)
    if local:
        planner._AMONG_OBSTACLES.update(planner._LOCAL)
    start = time.perf_counter()
    try:
        plan = pr.plan(robot, path, method, obstacles=obstacles, clearance=c, q_init=q_init, seed=0)
        error = None
    except pr.CollisionError as exc:
        plan, error = exc.plan, exc
    finally:
        planner._AMONG_OBSTACLES.clear()
        planner._AMONG_OBSTACLES.update(saved)
    wall = time.perf_counter() - start
    out: dict[str, Any] = {"time": wall, "error": None if error is None else str(error)}
    if plan is not None and plan.motion is not None:
        user = plan.q if plan.inserted is None else plan.q[~plan.inserted]
        scene = Scene(robot, obstacles, c)
        m = measure(robot, plan.path, user, plan.motion, scene, plan.q_init, path)
        out.update(m)
        out["success"] = bool(error is None and plan.success and m["clearance"] >= c - 1e-9)
        out["stages"] = {s.method: s.wall_time for s in plan.stages}
    else:
        out["success"] = False
    return out


# -- the peer ---------------------------------------------------------------------------------
def peer_nodes(robot: pr.PlanarRobot, path: pr.Path, rng: np.random.Generator) -> list[np.ndarray]:
    """Exact configurations per via point: the closed form on a 2.5 deg grid (3R), else 400 random restarts (NumPy Newton)."""
    out = []
    if robot.n_joints == 3:
        phi = np.deg2rad(np.arange(-180.0, 180.0, 2.5))
        for p in path.points:
            wrist = p - robot.joint_positions(np.zeros(3))[0]
            configs = []
            for elbow in ("up", "down"):
                for f in phi:
                    try:
                        configs.append(pr.analytic.solve_points(robot, p[None], f, elbow)[0])
                    except pr.PlanarRedundantError:
                        pass
            del wrist
            out.append(np.array(configs).reshape(-1, 3))
        return out
    prev = None
    for p in path.points:
        start = rng.uniform(robot.lower, robot.upper, (400, robot.n_joints))
        if prev is not None:
            start = np.vstack([start, prev])
        q, err = ik.solve(robot, start, np.tile(p, (start.shape[0], 1)), robot.lower, robot.upper, iterations=60)
        q = q[err <= 1e-12]
        _, first = np.unique(np.floor(q / np.deg2rad(2.5)).astype(np.int64), axis=0, return_index=True)
        q = q[np.sort(first)]
        if q.shape[0] > 400:
            q = q[np.sort(rng.choice(q.shape[0], 400, replace=False))]
        out.append(q)
        prev = q
    return out


def run_peer(scene_spec: dict[str, Any]) -> dict[str, Any]:
    import networkx as nx

    robot, path, obstacles, c, q_init = (scene_spec[k] for k in ("robot", "path", "obstacles", "clearance", "q_init"))
    q_init = robot.neutral() if q_init is None else q_init
    scene = Scene(robot, obstacles, c)
    start = time.perf_counter()
    nodes = peer_nodes(robot, path, np.random.default_rng(0))
    nodes = [q[scene.distances_reference(q).min(axis=1) >= c] if q.shape[0] else q for q in nodes]
    G = nx.DiGraph()
    for k, q in enumerate(nodes[0]):
        G.add_edge("source", (0, k), weight=float(np.sum((q - q_init) ** 2)))
    for k in range(nodes[-1].shape[0]):
        G.add_edge((path.n - 1, k), "sink", weight=0.0)
    for i in range(path.n - 1):
        a, b = nodes[i], nodes[i + 1]
        if a.shape[0] == 0 or b.shape[0] == 0:
            continue
        step = b[None] - a[:, None]
        span = np.max(np.abs(step), axis=-1)
        pairs = np.argwhere(span <= 0.6)
        if pairs.size == 0:
            continue
        S = int(np.clip(np.ceil(span[pairs[:, 0], pairs[:, 1]].max() / 0.02), 2, 256))
        u = (np.arange(1, S) / S)[None, :, None]
        moves = a[pairs[:, 0]][:, None] + u * step[pairs[:, 0], pairs[:, 1]][:, None]  # (E, S - 1, n)
        clear = scene.distances_reference(moves).min(axis=(1, 2)) >= c
        for (ka, kb), ok in zip(pairs, clear, strict=True):
            if ok:
                G.add_edge((i, int(ka)), (i + 1, int(kb)), weight=float(np.sum(step[ka, kb] ** 2)))
    try:
        route = nx.shortest_path(G, "source", "sink", weight="weight") if "source" in G and "sink" in G else None
    except nx.NetworkXNoPath:
        route = None
    wall = time.perf_counter() - start
    out: dict[str, Any] = {"time": wall, "error": None if route is not None else "no path in the graph"}
    if route is None:
        out["success"] = False
        return out
    q = np.stack([nodes[i][k] for i, k in route[1:-1]])
    motion = pr.Motion.through(path.times, q)
    m = measure(robot, path, q, motion, scene, q_init, path)
    out.update(m)
    # Success: exact at the via points and clear along the motion (its deviation is reported, not judged:
    # bounding it by inserting via points is the finish's job, which the peer does not have).
    out["success"] = bool(m["clearance"] >= c - 1e-9 and m["E_e"] <= 1e-12 * path.n)
    return out


# -- growth -----------------------------------------------------------------------------------
def posts_away_from(robot: pr.PlanarRobot, path: pr.Path, count: int, rng: np.random.Generator) -> list[Circle]:
    """``count`` posts of 2 cm radius in the upper workspace, at least 10 cm from the desired path, drawn again
    (seeded) until the roadmap holds a chain among them: the growth is measured on solvable scenes."""
    from planar_redundant.planning.roadmap import NoChain, search

    dense = path.point_on_segment(np.repeat(np.arange(path.n - 1), 20), np.tile(np.linspace(0, 1, 20), path.n - 1))
    while True:
        out: list[Circle] = []
        while len(out) < count:
            p = rng.uniform([-0.9, 0.0], [0.9, 0.95])
            if 0.15 < np.linalg.norm(p) < 0.95 and np.min(np.linalg.norm(dense - p, axis=1)) > 0.1:
                out.append(Circle(tuple(p), 0.02, f"post{len(out)}"))
        try:
            search(robot, path, pr.paper.Q_INIT, Scene(robot, [Circle((0.10, 0.50), 0.04), *out], CLEARANCE))
            return out
        except NoChain:
            continue


def median_time(fn: Any, repeat: int) -> tuple[float, Any]:
    times, last = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        last = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), last


def growth(repeat: int, quick: bool) -> dict[str, list[dict[str, Any]]]:
    robot = pr.PlanarRobot.default()
    post = [Circle((0.10, 0.50), 0.04)]
    out: dict[str, list[dict[str, Any]]] = {"via points": [], "obstacles": [], "resolution": []}

    def one(path: pr.Path, obstacles: list, roadmap: Any = None) -> dict[str, Any]:
        def call() -> Any:
            try:
                return pr.plan(
                    robot,
                    path,
                    obstacles=obstacles,
                    clearance=CLEARANCE,
                    q_init=pr.paper.Q_INIT,
                    seed=0,
                    roadmap=roadmap,
                )
            except pr.CollisionError as exc:
                return exc

        wall, res = median_time(call, repeat)
        ok = isinstance(res, pr.Plan) and res.success
        stage = res.stages[0] if isinstance(res, pr.Plan) else res.plan.stages[-1] if res.plan else None
        return {
            "time": wall,
            "global": stage.wall_time if stage is not None else float("nan"),
            "success": ok,
            "nodes": int(sum(stage.info.get("nodes", []))) if stage is not None else 0,
        }

    for n in [10, 20] if quick else [10, 20, 40, 80, 160]:
        out["via points"].append({"x": n, **one(pr.paper.line_path(n=n), post)})
    for k in [1, 2] if quick else [1, 2, 4, 8, 16]:
        obstacles = post + posts_away_from(robot, pr.paper.line_path(), k - 1, np.random.default_rng(k))
        out["obstacles"].append({"x": k, **one(pr.paper.line_path(), obstacles)})
    for deg in [5.0] if quick else [10.0, 5.0, 2.5, 1.25, 0.625]:
        out["resolution"].append(
            {"x": deg, **one(pr.paper.line_path(), post, pr.roadmap.RoadmapOptions(resolution=np.deg2rad(deg)))}
        )
    return out


def plot(g: dict[str, list[dict[str, Any]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    labels = {
        "via points": "via points (line, one post)",
        "obstacles": "obstacles (line, posts)",
        "resolution": "grid step [deg] (line, one post)",
    }
    for ax, (key, rows) in zip(axes, g.items(), strict=True):
        x = [r["x"] for r in rows]
        ax.plot(x, [r["time"] for r in rows], "o-", label="whole plan")
        ax.plot(x, [r["global"] for r in rows], "s--", label="global stage")
        ax.set_xscale("log")
        ax.set_xlabel(labels[key])
        ax.set_ylabel("time [s]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    axes[2].invert_xaxis()
    fig.suptitle(
        "Global search among obstacles: time against via points, obstacles and grid resolution (bench_global.py)"
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--plot", type=Path)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    repeat = 1 if args.quick else args.repeat
    lines, emit = _report.collector()
    import networkx

    emit("# Global search among obstacles (benchmarks/bench_global.py)")
    emit()
    for line in _report.provenance({"networkx": networkx.__version__}):
        emit(line)
    emit(f"- load average at start: {_report.load()}; speed probe at start: {_report.speed_probe()}")
    emit(f"- median of {repeat} run(s) per cell after an untimed warm-up; motions measured at {RATE:g} Hz")
    emit()
    specs = scenes(args.quick)
    run_ours(specs[0], "gps+smooth")  # warm-up: numba kernels loaded, scipy imported
    run_peer(specs[0])
    results: dict[str, Any] = {"scenes": [], "growth": {}}
    emit(
        "| scene | solver | result | E_e [m] | clearance along the motion [m] | deviation [m] | D_j [rad^2] | time [s] |"
    )
    emit("|---|---|---|---|---|---|---|---|")
    solvers = [
        ("ours gps+smooth", lambda s: run_ours(s, "gps+smooth")),
        ("ours gps", lambda s: run_ours(s, "gps")),
        ("ours before (local)", lambda s: run_ours(s, "gps+smooth", local=True)),
        ("networkx DP", run_peer),
    ]
    for spec in specs:
        for name, fn in solvers:
            print(f"{spec['name']} / {name} ...", file=sys.stderr, flush=True)
            times, res = [], None
            for _ in range(repeat):
                res = fn(spec)
                times.append(res["time"])
            res["time"] = statistics.median(times)
            error = res.get("error") or ""
            if res["success"]:
                result = "success"
            elif name == "networkx DP":
                result = "no path" if error else "collides"
            elif "in the roadmap" in error:
                result = "named error"
            elif "cannot get there" in error or "cannot follow it" in error:
                result = "refused before search"  # the up-front check (the tip's capsule cannot be clear there)
            else:
                result = "CollisionError" if error else "success False"
            cells = [
                f"{res['E_e']:.1e}" if "E_e" in res else "-",
                f"{res['clearance']:.4f}" if "clearance" in res else "-",
                f"{res['deviation']:.1e}" if "deviation" in res else "-",
                f"{res['D_j']:.3f}" if "D_j" in res else "-",
            ]
            emit(
                f"| {spec['name']} | {name} | {result} | " + " | ".join(cells) + f" | {_report.fmt_time(res['time'])} |"
            )
            results["scenes"].append(
                {
                    "scene": spec["name"],
                    "solver": name,
                    "result": result,
                    **{k: v for k, v in res.items() if k not in ("error",)},
                    "error": res.get("error"),
                }
            )
    emit()
    for solver, _ in solvers:
        rows = [r for r in results["scenes"] if r["solver"] == solver]
        solvable = [r for r in rows if "(impassable)" not in r["scene"]]
        impassable = [r for r in rows if "(impassable)" in r["scene"]]
        solved = sum(r["result"] == "success" for r in solvable)
        named = sum(r["result"] in ("named error", "refused before search", "no path") for r in impassable)
        emit(
            f"- {solver}: {solved} of {len(solvable)} solvable scenes solved (exact at the via points, clear along the "
            f"motion at 10 kHz{', deviation <= 1 mm' if solver.startswith('ours') else ''}); {named} of {len(impassable)} "
            "impassable ones reported as such"
        )
    emit()
    print("growth ...", file=sys.stderr, flush=True)
    g = growth(repeat, args.quick)
    results["growth"] = g
    for key, rows in g.items():
        emit(
            f"Growth with {key} (paper's line, gps+smooth): "
            + "; ".join(
                f"{r['x']:g}: {r['time']:.3f} s (global {r['global']:.3f} s, {r['nodes']} nodes{'' if r['success'] else ', not solved'})"
                for r in rows
            )
        )
        emit()
    emit(f"- load average at end: {_report.load()}; speed probe at end: {_report.speed_probe()}")
    text = "\n".join(lines) + "\n"
    _report.write_report(text, args.out)
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=1, default=float))
    if args.plot is not None:
        plot(g, args.plot)


if __name__ == "__main__":
    main()
