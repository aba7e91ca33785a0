"""optim.ga with a user's Python objective on the compiled operators (issue 15, optim.ga_compiled).

The run equals the numpy reference of the compiled GA (``optim._reference.reference_ga``) fed
the same objective, bit for bit, and the planner's fully compiled GA (``_compiled.CompiledGA``)
when the objective is the planner's own compiled fitness; the callback, the time limit, NaN
scores, the initial population, the hybrid step and the switch to the numpy engine behave as
on the numpy engine.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from conftest import paper_share_parameters

import planar_redundant as pr
from planar_redundant.kernels import fk as _fk_kernels
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.optim import GAOptions, GAState, PatternSearchOptions, ga, ga_compiled, pattern_search
from planar_redundant.optim._reference import reference_ga
from planar_redundant.optim.ga_engine import run_ga
from planar_redundant.optim.problems import rastrigin, rosenbrock, sphere
from planar_redundant.planning import compiled as _compiled
from planar_redundant.planning.fitness import Fitness

pytestmark = pytest.mark.skipif(not ga_compiled.enabled(), reason="numba not available or switched off")

OPTIONS = {
    "defaults": GAOptions(),
    "table1": pr.planner.DEFAULT_GA_OPTIONS,
    "no-elites-stall": GAOptions(
        population_size=17, elite_count=0, max_generations=120, max_stall_generations=7, mutation_shrink=0.5
    ),
    "mutation-only": GAOptions(population_size=12, elite_count=3, crossover_fraction=0.0, max_generations=30),
    "crossover-only-fitness-limit": GAOptions(
        population_size=12, elite_count=1, crossover_fraction=1.0, max_generations=30, fitness_limit=0.05
    ),
}


def box(n: int, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    return -half_width * np.ones(n), half_width * np.ones(n)


def shifted_rosenbrock(x: np.ndarray) -> np.ndarray:
    """Rosenbrock with its valley off the box's centre and unequal bounds' scales."""
    return rosenbrock(x - 0.3)


def assert_same_run(res: pr.optim.GAResult, ref: dict) -> None:
    """Every field of the result equals the reference's; the mean to round-off (summed in another order)."""
    assert (res.nit, res.nfev, res.exit_flag, res.message) == (ref["nit"], ref["nfev"], ref["exit_flag"], ref["message"])
    np.testing.assert_array_equal(res.x, ref["x"])
    assert res.fun == ref["fun"]
    np.testing.assert_array_equal(res.population, ref["population"])
    np.testing.assert_array_equal(res.scores, ref["scores"])
    np.testing.assert_array_equal(res.history["best"], ref["best"])
    np.testing.assert_allclose(res.history["mean"], ref["mean"], rtol=1e-13)


# -- the run equals the references ---------------------------------------------------------------
@pytest.mark.parametrize("name", list(OPTIONS))
@pytest.mark.parametrize(
    ("fun", "n", "half_width", "seed"),
    [(sphere, 3, 1.0, 0), (rastrigin, 3, 5.12, 1), (shifted_rosenbrock, 2, 2.048, 2), (rastrigin, 30, 5.12, 3)],
    ids=["sphere3", "rastrigin3", "rosenbrock2", "rastrigin30"],
)
def test_python_objective_run_equals_the_numpy_reference_fed_the_same_draws(
    name: str, fun: Callable[[np.ndarray], np.ndarray], n: int, half_width: float, seed: int
) -> None:
    """optim.ga on the compiled operators is reference_ga's run bit for bit: population, scores, best, counts, message."""
    options = OPTIONS[name]
    lower, upper = box(n, half_width)
    lower[0] -= 0.5  # unequal widths: the mutation spread is per variable
    res = ga(fun, lower, upper, options, seed=seed)
    ref = reference_ga(fun, lower, upper, options, np.random.default_rng(seed))
    assert_same_run(res, ref)


def test_initial_population_rows_start_the_run_as_in_the_reference() -> None:
    """The given rows are the first individuals of generation 0; the rest uniform: reference_ga's run."""
    lower, upper = box(4, 2.0)
    start = np.array([[0.5, -0.5, 1.0, 0.0], [1.9, 1.9, -1.9, 0.1]])
    seen: list[np.ndarray] = []

    def fun(x: np.ndarray) -> np.ndarray:
        seen.append(np.array(x))
        return rastrigin(x)

    options = GAOptions(population_size=20, max_generations=40)
    res = ga(fun, lower, upper, options, seed=8, initial_population=start)
    np.testing.assert_array_equal(seen[0][:2], start)
    assert seen[0].shape == (20, 4)
    ref = reference_ga(rastrigin, lower, upper, options, np.random.default_rng(8), start)
    assert_same_run(res, ref)


