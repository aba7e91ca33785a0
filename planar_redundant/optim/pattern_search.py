"""Generalized pattern search (MATLAB's ``patternsearch`` with the GPS poll), batched.

One iteration, for every problem still running::

    converged? (mesh small, see pattern_search)  or budget spent  -> stop
    search step (optional; first search_iterations iterations)
    poll: x + mesh * s * d for each direction d   (skipped if the search improved)
    success -> mesh = min(max_mesh_size, expansion * mesh)
    failure -> mesh = contraction * mesh

m independent problems of the same size are solved together: every call of
the objective carries all m problems (one call per poll or search step), and
each problem has its own point, mesh size, polling order, counters and exit
flag. A problem that has stopped gets its current point repeated as trial
points; those values are ignored and not counted.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError
from planar_redundant.optim._rng import SeedLike, as_generator
from planar_redundant.optim.bounds import as_box
from planar_redundant.optim.objective import Objective, evaluate
from planar_redundant.optim.pattern_search_options import PatternSearchOptions
from planar_redundant.optim.poll import accept_first_or_best, mesh_scale, move_to_front, poll_directions
from planar_redundant.optim.result import PATTERN_SEARCH_EXIT_FLAGS, History, PatternSearchResult
from planar_redundant.optim.search import ga_search, latin_hypercube, search_box

Evaluator = Callable[[np.ndarray], np.ndarray]

# Why a problem stopped: its exit flag, plus which budget ran out for flag 0.
_MESH, _STEP, _DECREASE, _ITERATIONS, _EVALUATIONS = 1, 2, 3, 10, 11


def pattern_search(
    fun: Objective,
    x0: Any,
    lower: Any = None,
    upper: Any = None,
    options: PatternSearchOptions | None = None,
    *,
    seed: SeedLike = None,
) -> PatternSearchResult:
    """Minimise ``fun`` from ``x0`` by generalized pattern search, within bounds.

    Single problem: ``x0`` of shape ``(n,)`` and ``fun: (k, n) -> (k,)``, called
    once per poll on its ``k`` trial points. Batched problems: ``x0`` of shape
    ``(m, n)`` and ``fun: (m, k, n) -> (m, k)``.

    Polling (``options.complete_poll``): the whole poll set is evaluated in one
    vectorized call, but evaluations are counted and a point accepted as
    MATLAB's sequential poll would: a complete poll charges every feasible
    point and moves to the best one if it is strictly better; an opportunistic
    poll moves to the first strictly better point in polling order and charges
    only the points up to it. So ``nfev`` equals MATLAB's count: evaluation 1
    is ``x0``, and an opportunistic first iteration that succeeds on its second
    direction leaves ``nfev == 3``.

    Stopping, checked at the start of each iteration, in this order (MATLAB's
    documented rules), with ``dx`` and ``df`` the step and the decrease of f of
    the previous iteration:

    * ``mesh < mesh_tolerance``: exit flag 1;
    * the previous iteration moved x, ``|dx| < step_tolerance`` and
      ``mesh < step_tolerance``: exit flag 2;
    * the previous iteration moved x, ``df < function_tolerance`` and
      ``mesh < step_tolerance``: exit flag 3;
    * ``max_iterations`` or ``max_function_evaluations`` reached: exit flag 0.

    With the default, equal tolerances this is the notes' rule "mesh below
    mesh_tolerance and (small change in f or in x)"; flags 2 and 3 occur only
    when ``step_tolerance > mesh_tolerance``. To refine to a mesh of 1e-12,
    lower ``step_tolerance`` (and ``function_tolerance``) too, as in MATLAB.

    Bounds: trial points outside ``[lower, upper]`` are dropped (not clipped,
    not evaluated, not counted: the objective sees the current point in their
    place). An infeasible ``x0`` is projected onto the bounds first, as MATLAB
    does. Infinite bounds are allowed; ScaleMesh then uses the rule for
    unbounded problems (:func:`~planar_redundant.optim.poll.mesh_scale`).
    ``NaN`` objective values count as ``+inf``. The result is never worse than
    the (projected) start point.

    Deliberate differences from MATLAB: no mesh accelerator, no mesh rotation,
    no time limit; the change in x and f are absolute; see also
    :mod:`~planar_redundant.optim.search` for the search region.

    Args:
        fun: Batched objective (see above).
        x0: Start point(s), ``(n,)`` or ``(m, n)``, finite.
        lower, upper: Bounds, ``(n,)`` or (batched) ``(m, n)``; entries may be
            +-inf; ``None`` means unbounded on that side.
        options: GPS options; ``PatternSearchOptions()`` (MATLAB defaults) if omitted.
        seed: ``int``, ``numpy.random.Generator`` or ``None`` (used only by
            ``polling_order="random"`` and the search step).

    Returns:
        :class:`~planar_redundant.optim.PatternSearchResult`. Single problem:
        scalars and ``x`` of shape ``(n,)``. Batched: ``x (m, n)``, and arrays
        ``fun, nfev, nit, exit_flag, success, mesh_size`` of shape ``(m,)``, with
        one summary ``message``. ``history`` has ``"best"`` (sum of f over the
        problems) and ``"max_mesh_size"`` per iteration.

    Raises:
        OptionsError: Bad options, seed, ``x0`` or bounds (shape, NaN, crossed).
        ObjectiveError: ``fun`` returned the wrong shape or non-numbers.
    """
    if options is None:
        options = PatternSearchOptions()
    if not isinstance(options, PatternSearchOptions):
        raise OptionsError("options", options, "a PatternSearchOptions instance")
    try:
        start = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError("x0", x0, "an array of real numbers of shape (n,) or (m, n)") from None
    if start.ndim not in (1, 2) or start.size == 0:
        raise OptionsError("x0", start, f"shape (n,) or (m, n) with m, n >= 1, got shape {start.shape}")
    if not np.isfinite(start).all():
        raise OptionsError("x0", start, "finite entries")
    rng = as_generator(seed)

    if start.ndim == 1:
        low, high = as_box(lower, upper, start.shape, require_finite=False)

        def single(points: np.ndarray) -> np.ndarray:
            return evaluate(fun, points[0], (points.shape[1],))[None, :]

        solved = _solve(single, start[None, :], low[None, :], high[None, :], options, rng)
        return _result(solved, batched=False)
    low, high = as_box(lower, upper, start.shape, require_finite=False)

    def batched(points: np.ndarray) -> np.ndarray:
        return evaluate(fun, points, points.shape[:2])

    return _result(_solve(batched, start, low, high, options, rng), batched=True)


def _solve(
    call: Evaluator,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    options: PatternSearchOptions,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The iteration loop on ``(m, n)`` arrays; returns the final arrays."""
    m, n = x0.shape
    max_iterations, max_evaluations, n_search = options.resolve(n)
    rows = np.arange(m)
    x = np.clip(x0, lower, upper)
    f = call(x[:, None, :])[:, 0]
    nfev = np.ones(m, dtype=np.int64)  # evaluation 1 is x0
    nit = np.zeros(m, dtype=np.int64)
    scale = mesh_scale(x, lower, upper) if options.scale_mesh else np.ones((m, n))
    directions = poll_directions(n, options.poll_method)
    order = np.tile(np.arange(directions.shape[0]), (m, 1))
    mesh = np.full(m, options.initial_mesh_size)
    running = np.ones(m, dtype=bool)
    why = np.zeros(m, dtype=np.int64)
    succeeded = np.zeros(m, dtype=bool)  # last iteration moved x
    step = np.zeros(m)  # |x_k - x_{k-1}|
    decrease = np.zeros(m)  # f_{k-1} - f_k
    history = History(("best", "max_mesh_size"), min(max_iterations, 10_000) + 1)
    history.append(float(f.sum()), float(mesh.max()))
    bounded = bool(np.isfinite(lower).any() or np.isfinite(upper).any())
    lower3, upper3 = lower[:, None, :], upper[:, None, :]
    codes = (_MESH, _STEP, _DECREASE, _ITERATIONS, _EVALUATIONS)
    all_feasible = np.ones((m, directions.shape[0]), dtype=bool)

    while True:
        # 1. Convergence, from the previous iteration's outcome (first true test wins).
        stops = (mesh < options.mesh_tolerance) | (nit >= max_iterations) | (nfev >= max_evaluations)
        fine = succeeded & (mesh < options.step_tolerance)
        if fine.any():
            stops |= fine & ((step < options.step_tolerance) | (decrease < options.function_tolerance))
        stops &= running
        if stops.any():
            tests = (
                mesh < options.mesh_tolerance,
                fine & (step < options.step_tolerance),
                fine & (decrease < options.function_tolerance),
                nit >= max_iterations,
                nfev >= max_evaluations,
            )
            why = np.where(stops, np.select(tests, codes, 0), why)
            running &= ~stops
            if not running.any():
                break
        nit += running
        moved = np.zeros(m, dtype=bool)

        # 2. Search step.
        if options.search is not None:
            searching = running & (nit <= options.search_iterations)
            if searching.any():
                reach_low, reach_high = search_box(x, mesh, scale, lower, upper)
                if options.search == "latin_hypercube":
                    points = np.clip(latin_hypercube(reach_low, reach_high, n_search, rng), lower3, upper3)
                    points = np.where(searching[:, None, None], points, x[:, None, :])
                    values = call(points)
                    candidate = np.broadcast_to(searching[:, None], values.shape)
                    found, position, charged = accept_first_or_best(values, candidate, f, max_evaluations - nfev, options.complete_search)
                    nfev += charged
                    new_x, new_f = points[rows, position], values[rows, position]
                else:

                    def padded(points: np.ndarray, mask: np.ndarray = searching, here: np.ndarray = x) -> np.ndarray:
                        # Problems that are not searching get their current point as trials.
                        return call(np.where(mask[:, None, None], points, here[:, None, :]))

                    new_x, new_f, used = ga_search(padded, x, reach_low, reach_high, n_search, options.search_generations, rng)
                    nfev += np.where(searching, used, 0)
                    found = new_f < f
                moved = searching & found
                x, f, step, decrease = _move(moved, new_x, new_f, x, f, step, decrease)

        # 3. Poll around x, for problems whose search did not improve.
        polling = running & ~moved
        if polling.any():
            if options.polling_order == "random":
                order = np.argsort(rng.random(order.shape), axis=1)
            ordered = directions[None, :, :] if options.polling_order == "consecutive" else directions[order]
            # Trial points x + mesh * s * d, shape (m, k, n).
            trials = x[:, None, :] + (mesh[:, None] * scale)[:, None, :] * ordered
            if bounded:
                feasible = ((trials >= lower3) & (trials <= upper3)).all(axis=2)
                feasible &= polling[:, None]
            elif polling.all():
                feasible = all_feasible  # the common case: skip broadcast_to's overhead
            else:
                feasible = np.broadcast_to(polling[:, None], trials.shape[:2])
            # Dropped points (infeasible, or problem not polling) are replaced by x.
            points = trials if feasible.all() else np.where(feasible[:, :, None], trials, x[:, None, :])
            values = call(points)
            accepted, position, charged = accept_first_or_best(values, feasible, f, max_evaluations - nfev, options.complete_poll)
            nfev += charged
            if accepted.any():
                x, f, step, decrease = _move(accepted, trials[rows, position], values[rows, position], x, f, step, decrease)
                if options.polling_order == "success":
                    move_to_front(order, rows[accepted], position[accepted])
                moved |= accepted

        # 4. Mesh update: expand after a success, contract after a failure.
        grown = np.minimum(mesh * options.expansion_factor, options.max_mesh_size)
        mesh = np.where(running, np.where(moved, grown, mesh * options.contraction_factor), mesh)
        step = np.where(moved, step, 0.0)
        decrease = np.where(moved, decrease, 0.0)
        succeeded = moved
        history.append(float(f.sum()), float(np.where(running, mesh, 0.0).max()))

    return {
        "x": x,
        "fun": f,
        "nfev": nfev,
        "nit": nit,
        "why": why,
        "mesh_size": mesh,
        "history": history.to_dict(),
        "limits": (max_iterations, max_evaluations),
        "tolerances": {
            _MESH: options.mesh_tolerance,
            _STEP: options.step_tolerance,
            _DECREASE: options.function_tolerance,
        },
    }


