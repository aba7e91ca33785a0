"""The planner's stages: small functions over one run state.

A stage reads the :class:`~planar_redundant.planning.request.PlanRequest` and the
current joints ``run.q`` ((n, n_joints) [rad or m]), sets ``run.q`` to its
result and appends its :class:`~planar_redundant.planning.result.Stage` record to
``run.stages``. While it runs, ``run.q`` is also the best plan so far (Ctrl-C
keeps it) and ``run.running`` its counts so far (Ctrl-C records them).

``"analytic"`` and ``"pinv"`` are one direct stage each; the GA-based methods
chain ``ga``, ``gps`` (:mod:`planar_redundant.planning.gps`), ``branch`` and ``smooth``
(see ``planner._PIPELINES``). A new stage is one more function here and one
more entry in that table.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError
from planar_redundant.optim import ga
from planar_redundant.paths import analytic
from planar_redundant.planning import avoid
from planar_redundant.planning import compiled as _compiled
from planar_redundant.planning.branches import least_motion_chain
from planar_redundant.planning.pinv import track
from planar_redundant.planning.result import Stage
from planar_redundant.planning.run import Run, ga_bounds, interrupted_stage, sequential_ga_record
from planar_redundant.planning.smooth import (
    loop_ties,
    minimise_displacement,
    minimise_displacement_clear,
    minimise_displacement_within_limits,
    project_onto_targets,
)

__all__ = [
    "Run",
    "analytic_stage",
    "branch_stage",
    "clear_stage",
    "ga_bounds",
    "ga_stage",
    "interrupted_stage",
    "pinv_stage",
    "sequential_ga_record",
    "smooth_stage",
]


# -- direct methods -------------------------------------------------------------------------
def analytic_stage(run: Run) -> None:
    """Closed form (eqs. 5-7) with the request's phi; UnreachableError where the wrist leaves its reach."""
    req = run.request
    start = time.perf_counter()
    run.q = analytic.solve(req.robot, req.path, req.phi_values, elbow=req.elbow)
    phi = req.phi
    described = phi if isinstance(phi, str) else ("cubic" if np.ndim(phi) == 1 and np.size(phi) == 2 else "array")
    phi_deg = [] if req.phi_values is None else np.rad2deg(req.phi_values).tolist()
    run.stages.append(
        Stage(
            "analytic",
            nfev=req.path.n,
            nit=1,
            wall_time=time.perf_counter() - start,
            exit_reason="closed form",
            info={"phi": described, "phi_deg": phi_deg, "elbow": req.elbow},
        )
    )


def pinv_stage(run: Run) -> None:
    """Damped pseudo-inverse resolved rates from ``q_init`` (:func:`planar_redundant.planning.pinv.track`)."""
    req = run.request
    run.q, info = track(req.robot, req.path.points, req.q_init, scene=req.scene)
    # What the rates reached (the finish's check says the same against the tolerance): a singular start (a
    # stretched arm asked to move inward) can leave via points off target.
    errors = np.linalg.norm(req.robot.fk_unchecked(run.q) - req.path.points, axis=1)
    worst = int(np.argmax(errors)) if errors.size else 0
    reached = (
        "tracked every via point"
        if errors.size == 0 or errors[worst] <= req.tolerance
        else f"{int(np.sum(errors > req.tolerance))} via point(s) off target, #{worst} by {errors[worst]:.3g} m"
    )
    run.stages.append(
        Stage(
            "pinv",
            nfev=int(info["nfev"]),
            nit=int(info["nit"]),
            wall_time=float(info["wall_time"]),
            exit_reason=reached + (" with null-space obstacle avoidance" if req.scene else ""),
            info={"substeps": 10, "damping": 1e-4, "avoidance": req.scene is not None},
        )
    )


# -- GA ---------------------------------------------------------------------------------------
def ga_stage(run: Run) -> None:
    """The GA on F of eq. (8), in the request's formulation (compiled when the run allows, :mod:`planar_redundant.planning.compiled`)."""
    if _compiled.ga_supported(run):
        return _compiled.ga_stage(run)
    (_ga_trajectory if run.request.formulation == "trajectory" else _ga_sequential)(run)


def _ga_trajectory(run: Run) -> None:
    """One GA over every via point's joints at once (n * n_joints variables)."""
    fitness, options = run.fitness, run.request.ga_options
    n, nj = fitness.n_points, fitness.n_joints
    start = time.perf_counter()

    def callback(state: Any) -> bool:
        run.q = np.asarray(state.best_x).reshape(n, nj)
        run.count(state.nfev, state.generation)
        if run.request.progress is not None:
            run.progress(
                {
                    "stage": "ga",
                    "generation": state.generation,
                    "of": options.max_generations,
                    "best": float(state.best_f),
                    "E_e": float(fitness.terms(run.q)["E_e"]),
                }
            )
        return False

    res = ga(
        fitness.trajectory,
        np.tile(run.lower, n),
        np.tile(run.upper, n),
        options=options,
        seed=run.rng,
        callback=callback,
    )
    run.q = np.asarray(res.x).reshape(n, nj)
    run.stages.append(
        Stage(
            "ga",
            nfev=int(res.nfev),
            nit=int(res.nit),
            wall_time=time.perf_counter() - start,
            exit_reason=str(res.message),
            history={k: np.asarray(v) for k, v in res.history.items()},
            info={"formulation": "trajectory", "exit_flag": int(res.exit_flag), "n_variables": n * nj},
        )
    )


