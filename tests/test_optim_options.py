"""GAOptions / PatternSearchOptions: MATLAB defaults, resolution for n, validation."""

from __future__ import annotations

import dataclasses
import math

import pytest

from planar_redundant.errors import OptionsError, PlanarRedundantError
from planar_redundant.optim import GAOptions, PatternSearchOptions


def test_ga_defaults_are_matlab_defaults() -> None:
    options = GAOptions()
    assert options.crossover_fraction == 0.8
    assert options.max_stall_generations == 50
    assert options.function_tolerance == 1e-6
    assert options.fitness_limit == -math.inf
    assert options.time_limit == math.inf
    assert (options.scaling, options.selection, options.crossover) == ("rank", "stochastic_uniform", "scattered")
    assert (options.mutation_scale, options.mutation_shrink, options.crossover_ratio) == (1.0, 1.0, 1.2)
    assert (options.migration_direction, options.migration_fraction, options.migration_interval) == ("forward", 0.2, 20)
    assert options.tournament_size == 4


@pytest.mark.parametrize(("n", "size", "elites", "generations"), [(2, 50, 3, 200), (5, 50, 3, 500), (6, 200, 10, 600)])
def test_ga_rules_that_depend_on_n(n: int, size: int, elites: int, generations: int) -> None:
    """Population 50 for n <= 5 else 200, elites ceil(0.05 P), 100 n generations."""
    resolved = GAOptions().resolve(n)
    assert resolved.sizes == (size,)
    assert resolved.elites == (elites,)
    assert resolved.max_generations == generations


def test_ga_counts_of_the_paper_setting() -> None:
    """P = 100, E = 2, CF = 0.8: 78 crossover children, 20 mutants, 176 parents."""
    resolved = GAOptions(population_size=100, elite_count=2).resolve(60)
    assert resolved.n_xover == (78,)
    assert resolved.n_mutants == (20,)
    assert 2 * resolved.n_xover[0] + resolved.n_mutants[0] == 176


def test_ga_counts_round_half_away_from_zero() -> None:
    """MATLAB's round: CF (P - E) = 0.5 * 5 = 2.5 gives 3 crossover children, not 2."""
    resolved = GAOptions(population_size=6, elite_count=1, crossover_fraction=0.5).resolve(2)
    assert resolved.n_xover == (3,)
    assert resolved.n_mutants == (2,)


def test_subpopulations_are_a_tuple_and_get_their_own_elites() -> None:
    options = GAOptions(population_size=[20, 40])
    assert options.population_size == (20, 40)
    assert options.resolve(3).elites == (1, 2)


def test_options_are_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        GAOptions().elite_count = 3  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        PatternSearchOptions().complete_poll = True  # type: ignore[misc]


