"""The genetic algorithm: convergence, bounds, bookkeeping, stopping, hybrid, reproducibility."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planar_redundant.errors import OptionsError
from planar_redundant.optim import GAOptions, GAState, ObjectiveError, PatternSearchOptions, ga
from planar_redundant.optim.problems import rastrigin, rosenbrock, sphere

ROOT = Path(__file__).resolve().parent.parent





def box(n: int, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    return -half_width * np.ones(n), half_width * np.ones(n)


PAPER = GAOptions(population_size=100, elite_count=2, max_generations=200)
REFINE = PatternSearchOptions(complete_poll=True, mesh_tolerance=1e-10, step_tolerance=1e-10, function_tolerance=1e-14, max_function_evaluations=50_000)


# --- convergence --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_10(seed: int) -> None:
    res = ga(sphere, *box(10, 5.12), PAPER, seed=seed)
    assert res.fun < 0.05
    assert res.nit == 200 and res.exit_flag == 0 and not res.success


@pytest.fixture
def numpy_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    """Run optim.ga on the numpy engine: the seeds of the tests using this were picked on its stream
    (the compiled operators draw another stream; their convergence is tested in tests/test_ga_compiled.py)."""
    monkeypatch.setenv("PLANAR_REDUNDANT_COMPILED", "0")


@pytest.mark.usefixtures("numpy_engine")
def test_rosenbrock_2_with_hybrid() -> None:
    res = ga(
        rosenbrock,
        *box(2, 2.048),
        PAPER,
        seed=0,
        hybrid=PatternSearchOptions(mesh_tolerance=1e-10, step_tolerance=1e-10, function_tolerance=1e-16, max_function_evaluations=20_000),
    )
    assert res.hybrid is not None
    assert res.hybrid.fun < 1e-3
    assert res.fun == min(res.hybrid.fun, float(res.scores.min()))


@pytest.mark.usefixtures("numpy_engine")
def test_rosenbrock_2_ga_alone() -> None:
    res = ga(rosenbrock, *box(2, 2.048), PAPER, seed=0)
    assert res.fun < 0.01
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=0.1)


@pytest.mark.slow
def test_rosenbrock_10_with_hybrid() -> None:
    options = GAOptions(population_size=100, elite_count=2, max_generations=1000, max_stall_generations=100)
    refine = PatternSearchOptions(mesh_tolerance=1e-12, step_tolerance=1e-12, function_tolerance=1e-14, max_iterations=10**6, max_function_evaluations=10**6)
    res = ga(rosenbrock, *box(10, 2.048), options, seed=0, hybrid=refine)
    assert res.fun < 1e-12
    np.testing.assert_allclose(res.x, np.ones(10), atol=1e-5)


@pytest.mark.usefixtures("numpy_engine")
def test_rosenbrock_10_improves_a_lot() -> None:
    res = ga(rosenbrock, *box(10, 2.048), PAPER, seed=2)
    start = rosenbrock(np.random.default_rng(0).uniform(-2.048, 2.048, (100, 10))).min()
    assert res.fun < 1.0 < start / 10


@pytest.mark.parametrize("n", [5, 10])
def test_rastrigin_global_minimum_with_hybrid(n: int) -> None:
    res = ga(rastrigin, *box(n, 5.12), PAPER, seed=0, hybrid=REFINE)
    assert res.fun < 1e-8
    np.testing.assert_allclose(res.x, 0.0, atol=1e-5)


@pytest.mark.parametrize(
    "options",
    [
        GAOptions(scaling="proportional"),
        GAOptions(selection="roulette"),
        GAOptions(selection="tournament", tournament_size=3),
        GAOptions(crossover="heuristic"),
        GAOptions(crossover="arithmetic"),
        GAOptions(population_size=(20, 20, 20), migration_interval=5),
        GAOptions(population_size=(30, 30), migration_direction="both", migration_interval=5),
    ],
    ids=["proportional", "roulette", "tournament", "heuristic", "arithmetic", "subpopulations", "both-ways"],
)
def test_every_operator_choice_minimises_the_sphere(options: GAOptions) -> None:
    from dataclasses import replace

    options = replace(options, max_generations=100, max_stall_generations=100)
    lower, upper = box(4, 5.12)
    res = ga(sphere, lower, upper, options, seed=0)
    # What a GA does that uniform random search with the same budget does not: 200 random searches of
    # res.nfev points each end at a median of ~0.6; every operator choice ends below all but the best 5 %.
    rng = np.random.default_rng(12345)
    random_best = np.array([sphere(rng.uniform(lower, upper, (res.nfev, 4))).min() for _ in range(200)])
    assert res.fun < np.quantile(random_best, 0.05), (res.fun, np.quantile(random_best, [0.05, 0.5]))
    assert res.fun < 0.1 * np.median(random_best)


# --- bounds -------------------------------------------------------------------------------


@pytest.mark.parametrize("crossover", ["scattered", "heuristic", "arithmetic"])
def test_individuals_never_leave_the_bounds(crossover: str) -> None:
    """The optimum is outside the box, heuristic crossover overshoots and mutation is wide."""
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.0, 2.5])  # a zero-width coordinate too
    seen: list[bool] = []

    def pulled_out(x: np.ndarray) -> np.ndarray:
        seen.append(bool(np.all((x >= lower) & (x <= upper))))
        return np.sum((x - 10.0) ** 2, axis=-1)

    def check(state: GAState) -> None:
        assert np.all((state.population >= lower) & (state.population <= upper))

    options = GAOptions(population_size=30, max_generations=40, crossover=crossover, mutation_scale=3.0)
    res = ga(pulled_out, lower, upper, options, seed=0, callback=check)
    assert all(seen)
    np.testing.assert_allclose(res.x, [1.0, 0.0, 2.5], atol=0.05)


# --- bookkeeping --------------------------------------------------------------------------


def test_one_call_per_generation_and_elites_are_not_rescored() -> None:
    sizes: list[int] = []

    def counted(x: np.ndarray) -> np.ndarray:
        sizes.append(x.shape[0])
        return sphere(x)

    res = ga(counted, *box(3, 1.0), GAOptions(population_size=20, elite_count=3, max_generations=7), seed=0)
    assert sizes == [20] + [17] * 7
    assert res.nfev == 20 + 7 * 17 == sum(sizes)
    assert res.nit == 7


def test_subpopulations_are_scored_in_one_call() -> None:
    sizes: list[int] = []

    def counted(x: np.ndarray) -> np.ndarray:
        sizes.append(x.shape[0])
        return sphere(x)

    options = GAOptions(population_size=(10, 20), elite_count=2, max_generations=3, migration_interval=1)
    res = ga(counted, *box(3, 1.0), options, seed=0)
    assert sizes == [30, 26, 26, 26]
    assert res.population.shape == (30, 3)


def test_history_has_the_initial_population_and_one_entry_per_generation() -> None:
    res = ga(sphere, *box(3, 1.0), GAOptions(population_size=20, max_generations=12), seed=0)
    assert res.history["best"].shape == res.history["mean"].shape == (13,)
    assert np.all(np.diff(res.history["best"]) <= 0)  # elitism: the best never gets worse
    assert np.all(res.history["mean"] >= res.history["best"])
    assert res.history["best"][-1] == res.scores.min() == res.fun
    np.testing.assert_array_equal(res.x, res.population[np.argmin(res.scores)])


def test_without_elites_the_best_ever_is_returned() -> None:
    res = ga(sphere, *box(3, 1.0), GAOptions(population_size=10, elite_count=0, max_generations=30), seed=0)
    assert res.fun == res.history["best"].min()
    assert sphere(res.x[None])[0] == res.fun


def test_nan_scores_count_as_infinite() -> None:
    def holes(x: np.ndarray) -> np.ndarray:
        return np.where(x[:, 0] > 0.0, np.nan, sphere(x))

    res = ga(holes, *box(2, 1.0), GAOptions(population_size=20, max_generations=20), seed=0)
    assert res.x[0] <= 0.0 and np.isfinite(res.fun)
    # Every NaN score is kept as +inf, every other as the objective's value.
    nan = res.population[:, 0] > 0.0
    assert np.all(np.isposinf(res.scores[nan]))
    np.testing.assert_array_equal(res.scores[~nan], sphere(res.population[~nan]))
    # After one generation (children of a uniform population) some are NaN-scored: +inf, and never the best.
    first = ga(holes, *box(2, 1.0), GAOptions(population_size=20, max_generations=1), seed=0)
    assert np.isposinf(first.scores).any() and np.isfinite(first.fun) and first.x[0] <= 0.0


def test_initial_population_is_used_and_completed() -> None:
    start = np.array([[0.0, 0.0], [0.5, 0.5]])
    scored: list[np.ndarray] = []

    def keep_first(x: np.ndarray) -> np.ndarray:
        if not scored:
            scored.append(x.copy())
        return sphere(x)

    res = ga(keep_first, *box(2, 1.0), GAOptions(population_size=10, max_generations=2), seed=0, initial_population=start)
    np.testing.assert_array_equal(scored[0][:2], start)
    assert scored[0].shape == (10, 2)
    assert res.fun == 0.0


# --- stopping -----------------------------------------------------------------------------


def test_exit_flag_0_max_generations() -> None:
    res = ga(sphere, *box(2, 1.0), GAOptions(population_size=10, max_generations=5), seed=0)
    assert (res.exit_flag, res.nit) == (0, 5) and "max_generations" in res.message


def test_exit_flag_minus_5_time_limit() -> None:
    res = ga(sphere, *box(2, 1.0), GAOptions(population_size=10, time_limit=1e-9), seed=0)
    assert (res.exit_flag, res.nit) == (-5, 1) and "time_limit" in res.message


def test_exit_flag_3_stall_generations() -> None:
    """A flat objective never improves: stops once more than 5 generations passed without improvement."""
    res = ga(lambda x: np.ones(x.shape[0]), *box(2, 1.0), GAOptions(population_size=10, max_stall_generations=5), seed=0)
    assert (res.exit_flag, res.nit) == (3, 6) and res.success


def test_exit_flag_5_fitness_limit() -> None:
    res = ga(sphere, *box(2, 1.0), GAOptions(population_size=20, fitness_limit=1e-3), seed=0)
    assert res.exit_flag == 5 and res.fun <= 1e-3
    assert res.history["best"][-2] > 1e-3


def test_exit_flag_1_function_tolerance() -> None:
    """Around 1e9 every improvement is a relative change far below 1e-6."""
    res = ga(lambda x: 1e9 + sphere(x), *box(2, 1.0), GAOptions(population_size=20, max_stall_generations=5), seed=0)
    assert (res.exit_flag, res.nit) == (1, 6) and "function_tolerance" in res.message


def test_exit_flag_minus_1_callback() -> None:
    states: list[GAState] = []

    def stop_at_three(state: GAState) -> bool:
        states.append(state)
        return state.generation == 3

    res = ga(sphere, *box(2, 1.0), GAOptions(population_size=10, max_generations=50), seed=0, callback=stop_at_three)
    assert (res.exit_flag, res.nit) == (-1, 3) and "callback" in res.message
    assert [s.generation for s in states] == [1, 2, 3]
    last = states[-1]
    assert last.best_f == res.fun and last.nfev == res.nfev
    np.testing.assert_array_equal(last.best_x, res.x)
    assert not last.population.flags.writeable


# --- hybrid -------------------------------------------------------------------------------


def test_hybrid_result_is_kept_when_strictly_better() -> None:
    res = ga(sphere, *box(3, 1.0), GAOptions(population_size=20, max_generations=10), seed=0, hybrid=PatternSearchOptions())
    assert res.hybrid is not None and res.hybrid_accepted
    assert res.fun == res.hybrid.fun < res.scores.min()
    np.testing.assert_array_equal(res.x, res.hybrid.x)
    assert res.nfev == 20 + 10 * 19 + res.hybrid.nfev
    assert "improved" in res.message


def test_hybrid_result_is_dropped_when_not_better() -> None:
    """On a plateau the pattern search cannot strictly improve: the GA's point stays."""
    plateau = lambda x: np.floor(np.sum(x**2, axis=-1) + 0.5)  # noqa: E731
    plain = ga(plateau, *box(3, 1.0), GAOptions(population_size=20, max_generations=10), seed=4)
    res = ga(plateau, *box(3, 1.0), GAOptions(population_size=20, max_generations=10), seed=4, hybrid=PatternSearchOptions())
    assert res.hybrid is not None and not res.hybrid_accepted
    assert res.fun == plain.fun == 0.0
    np.testing.assert_array_equal(res.x, plain.x)
    assert res.nfev == plain.nfev + res.hybrid.nfev