def _share_objective(robot: PlanarRobot, prm: np.ndarray, q_prev: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The planner's compiled share (``_fk_kernels._score_rows``, kind SHARE) as a Python callable."""
    kin = _compiled.kinematics(robot)
    return lambda X: _fk_kernels.evaluate_rows(_fk_kernels.SHARE, X, kin, prm, q_prev, np.zeros((1, 2)), np.zeros(0))


def _trajectory_objective(robot: PlanarRobot, fitness: Fitness) -> tuple[Callable[[np.ndarray], np.ndarray], tuple]:
    """The planner's compiled trajectory F (kind TRAJECTORY) as a Python callable, and the kernel's arguments."""
    kin = _compiled.kinematics(robot)
    prm, vec = _compiled._c_array(fitness._c), _compiled._c_array(fitness.q_init)
    targets, steps = _compiled._c_array(fitness.targets), _compiled._c_array(fitness.desired_steps)

    def fun(X: np.ndarray) -> np.ndarray:
        return _fk_kernels.evaluate_rows(_fk_kernels.TRAJECTORY, X, kin, prm, vec, targets, steps)

    return fun, (kin, prm, vec, targets, steps)


@pytest.mark.parametrize("name", ["table1", "no-elites-stall", "crossover-only-fitness-limit"])
def test_python_share_objective_equals_the_fully_compiled_planner_ga(name: str) -> None:
    """With the planner's share as a Python objective, optim.ga is CompiledGA's run (fitness inline) bit for bit."""
    options = OPTIONS[name]
    robot = PlanarRobot.default()
    prm, q_prev = paper_share_parameters()
    lower, upper = robot.lower.copy(), robot.upper.copy()
    compiled = _compiled.CompiledGA(options, np.random.default_rng(11), lower, upper, q_prev[None])
    compiled.run_to_end(_fk_kernels.SHARE, _compiled.kinematics(robot), prm, q_prev, np.zeros((1, 2)), np.zeros(0))
    res = ga(_share_objective(robot, prm, q_prev), lower, upper, options, seed=11, initial_population=q_prev[None])
    assert (res.nit, res.nfev, res.exit_flag, res.message) == (
        compiled.generation,
        compiled.nfev,
        compiled.exit_flag,
        compiled.message(),
    )
    np.testing.assert_array_equal(res.x, compiled.best_x)
    assert res.fun == compiled.fstate[1]
    np.testing.assert_array_equal(res.population, compiled.pop)
    np.testing.assert_array_equal(res.scores, compiled.scores)
    np.testing.assert_array_equal(res.history["best"], compiled.history[0, : compiled.generation + 1])
    np.testing.assert_array_equal(res.history["mean"], compiled.history[1, : compiled.generation + 1])


def test_python_trajectory_objective_equals_the_fully_compiled_planner_ga() -> None:
    """The trajectory formulation's F (12 variables) as a Python objective: CompiledGA's run bit for bit."""
    robot = PlanarRobot.default()
    path = pr.paper.line_path()
    fitness = Fitness(robot, path.points[:4], pr.paper.Q_INIT, pr.paper.LINE_WEIGHTS)
    options = GAOptions(population_size=30, max_generations=60)
    fun, (kin, prm, vec, targets, steps) = _trajectory_objective(robot, fitness)
    lower, upper = np.tile(robot.lower, 4), np.tile(robot.upper, 4)
    compiled = _compiled.CompiledGA(options, np.random.default_rng(4), lower, upper, None)
    compiled.run_to_end(_fk_kernels.TRAJECTORY, kin, prm, vec, targets, steps)
    res = ga(fun, lower, upper, options, seed=4)
    assert (res.nit, res.nfev, res.exit_flag) == (compiled.generation, compiled.nfev, compiled.exit_flag)
    np.testing.assert_array_equal(res.x, compiled.best_x)
    np.testing.assert_array_equal(res.population, compiled.pop)
    np.testing.assert_array_equal(res.history["best"], compiled.history[0, : compiled.generation + 1])


# -- callback, time limit, NaN, history, hybrid ---------------------------------------------------
def test_callback_sees_each_generation_and_stops_the_run_with_exit_flag_minus_1() -> None:
    """GAState every generation (read-only views, best of the generation, counts); True stops: flag -1,
    and the stopped run is the first generations of the unstopped one."""
    options = GAOptions(population_size=20, elite_count=2, max_generations=50)
    states: list[GAState] = []

    def stop_at_four(state: GAState) -> bool:
        assert not state.population.flags.writeable and not state.scores.flags.writeable
        assert state.best_f == state.scores.min()
        np.testing.assert_array_equal(state.best_x, state.population[int(np.argmin(state.scores))])
        states.append(state)
        return state.generation == 4

    res = ga(rastrigin, *box(3, 5.12), options, seed=5, callback=stop_at_four)
    full = ga(rastrigin, *box(3, 5.12), options, seed=5)
    assert [s.generation for s in states] == [1, 2, 3, 4]
    assert [s.nfev for s in states] == [20 + 18 * g for g in (1, 2, 3, 4)]
    assert (res.exit_flag, res.nit, res.nfev, res.success) == (-1, 4, 20 + 4 * 18, False)
    assert res.message == "stopped by the callback at generation 4"
    np.testing.assert_array_equal(res.history["best"], full.history["best"][:5])
    assert full.nit > 4


def test_time_limit_stops_the_run_with_exit_flag_minus_5() -> None:
    """A time limit shorter than one generation stops after the first (flag -5, MATLAB's order: after max_generations)."""
    res = ga(sphere, *box(2, 1.0), GAOptions(population_size=10, time_limit=1e-9), seed=0)
    assert (res.exit_flag, res.nit, res.nfev) == (-5, 1, 10 + 9)
    assert res.message.startswith("time_limit exceeded (") and "s > 1e-09 s" in res.message
    last = ga(sphere, *box(2, 1.0), GAOptions(population_size=10, max_generations=1, time_limit=1e-9), seed=0)
    assert last.exit_flag == 0


def test_a_time_limit_that_is_not_reached_leaves_the_run_unchanged() -> None:
    """The time limit is tested in Python; a generous one takes the compiled path with the same draws."""
    lower, upper = box(3, 5.12)
    timed = ga(rastrigin, lower, upper, GAOptions(population_size=30, time_limit=1e6), seed=6)
    ref = reference_ga(rastrigin, lower, upper, GAOptions(population_size=30), np.random.default_rng(6))
    assert_same_run(timed, ref)


def test_nan_scores_count_as_infinite_and_the_run_is_the_reference_run_on_inf() -> None:
    """NaN -> +inf (optim.objective.evaluate): the run is reference_ga's on the objective with inf in the holes."""

    def holes(x: np.ndarray) -> np.ndarray:
        f = sphere(x - 0.2)
        f[x[:, 0] > 0.5] = np.nan
        return f

    def infs(x: np.ndarray) -> np.ndarray:
        f = holes(x)
        f[np.isnan(f)] = np.inf
        return f

    lower, upper = box(2, 1.0)
    options = GAOptions(population_size=20, max_generations=25)
    res = ga(holes, lower, upper, options, seed=0)
    assert np.isfinite(res.fun) and res.x[0] <= 0.5
    assert np.isinf(res.scores[res.population[:, 0] > 0.5]).all()
    assert_same_run(res, reference_ga(infs, lower, upper, options, np.random.default_rng(0)))


def test_objective_gets_read_only_children_once_per_generation() -> None:
    """One call on P rows, then one per generation on the P - E children, read-only."""
    shapes: list[tuple[int, ...]] = []

    def counted(x: np.ndarray) -> np.ndarray:
        assert not x.flags.writeable
        shapes.append(x.shape)
        return sphere(x)

    res = ga(counted, *box(3, 1.0), GAOptions(population_size=20, elite_count=3, max_generations=7), seed=0)
    assert shapes == [(20, 3)] + [(17, 3)] * 7
    assert res.nfev == 20 + 7 * 17


def test_history_grows_past_its_first_allocation_without_changing_the_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """The history starts at _HISTORY_CAPACITY + 1 columns and doubles (as ga_engine's History): same run when it grows."""
    options = GAOptions(population_size=10, max_generations=70, max_stall_generations=200)
    plain = ga(rastrigin, *box(2, 5.12), options, seed=3)
    monkeypatch.setattr(ga_compiled, "_HISTORY_CAPACITY", 4)
    grown = ga(rastrigin, *box(2, 5.12), options, seed=3)
    assert grown.nit == plain.nit == 70
    for key in ("best", "mean"):
        np.testing.assert_array_equal(grown.history[key], plain.history[key])
    np.testing.assert_array_equal(grown.x, plain.x)


def test_hybrid_runs_pattern_search_from_the_ga_best_with_the_same_generator() -> None:
    """The hybrid step is pattern_search from the GA's best, seeded by the GA's generator after the run; kept if better."""
    lower, upper = box(3, 5.12)
    options = GAOptions(population_size=30, max_generations=40)
    hybrid = PatternSearchOptions(complete_poll=True, polling_order="random", max_iterations=50)
    res = ga(rastrigin, lower, upper, options, seed=9, hybrid=hybrid)
    rng = np.random.default_rng(9)
    plain = ga(rastrigin, lower, upper, options, seed=rng)
    refined = pattern_search(rastrigin, plain.x, lower, upper, hybrid, seed=rng)
    assert res.hybrid is not None
    np.testing.assert_array_equal(res.hybrid.x, refined.x)
    assert res.hybrid_accepted == (refined.fun < plain.fun)
    assert res.fun == min(refined.fun, plain.fun)
    assert res.nfev == plain.nfev + refined.nfev


def test_one_seed_gives_one_run_bit_for_bit() -> None:
    """Two runs of one seed on the compiled operators are identical."""
    a = ga(rastrigin, *box(5, 5.12), seed=21)
    b = ga(rastrigin, *box(5, 5.12), seed=21)
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.history["mean"], b.history["mean"])
    assert (a.fun, a.nit, a.message) == (b.fun, b.nit, b.message)


