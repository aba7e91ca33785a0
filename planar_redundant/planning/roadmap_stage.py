"""The planner's global stage among obstacles: the roadmap's chain (:mod:`planar_redundant.planning.roadmap`) as ``run.q``.

Among obstacles the GA-based methods start from it (see ``planner._AMONG_OBSTACLES``):
``gps`` polishes it with the pattern search, ``gps+smooth`` then lowers D_j with the
clearance as a constraint. When the roadmap holds no chain, the stage raises the
:class:`~planar_redundant.errors.CollisionError` that names where and at what resolution,
with the best-effort plan (colliding) as ``.plan``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planar_redundant.errors import CollisionError
from planar_redundant.planning.result import Stage
from planar_redundant.planning.roadmap import NoChain, RoadmapOptions, search
from planar_redundant.planning.run import Run

__all__ = ["global_stage"]


def global_stage(run: Run) -> None:
    """The least-D_j chain of exact, clear configurations over the roadmap (:func:`planar_redundant.planning.roadmap.search`)."""
    req = run.request
    scene = req.scene
    given = getattr(req, "roadmap", None)
    # With the default options, a scene without a chain is searched once more on a finer roadmap before it is
    # declared impassable (the search is complete at its resolution only; a random restart may miss a narrow
    # passage of an arm with more than 3 joints). Options the user gave are used as given.
    attempts = [given] if given is not None else [RoadmapOptions(), FINER]
    start = time.perf_counter()
    # Least time when the plan is retimed under velocity limits (cost "auto"), else least D_j.
    velocity = req.limits.get("retime_velocity")
    for k, options in enumerate(attempts):
        try:
            found = search(
                req.robot,
                req.path,
                req.q_init,
                scene,
                options,
                run.rng,
                box=(run.lower, run.upper),
                seeds=run.q,
                velocity=None if velocity is None else np.asarray(velocity, dtype=float),
            )
            break
        except NoChain as exc:
            if k + 1 < len(attempts):
                continue
            _no_chain(run, exc, start, len(attempts))
    _found(run, found, options, start, len(attempts) if options is FINER else 1)


#: The finer roadmap tried when the default one holds no chain: 1 degree cells, three times the random restarts,
#: and longer steps between via points (edges are still checked at ``sample_step``).
FINER = RoadmapOptions(resolution=float(np.deg2rad(1.0)), samples=1200, max_step=1.0)


def _no_chain(run: Run, exc: NoChain, start: float, attempts: int) -> None:
    run.stages.append(
        Stage(
            "global",
            nfev=0,
            nit=0,
            wall_time=time.perf_counter() - start,
            exit_reason=f"no chain: {exc.kind} {exc.indices}" + (f" (roadmaps tried: {attempts})" if attempts > 1 else ""),
            info={"kind": exc.kind, "indices": exc.indices, "obstacle": exc.other, "roadmaps": attempts},
        )
    )
    raise _collision(run, exc) from None


def _found(run: Run, found: Any, options: RoadmapOptions, start: float, attempts: int) -> None:
    run.q = found.q
    run.stages.append(
        Stage(
            "global",
            nfev=int(found.samples_checked),
            nit=int(found.rounds),
            wall_time=time.perf_counter() - start,
            exit_reason=(
                f"least-D_j chain over {sum(found.nodes)} clear configurations ({found.manifold}), "
                f"{found.edges} candidate edges, clearance {found.clearance:g} m"
            ),
            info={
                "manifold": found.manifold,
                "nodes": found.nodes,
                "sampled": found.sampled,
                "edges": found.edges,
                "edges_checked_finely": found.checked,
                "rounds": found.rounds,
                "clearance": found.clearance,
                "D_j": found.cost,
                "cost": found.info.get("cost", "D_j"),
                "resolution": options.resolution,
                "max_step": options.max_step,
                "roadmaps": attempts,
                **found.info,
            },
        )
    )


def _collision(run: Run, exc: NoChain) -> CollisionError:
    """The roadmap's statement as a CollisionError, with the best-effort chain's plan as ``.plan``: its motion
    through the user's via points (no via points inserted: the chain collides), ``success`` False and the
    closest approach along it in ``min_clearance``."""
    from planar_redundant.motion.motion import Motion
    from planar_redundant.planning import contract
    from planar_redundant.planning.finish import _bound, _contract_limits, make_plan, min_clearance

    req = run.request
    robot, path, scene = req.robot, req.path, req.scene
    q = robot.unwrap(np.asarray(exc.best_effort, dtype=float))  # as the motion executes it (continuous joints)
    continuous = robot.continuous
    plan = make_plan(
        robot, path, req.method, req.formulation, q, run.fitness, list(run.stages), req.seed_value, req.tolerance
    )
    plan.motion = Motion.through(path.times, q, continuous)
    plan.limits = req.limits
    plan.obstacles, plan.clearance, plan.link_radius = scene.obstacles, scene.clearance, req.link_radius
    plan.min_clearance = contact = min_clearance(scene, plan.motion)
    # What the best-effort chain breaks, measured as any plan's promises are (its violations, worst first): it may
    # keep the clearance by leaving the path (a jump between via points the roadmap could not connect).
    measured: dict[str, float] = {}
    violations = contract.check(
        robot, path, q, None, plan.motion, req.tolerance, _bound(req), _contract_limits(req), scene, measured
    )
    plan.deviation = measured["deviation"]
    plan.violations = [v.to_dict() for v in violations]
    plan.success = False
    if contact.distance < 0:
        said = f"the best-effort chain collides: {contact.describe()}"
    elif contact.distance < scene.clearance - contract.CLEARANCE_TOL:
        said = f"the best-effort chain comes within the clearance: {contact.describe()}"
    else:
        said = f"the best-effort chain keeps the clearance ({contact.describe()})"
    broken = [v.message for v in violations if v.kind != "clearance"]
    plan.message = "; ".join([exc.message, said, *broken[:3]])
    return CollisionError(exc.message, exc.indices, exc.other, plan)


#: Clearance [m] beyond the scene's that the least-motion smoothing keeps at its constrained samples, so that
#: the executed cubic (which differs from the straight moves between via points) keeps the scene's.
SMOOTH_MARGIN = 0.003
#: Longer paths are smoothed in consecutive windows of this many via points (SLSQP's subproblems are dense:
#: 80 via points at once took 16 s, windows of 20 keep the cost linear in the path's length).
WINDOW = 24


def smooth_stage(run: Run) -> None:
    """Least D_j from the roadmap's chain with the clearance (plus :data:`SMOOTH_MARGIN`) as a constraint
    (:func:`planar_redundant.planning.stages.smooth_stage`), kept only when the motion through the smoothed via
    points keeps the clearance at 1 kHz: the smoothing never takes the chain into another homotopy class
    (across an obstacle) between its constrained samples."""
    from dataclasses import replace

    from planar_redundant.motion.motion import Motion
    from planar_redundant.obstacles import Scene
    from planar_redundant.planning import stages
    from planar_redundant.planning.contract import CLEARANCE_TOL, clearance_profile

    req = run.request
    scene = req.scene
    chain = np.array(run.q, copy=True)
    inflated = Scene(
        req.robot,
        scene.obstacles,
        scene.clearance + SMOOTH_MARGIN,
        arm=scene.arm,
        self_collision=scene.self_collision,
    )
    if req.path.n <= WINDOW:
        run.request = replace(req, scene=inflated)
        try:
            stages.smooth_stage(run)
        finally:
            run.request = req
    else:
        _smooth_windows(run, inflated)
    continuous = req.robot.continuous

    def least(q: np.ndarray) -> float:
        _, d, _ = clearance_profile(scene, Motion.through(req.path.times, q, continuous))
        return float(d.min()) if d.size else np.inf

    smoothed = least(run.q)
    if smoothed < scene.clearance - CLEARANCE_TOL and least(chain) > smoothed:
        run.q = chain
        record = run.stages[-1]
        record.exit_reason += "; kept the roadmap's chain (the smoothed motion came within the clearance)"
        record.info["kept_chain"] = True


def _smooth_windows(run: Run, inflated: object) -> None:
    """Least D_j window by window (:data:`WINDOW` via points, each from the last one before it, held fixed):
    block coordinate descent on D_j, each block the constrained problem of
    :func:`planar_redundant.planning.smooth.minimise_displacement_clear`; a window is kept when it lowers its D_j
    with every via point on target and clear."""
    from planar_redundant.planning.smooth import minimise_displacement_clear

    req = run.request
    robot, targets = req.robot, run.fitness.targets
    start = time.perf_counter()
    q = np.array(run.q, dtype=float, copy=True)
    n = q.shape[0]
    size = WINDOW - 4
    kept = nit = 0

    def steps(block: np.ndarray, before: np.ndarray) -> float:
        return float(np.sum(np.diff(np.vstack([before[None], block]), axis=0) ** 2))

    before_total = steps(q, req.q_init)
    for s in range(0, n, size):
        e = min(n, s + size)
        prev = req.q_init if s == 0 else q[s - 1]
        block, info = minimise_displacement_clear(robot, q[s:e], targets[s:e], prev, robot.lower, robot.upper, inflated)
        nit += int(info["nit"])
        on_target = np.linalg.norm(robot.fk_unchecked(block) - targets[s:e], axis=1).max() <= 1e-13
        clear = inflated.min_distance(block).min() >= req.scene.clearance
        # The window's D_j includes its step into the next (fixed) via point.
        after = q[e : e + 1]
        old = steps(np.vstack([q[s:e], after]), prev)
        new = steps(np.vstack([block, after]), prev)
        if on_target and clear and new < old:
            q[s:e] = block
            kept += 1
    run.q = q
    windows = -(-n // size)
    run.stages.append(
        Stage(
            "smooth",
            nfev=nit,
            nit=nit,
            wall_time=time.perf_counter() - start,
            exit_reason=f"slsqp (clearance constraints) in {windows} windows of {size} via points ({kept} kept): "
            f"D_j {before_total:.6g} -> {steps(q, req.q_init):.6g}",
            info={"solver": "slsqp windows", "windows": windows, "kept": kept, "D_j_before": before_total},
        )
    )
