"""MATLAB-faithful genetic algorithm and generalized pattern search, vectorized.

A robotics-free optimisation toolbox: any objective that evaluates a batch of
points at once can use it.

>>> import numpy as np
>>> from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search
>>> sphere = lambda x: np.sum(x**2, axis=-1)
>>> res = ga(sphere, -np.ones(3), np.ones(3), GAOptions(population_size=40, max_generations=50), seed=0)
>>> bool(res.fun < 1e-2)
True
>>> res2 = pattern_search(sphere, res.x, -np.ones(3), np.ones(3), PatternSearchOptions(complete_poll=True))
>>> bool(res2.fun <= res.fun)
True

Operators (:mod:`.scaling`, :mod:`.selection`, :mod:`.crossover`,
:mod:`.mutation`, :mod:`.population`, :mod:`.poll`) are plain functions that take
their random draws as arguments, so each can be checked by hand.
"""

from planar_redundant.optim.bounds import reflect_into_bounds
from planar_redundant.optim.crossover import arithmetic_crossover, heuristic_crossover, scattered_crossover
from planar_redundant.optim.ga import ga
from planar_redundant.optim.ga_options import GAOptions
from planar_redundant.optim.mutation import gaussian_mutation, gaussian_mutation_sigma
from planar_redundant.optim.objective import ObjectiveError
from planar_redundant.optim.pattern_search import pattern_search
from planar_redundant.optim.pattern_search_options import PatternSearchOptions
from planar_redundant.optim.poll import mesh_scale, poll_directions
from planar_redundant.optim.population import migrate, uniform_creation
from planar_redundant.optim.result import (
    GA_EXIT_FLAGS,
    PATTERN_SEARCH_EXIT_FLAGS,
    GAResult,
    GAState,
    OptimizeResult,
    PatternSearchResult,
)
from planar_redundant.optim.scaling import proportional_scaling, rank_scaling
from planar_redundant.optim.selection import (
    roulette_selection,
    stochastic_uniform_selection,
    tournament_selection,
)

__all__ = [
    "GA_EXIT_FLAGS",
    "PATTERN_SEARCH_EXIT_FLAGS",
    "GAOptions",
    "GAResult",
    "GAState",
    "ObjectiveError",
    "OptimizeResult",
    "PatternSearchOptions",
    "PatternSearchResult",
    "arithmetic_crossover",
    "ga",
    "gaussian_mutation",
    "gaussian_mutation_sigma",
    "heuristic_crossover",
    "mesh_scale",
    "migrate",
    "pattern_search",
    "poll_directions",
    "proportional_scaling",
    "rank_scaling",
    "reflect_into_bounds",
    "roulette_selection",
    "scattered_crossover",
    "stochastic_uniform_selection",
    "tournament_selection",
    "uniform_creation",
]