@pytest.mark.parametrize(
    ("fun", "n", "half_width", "threshold"),
    [(sphere, 10, 5.12, 0.05), (shifted_rosenbrock, 2, 2.048, 0.02), (rastrigin, 3, 5.12, 1.0)],
    ids=["sphere10", "rosenbrock2", "rastrigin3"],
)
def test_compiled_operators_converge_over_seeds(
    fun: Callable[[np.ndarray], np.ndarray], n: int, half_width: float, threshold: float
) -> None:
    """The median best of 9 seeds (100 individuals, 200 generations) is below the threshold the numpy engine meets."""
    options = GAOptions(population_size=100, elite_count=2, max_generations=200)
    best = [ga(fun, *box(n, half_width), options, seed=seed).fun for seed in range(9)]
    assert np.median(best) < threshold


# -- which engine runs ----------------------------------------------------------------------------
def _numpy_engine_run(fun: Callable, lower: np.ndarray, upper: np.ndarray, options: GAOptions, seed: int):
    resolved = options.resolve(lower.shape[0])
    count = len(resolved.sizes)
    return run_ga(
        fun, np.tile(lower, (count, 1)), np.tile(upper, (count, 1)), options, resolved, np.random.default_rng(seed)
    )


def test_switch_off_gives_the_numpy_engines_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """PLANAR_REDUNDANT_COMPILED=0: optim.ga is ga_engine.run_ga's run; switched on, another (the kernels') stream."""
    lower, upper = box(3, 5.12)
    options = GAOptions(population_size=30)
    engine = _numpy_engine_run(rastrigin, lower, upper, options, 2)
    on = ga(rastrigin, lower, upper, options, seed=2)
    assert not np.array_equal(on.population, engine.population)
    monkeypatch.setenv("PLANAR_REDUNDANT_COMPILED", "0")
    assert not ga_compiled.enabled()
    off = ga(rastrigin, lower, upper, options, seed=2)
    np.testing.assert_array_equal(off.population, engine.population)
    assert (off.fun, off.nit, off.message) == (engine.fun, engine.nit, engine.message)


