"""The numpy reference of the compiled GA (:mod:`planar_redundant.optim._kernels`), fed the same random numbers.

:func:`reference_ga` runs the GA that ``_compiled.CompiledGA`` runs, generation by
generation, with the numpy operators of this package (rank scaling, stochastic
uniform selection, scattered crossover, Gaussian mutation, reflection into the
bounds, MATLAB's stopping tests) and the compiled run's draws, generation by
generation (:func:`~planar_redundant.optim._kernels.draw_generation`). Given the
same generator state and an objective that returns the same numbers, both give the
same run bit for bit; tests/test_kernels.py checks it. It is a test oracle, not an
engine: use :func:`planar_redundant.optim.ga`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from planar_redundant.optim._kernels import draw_generation
from planar_redundant.optim.bounds import reflect_into_bounds
from planar_redundant.optim.crossover import scattered_crossover
from planar_redundant.optim.ga_engine import _stopping
from planar_redundant.optim.ga_options import GAOptions
from planar_redundant.optim.mutation import gaussian_mutation, gaussian_mutation_sigma
from planar_redundant.optim.population import uniform_creation
from planar_redundant.optim.result import History
from planar_redundant.optim.scaling import rank_scaling
from planar_redundant.optim.selection import stochastic_uniform_selection

__all__ = ["bits_from_words", "reference_ga", "shuffle"]


def shuffle(values: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
    """Fisher-Yates with given uniforms (a copy): for i = k-1 .. 1, swap i with floor(u (i + 1))."""
    out = np.array(values)
    k = out.shape[0]
    for step in range(k - 1):
        i = k - 1 - step
        j = min(int(uniforms[step] * (i + 1)), i)
        out[i], out[j] = out[j], out[i]
    return out


def bits_from_words(words: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The coin flips ``optim.ga_engine.random_bits`` makes of its raw words, as bools of ``shape``."""
    count = shape[0] * shape[1]
    return np.unpackbits(np.ascontiguousarray(words).view(np.uint8), count=count).view(bool).reshape(shape)


def reference_ga(
    fun: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    options: GAOptions,
    rng: np.random.Generator,
    initial: np.ndarray | None = None,
) -> dict[str, Any]:
    """The compiled GA's run in numpy: ``{"x", "fun", "nfev", "nit", "exit_flag", "best", "mean", "population", "scores"}``.

    Args:
        fun: ``(m, n) -> (m,)`` objective (no NaN handling: give finite values).
        lower, upper: Finite bounds ``(n,)``.
        options: Rank scaling, stochastic uniform selection, scattered crossover, one population.
        rng: The generator, in the state the compiled run starts from.
        initial: First rows of the initial population.
    """
    n = lower.shape[0]
    resolved = options.resolve(n)
    size, elites = resolved.sizes[0], resolved.elites[0]
    n_xover, n_mutants = resolved.n_xover[0], resolved.n_mutants[0]
    n_parents = 2 * n_xover + n_mutants
    generations = resolved.max_generations
    stall = options.max_stall_generations
    pop = uniform_creation(lower, upper, rng.random((size, n)))
    if initial is not None:
        pop[: initial.shape[0]] = initial
    scores = np.asarray(fun(pop), dtype=float)
    nfev = size
    history = History(("best", "mean"), generations + 1)
    best_now = float(scores.min())
    history.append(best_now, float(scores.sum()) / size)
    best_x, best_f = pop[int(np.argmin(scores))].copy(), best_now
    last_improvement = 0
    generation = 0
    while True:
        generation += 1
        start, uniforms, words, noise = draw_generation(rng, n, n_xover, n_mutants)
        order = np.argsort(scores, kind="stable")
        expectation = rank_scaling(scores, n_parents, order)
        parents = stochastic_uniform_selection(expectation, n_parents, start)
        parents = shuffle(parents, uniforms)
        children = scattered_crossover(
            pop[parents[0 : 2 * n_xover : 2]],
            pop[parents[1 : 2 * n_xover : 2]],
            bits_from_words(words, (n_xover, n)),
        )
        sigma = gaussian_mutation_sigma(
            options.mutation_scale, options.mutation_shrink, generation, generations, lower, upper
        )
        mutants = reflect_into_bounds(
            gaussian_mutation(pop[parents[2 * n_xover :]], sigma, noise), lower, upper
        )
        offspring = np.vstack((children, mutants))
        scores = np.concatenate((scores[order[:elites]], np.asarray(fun(offspring), dtype=float)))
        pop = np.vstack((pop[order[:elites]], offspring))
        nfev += size - elites
        index = int(np.argmin(scores))
        previous, best_now = best_now, float(scores[index])
        history.append(best_now, float(scores.sum()) / size)
        if best_now < previous:
            last_improvement = generation
        if best_now < best_f:
            best_x, best_f = pop[index].copy(), best_now
        outcome = _stopping(generation, 0.0, last_improvement, best_now, history, options, generations, stall)
        if outcome is not None:
            recorded = history.to_dict()
            return {
                "x": best_x,
                "fun": best_f,
                "nfev": nfev,
                "nit": generation,
                "exit_flag": outcome[0],
                "message": outcome[1],
                "best": recorded["best"],
                "mean": recorded["mean"],
                "population": pop,
                "scores": scores,
            }
