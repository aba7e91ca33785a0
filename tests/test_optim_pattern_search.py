"""Generalized pattern search: counting, mesh updates, bounds, stopping, batching."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planar_redundant.errors import OptionsError
from planar_redundant.optim import ObjectiveError, PatternSearchOptions, pattern_search

TIGHT = {"mesh_tolerance": 1e-12, "step_tolerance": 1e-12, "function_tolerance": 1e-14}


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum((x - 0.3) ** 2, axis=-1)


class Recorder:
    """An objective that keeps a copy of every batch it was called with."""

    def __init__(self, fun):  # type: ignore[no-untyped-def]
        self.fun = fun
        self.calls: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls.append(np.array(x))
        return self.fun(x)


# --- counting ---------------------------------------------------------------------------


def test_x0_is_evaluation_one() -> None:
    res = pattern_search(sphere, np.zeros(2), options=PatternSearchOptions(initial_mesh_size=1e-7))
    assert res.nfev == 1 and res.nit == 0 and res.exit_flag == 1


def test_opportunistic_success_on_the_second_direction_makes_three_evaluations() -> None:
    """f = x1^2 + (x2 - 1)^2 from 0: +e1 is worse (2 > 1), +e2 improves (0): 1 + 2 evaluations."""
    fun = Recorder(lambda x: x[:, 0] ** 2 + (x[:, 1] - 1.0) ** 2)
    options = PatternSearchOptions(max_iterations=1, scale_mesh=False)
    res = pattern_search(fun, np.zeros(2), None, None, options)
    assert res.nfev == 3
    np.testing.assert_array_equal(res.x, [0.0, 1.0])
    assert res.exit_flag == 0 and "max_iterations (1)" in res.message
    assert len(fun.calls) == 2  # x0, then the whole poll set in one call


def test_complete_poll_charges_every_poll_point() -> None:
    options = PatternSearchOptions(max_iterations=1, complete_poll=True)
    assert pattern_search(sphere, np.zeros(3), None, None, options).nfev == 1 + 6


def test_infeasible_poll_points_are_dropped_not_counted_not_evaluated() -> None:
    """x0 on the lower bound: -e1 leaves the box and is neither evaluated nor counted."""
    fun = Recorder(lambda x: x[:, 0] + 10.0)
    options = PatternSearchOptions(max_iterations=1, scale_mesh=False)
    res = pattern_search(fun, np.array([0.0]), np.array([0.0]), np.array([5.0]), options)
    assert res.nfev == 2  # x0 and +e1 (worse)
    assert all(np.all((call >= 0.0) & (call <= 5.0)) for call in fun.calls)
    assert res.x[0] == 0.0


def test_nfev_never_exceeds_the_budget() -> None:
    options = PatternSearchOptions(max_function_evaluations=10, complete_poll=True)
    res = pattern_search(sphere, np.zeros(3), None, None, options)
    assert res.nfev == 10 and res.exit_flag == 0
    assert "max_function_evaluations (10)" in res.message


# --- poll points, expansion and contraction -----------------------------------------------


@pytest.mark.parametrize(
    ("method", "expected"),
    [("2N", [[1.5, 2.0], [1.0, 2.5], [0.5, 2.0], [1.0, 1.5]]), ("N+1", [[1.5, 2.0], [1.0, 2.5], [0.5, 1.5]])],
)
def test_poll_points_around_x(method: str, expected: list[list[float]]) -> None:
    fun = Recorder(lambda x: np.zeros(x.shape[0]))
    options = PatternSearchOptions(poll_method=method, initial_mesh_size=0.5, scale_mesh=False, max_iterations=1)
    pattern_search(fun, np.array([1.0, 2.0]), None, None, options)
    np.testing.assert_array_equal(fun.calls[1], expected)


def test_scaled_poll_points_with_bounds_of_pi() -> None:
    """ScaleMesh with +-pi bounds multiplies the steps by 4: mesh 0.25 gives steps of 1."""
    fun = Recorder(lambda x: np.zeros(x.shape[0]))
    options = PatternSearchOptions(initial_mesh_size=0.25, max_iterations=1)
    pattern_search(fun, np.zeros(1), -np.pi * np.ones(1), np.pi * np.ones(1), options)
    np.testing.assert_array_equal(fun.calls[1], [[1.0], [-1.0]])


def test_mesh_doubles_on_success_and_halves_on_failure() -> None:
    """f = (x - 10)^2 from 0, 1-D, opportunistic, by hand:

    it  mesh  trials     outcome        it  mesh  trials     outcome
    1   1     1, -1      1 (81)         6   8     19, 3      fail
    2   2     3, -1      3 (49)         7   4     15, 7      fail
    3   4     7, -1      7 (9)          8   2     13, 9      fail (f(9) = 1 = f(11))
    4   8     15, -1     fail           9   1     12, 10     10 (0)
    5   4     11, 3      11 (1)
    """
    fun = Recorder(lambda x: (x[:, 0] - 10.0) ** 2)
    options = PatternSearchOptions(scale_mesh=False, max_iterations=9)
    res = pattern_search(fun, np.zeros(1), None, None, options)
    trials = [call[:, 0].tolist() for call in fun.calls[1:]]
    assert trials == [[1, -1], [3, -1], [7, -1], [15, -1], [11, 3], [19, 3], [15, 7], [13, 9], [12, 10]]
    np.testing.assert_array_equal(res.history["max_mesh_size"], [1, 2, 4, 8, 4, 8, 4, 2, 1, 2])
    assert res.x[0] == 10.0 and res.mesh_size == 2.0
    assert res.nfev == 1 + 1 + 1 + 1 + 2 + 1 + 2 + 2 + 2 + 2


def test_expansion_contraction_factors_and_max_mesh() -> None:
    fun = lambda x: (x[:, 0] - 100.0) ** 2  # noqa: E731
    options = PatternSearchOptions(scale_mesh=False, expansion_factor=3.0, contraction_factor=0.25, max_mesh_size=20.0, max_iterations=5)
    res = pattern_search(fun, np.zeros(1), None, None, options)
    # successes at 1, 3, 9, then the mesh is capped at 20: 1 -> 3 -> 9 -> 20 -> 20 -> 20
    np.testing.assert_array_equal(res.history["max_mesh_size"], [1, 3, 9, 20, 20, 20])
    options = PatternSearchOptions(scale_mesh=False, contraction_factor=0.25, max_iterations=3)
    res = pattern_search(lambda x: np.abs(x[:, 0]), np.zeros(1), None, None, options)
    np.testing.assert_array_equal(res.history["max_mesh_size"], [1, 0.25, 0.0625, 0.015625])


# --- polling order ------------------------------------------------------------------------


def test_success_order_polls_the_last_successful_direction_first() -> None:
    """Moving along -e2 (position 3 of 2N in 2-D) puts -e2 first in the next poll."""
    fun = Recorder(lambda x: x[:, 1])
    options = PatternSearchOptions(polling_order="success", scale_mesh=False, max_iterations=2)
    pattern_search(fun, np.zeros(2), None, None, options)
    np.testing.assert_array_equal(fun.calls[1], [[1, 0], [0, 1], [-1, 0], [0, -1]])
    # mesh 2 around (0, -1), order -e2, +e1, +e2, -e1
    np.testing.assert_array_equal(fun.calls[2], [[0, -3], [2, -1], [0, 1], [-2, -1]])


def test_random_order_is_reproducible_and_converges() -> None:
    options = PatternSearchOptions(polling_order="random", **TIGHT)
    first = pattern_search(sphere, np.zeros(4), None, None, options, seed=3)
    again = pattern_search(sphere, np.zeros(4), None, None, options, seed=3)
    assert first.x.tobytes() == again.x.tobytes() and first.nfev == again.nfev
    assert first.fun < 1e-20


# --- stopping -----------------------------------------------------------------------------


@pytest.mark.parametrize("complete", [False, True])
def test_smooth_objective_to_a_mesh_of_1e_12(complete: bool) -> None:
    options = PatternSearchOptions(complete_poll=complete, max_iterations=10_000, **TIGHT)
    res = pattern_search(sphere, np.array([2.0, -1.0, 0.5]), -np.pi * np.ones(3), np.pi * np.ones(3), options)
    assert res.exit_flag == 1 and res.mesh_size < 1e-12
    np.testing.assert_allclose(res.x, 0.3, atol=1e-11)


def test_non_smooth_sum_of_norms_to_a_mesh_of_1e_12() -> None:
    """Sum of 2-D distances to three targets (the planner's summed position error)."""
    targets = np.array([[0.2, -0.4], [1.0, 0.5], [-0.7, 0.1]])

    def sum_of_norms(x: np.ndarray) -> np.ndarray:
        blocks = x.reshape(*x.shape[:-1], 3, 2)
        return np.linalg.norm(blocks - targets, axis=-1).sum(axis=-1)

    options = PatternSearchOptions(complete_poll=True, max_iterations=20_000, max_function_evaluations=200_000, **TIGHT)
    res = pattern_search(sum_of_norms, np.zeros(6), -2.0 * np.ones(6), 2.0 * np.ones(6), options)
    assert res.exit_flag == 1 and res.mesh_size < 1e-12
    assert res.fun < 1e-10
    np.testing.assert_allclose(res.x.reshape(3, 2), targets, atol=1e-10)


def test_exit_flag_2_step_and_mesh_below_step_tolerance() -> None:
    """f = (x - 0.3)^2: fail (mesh 0.5), move to 0.5 (mesh 1), fail, fail, move to 0.25 by a step of 0.25 with mesh 0.5 < 1."""
    options = PatternSearchOptions(scale_mesh=False, step_tolerance=1.0)
    res = pattern_search(lambda x: (x[:, 0] - 0.3) ** 2, np.zeros(1), None, None, options)
    assert res.exit_flag == 2 and res.nit == 5 and res.x[0] == 0.25
    assert "step_tolerance" in res.message


def test_exit_flag_3_decrease_below_function_tolerance() -> None:
    """Bounds +-pi (scale 4), f = (x - 1)^2: +-4 infeasible, +-2 no better, then a step of 1 to the optimum
    with mesh 0.5 < step_tolerance = 1: the step is not below 1 but the decrease 1 < 10."""
    options = PatternSearchOptions(step_tolerance=1.0, function_tolerance=10.0)
    res = pattern_search(lambda x: (x[:, 0] - 1.0) ** 2, np.zeros(1), -np.pi * np.ones(1), np.pi * np.ones(1), options)
    assert res.exit_flag == 3 and res.x[0] == 1.0 and res.mesh_size == 0.5


def test_matlab_defaults_for_the_limits() -> None:
    """MaxIterations 100 n: a descent along a ray never converges."""
    res = pattern_search(lambda x: -x[:, 0], np.zeros(2), options=PatternSearchOptions(max_mesh_size=1.0))
    assert res.nit == 200 and res.exit_flag == 0 and not res.success


def test_never_worse_than_the_start() -> None:
    rng = np.random.default_rng(0)
    for _ in range(5):
        offset = rng.normal(size=3)
        noisy = lambda x, o=offset: np.sum(np.abs(x - o), axis=-1) + 0.3 * np.sin(40 * x).sum(axis=-1)  # noqa: E731
        x0 = rng.normal(size=3)
        res = pattern_search(noisy, x0, -3 * np.ones(3), 3 * np.ones(3))
        assert res.fun <= noisy(x0[None])[0]


def test_infeasible_start_is_projected_onto_the_bounds() -> None:
    fun = Recorder(sphere)
    res = pattern_search(fun, np.array([5.0, -5.0]), -np.ones(2), np.ones(2))
    np.testing.assert_array_equal(fun.calls[0], [[1.0, -1.0]])
    np.testing.assert_allclose(res.x, 0.3, atol=1e-5)


def test_nan_values_count_as_infeasible() -> None:
    fun = lambda x: np.where(x[:, 0] > 0.5, np.nan, (x[:, 0] - 1.0) ** 2)  # noqa: E731
    res = pattern_search(fun, np.zeros(1), options=PatternSearchOptions(scale_mesh=False))
    assert res.x[0] <= 0.5 and np.isfinite(res.fun)


# --- batched problems ---------------------------------------------------------------------


TARGETS = np.array([[0.0, 0.0], [0.7, -0.2], [2.9, 1.3], [0.123456, 2.0]])


def batched_distance(x: np.ndarray) -> np.ndarray:
    """(m, k, 2) -> (m, k): problem i minimises the distance to TARGETS[i] (non-smooth)."""
    return np.linalg.norm(x - TARGETS[:, None, :], axis=-1)


@pytest.mark.parametrize("complete", [False, True])
@pytest.mark.parametrize("order", ["consecutive", "success"])
def test_batched_problems_match_separate_runs(complete: bool, order: str) -> None:
    options = PatternSearchOptions(complete_poll=complete, polling_order=order, max_iterations=60)
    lower, upper = -np.pi * np.ones(2), np.pi * np.ones(2)
    together = pattern_search(batched_distance, np.zeros((4, 2)), lower, upper, options)
    assert together.x.shape == (4, 2) and together.fun.shape == together.nfev.shape == (4,)
    for i in range(4):
        alone = pattern_search(lambda x, i=i: np.linalg.norm(x - TARGETS[i], axis=-1), np.zeros(2), lower, upper, options)
        assert together.x[i].tobytes() == alone.x.tobytes()
        assert (together.fun[i], together.nfev[i], together.nit[i], together.exit_flag[i]) == (alone.fun, alone.nfev, alone.nit, alone.exit_flag)
        assert together.mesh_size[i] == alone.mesh_size


def test_batched_problems_converge_separately() -> None:
    """Problem 0 starts at its optimum and converges first; its trials are its current point afterwards."""
    fun = Recorder(batched_distance)
    options = PatternSearchOptions(max_iterations=40)
    res = pattern_search(fun, np.zeros((4, 2)), -np.pi * np.ones(2), np.pi * np.ones(2), options)
    assert len(set(res.nit.tolist())) > 1
    assert res.nit[0] == res.nit.min()
    assert all(call.shape[0] == 4 for call in fun.calls)  # every call carries every problem
    late = fun.calls[res.nit[0] + 2]
    np.testing.assert_array_equal(late[0], np.broadcast_to(res.x[0], late[0].shape))
    assert set(res.exit_flag.tolist()) <= {0, 1}
    assert "4 problems:" in res.message


def test_batched_problems_hit_different_stopping_criteria() -> None:
    options = PatternSearchOptions(max_iterations=25, scale_mesh=False)
    x0 = np.array([[0.0, 0.0], [0.7, -0.2], [0.0, 0.0], [0.0, 0.0]])
    res = pattern_search(batched_distance, x0, None, None, options)
    assert res.exit_flag.tolist()[:2] == [1, 1]
    assert 0 in res.exit_flag.tolist()
    np.testing.assert_array_equal(res.success, res.exit_flag > 0)


def test_batched_bounds_per_problem() -> None:
    lower = np.array([[-1.0, -1.0], [1.0, 1.0]])
    upper = np.array([[1.0, 1.0], [2.0, 2.0]])
    res = pattern_search(lambda x: np.sum(x**2, axis=-1), np.array([[0.5, 0.5], [1.5, 1.5]]), lower, upper, PatternSearchOptions(**TIGHT))
    np.testing.assert_allclose(res.x, [[0.0, 0.0], [1.0, 1.0]], atol=1e-11)
    assert np.all(res.x >= lower) and np.all(res.x <= upper)


def test_batched_history_is_a_sum_over_problems() -> None:
    res = pattern_search(batched_distance, np.zeros((4, 2)), None, None, PatternSearchOptions(max_iterations=5))
    assert res.history["best"][0] == pytest.approx(np.linalg.norm(TARGETS, axis=1).sum())
    assert res.history["best"].shape == res.history["max_mesh_size"].shape == (6,)
    assert np.all(np.diff(res.history["best"]) <= 0)


# --- search step --------------------------------------------------------------------------


@pytest.mark.parametrize("search", ["latin_hypercube", "ga"])
def test_search_step_finds_the_far_basin(search: str) -> None:
    """A narrow well far from x0: the poll alone stalls on the plateau, a search over the bounds finds it."""

    def well(x: np.ndarray) -> np.ndarray:
        return np.minimum(1.0, np.sum((x - 2.5) ** 2, axis=-1) / 0.5)

    lower, upper = -3 * np.ones(2), 3 * np.ones(2)
    plain = pattern_search(well, np.array([-2.0, -2.0]), lower, upper)
    assert plain.fun == 1.0
    options = PatternSearchOptions(search=search, complete_search=True, search_points=40)
    res = pattern_search(well, np.array([-2.0, -2.0]), lower, upper, options, seed=1)
    assert res.fun < 1e-6


def test_latin_hypercube_search_counts_its_points() -> None:
    fun = Recorder(sphere)
    options = PatternSearchOptions(search="latin_hypercube", complete_search=True, search_points=7, max_iterations=1)
    res = pattern_search(fun, np.zeros(2), -np.ones(2), np.ones(2), options, seed=0)
    assert fun.calls[1].shape == (7, 2)
    searched_better = sphere(fun.calls[1]).min() < sphere(np.zeros((1, 2)))[0]
    assert res.nfev == 1 + 7 + (0 if searched_better else 4)
    assert len(fun.calls) == (2 if searched_better else 3)  # a successful search skips the poll


def test_batched_search_step() -> None:
    options = PatternSearchOptions(search="ga", search_points=10, search_generations=3, max_iterations=30)
    res = pattern_search(batched_distance, np.zeros((4, 2)), -np.pi * np.ones(2), np.pi * np.ones(2), options, seed=0)
    assert np.all(res.fun <= np.linalg.norm(TARGETS, axis=1))


# --- validation ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("x0", "lower", "pattern"),
    [
        (np.zeros((2, 2, 2)), None, r"(?s)x0=.*got shape \(2, 2, 2\)"),
        (np.zeros(0), None, r"x0=.*got shape \(0,\)"),
        (np.array([0.0, np.nan]), None, r"x0=.*expected finite entries"),
        ("x", None, r"x0='x': expected an array of real numbers"),
        (np.zeros(2), np.zeros(3), r"lower=.*expected shape \(2,\), got shape \(3,\)"),
        (np.zeros((3, 2)), np.zeros((2, 2)), r"(?s)lower=.*expected shape \(2,\) or \(3, 2\), got shape \(2, 2\)"),
        (np.zeros(2), np.array([1.0, 1.0]), r"lower <= upper everywhere"),
    ],
)
def test_bad_inputs_are_refused(x0: object, lower: object, pattern: str) -> None:
    with pytest.raises(OptionsError, match=pattern):
        pattern_search(sphere, x0, lower, np.zeros(2) if lower is not None and np.ndim(lower) == 1 and len(lower) == 2 else None)


