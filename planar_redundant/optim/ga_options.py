"""Options of the genetic algorithm, with MATLAB's names in Python spelling.

Defaults are those of MATLAB's ``ga`` (Global Optimization Toolbox, about R2015).
Where MATLAB's default depends on the number of variables ``n``, the field
defaults to ``None``, meaning "MATLAB's rule for this n"; :meth:`GAOptions.resolve`
turns the options into concrete numbers once ``n`` is known.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from planar_redundant._validate import is_integer, is_real
from planar_redundant.errors import OptionsError
from planar_redundant.optim._checks import check_choice, check_int, check_real, matlab_round

Scaling = Literal["rank", "proportional"]
Selection = Literal["stochastic_uniform", "roulette", "tournament"]
Crossover = Literal["scattered", "heuristic", "arithmetic"]
MigrationDirection = Literal["forward", "both"]
PopulationSize = int | tuple[int, ...] | None


@dataclass(frozen=True)
class GAOptions:
    """Settings of :func:`~planar_redundant.optim.ga`; validated on construction.

    Attributes:
        population_size: Individuals per generation. An ``int``, or a tuple of
            ints for independent subpopulations that exchange migrants. ``None``:
            MATLAB's rule, 50 when ``n <= 5`` else 200.
        elite_count: Best individuals copied unchanged into the next generation
            (per subpopulation). ``None``: ``ceil(0.05 * size)`` of each
            subpopulation. Must be smaller than every subpopulation.
        crossover_fraction: Share of the non-elite children made by crossover,
            in ``[0, 1]``; the rest are mutants. MATLAB's default 0.8.
        max_generations: Generation limit (exit flag 0). ``None``: ``100 * n``.
        max_stall_generations: Window ``S`` of the stall tests (exit flags 3 and 1).
        function_tolerance: Tolerance of the relative change of the best score
            over the last ``S`` generations (exit flag 1), > 0.
        fitness_limit: Stop once the best score is <= this (exit flag 5).
        time_limit: Wall-clock limit [s] (exit flag -5), > 0.
        scaling: Fitness scaling, ``"rank"`` (MATLAB default) or ``"proportional"``.
        selection: ``"stochastic_uniform"`` (default), ``"roulette"`` or ``"tournament"``.
        crossover: ``"scattered"`` (default), ``"heuristic"`` or ``"arithmetic"``.
        crossover_ratio: ``R`` of heuristic crossover, child = p2 + R (p1 - p2),
            MATLAB's default 1.2; unused by the other crossovers.
        mutation_scale: Gaussian mutation scale (MATLAB ``Scale``), >= 0.
        mutation_shrink: Gaussian mutation shrink (MATLAB ``Shrink``), in [0, 1].
        migration_direction: ``"forward"`` (i -> i+1) or ``"both"``.
        migration_fraction: Share of the smaller subpopulation that migrates, [0, 1].
        migration_interval: Generations between migrations, >= 1.
        tournament_size: Contestants per tournament (MATLAB default 4).

    Raises:
        OptionsError: For any value outside its range, naming it. In particular
            ``crossover_fraction=1.2`` (the paper's "crossover rate 1.2") is refused
            with a pointer to ``crossover="heuristic", crossover_ratio=1.2``.
    """

    population_size: PopulationSize = None
    elite_count: int | None = None
    crossover_fraction: float = 0.8
    max_generations: int | None = None
    max_stall_generations: int = 50
    function_tolerance: float = 1e-6
    fitness_limit: float = -math.inf
    time_limit: float = math.inf
    scaling: Scaling = "rank"
    selection: Selection = "stochastic_uniform"
    crossover: Crossover = "scattered"
    crossover_ratio: float = 1.2
    mutation_scale: float = 1.0
    mutation_shrink: float = 1.0
    migration_direction: MigrationDirection = "forward"
    migration_fraction: float = 0.2
    migration_interval: int = 20
    tournament_size: int = 4

    def __post_init__(self) -> None:
        put = object.__setattr__  # normalise fields of the frozen instance
        put(self, "population_size", _check_population_size(self.population_size))
        put(self, "elite_count", check_int("elite_count", self.elite_count, 0, allow_none=True))
        if self.population_size is not None and self.elite_count is not None:
            _check_elite(self.elite_count, self.population_size)
        put(self, "crossover_fraction", _check_crossover_fraction(self.crossover_fraction))
        put(self, "max_generations", check_int("max_generations", self.max_generations, 1, allow_none=True))
        put(self, "max_stall_generations", check_int("max_stall_generations", self.max_stall_generations, 1))
        put(
            self,
            "function_tolerance",
            check_real("function_tolerance", self.function_tolerance, low=0.0, low_open=True),
        )
        fitness_limit = check_real("fitness_limit", self.fitness_limit, high=math.inf, high_open=True)
        put(self, "fitness_limit", fitness_limit)
        put(self, "time_limit", check_real("time_limit", self.time_limit, low=0.0, low_open=True))
        check_choice("scaling", self.scaling, ("rank", "proportional"))
        check_choice("selection", self.selection, ("stochastic_uniform", "roulette", "tournament"))
        check_choice("crossover", self.crossover, ("scattered", "heuristic", "arithmetic"))
        ratio = check_real("crossover_ratio", self.crossover_ratio, low=0.0, low_open=True, finite=True)
        put(self, "crossover_ratio", ratio)
        put(self, "mutation_scale", check_real("mutation_scale", self.mutation_scale, low=0.0, finite=True))
        put(self, "mutation_shrink", check_real("mutation_shrink", self.mutation_shrink, low=0.0, high=1.0))
        check_choice("migration_direction", self.migration_direction, ("forward", "both"))
        fraction = check_real("migration_fraction", self.migration_fraction, low=0.0, high=1.0)
        put(self, "migration_fraction", fraction)
        put(self, "migration_interval", check_int("migration_interval", self.migration_interval, 1))
        put(self, "tournament_size", check_int("tournament_size", self.tournament_size, 1))

    def resolve(self, n: int) -> ResolvedGA:
        """Concrete sizes and limits for a problem with ``n`` variables.

        Raises:
            OptionsError: If ``elite_count`` is not below every subpopulation size
                (only checkable here when ``population_size`` is ``None``), or a
                subpopulation of 1 leaves no room for children beside the default elite.
        """
        if self.population_size is None:
            sizes: tuple[int, ...] = (50 if n <= 5 else 200,)
        elif isinstance(self.population_size, tuple):
            sizes = self.population_size
        else:
            sizes = (self.population_size,)
        if self.elite_count is None:
            elites = tuple(math.ceil(0.05 * size) for size in sizes)
            if any(e >= size for e, size in zip(elites, sizes, strict=True)):
                # MATLAB's default elites, ceil(0.05 P), take the whole of a population of 1: no children.
                raise OptionsError(
                    "population_size",
                    self.population_size,
                    "at least 2 individuals per (sub)population with the default elite_count (ceil(0.05 P)), so that children are made",
                )
        else:
            _check_elite(self.elite_count, sizes)
            elites = (self.elite_count,) * len(sizes)
        # MATLAB stepGA: nXover = round(CF (P - E)), nMut = P - E - nXover,
        # nParents = 2 nXover + nMut (a crossover child needs two parents).
        n_xover = tuple(matlab_round(self.crossover_fraction * (p - e)) for p, e in zip(sizes, elites, strict=True))
        n_mutants = tuple(p - e - x for p, e, x in zip(sizes, elites, n_xover, strict=True))
        max_generations = self.max_generations if self.max_generations is not None else 100 * n
        return ResolvedGA(sizes, elites, n_xover, n_mutants, max_generations)


@dataclass(frozen=True)
class ResolvedGA:
    """:class:`GAOptions` made concrete for one ``n``: per-subpopulation counts.

    Attributes:
        sizes: Size of each subpopulation.
        elites: Elite count of each subpopulation.
        n_xover: Crossover children of each subpopulation.
        n_mutants: Mutants of each subpopulation.
        max_generations: Generation limit.
    """

    sizes: tuple[int, ...]
    elites: tuple[int, ...]
    n_xover: tuple[int, ...]
    n_mutants: tuple[int, ...]
    max_generations: int


def _check_population_size(value: object) -> int | tuple[int, ...] | None:
    if value is None:
        return None
    if isinstance(value, (list, tuple)):
        if not value:
            raise OptionsError("population_size", value, "a positive int or a non-empty tuple of positive ints")
        return tuple(check_int(f"population_size[{i}]", v, 1) for i, v in enumerate(value))  # type: ignore[misc]
    if is_integer(value):
        return check_int("population_size", value, 1)
    raise OptionsError("population_size", value, "a positive int, a tuple of positive ints or None")


def _check_elite(elite_count: int, sizes: int | tuple[int, ...]) -> None:
    smallest = min(sizes) if isinstance(sizes, tuple) else sizes
    if elite_count >= smallest:
        raise OptionsError(
            "elite_count",
            elite_count,
            f"an integer below the (smallest sub)population size {smallest}, so that children are made",
        )


def _check_crossover_fraction(value: object) -> float:
    if is_real(value) and float(value) > 1.0:
        raise OptionsError(
            "crossover_fraction",
            value,
            "a value in [0, 1]: CrossoverFraction is the share of non-elite children made by "
            "crossover (MATLAB refuses values above 1). A 'crossover rate of 1.2' is most likely "
            "MATLAB's heuristic crossover ratio: use crossover='heuristic', crossover_ratio=1.2",
        )
    return check_real("crossover_fraction", value, low=0.0, high=1.0)