@pytest.mark.parametrize(
    "options",
    [
        GAOptions(population_size=20, scaling="proportional"),
        GAOptions(population_size=20, selection="tournament"),
        GAOptions(population_size=20, selection="roulette"),
        GAOptions(population_size=20, crossover="heuristic"),
        GAOptions(population_size=20, crossover="arithmetic"),
        GAOptions(population_size=(10, 10), migration_interval=5),
    ],
    ids=["proportional", "tournament", "roulette", "heuristic", "arithmetic", "subpopulations"],
)
def test_other_operators_keep_the_numpy_engine(options: GAOptions) -> None:
    """Operators the kernels do not implement (and subpopulations) run ga_engine.run_ga, whatever the switch."""
    lower, upper = box(3, 5.12)
    res = ga(rastrigin, lower, upper, options, seed=1)
    engine = _numpy_engine_run(rastrigin, lower, upper, options, 1)
    np.testing.assert_array_equal(res.population, engine.population)
    assert (res.fun, res.nit, res.message) == (engine.fun, engine.nit, engine.message)


def test_supported_names_the_compiled_operator_set() -> None:
    """supported: rank, stochastic uniform, scattered, one population (any time limit); not the other operators."""
    assert ga_compiled.supported(GAOptions(time_limit=5.0), GAOptions().resolve(3))
    assert not ga_compiled.supported(GAOptions(crossover="heuristic"), GAOptions().resolve(3))
    two = GAOptions(population_size=(10, 10))
    assert not ga_compiled.supported(two, two.resolve(3))


@pytest.mark.parametrize("size", [1, (4, 1)])
def test_a_population_of_one_is_refused_with_the_default_elites(size) -> None:
    """ceil(0.05 P) default elites fill a (sub)population of 1: no children, so an OptionsError naming
    population_size (not a ZeroDivisionError from the numpy engine, nor a GA that never changes)."""
    from planar_redundant.errors import OptionsError

    with pytest.raises(OptionsError, match=r"population_size.*at least 2 individuals"):
        GAOptions(population_size=size).resolve(3)
    with pytest.raises(OptionsError, match="population_size"):
        ga(sphere, -np.ones(3), np.ones(3), GAOptions(population_size=size, max_generations=5), seed=0)