def _ga_sequential(run: Run) -> None:
    """One GA per via point, in order, on that point's share of F; the previous solution seeds each population."""
    fitness, options, lower, upper = run.fitness, run.request.ga_options, run.lower, run.upper
    n, nj = fitness.n_points, fitness.n_joints
    start = time.perf_counter()
    q = np.empty((n, nj))
    q_prev, p_prev, a_prev = fitness.q_init, None, None
    nfev = nit = 0
    solved_error = 0.0
    best_hist, exits = [], []
    for i in range(n):
        share = fitness.point(i, q_prev, p_prev, a_prev)

        def callback(
            state: Any, i: int = i, solved_error: float = solved_error, nfev: int = nfev, nit: int = nit
        ) -> bool:
            run.count(nfev + state.nfev, nit + state.generation, points_done=i, points=n)
            # E_e of the via points solved so far plus this GA's current best.
            err = float(np.linalg.norm(fitness.robot.fk_unchecked(state.best_x) - fitness.targets[i]))
            run.progress(
                {
                    "stage": "ga",
                    "point": i,
                    "of_points": n,
                    "generation": state.generation,
                    "of": options.max_generations,
                    "best": float(state.best_f),
                    "E_e": solved_error + err,
                }
            )
            return False

        # The previous via point's solution joins the uniform initial population
        # (MATLAB's InitialPopulation): the arm moves little between via points.
        res = ga(
            share,
            lower,
            upper,
            options=options,
            seed=run.rng,
            callback=callback if run.request.progress is not None else None,
            initial_population=np.clip(q_prev, lower, upper)[None],
        )
        q[i] = res.x
        run.q = np.concatenate([q[: i + 1], np.tile(q[i], (n - i - 1, 1))])
        nfev += int(res.nfev)
        nit += int(res.nit)
        run.count(nfev, nit, points_done=i + 1, points=n)
        best_hist.append(float(res.fun))
        exits.append(int(res.exit_flag))
        p_prev = fitness.robot.fk_unchecked(q[i])
        solved_error += float(np.linalg.norm(p_prev - fitness.targets[i]))
        a_prev = float(np.abs(q[i] - q_prev).sum())
        q_prev = q[i]
    run.q = q
    run.stages.append(sequential_ga_record(nfev, nit, time.perf_counter() - start, exits, best_hist, nj))


# -- after GA + GPS ---------------------------------------------------------------------------
#: Per-via-point error [m] below which a via point counts as on target (the pattern search's POINT_TOL).
ON_TARGET = 1e-13


def clear_stage(run: Run) -> None:
    """With obstacles: via points left colliding (or off target) by the pattern search are moved
    clear along their self-motion manifold (:func:`planar_redundant.planning.avoid.clear`)."""
    scene, robot = run.request.scene, run.request.robot
    start = time.perf_counter()
    targets = run.fitness.targets
    q = np.array(run.q, dtype=float, copy=True)
    err = np.linalg.norm(robot.fk_unchecked(q) - targets, axis=1)
    dist = scene.min_distance(q)
    bad = np.flatnonzero((dist < scene.clearance) | (err > ON_TARGET))
    fixed = 0
    if bad.size:
        q_new, err_new, d_new = avoid.clear(robot, scene, q[bad], targets[bad], robot.lower, robot.upper)
        ok = (d_new >= scene.clearance) & (err_new <= ON_TARGET)
        q[bad[ok]] = q_new[ok]
        fixed = int(ok.sum())
        dist = scene.min_distance(q)
        err = np.linalg.norm(robot.fk_unchecked(q) - targets, axis=1)
    run.q = q
    left = np.flatnonzero(dist < scene.clearance)
    run.stages.append(
        Stage(
            "clear",
            nfev=int(bad.size),
            nit=int(bad.size),
            wall_time=time.perf_counter() - start,
            exit_reason=f"{fixed} of {bad.size} colliding or off-target via point(s) moved clear"
            + (f"; via point(s) {left[:10].tolist()} still collide" if left.size else ""),
            info={
                "moved": fixed,
                "checked": int(bad.size),
                "colliding": left.tolist(),
                "min_distance": float(dist.min()),
            },
        )
    )


