"""Pattern search on compiled poll kernels around a Python objective (issue 15).

:func:`~planar_redundant.optim.pattern_search` runs here when there is no search step,
the polling order is consecutive or success (no random numbers) and
:func:`~planar_redundant.optim.ga_compiled.enabled` says numba may be used. The
iteration loop stays in Python, because the objective is a Python callable; each
iteration of the ``m`` problems is::

    ps_poll:   the stopping tests (gps_stop_all), then the trial points
               x + (mesh s) d in polling order, dropped ones (outside the box, or
               problem stopped) replaced by x               (one kernel call)
    F(trials)  on all (m, k, n) points at once            (one call of the objective)
    ps_accept: MATLAB's counting and acceptance (gps_accept), the move, the
               success order, the mesh update               (one kernel call)

instead of the ~40 small numpy calls of :func:`~planar_redundant.optim.pattern_search._solve`.
The operations are those of the numpy engine, in the same order on the same numbers,
so the run is the numpy engine's: same points, values, counts, meshes and messages
(tests/test_ps_compiled.py). The one quantity computed another way is the step length
``|x_k - x_{k-1}|`` (a sequential sum here, numpy's einsum there): it enters only the
step test ``|dx| < step_tolerance`` and could flip it only at a tie within round-off.

Imports numba: import this module only when ``ga_compiled.enabled()``.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from planar_redundant.optim._kernels import gps_accept, gps_move, gps_stop_all, gps_trials
from planar_redundant.optim.ga_compiled import c_array

__all__ = ["ps_accept", "ps_poll", "solve_compiled"]

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def ps_poll(
    x: np.ndarray,
    mesh: np.ndarray,
    scale: np.ndarray,
    directions: np.ndarray,
    order: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    running: np.ndarray,
    succeeded: np.ndarray,
    step: np.ndarray,
    decrease: np.ndarray,
    nit: np.ndarray,
    nfev: np.ndarray,
    why: np.ndarray,
    tolerances: np.ndarray,
    limits: np.ndarray,
    points: np.ndarray,
    feasible: np.ndarray,
) -> bool:
    """``pattern_search._converged``, ``nit += running`` and the trial points of ``_poll_step``.

    Stops the running problems whose test holds (``why`` their code, ``running`` False);
    returns whether any problem is left. Then, for each running problem, ``nit += 1`` and
    ``points[p, j] = x_p + (mesh_p s_p) d_{order[p, j]}``, ``feasible[p, j]`` whether it is
    inside the box; stopped problems get ``x_p`` as every trial and ``feasible`` False.
    ``tolerances = [mesh, step, function]``, ``limits = [max_iterations, max_evaluations]``.
    """
    m, k, n = points.shape
    alive = gps_stop_all(
        mesh,
        succeeded,
        step,
        decrease,
        nit,
        nfev,
        tolerances[0],
        tolerances[1],
        tolerances[2],
        limits[0],
        limits[1],
        running,
        why,
    )
    if not alive:
        return False
    for p in range(m):
        if not running[p]:
            for j in range(k):
                feasible[p, j] = False
                for c in range(n):
                    points[p, j, c] = x[p, c]
            continue
        nit[p] += 1
        gps_trials(x, p, mesh[p], scale, directions, order, lower, upper, points[p], feasible[p])
        for j in range(k):
            if not feasible[p, j]:  # a dropped trial: the objective sees x in its place
                for c in range(n):
                    points[p, j, c] = x[p, c]
    return True


@_jit
def ps_accept(
    values: np.ndarray,
    feasible: np.ndarray,
    points: np.ndarray,
    x: np.ndarray,
    f: np.ndarray,
    mesh: np.ndarray,
    order: np.ndarray,
    running: np.ndarray,
    succeeded: np.ndarray,
    step: np.ndarray,
    decrease: np.ndarray,
    nfev: np.ndarray,
    factors: np.ndarray,
    max_evaluations: int,
    complete: bool,
    success_order: bool,
) -> None:
    """``accept_first_or_best``, the move, ``move_to_front`` and ``_update_mesh`` of one iteration.

    ``values (m, k)`` the objective on the trial ``points (m, k, n)`` of :func:`ps_poll`
    (NaN already +inf); ``factors = [expansion, contraction, max_mesh_size]``.
    """
    m = x.shape[0]
    for p in range(m):
        if not running[p]:
            succeeded[p] = False
            step[p] = 0.0
            decrease[p] = 0.0
            continue
        success, position, charged = gps_accept(values[p], feasible[p], f[p], max_evaluations - nfev[p], complete)
        nfev[p] += charged
        gps_move(
            p,
            success,
            points[p, position],
            values[p, position],
            position,
            x,
            f,
            mesh,
            order,
            succeeded,
            step,
            decrease,
            factors[0],
            factors[1],
            factors[2],
            success_order,
        )


def solve_compiled(run: Any) -> None:
    """Run the iterations of ``run`` (a started ``pattern_search._Run``) to the end, on the kernels; updates ``run``.

    ``run.call`` evaluates ``(m, k, n)`` points to ``(m, k)`` values (NaN as +inf).
    """
    poll: Any = ps_poll  # numba's Dispatcher stubs do not know the kernels' signatures
    accept: Any = ps_accept
    options = run.options
    x, f, mesh, scale = c_array(run.x), c_array(run.f), c_array(run.mesh), c_array(run.scale)
    lower, upper = c_array(np.broadcast_to(run.lower, x.shape)), c_array(np.broadcast_to(run.upper, x.shape))
    directions, order = c_array(run.directions), c_array(run.order, np.int64)
    running, succeeded = c_array(run.running, np.bool_), c_array(run.succeeded, np.bool_)
    step, decrease = c_array(run.step), c_array(run.decrease)
    nit, nfev, why = c_array(run.nit, np.int64), c_array(run.nfev, np.int64), c_array(run.why, np.int64)
    tolerances = np.array([options.mesh_tolerance, options.step_tolerance, options.function_tolerance])
    limits = np.array([run.max_iterations, run.max_evaluations], dtype=np.int64)
    factors = np.array([options.expansion_factor, options.contraction_factor, options.max_mesh_size])
    m, n = x.shape
    k = directions.shape[0]
    feasible = np.empty((m, k), dtype=np.bool_)
    complete, success_order = bool(options.complete_poll), options.polling_order == "success"
    call, history = run.call, run.history
    while True:
        points = np.empty((m, k, n))  # a fresh array per call, as the numpy engine passes
        if not poll(
            x, mesh, scale, directions, order, lower, upper, running, succeeded, step, decrease, nit, nfev, why,
            tolerances, limits, points, feasible,
        ):  # fmt: skip
            break
        values = np.ascontiguousarray(call(points), dtype=float)
        accept(
            values, feasible, points, x, f, mesh, order, running, succeeded, step, decrease, nfev,
            factors, run.max_evaluations, complete, success_order,
        )  # fmt: skip
        # _update_mesh's record, with numpy's sum and max as there.
        history.append(float(f.sum()), float(np.where(running, mesh, 0.0).max()))
    run.x, run.f, run.mesh, run.nit, run.nfev, run.why = x, f, mesh, nit, nfev, why
    run.running, run.succeeded, run.step, run.decrease, run.order = running, succeeded, step, decrease, order