def test_crossover_fraction_above_one_points_to_heuristic_crossover() -> None:
    with pytest.raises(OptionsError, match=r"crossover_fraction=1\.2: expected a value in \[0, 1\].*crossover='heuristic', crossover_ratio=1\.2"):
        GAOptions(crossover_fraction=1.2)


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("population_size", 0, r"population_size=0: expected an integer >= 1"),
        ("population_size", -5, r"population_size=-5"),
        ("population_size", 10.5, r"population_size=10\.5"),
        ("population_size", (), r"population_size=\(\)"),
        ("population_size", (10, 0), r"population_size\[1\]=0"),
        ("population_size", True, r"population_size=True"),
        ("elite_count", -1, r"elite_count=-1: expected an integer >= 0"),
        ("crossover_fraction", -0.1, r"crossover_fraction=-0\.1"),
        ("crossover_fraction", math.nan, r"crossover_fraction=nan"),
        ("max_generations", 0, r"max_generations=0"),
        ("max_stall_generations", 0, r"max_stall_generations=0"),
        ("function_tolerance", 0.0, r"function_tolerance=0\.0: expected a real number in \(0"),
        ("function_tolerance", -1e-6, r"function_tolerance=-1e-06"),
        ("fitness_limit", math.inf, r"fitness_limit=inf"),
        ("time_limit", 0.0, r"time_limit=0\.0"),
        ("scaling", "top", r"scaling='top': expected one of 'rank' \| 'proportional'"),
        ("selection", "remainder", r"selection='remainder'"),
        ("crossover", "two_point", r"crossover='two_point'"),
        ("crossover_ratio", 0.0, r"crossover_ratio=0\.0"),
        ("mutation_scale", -1.0, r"mutation_scale=-1\.0"),
        ("mutation_shrink", 1.5, r"mutation_shrink=1\.5: expected a real number in \[0, 1\]"),
        ("migration_direction", "backward", r"migration_direction='backward'"),
        ("migration_fraction", 1.5, r"migration_fraction=1\.5"),
        ("migration_interval", 0, r"migration_interval=0"),
        ("tournament_size", 0, r"tournament_size=0"),
    ],
)
def test_ga_option_validation_names_the_value(field: str, value: object, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        GAOptions(**{field: value})


def test_elite_count_must_leave_room_for_children() -> None:
    with pytest.raises(OptionsError, match=r"elite_count=10: expected an integer below the \(smallest sub\)population size 10"):
        GAOptions(population_size=10, elite_count=10)
    with pytest.raises(OptionsError, match=r"elite_count=6.*size 5"):
        GAOptions(population_size=(20, 5), elite_count=6)
    # Only checkable once n (hence MATLAB's default population) is known.
    with pytest.raises(OptionsError, match=r"elite_count=60.*size 50"):
        GAOptions(elite_count=60).resolve(3)


def test_options_error_is_a_value_error_of_the_package() -> None:
    with pytest.raises(ValueError):
        GAOptions(scaling="none")
    with pytest.raises(PlanarRedundantError):
        PatternSearchOptions(poll_method="MADS")


def test_pattern_search_defaults_are_matlab_defaults() -> None:
    options = PatternSearchOptions()
    assert (options.poll_method, options.complete_poll, options.polling_order) == ("2N", False, "consecutive")
    assert (options.initial_mesh_size, options.expansion_factor, options.contraction_factor) == (1.0, 2.0, 0.5)
    assert options.max_mesh_size == math.inf
    assert options.scale_mesh is True
    assert (options.mesh_tolerance, options.step_tolerance, options.function_tolerance) == (1e-6, 1e-6, 1e-6)
    assert (options.search, options.complete_search) == (None, False)
    assert options.resolve(3) == (300, 6000, 45)


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("poll_method", "2n", r"poll_method='2n': expected one of '2N' \| 'N\+1'"),
        ("complete_poll", 1, r"complete_poll=1: expected True or False"),
        ("polling_order", "best", r"polling_order='best'"),
        ("initial_mesh_size", 0.0, r"initial_mesh_size=0\.0"),
        ("initial_mesh_size", math.inf, r"initial_mesh_size=inf"),
        ("expansion_factor", 0.5, r"expansion_factor=0\.5: expected a real number in \[1"),
        ("contraction_factor", 1.0, r"contraction_factor=1\.0: expected a real number in \(0, 1\)"),
        ("contraction_factor", 0.0, r"contraction_factor=0\.0"),
        ("max_mesh_size", -1.0, r"max_mesh_size=-1\.0"),
        ("scale_mesh", "yes", r"scale_mesh='yes'"),
        ("mesh_tolerance", 0.0, r"mesh_tolerance=0\.0"),
        ("step_tolerance", -1.0, r"step_tolerance=-1\.0"),
        ("function_tolerance", math.nan, r"function_tolerance=nan"),
        ("max_iterations", 0, r"max_iterations=0"),
        ("max_function_evaluations", 2.5, r"max_function_evaluations=2\.5"),
        ("search", "mads", r"search='mads': expected one of None \| 'latin_hypercube' \| 'ga'"),
        ("complete_search", None, r"complete_search=None"),
        ("search_points", 1, r"search_points=1"),
        ("search_iterations", 0, r"search_iterations=0"),
        ("search_generations", 0, r"search_generations=0"),
    ],
)
def test_pattern_search_option_validation_names_the_value(field: str, value: object, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        PatternSearchOptions(**{field: value})


def test_initial_mesh_may_not_exceed_max_mesh() -> None:
    with pytest.raises(OptionsError, match=r"initial_mesh_size=2\.0: expected <= max_mesh_size=1"):
        PatternSearchOptions(initial_mesh_size=2.0, max_mesh_size=1.0)
