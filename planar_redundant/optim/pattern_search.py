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
from dataclasses import dataclass, field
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
_CODES = (_MESH, _STEP, _DECREASE, _ITERATIONS, _EVALUATIONS)  # in the order the tests are checked


__all__ = ["pattern_search"]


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

    Which loop runs: without search step and with consecutive or success polling,
    and numba importable and not switched off (``PLANAR_REDUNDANT_COMPILED=0``), the
    iterations run on compiled poll kernels around ``fun``
    (:mod:`~planar_redundant.optim.ps_compiled`: trial points, counting, acceptance,
    mesh update); otherwise in numpy. Both make the same calls of ``fun`` and give
    the same run (the pattern search draws no random numbers on that path).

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


@dataclass
class _Run:
    """One batched GPS run: the fixed problem (evaluator, box, options, poll set) and the state of its m problems.

    Shapes: ``x (m, n)``; ``f, nfev, nit, mesh, running, why, succeeded, step, decrease (m,)``;
    ``order (m, k)`` the polling order over the ``k`` directions.
    """

    call: Evaluator
    lower: np.ndarray
    upper: np.ndarray
    options: PatternSearchOptions
    rng: np.random.Generator
    max_iterations: int
    max_evaluations: int
    n_search: int
    scale: np.ndarray  # ScaleMesh factors s, (m, n)
    directions: np.ndarray  # poll directions d, (k, n)
    bounded: bool
    x: np.ndarray
    f: np.ndarray
    nfev: np.ndarray
    nit: np.ndarray
    order: np.ndarray
    mesh: np.ndarray
    history: History
    running: np.ndarray = field(init=False)
    why: np.ndarray = field(init=False)  # stop code (_MESH ... _EVALUATIONS), 0 while running
    succeeded: np.ndarray = field(init=False)  # last iteration moved x
    step: np.ndarray = field(init=False)  # |x_k - x_{k-1}|
    decrease: np.ndarray = field(init=False)  # f_{k-1} - f_k
    rows: np.ndarray = field(init=False)  # 0 .. m-1, to pick one trial per problem
    lower3: np.ndarray = field(init=False)  # bounds as (m, 1, n), against trials (m, k, n)
    upper3: np.ndarray = field(init=False)
    all_feasible: np.ndarray = field(init=False)  # (m, k) of True

    def __post_init__(self) -> None:
        m = self.x.shape[0]
        self.rows = np.arange(m)
        self.lower3, self.upper3 = self.lower[:, None, :], self.upper[:, None, :]
        self.all_feasible = np.ones((m, self.directions.shape[0]), dtype=bool)
        self.running = np.ones(m, dtype=bool)
        self.why = np.zeros(m, dtype=np.int64)
        self.succeeded = np.zeros(m, dtype=bool)
        self.step = np.zeros(m)
        self.decrease = np.zeros(m)

    def move(self, mask: np.ndarray, new_x: np.ndarray, new_f: np.ndarray) -> None:
        """Move the problems in ``mask`` to their new points ``new_x (m, n)`` with values ``new_f (m,)``."""
        self.x, self.f, self.step, self.decrease = _move(mask, new_x, new_f, self.x, self.f, self.step, self.decrease)