def branch_stage(run: Run) -> None:
    """The least-motion choice of solution branch (see :mod:`planar_redundant.planning.branches`), before the smoothing.

    With obstacles, only candidates that keep the clearance take part."""
    robot, path, scene = run.request.robot, run.request.path, run.request.scene
    start = time.perf_counter()
    admissible = None
    if scene is not None and not scene.empty:

        def admissible(c: np.ndarray) -> np.ndarray:
            return scene.min_distance(c) >= scene.clearance

    run.q, info = least_motion_chain(
        robot,
        path,
        run.request.q_init,
        run.q,
        robot.lower,
        robot.upper,
        admissible=admissible,
        scene=scene if admissible is not None else None,
    )
    run.stages.append(
        Stage(
            "branch",
            nfev=int(info["candidates"]),
            nit=path.n,
            wall_time=time.perf_counter() - start,
            exit_reason=f"least-motion chain over exact candidates; {info['switched']} of {path.n} via points moved off GA + GPS's solution",
            info=dict(info),
        )
    )


def smooth_stage(run: Run) -> None:
    """Least D_j with every via point on target (:mod:`planar_redundant.planning.smooth`).

    On a cyclic path (``cyclic=None`` detects it with :func:`~planar_redundant.planning.smooth.loop_ties`), the
    ends of every loop are also tied together, and the search starts from the
    first loop of ``q`` repeated, so that the joints return exactly to where
    each loop started. Keeps the input when the refinement would not lower D_j
    (acyclic case) or would lose track.
    """
    robot, fitness, cyclic, q = run.request.robot, run.fitness, run.request.cyclic, run.q
    start = time.perf_counter()
    targets, q_init = fitness.targets, fitness.q_init
    ties = loop_ties(targets) if cyclic is None or cyclic else []
    if cyclic and not ties:
        raise OptionsError(
            "cyclic", cyclic, "a path whose via points repeat with a period (e.g. paths.circle(..., loops=3))"
        )
    # Continuous joints as the motion executes them (shortest steps between via points, as Motion.through
    # unwraps them), so that D_j counts the steps the arm makes, and a loop may end whole turns further.
    q = robot.unwrap(q)
    before = fitness.terms(q)
    q_start, turns = q, np.zeros(robot.n_joints)
    if ties:
        period = ties[0][1]
        continuous = robot.continuous
        turns[continuous] = 2 * np.pi * np.round((q[period, continuous] - q[0, continuous]) / (2 * np.pi))
        q_start = q.copy()
        for a, _ in ties:
            q_start[a : a + period + 1] = q[: period + 1] + (a // period) * turns if turns.any() else q[: period + 1]
    scene = run.request.scene
    if scene is not None and not scene.empty:
        Q, info = minimise_displacement_clear(robot, q, targets, q_init, robot.lower, robot.upper, scene)
        used = info["solver"]
        inside = True
    else:
        Q, info = minimise_displacement(robot, q_start, targets, q_init, ties=ties, turns=turns)
        used = "sqp"
        inside = np.all((Q >= robot.lower - 1e-12) & (Q <= robot.upper + 1e-12))
    if not inside:
        limited = minimise_displacement_within_limits(
            robot, q_start, targets, q_init, run.lower, run.upper, ties=ties, turns=turns
        )
        Q = np.clip(project_onto_targets(robot, limited, targets), robot.lower, robot.upper)
        for a, b in ties:  # the projection moves tied points identically (a whole turn is the same pose)
            Q[b] = Q[a] + turns
        used = "slsqp (limits active)"
    after = fitness.terms(Q)
    # A cyclic solution may cost more D_j than a drifting one: zero drift is what was asked.
    kept = bool((ties or after["D_j"] <= before["D_j"]) and after["E_e"] <= max(before["E_e"], 1e-12))
    if kept and scene is not None and not scene.empty:
        kept = bool(scene.min_distance(Q).min() >= min(scene.clearance, scene.min_distance(q).min()))
    if not kept:
        Q = q
        after = before
    # Whether every loop ends where it started (whole turns apart on continuous joints): the input, or a
    # solver without the ties (among obstacles), may drift; said in the stage and, with cyclic=True, in the plan.
    held = bool(all(np.abs(Q[b] - Q[a] - turns).max() <= 1e-9 for a, b in ties))
    run.q = Q
    run.stages.append(
        Stage(
            "smooth",
            nfev=int(info["nit"]),
            nit=int(info["nit"]),
            wall_time=time.perf_counter() - start,
            exit_reason=f"{used}: D_j {before['D_j']:.6g} -> {after['D_j']:.6g}"
            + ("" if kept else " (kept the input)")
            + ("" if held else "; the loops' ends are not tied"),
            info={
                "solver": used,
                "violation": info["violation"],
                "D_j_before": float(before["D_j"]),
                "loop_ties": [list(t) for t in ties],
                "loop_ties_held": held,
            },
        )
    )
