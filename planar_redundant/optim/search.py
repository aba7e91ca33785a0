"""Optional GPS search step: Latin hypercube points or a short GA run.

The search step runs before the poll in the first ``search_iterations``
iterations; if it finds a point strictly better than the current one, the poll
is skipped and the mesh expands (MATLAB's rule).

Search region: the bounds where they are finite; an infinite side is replaced
by ``x -+ mesh * scale`` (our choice: MATLAB's notes do not say, and the search
needs a finite box).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from planar_redundant.optim.ga_engine import run_ga
from planar_redundant.optim.ga_options import GAOptions


def search_box(
    x: np.ndarray, mesh: np.ndarray, scale: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Finite region searched for each problem, shapes ``(m, n)`` each."""
    reach = mesh[:, None] * scale
    return np.where(np.isfinite(lower), lower, x - reach), np.where(np.isfinite(upper), upper, x + reach)


def latin_hypercube(lower: np.ndarray, upper: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """A Latin hypercube of ``count`` points in each problem's box.

    Each coordinate's range is cut into ``count`` equal strata; every stratum
    holds exactly one point (a random permutation of strata per coordinate,
    a uniform position inside the stratum):

        u_ij = (pi_j(i) + U[0, 1)) / count,      x_ij = lower_j + u_ij (upper_j - lower_j)

    Args:
        lower, upper: Finite boxes, shape ``(m, n)``.
        count: Points per problem.
        rng: Generator.

    Returns:
        Points, shape ``(m, count, n)``.
    """
    m, n = lower.shape
    strata = np.argsort(rng.random((m, count, n)), axis=1)  # a permutation per (problem, coordinate)
    unit = (strata + rng.random((m, count, n))) / count
    return lower[:, None, :] + unit * (upper - lower)[:, None, :]


def ga_search(
    evaluator: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    population: int,
    generations: int,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, int]:
    """A short GA per problem, all problems stepped together as subpopulations.

    Each problem is one subpopulation of ``population`` individuals in its own
    box, with MATLAB's default operators and no migration; every generation is
    one call of the batched objective for all problems. The current point is
    seeded into each subpopulation, so the search never returns anything worse.

    Args:
        evaluator: Checked batched objective ``(m, k, n) -> (m, k)``.
        x: Current points, shape ``(m, n)``, inside the boxes.
        lower, upper: Finite boxes, shape ``(m, n)``.
        population: Individuals per problem (>= 2).
        generations: Generations to run.
        rng: Generator.

    Returns:
        ``(best_x (m, n), best_f (m,), evaluations per problem)``.
    """
    m, n = x.shape
    options = GAOptions(
        population_size=(population,) * m,
        max_generations=generations,
        max_stall_generations=generations,  # fixed length run: disable the stall tests
        elite_count=math.ceil(0.05 * population),
    )
    resolved = options.resolve(n)

    def flat(points: np.ndarray) -> np.ndarray:
        # Rows come subpopulation by subpopulation, the same count from each.
        return evaluator(points.reshape(m, points.shape[0] // m, n)).ravel()

    # run_ga takes leading rows as its initial population: build the whole
    # population (uniform in each box) with each problem's current point first.
    draws = rng.random((m, population, n))
    initial = (lower[:, None, :] + draws * (upper - lower)[:, None, :]).reshape(m * population, n)
    initial[::population] = x
    result = run_ga(flat, lower, upper, options, resolved, rng, initial)
    scores = result.scores.reshape(m, population)
    best = np.argmin(scores, axis=1)
    best_x = result.population.reshape(m, population, n)[np.arange(m), best]
    return best_x, scores[np.arange(m), best], int(result.nfev) // m