def _move(
    mask: np.ndarray,
    new_x: np.ndarray,
    new_f: np.ndarray,
    x: np.ndarray,
    f: np.ndarray,
    step: np.ndarray,
    decrease: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(x, f, step, decrease)`` after moving the problems in ``mask`` to their new points."""
    delta = new_x - x
    step = np.where(mask, np.sqrt(np.einsum("ij,ij->i", delta, delta)), step)
    with np.errstate(invalid="ignore"):  # inf - inf in rows that do not move (masked out)
        decrease = np.where(mask, f - new_f, decrease)
    return np.where(mask[:, None], new_x, x), np.where(mask, new_f, f), step, decrease


def _reason(code: int, limits: tuple[int, int], tolerances: dict[int, float]) -> str:
    if code == _ITERATIONS:
        return f"max_iterations ({limits[0]}) reached"
    if code == _EVALUATIONS:
        return f"max_function_evaluations ({limits[1]}) reached"
    return f"{PATTERN_SEARCH_EXIT_FLAGS[code]} ({tolerances[code]:g})"


def _result(solved: dict[str, Any], *, batched: bool) -> PatternSearchResult:
    why = solved["why"]
    exit_flag = np.where(why >= _ITERATIONS, 0, why)
    limits, tolerance = solved["limits"], solved["tolerances"]
    if not batched:
        flag = int(exit_flag[0])
        return PatternSearchResult(
            x=solved["x"][0],
            fun=float(solved["fun"][0]),
            nfev=int(solved["nfev"][0]),
            nit=int(solved["nit"][0]),
            exit_flag=flag,
            message=_reason(int(why[0]), limits, tolerance),
            success=flag > 0,
            history=solved["history"],
            mesh_size=float(solved["mesh_size"][0]),
        )
    counts = Counter(int(code) for code in why)
    summary = "; ".join(f"{count} x {_reason(code, limits, tolerance)} (exit {0 if code >= _ITERATIONS else code})" for code, count in sorted(counts.items()))
    return PatternSearchResult(
        x=solved["x"],
        fun=solved["fun"],
        nfev=solved["nfev"],
        nit=solved["nit"],
        exit_flag=exit_flag,
        message=f"{why.shape[0]} problems: {summary}",
        success=exit_flag > 0,
        history=solved["history"],
        mesh_size=solved["mesh_size"],
    )
