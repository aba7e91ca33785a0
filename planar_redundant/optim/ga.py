"""The genetic algorithm's public entry point: validation, then engine, then hybrid."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError
from planar_redundant.optim._rng import SeedLike, as_generator
from planar_redundant.optim.bounds import as_box
from planar_redundant.optim.ga_compiled import run_ga_compiled, supported
from planar_redundant.optim.ga_engine import Callback, run_ga
from planar_redundant.optim.ga_options import GAOptions
from planar_redundant.optim.objective import Objective
from planar_redundant.optim.pattern_search import pattern_search
from planar_redundant.optim.pattern_search_options import PatternSearchOptions
from planar_redundant.optim.result import GAResult

__all__ = ["ga"]


def ga(
    fun: Objective,
    lower: Any,
    upper: Any,
    options: GAOptions | None = None,
    *,
    seed: SeedLike = None,
    initial_population: Any = None,
    callback: Callback | None = None,
    hybrid: PatternSearchOptions | None = None,
) -> GAResult:
    """Minimise ``fun`` over the box ``[lower, upper]`` with MATLAB's real-coded GA.

    Each generation: rank (or proportional) fitness scaling, stochastic uniform
    (or roulette / tournament) selection, elites, scattered (or heuristic /
    arithmetic) crossover and Gaussian mutation with shrinking spread, as in
    MATLAB's ``ga`` (see the operator modules for the formulas). Subpopulations
    (``population_size`` a tuple) migrate every ``migration_interval`` generations.

    Deliberate differences from MATLAB:

    * Individuals never leave the bounds: crossover children and mutants that
      fall outside are mirrored back in and clipped
      (:func:`~planar_redundant.optim.bounds.reflect_into_bounds`). MATLAB's
      Gaussian mutation does not enforce bounds.
    * All subpopulations are scored in one call per generation (MATLAB calls the
      fitness once per subpopulation); elites are not re-scored, as in MATLAB.
    * ``res.x`` is the best individual ever evaluated; it equals MATLAB's (best of
      the final population) whenever ``elite_count >= 1``.
    * ``NaN`` scores count as ``+inf``.

    Which engine runs: with the operators the compiled kernels implement (rank
    scaling, stochastic uniform selection, scattered crossover, one population;
    any time limit), and numba importable and not switched off by the environment
    variable ``PLANAR_REDUNDANT_COMPILED=0``, each generation is bred by the
    compiled operators of :mod:`planar_redundant.optim._kernels` around ``fun``
    (:mod:`planar_redundant.optim.ga_compiled`), each generation's random numbers
    drawn in the kernel from the run's numpy Generator; otherwise by the numpy engine
    (:mod:`planar_redundant.optim.ga_engine`). Both call ``fun`` the same way and
    give the same kind of result, but draw different streams: for one seed the two
    give different, equally valid, runs (each one bit for bit per seed).

    Args:
        fun: Objective, ``(m, n) -> (m,)``, called once per generation on all
            children (``m = P - elites``) and once on the initial population.
        lower, upper: Finite bounds, shape ``(n,)``, ``lower <= upper``. They are
            also the initial range of creation and of the mutation spread.
        options: GA options; ``GAOptions()`` (MATLAB's defaults) if omitted.
        seed: ``int``, ``numpy.random.Generator`` or ``None``. One seed gives
            bit-identical runs; numpy's global RNG is never used.
        initial_population: Optional ``(k, n)`` array, ``k <= P``, inside the
            bounds: the first ``k`` individuals; the rest are created uniformly.
        callback: ``callback(state: GAState) -> bool | None`` after every
            generation; returning ``True`` stops the run (exit flag -1).
        hybrid: If given, pattern search with these options is run from the GA's
            best point with the same bounds (MATLAB's HybridFcn); its point is
            kept only if strictly better. ``res.hybrid`` holds its result and
            ``res.nfev`` includes its evaluations.

    Returns:
        :class:`~planar_redundant.optim.GAResult`; ``history["best"]`` and
        ``history["mean"]`` have one entry per generation plus the initial one.

    Raises:
        OptionsError: Bad options, bounds (shape, NaN, infinite, crossed), seed,
            initial population, callback or hybrid.
        ObjectiveError: ``fun`` returned the wrong shape or non-numbers.
    """
    if options is None:
        options = GAOptions()
    if not isinstance(options, GAOptions):
        raise OptionsError("options", options, "a GAOptions instance")
    if hybrid is not None and not isinstance(hybrid, PatternSearchOptions):
        raise OptionsError("hybrid", hybrid, "a PatternSearchOptions instance or None")
    if callback is not None and not callable(callback):
        raise OptionsError("callback", callback, "a callable or None")
    n = _dimension(lower)
    low, high = as_box(lower, upper, (n,), require_finite=True)
    resolved = options.resolve(n)
    initial = _initial_population(initial_population, sum(resolved.sizes), low, high)
    rng = as_generator(seed)

    if supported(options, resolved):
        result = run_ga_compiled(fun, low, high, options, rng, initial, callback)
    else:
        count = len(resolved.sizes)
        result = run_ga(
            fun, np.tile(low, (count, 1)), np.tile(high, (count, 1)), options, resolved, rng, initial, callback
        )
    if hybrid is None:
        return result
    refined = pattern_search(fun, result.x, low, high, hybrid, seed=rng)
    nfev = result.nfev + int(refined.nfev)
    if refined.fun < result.fun:
        message = f"{result.message}; hybrid pattern search improved f to {refined.fun:.6g} ({refined.message})"
        return replace(
            result, x=refined.x, fun=refined.fun, nfev=nfev, message=message, hybrid=refined, hybrid_accepted=True
        )
    message = f"{result.message}; hybrid pattern search did not improve ({refined.message})"
    return replace(result, nfev=nfev, message=message, hybrid=refined)


def _dimension(lower: Any) -> int:
    shape = np.shape(lower) if lower is not None else None
    if shape is None or len(shape) != 1 or shape[0] < 1:
        raise OptionsError("lower", lower, f"finite bounds of shape (n,) with n >= 1, got shape {shape}")
    return int(shape[0])


def _initial_population(value: Any, total: int, lower: np.ndarray, upper: np.ndarray) -> np.ndarray | None:
    if value is None:
        return None
    n = lower.shape[0]
    try:
        population = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError("initial_population", value, f"an array of real numbers of shape (k, {n})") from None
    if population.ndim != 2 or population.shape[1] != n or not 1 <= population.shape[0] <= total:
        raise OptionsError(
            "initial_population", population, f"shape (k, {n}) with 1 <= k <= {total}, got shape {population.shape}"
        )
    if not np.isfinite(population).all():
        raise OptionsError("initial_population", population, "finite entries")
    outside = (population < lower) | (population > upper)
    if outside.any():
        row, col = (int(i) for i in np.argwhere(outside)[0])
        raise OptionsError(
            "initial_population",
            population,
            f"individuals inside the bounds (row {row}, variable {col}: {population[row, col]:g} not in [{lower[col]:g}, {upper[col]:g}])",
        )
    return population
