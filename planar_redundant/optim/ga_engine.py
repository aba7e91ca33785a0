"""The generation loop of the genetic algorithm (MATLAB's gaunc / stepGA).

One generation of a (sub)population of size ``P`` with ``E`` elites::

    scores --scaling--> expectations --selection--> n_parents parent indices
          --shuffle--> [ 2 * n_xover crossover parents | n_mutants mutation parents ]
    next = [ E elites (best raw scores) ; n_xover crossover children ; n_mutants mutants ]

Children are repaired into the bounds (see :func:`reflect_into_bounds`) and all
children of all subpopulations are scored in one call of the objective; elites
keep their scores (MATLAB does not re-evaluate them either).

This module is the engine shared by :func:`~planar_redundant.optim.ga` and the
GA search step of pattern search; it takes already validated inputs.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planar_redundant.optim.bounds import reflect_into_bounds
from planar_redundant.optim.crossover import arithmetic_crossover, heuristic_crossover, scattered_crossover
from planar_redundant.optim.ga_options import GAOptions, ResolvedGA
from planar_redundant.optim.mutation import gaussian_mutation, gaussian_mutation_sigma
from planar_redundant.optim.objective import Objective, evaluate
from planar_redundant.optim.population import migrate, uniform_creation
from planar_redundant.optim.result import GA_EXIT_FLAGS, GAResult, GAState, History
from planar_redundant.optim.scaling import proportional_scaling, rank_scaling
from planar_redundant.optim.selection import (
    roulette_selection,
    stochastic_uniform_selection,
    tournament_selection,
)

__all__ = ["Callback", "random_bits", "run_ga"]

Callback = Callable[[GAState], "bool | None"]


@dataclass(frozen=True)
class _Block:
    """One subpopulation: its rows, counts and bounds."""

    start: int
    stop: int
    elites: int
    n_xover: int
    n_mutants: int
    lower: np.ndarray
    upper: np.ndarray

    @property
    def size(self) -> int:
        return self.stop - self.start

    @property
    def n_parents(self) -> int:
        return 2 * self.n_xover + self.n_mutants


@dataclass(frozen=True)
class _Layout:
    """Where the subpopulations sit in the population: ``total`` rows, ``blocks`` in order, child rows."""

    total: int
    blocks: list[_Block]
    child_rows: slice | np.ndarray  # rows that hold children (not elites): scored in one call per generation
    n_children: int


@dataclass
class _Run:
    """The state of one GA run between generations.

    ``population (R, n)`` and ``scores (R,)`` are the current generation; ``spare_*``
    the buffers the next one is written into (ping-pong). ``best_x (n,)``, ``best_f``
    the best point ever seen; ``best_now`` the best score of the current generation.
    """

    population: np.ndarray
    scores: np.ndarray
    spare_population: np.ndarray
    spare_scores: np.ndarray
    nfev: int
    history: History
    best_now: float
    best_x: np.ndarray
    best_f: float
    started: float  # time.perf_counter() at the start [s]
    generation: int = 0
    last_improvement: int = 0
    index: int = 0  # row of the current generation's best


def run_ga(
    fun: Objective,
    lower: np.ndarray,
    upper: np.ndarray,
    options: GAOptions,
    resolved: ResolvedGA,
    rng: np.random.Generator,
    initial_population: np.ndarray | None = None,
    callback: Callback | None = None,
) -> GAResult:
    """Run the GA on validated inputs.

    Args:
        fun: Objective ``(R, n) -> (R,)``; rows are ordered subpopulation by subpopulation.
        lower, upper: Finite bounds per subpopulation, shape ``(S, n)``.
        options: The options (operators, tolerances).
        resolved: ``options.resolve(n)`` (possibly with other sizes, for the GA search).
        rng: The run's generator.
        initial_population: Optional first rows of the population, shape ``(k, n)``,
            inside the bounds; the remaining rows are created uniformly.
        callback: Called after each generation with a :class:`GAState`; returning
            ``True`` stops the run (exit flag -1).

    Returns:
        The result, without hybrid step.
    """
    started = time.perf_counter()
    layout = _layout(lower, upper, resolved)
    run = _initial(fun, layout, lower, upper, resolved, rng, initial_population, started)
    outcome: tuple[int, str] | None = None
    while outcome is None:
        _next_generation(run, fun, layout, options, resolved, rng)
        _record(run)
        outcome = _stop(run, options, resolved.max_generations, callback)
    exit_flag, message = outcome
    return GAResult(
        x=run.best_x,
        fun=run.best_f,
        nfev=run.nfev,
        nit=run.generation,
        exit_flag=exit_flag,
        message=message,
        success=exit_flag > 0,
        history=run.history.to_dict(),
        population=run.population,
        scores=run.scores,
    )


def _layout(lower: np.ndarray, upper: np.ndarray, resolved: ResolvedGA) -> _Layout:
    """The subpopulation blocks (bounds ``(S, n)``, sizes from ``resolved``) and the rows of their children."""
    offsets = np.concatenate(([0], np.cumsum(resolved.sizes)))
    total = int(offsets[-1])
    blocks = [
        _Block(int(offsets[i]), int(offsets[i + 1]), e, x, m, lower[i], upper[i])
        for i, (e, x, m) in enumerate(zip(resolved.elites, resolved.n_xover, resolved.n_mutants, strict=True))
    ]
    if len(blocks) == 1:
        return _Layout(total, blocks, slice(blocks[0].elites, total), total - blocks[0].elites)
    child_rows = np.concatenate([np.arange(b.start + b.elites, b.stop) for b in blocks])
    return _Layout(total, blocks, child_rows, child_rows.shape[0])


def _initial(
    fun: Objective,
    layout: _Layout,
    lower: np.ndarray,
    upper: np.ndarray,
    resolved: ResolvedGA,
    rng: np.random.Generator,
    initial_population: np.ndarray | None,
    started: float,
) -> _Run:
    """Generation 0: uniform in each block's box (first rows from ``initial_population``), scored."""
    total, n = layout.total, lower.shape[1]
    row_lower = np.repeat(lower, resolved.sizes, axis=0)
    row_upper = np.repeat(upper, resolved.sizes, axis=0)
    population = uniform_creation(row_lower, row_upper, rng.random((total, n)))
    if initial_population is not None:
        population[: initial_population.shape[0]] = initial_population
    scores = evaluate(fun, population, (total,))
    history = History(("best", "mean"), min(resolved.max_generations, 100_000) + 1)
    best_now = float(scores.min())
    history.append(best_now, float(scores.sum()) / total)
    best_index = int(np.argmin(scores))
    return _Run(
        population=population,
        scores=scores,
        spare_population=np.empty_like(population),
        spare_scores=np.empty_like(scores),
        nfev=total,
        history=history,
        best_now=best_now,
        best_x=population[best_index].copy(),
        best_f=float(scores[best_index]),
        started=started,
    )