def test_bad_options_and_seed_are_refused() -> None:
    with pytest.raises(OptionsError, match=r"options=.*expected a PatternSearchOptions instance"):
        pattern_search(sphere, np.zeros(2), options={"complete_poll": True})  # type: ignore[arg-type]
    with pytest.raises(OptionsError, match=r"seed=-3"):
        pattern_search(sphere, np.zeros(2), seed=-3)


def test_objective_with_the_wrong_shape_is_refused() -> None:
    with pytest.raises(ObjectiveError, match=r"expected \(1,\)"):
        pattern_search(lambda x: np.sum(x), np.zeros(2))
    with pytest.raises(ObjectiveError, match=r"expected \(3, 1\)"):
        pattern_search(lambda x: np.zeros(x.shape[0]), np.zeros((3, 2)))


# --- properties ---------------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["2N", "N+1"]), st.booleans(), st.sampled_from(["consecutive", "success", "random"]))
def test_result_is_feasible_and_never_worse_than_the_start(seed: int, method: str, complete: bool, order: str) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 5))
    lower = rng.uniform(-3.0, 0.0, n)
    upper = lower + rng.uniform(0.0, 3.0, n)
    x0 = rng.uniform(-4.0, 4.0, n)  # may start outside: projected
    centre = rng.normal(size=n)
    fun = lambda x: np.abs(x - centre).sum(axis=-1) + np.sin(5 * x).sum(axis=-1)  # noqa: E731
    options = PatternSearchOptions(poll_method=method, complete_poll=complete, polling_order=order, max_iterations=50)
    res = pattern_search(fun, x0, lower, upper, options, seed=seed)
    assert np.all(res.x >= lower) and np.all(res.x <= upper)
    assert res.fun <= fun(np.clip(x0, lower, upper)[None])[0]
    assert res.fun == fun(res.x[None])[0]