# --- reproducibility ----------------------------------------------------------------------


def _fingerprint(seed: object) -> tuple[bytes, float, int]:
    options = GAOptions(population_size=30, max_generations=20, selection="tournament")
    res = ga(rastrigin, *box(4, 5.12), options, seed=seed, hybrid=PatternSearchOptions(polling_order="random", max_iterations=20))  # type: ignore[arg-type]
    return res.population.tobytes() + res.x.tobytes(), res.fun, res.nfev


def test_one_seed_gives_bit_identical_runs() -> None:
    assert _fingerprint(11) == _fingerprint(11)
    assert _fingerprint(11) != _fingerprint(12)
    assert _fingerprint(np.random.default_rng(11)) == _fingerprint(np.random.default_rng(11))


def test_bit_identical_in_a_fresh_interpreter() -> None:
    script = textwrap.dedent(
        """
        import numpy as np
        from planar_redundant.optim import GAOptions, PatternSearchOptions, ga
        f = lambda x: 10.0 * x.shape[-1] + np.sum(x**2 - 10.0 * np.cos(2.0 * np.pi * x), axis=-1)
        res = ga(f, -5.12 * np.ones(4), 5.12 * np.ones(4), GAOptions(population_size=30, max_generations=20, selection="tournament"),
                 seed=11, hybrid=PatternSearchOptions(polling_order="random", max_iterations=20))
        print((res.population.tobytes() + res.x.tobytes()).hex(), repr(res.fun), res.nfev)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT)}, check=True)
    data, fun, nfev = _fingerprint(11)
    assert done.stdout.split() == [data.hex(), repr(fun), str(nfev)]


# --- validation ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("lower", "upper", "pattern"),
    [
        (np.array([0.0, -np.inf]), np.ones(2), r"(?s)lower=.*expected finite entries"),
        (np.zeros(2), np.array([1.0, np.nan]), r"(?s)upper=.*expected no NaN"),
        (np.array([0.0, 2.0]), np.ones(2), r"lower <= upper everywhere"),
        (np.zeros(2), np.ones(3), r"(?s)upper=.*expected shape \(2,\), got shape \(3,\)"),
        (np.zeros((2, 2)), np.ones((2, 2)), r"(?s)lower=.*got shape \(2, 2\)"),
        (None, np.ones(2), r"lower=None"),
    ],
)
def test_bad_bounds_are_refused(lower: object, upper: object, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        ga(sphere, lower, upper)


def test_bad_arguments_are_refused() -> None:
    lower, upper = box(2, 1.0)
    with pytest.raises(OptionsError, match=r"options=.*expected a GAOptions instance"):
        ga(sphere, lower, upper, PatternSearchOptions())  # type: ignore[arg-type]
    with pytest.raises(OptionsError, match=r"hybrid=.*expected a PatternSearchOptions instance or None"):
        ga(sphere, lower, upper, hybrid=GAOptions())  # type: ignore[arg-type]
    with pytest.raises(OptionsError, match=r"callback=3: expected a callable or None"):
        ga(sphere, lower, upper, callback=3)  # type: ignore[arg-type]
    with pytest.raises(OptionsError, match=r"seed=-1"):
        ga(sphere, lower, upper, seed=-1)


@pytest.mark.parametrize(
    ("population", "pattern"),
    [
        (np.zeros((3, 3)), r"(?s)initial_population=.*expected shape \(k, 2\) with 1 <= k <= 10, got shape \(3, 3\)"),
        (np.zeros((11, 2)), r"(?s)initial_population=.*got shape \(11, 2\)"),
        (np.array([[0.0, np.nan]]), r"(?s)initial_population=.*expected finite entries"),
        (np.array([[0.0, 2.0]]), r"(?s)initial_population=.*row 0, variable 1: 2 not in \[-1, 1\]"),
    ],
)
def test_bad_initial_population_is_refused(population: np.ndarray, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        ga(sphere, *box(2, 1.0), GAOptions(population_size=10), initial_population=population)


def test_objective_with_the_wrong_shape_is_refused() -> None:
    with pytest.raises(ObjectiveError, match=r"objective returned shape \(10, 1\) for points of shape \(10, 2\): expected \(10,\)"):
        ga(lambda x: sphere(x)[:, None], *box(2, 1.0), GAOptions(population_size=10))


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["scattered", "heuristic", "arithmetic"]), st.sampled_from(["stochastic_uniform", "roulette", "tournament"]))
def test_random_boxes_are_never_left(seed: int, crossover: str, selection: str) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 6))
    lower = rng.uniform(-5.0, 5.0, n)
    upper = lower + rng.choice([0.0, 1e-9, 1.0, 10.0], n)
    target = rng.normal(scale=20.0, size=n)  # usually outside the box

    def fun(x: np.ndarray) -> np.ndarray:
        assert np.all((x >= lower) & (x <= upper))
        return np.sum((x - target) ** 2, axis=-1)

    options = GAOptions(population_size=12, max_generations=15, crossover=crossover, selection=selection, mutation_scale=2.0)
    res = ga(fun, lower, upper, options, seed=seed)
    assert np.all((res.population >= lower) & (res.population <= upper))