def _next_generation(
    run: _Run, fun: Objective, layout: _Layout, options: GAOptions, resolved: ResolvedGA, rng: np.random.Generator
) -> None:
    """Breed every block into the spare buffers, score the children in one call, swap, and migrate when due."""
    run.generation += 1
    for block in layout.blocks:
        _breed(
            block,
            run.population,
            run.scores,
            run.spare_population,
            run.spare_scores,
            run.generation,
            resolved.max_generations,
            options,
            rng,
        )
    run.spare_scores[layout.child_rows] = evaluate(fun, run.spare_population[layout.child_rows], (layout.n_children,))
    run.nfev += layout.n_children
    run.population, run.spare_population = run.spare_population, run.population
    run.scores, run.spare_scores = run.spare_scores, run.scores
    if len(layout.blocks) > 1 and run.generation % options.migration_interval == 0:
        migrate(run.population, run.scores, resolved.sizes, options.migration_fraction, options.migration_direction)


def _record(run: _Run) -> None:
    """History, last improvement and best ever after a generation."""
    run.index = int(np.argmin(run.scores))
    previous, run.best_now = run.best_now, float(run.scores[run.index])
    run.history.append(run.best_now, float(run.scores.sum()) / run.scores.shape[0])
    if run.best_now < previous:
        run.last_improvement = run.generation
    if run.best_now < run.best_f:
        # Track the best ever seen: with elite_count = 0 MATLAB can lose it.
        run.best_x, run.best_f = run.population[run.index].copy(), run.best_now


def _stop(run: _Run, options: GAOptions, max_generations: int, callback: Callback | None) -> tuple[int, str] | None:
    """The callback's verdict, then MATLAB's stopping tests: ``(exit_flag, message)``, or ``None`` to go on."""
    elapsed = time.perf_counter() - run.started
    if callback is not None and callback(
        _state(run.generation, run.population, run.scores, run.index, run.nfev, elapsed)
    ):
        return -1, f"stopped by the callback at generation {run.generation}"
    return _stopping(
        run.generation,
        elapsed,
        run.last_improvement,
        run.best_now,
        run.history,
        options,
        max_generations,
        options.max_stall_generations,
    )


def _breed(
    block: _Block,
    population: np.ndarray,
    scores: np.ndarray,
    next_population: np.ndarray,
    next_scores: np.ndarray,
    generation: int,
    max_generations: int,
    options: GAOptions,
    rng: np.random.Generator,
) -> None:
    """Write the next generation of one subpopulation (elites with their scores)."""
    pop = population[block.start : block.stop]
    score = scores[block.start : block.stop]
    out = next_population[block.start : block.stop]
    n_elites, n_xover = block.elites, block.n_xover
    order = np.argsort(score, kind="stable")
    parents = _select_parents(block, score, order, options, rng)

    elite_rows = order[:n_elites]
    out[:n_elites] = pop[elite_rows]
    next_scores[block.start : block.start + n_elites] = score[elite_rows]
    if n_xover:
        out[n_elites : n_elites + n_xover] = _crossover(block, pop, score, parents[: 2 * n_xover], options, rng)
    if block.n_mutants:
        mutation_parents = pop[parents[2 * n_xover :]]
        out[n_elites + n_xover :] = _mutate(block, mutation_parents, generation, max_generations, options, rng)