def _solve(
    call: Evaluator,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    options: PatternSearchOptions,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The iteration loop on ``(m, n)`` arrays; returns the final arrays."""
    run = _start(call, x0, lower, upper, options, rng)
    if _compiled_poll(options):
        from planar_redundant.optim.ps_compiled import solve_compiled

        solve_compiled(run)
        return _final(run)
    while not _converged(run):
        run.nit += run.running
        moved = _search_step(run)
        moved |= _poll_step(run, ~moved)
        _update_mesh(run, moved)
    return _final(run)


def _compiled_poll(options: PatternSearchOptions) -> bool:
    """The iterations may run on the compiled poll (:mod:`~planar_redundant.optim.ps_compiled`): no search
    step, consecutive or success polling, numba enabled (``PLANAR_REDUNDANT_COMPILED`` not "0")."""
    from planar_redundant.optim.ga_compiled import enabled

    return options.search is None and options.polling_order in ("consecutive", "success") and enabled()


def _start(
    call: Evaluator,
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    options: PatternSearchOptions,
    rng: np.random.Generator,
) -> _Run:
    """The run before its first iteration: x0 projected onto the box and evaluated (evaluation 1)."""
    m, n = x0.shape
    max_iterations, max_evaluations, n_search = options.resolve(n)
    x = np.clip(x0, lower, upper)
    f = call(x[:, None, :])[:, 0]
    directions = poll_directions(n, options.poll_method)
    mesh = np.full(m, options.initial_mesh_size)
    history = History(("best", "max_mesh_size"), min(max_iterations, 10_000) + 1)
    history.append(float(f.sum()), float(mesh.max()))
    return _Run(
        call=call,
        lower=lower,
        upper=upper,
        options=options,
        rng=rng,
        max_iterations=max_iterations,
        max_evaluations=max_evaluations,
        n_search=n_search,
        scale=mesh_scale(x, lower, upper) if options.scale_mesh else np.ones((m, n)),
        directions=directions,
        bounded=bool(np.isfinite(lower).any() or np.isfinite(upper).any()),
        x=x,
        f=f,
        nfev=np.ones(m, dtype=np.int64),  # evaluation 1 is x0
        nit=np.zeros(m, dtype=np.int64),
        order=np.tile(np.arange(directions.shape[0]), (m, 1)),
        mesh=mesh,
        history=history,
    )


def _converged(run: _Run) -> bool:
    """Stop the problems that meet a test on the previous iteration's outcome (first true test wins).

    Returns True when no problem is left running.
    """
    options, mesh, nit, nfev = run.options, run.mesh, run.nit, run.nfev
    stops = (mesh < options.mesh_tolerance) | (nit >= run.max_iterations) | (nfev >= run.max_evaluations)
    fine = run.succeeded & (mesh < options.step_tolerance)
    if fine.any():
        stops |= fine & ((run.step < options.step_tolerance) | (run.decrease < options.function_tolerance))
    stops &= run.running
    if not stops.any():
        return False
    tests = (
        mesh < options.mesh_tolerance,
        fine & (run.step < options.step_tolerance),
        fine & (run.decrease < options.function_tolerance),
        nit >= run.max_iterations,
        nfev >= run.max_evaluations,
    )
    run.why = np.where(stops, np.select(tests, _CODES, 0), run.why)
    run.running &= ~stops
    return not run.running.any()


def _search_step(run: _Run) -> np.ndarray:
    """The optional search step (first ``search_iterations`` iterations); returns which problems moved, ``(m,)``."""
    options = run.options
    moved = np.zeros(run.x.shape[0], dtype=bool)
    if options.search is None:
        return moved
    searching = run.running & (run.nit <= options.search_iterations)
    if not searching.any():
        return moved
    x, f = run.x, run.f
    reach_low, reach_high = search_box(x, run.mesh, run.scale, run.lower, run.upper)
    if options.search == "latin_hypercube":
        points = np.clip(latin_hypercube(reach_low, reach_high, run.n_search, run.rng), run.lower3, run.upper3)
        points = np.where(searching[:, None, None], points, x[:, None, :])
        values = run.call(points)
        candidate = np.broadcast_to(searching[:, None], values.shape)
        budget = run.max_evaluations - run.nfev
        found, position, charged = accept_first_or_best(values, candidate, f, budget, options.complete_search)
        run.nfev += charged
        new_x, new_f = points[run.rows, position], values[run.rows, position]
    else:
        call = run.call

        def padded(points: np.ndarray, mask: np.ndarray = searching, here: np.ndarray = x) -> np.ndarray:
            # Problems that are not searching get their current point as trials.
            return call(np.where(mask[:, None, None], points, here[:, None, :]))

        generations = options.search_generations
        new_x, new_f, used = ga_search(padded, x, reach_low, reach_high, run.n_search, generations, run.rng)
        run.nfev += np.where(searching, used, 0)
        found = new_f < f
    moved = searching & found
    run.move(moved, new_x, new_f)
    return moved


def _poll_step(run: _Run, wanted: np.ndarray) -> np.ndarray:
    """Poll around x for the running problems in ``wanted`` (those the search did not move); returns which moved."""
    options, x = run.options, run.x
    polling = run.running & wanted
    if not polling.any():
        return np.zeros(x.shape[0], dtype=bool)
    if options.polling_order == "random":
        run.order = np.argsort(run.rng.random(run.order.shape), axis=1)
    ordered = run.directions[None, :, :] if options.polling_order == "consecutive" else run.directions[run.order]
    # Trial points x + mesh * s * d, shape (m, k, n).
    trials = x[:, None, :] + (run.mesh[:, None] * run.scale)[:, None, :] * ordered
    if run.bounded:
        feasible = ((trials >= run.lower3) & (trials <= run.upper3)).all(axis=2)
        feasible &= polling[:, None]
    elif polling.all():
        feasible = run.all_feasible  # the common case: skip broadcast_to's overhead
    else:
        feasible = np.broadcast_to(polling[:, None], trials.shape[:2])
    # Dropped points (infeasible, or problem not polling) are replaced by x.
    points = trials if feasible.all() else np.where(feasible[:, :, None], trials, x[:, None, :])
    values = run.call(points)
    budget = run.max_evaluations - run.nfev
    accepted, position, charged = accept_first_or_best(values, feasible, run.f, budget, options.complete_poll)
    run.nfev += charged
    if accepted.any():
        run.move(accepted, trials[run.rows, position], values[run.rows, position])
        if options.polling_order == "success":
            move_to_front(run.order, run.rows[accepted], position[accepted])
    return accepted


def _update_mesh(run: _Run, moved: np.ndarray) -> None:
    """Expand the mesh after a success (up to max_mesh_size), contract it after a failure; record the iteration."""
    options, mesh = run.options, run.mesh
    grown = np.minimum(mesh * options.expansion_factor, options.max_mesh_size)
    run.mesh = np.where(run.running, np.where(moved, grown, mesh * options.contraction_factor), mesh)
    run.step = np.where(moved, run.step, 0.0)
    run.decrease = np.where(moved, run.decrease, 0.0)
    run.succeeded = moved
    run.history.append(float(run.f.sum()), float(np.where(run.running, run.mesh, 0.0).max()))


def _final(run: _Run) -> dict[str, Any]:
    """The arrays :func:`_result` reads."""
    options = run.options
    return {
        "x": run.x,
        "fun": run.f,
        "nfev": run.nfev,
        "nit": run.nit,
        "why": run.why,
        "mesh_size": run.mesh,
        "history": run.history.to_dict(),
        "limits": (run.max_iterations, run.max_evaluations),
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
    summary = "; ".join(
        f"{count} x {_reason(code, limits, tolerance)} (exit {0 if code >= _ITERATIONS else code})"
        for code, count in sorted(counts.items())
    )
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