def _select_parents(
    block: _Block, score: np.ndarray, order: np.ndarray, options: GAOptions, rng: np.random.Generator
) -> np.ndarray:
    """Fitness scaling then selection: ``block.n_parents`` row indices into the block, in random order."""
    n_parents = block.n_parents
    if options.scaling == "rank":
        expectation = rank_scaling(score, n_parents, order)
    else:
        expectation = proportional_scaling(score, n_parents)
    if options.selection == "stochastic_uniform":
        parents = stochastic_uniform_selection(expectation, n_parents, rng.random() / n_parents)
    elif options.selection == "roulette":
        parents = roulette_selection(expectation, n_parents, rng.random(n_parents))
    else:
        contestants = rng.integers(0, block.size, (n_parents, options.tournament_size))
        parents = tournament_selection(expectation, contestants)
    # Shuffle so that crossover pairs and mutation parents are not ordered by
    # fitness (SUS returns sorted picks); MATLAB's stepGA does the same.
    return rng.permutation(parents)


def _crossover(
    block: _Block, pop: np.ndarray, score: np.ndarray, parents: np.ndarray, options: GAOptions, rng: np.random.Generator
) -> np.ndarray:
    """``block.n_xover`` children ``(n_xover, n)``, in the box, of the parent pairs ``(parents[0], parents[1])``,
    ``(parents[2], parents[3])``, ... (row indices into ``pop``)."""
    first_rows, second_rows = parents[0::2], parents[1::2]
    first, second = pop[first_rows], pop[second_rows]
    if options.crossover == "scattered":
        # Every gene is copied from a parent inside the box: no repair needed.
        return scattered_crossover(first, second, random_bits(rng, first.shape))
    if options.crossover == "heuristic":
        children = heuristic_crossover(first, second, score[first_rows], score[second_rows], options.crossover_ratio)
    else:  # arithmetic: inside in exact arithmetic, repaired against round-off
        children = arithmetic_crossover(first, second, rng.random((block.n_xover, 1)))
    return reflect_into_bounds(children, block.lower, block.upper)


def _mutate(
    block: _Block,
    parents: np.ndarray,
    generation: int,
    max_generations: int,
    options: GAOptions,
    rng: np.random.Generator,
) -> np.ndarray:
    """Gaussian mutants of ``parents (n_mutants, n)``, spread shrinking with the generation, repaired into the box."""
    sigma = gaussian_mutation_sigma(
        options.mutation_scale, options.mutation_shrink, generation, max_generations, block.lower, block.upper
    )
    mutants = gaussian_mutation(parents, sigma, rng.standard_normal(parents.shape))
    return reflect_into_bounds(mutants, block.lower, block.upper)


def random_bits(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """Fair coin flips of ``shape`` (bool): 64 per raw output of the bit generator.

    Same distribution as MATLAB's ``rand > 0.5`` at a fraction of the cost of
    drawing one double per gene.
    """
    count = shape[0] * shape[1]
    raw = rng.bit_generator.random_raw((count + 63) // 64).view(np.uint8)
    return np.unpackbits(raw, count=count).view(bool).reshape(shape)


def _state(
    generation: int, population: np.ndarray, scores: np.ndarray, index: int, nfev: int, elapsed: float
) -> GAState:
    pop_view, score_view = population.view(), scores.view()
    pop_view.flags.writeable = False
    score_view.flags.writeable = False
    # best_x is a copy (n floats) so that it can be kept; the big arrays are views.
    return GAState(generation, population[index].copy(), float(scores[index]), pop_view, score_view, nfev, elapsed)


def _stopping(
    generation: int,
    elapsed: float,
    last_improvement: int,
    best: float,
    history: History,
    options: GAOptions,
    max_generations: int,
    stall: int,
) -> tuple[int, str] | None:
    """MATLAB's gaisdone, tests in its order; ``None`` means go on."""
    if generation >= max_generations:
        return 0, f"{GA_EXIT_FLAGS[0]} ({max_generations})"
    if elapsed > options.time_limit:
        return -5, f"{GA_EXIT_FLAGS[-5]} ({elapsed:.3g} s > {options.time_limit:g} s)"
    if generation - last_improvement > stall:
        return 3, f"{GA_EXIT_FLAGS[3]} ({stall}); best {best:.6g}"
    if best <= options.fitness_limit:
        return 5, f"{GA_EXIT_FLAGS[5]}: best {best:.6g} <= {options.fitness_limit:g}"
    if generation > stall:
        # Relative change of the best score over the last S generations:
        #   |best(G - S) - best(G)| / (S * max(1, |best(G)|)) <= FunctionTolerance
        earlier = history.value("best", generation - stall)
        change = abs(earlier - best) / (stall * max(1.0, abs(best)))
        if change <= options.function_tolerance:
            return 1, f"{GA_EXIT_FLAGS[1]} ({change:.3g} <= {options.function_tolerance:g})"
    return None
