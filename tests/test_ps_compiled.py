"""optim.pattern_search with a Python objective on the compiled poll kernels (issue 15, optim.ps_compiled).

Without search step and with consecutive or success polling, the iterations run on
``ps_poll`` / ``ps_accept`` around the objective; the run is the numpy engine's
(``PLANAR_REDUNDANT_COMPILED=0``): same points, values, counts, meshes, exit flags,
messages and history, single and batched, bounded or not, on every poll option.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pytest

from planar_redundant.optim import PatternSearchOptions, ga_compiled, pattern_search
from planar_redundant.optim.problems import rastrigin, rosenbrock, sphere

pytestmark = pytest.mark.skipif(not ga_compiled.enabled(), reason="numba not available or switched off")


def _both(monkeypatch: pytest.MonkeyPatch, *args, **kwargs):
    """``pattern_search(*args, **kwargs)`` on the compiled poll, then on the numpy engine."""
    compiled = pattern_search(*args, **kwargs)
    with monkeypatch.context() as patch:
        patch.setenv(ga_compiled.ENV, "0")
        numpy = pattern_search(*args, **kwargs)
    return compiled, numpy


def assert_same(a, b) -> None:
    """Every field equal, bit for bit (the history too: it is summed by numpy in both)."""
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.fun, b.fun)
    for name in ("nfev", "nit", "exit_flag", "success", "mesh_size"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.message == b.message
    for key in ("best", "max_mesh_size"):
        np.testing.assert_array_equal(a.history[key], b.history[key], err_msg=key)


def test_compiled_poll_is_used_only_without_search_and_random_polling(monkeypatch: pytest.MonkeyPatch) -> None:
    """The dispatch: consecutive / success polling without search step and numba on; otherwise the numpy loop."""
    used: list[bool] = []
    from planar_redundant.optim import ps_compiled

    original = ps_compiled.solve_compiled
    monkeypatch.setattr(ps_compiled, "solve_compiled", lambda run: (used.append(True), original(run)))
    x0 = np.array([0.3, -0.2])
    pattern_search(sphere, x0, -np.ones(2), np.ones(2), PatternSearchOptions(polling_order="success"))
    assert used == [True]
    pattern_search(sphere, x0, -np.ones(2), np.ones(2), PatternSearchOptions(polling_order="random"), seed=0)
    pattern_search(sphere, x0, -np.ones(2), np.ones(2), PatternSearchOptions(search="latin_hypercube"), seed=0)
    monkeypatch.setenv(ga_compiled.ENV, "0")
    pattern_search(sphere, x0, -np.ones(2), np.ones(2))
    assert used == [True]


OPTION_GRID = [
    PatternSearchOptions(poll_method=poll, complete_poll=complete, polling_order=order, scale_mesh=scaled)
    for poll, complete, order, scaled in itertools.product(("2N", "N+1"), (False, True), ("consecutive", "success"), (True, False))
]


def _option_id(o: PatternSearchOptions) -> str:
    return f"{o.poll_method}-{'complete' if o.complete_poll else 'opp'}-{o.polling_order}-{'scaled' if o.scale_mesh else 'unscaled'}"


@pytest.mark.parametrize("options", OPTION_GRID, ids=_option_id)
@pytest.mark.parametrize(
    ("fun", "n", "bounds"),
    [(rosenbrock, 2, "box"), (rastrigin, 3, "box"), (sphere, 4, "none"), (rosenbrock, 3, "lower only")],
    ids=["rosenbrock2-box", "rastrigin3-box", "sphere4-unbounded", "rosenbrock3-half"],
)
def test_single_problem_run_is_the_numpy_engines(
    monkeypatch: pytest.MonkeyPatch, options: PatternSearchOptions, fun: Callable, n: int, bounds: str
) -> None:
    """One problem, every poll option and kind of bounds: x, f, counts, mesh, flag, message, history bit for bit."""
    rng = np.random.default_rng(n)
    x0 = rng.uniform(-1.5, 1.5, n)
    lower, upper = {"box": (-2.0 * np.ones(n), 1.7 * np.ones(n)), "none": (None, None), "lower only": (-0.5 * np.ones(n), None)}[bounds]
    compiled, numpy = _both(monkeypatch, fun, x0, lower, upper, options)
    assert_same(compiled, numpy)


@pytest.mark.parametrize("complete", [False, True])
@pytest.mark.parametrize("order", ["consecutive", "success"])
def test_batched_problems_with_their_own_boxes_and_budgets_are_the_numpy_engines(
    monkeypatch: pytest.MonkeyPatch, complete: bool, order: str
) -> None:
    """40 problems at once, per-problem boxes (some starting outside), a budget that stops some: the numpy run."""
    rng = np.random.default_rng(3)
    m, n = 40, 3
    centres = rng.uniform(-1, 1, (m, n))
    lower, upper = -rng.uniform(0.2, 2.0, (m, n)), rng.uniform(0.2, 2.0, (m, n))
    x0 = rng.uniform(-2.5, 2.5, (m, n))

    def fun(x: np.ndarray) -> np.ndarray:
        return np.abs(x - centres[:, None, :]).sum(axis=-1) + rastrigin(x) * 0.01

    options = PatternSearchOptions(complete_poll=complete, polling_order=order, max_function_evaluations=400)
    compiled, numpy = _both(monkeypatch, fun, x0, lower, upper, options)
    assert_same(compiled, numpy)
    assert set(np.unique(numpy.exit_flag)) >= {0, 1}  # both the budget and the mesh stopped some


def test_step_and_decrease_stops_and_nan_values_are_the_numpy_engines(monkeypatch: pytest.MonkeyPatch) -> None:
    """step_tolerance above mesh_tolerance (flags 2 and 3 possible) and NaN holes (+inf): the numpy run."""

    def holes(x: np.ndarray) -> np.ndarray:
        f = sphere(x - 0.3)
        f[(x[..., 0] > 0.6)] = np.nan
        return f

    rng = np.random.default_rng(8)
    x0 = rng.uniform(-1, 0.5, (25, 2))
    options = PatternSearchOptions(step_tolerance=1e-2, mesh_tolerance=1e-9, function_tolerance=1e-3)
    compiled, numpy = _both(monkeypatch, holes, x0, -np.ones(2), np.ones(2), options)
    assert_same(compiled, numpy)
    assert {2, 3} & set(np.unique(numpy.exit_flag).tolist())


def test_objective_gets_a_fresh_read_only_array_per_poll() -> None:
    """Each call sees its own (k, n) trial points, read-only; kept arrays are not overwritten by later polls."""
    kept: list[np.ndarray] = []

    def keep(x: np.ndarray) -> np.ndarray:
        assert not x.flags.writeable
        kept.append(x)
        return sphere(x)

    res = pattern_search(keep, np.array([0.7, -0.4]), -np.ones(2), np.ones(2), PatternSearchOptions(max_iterations=6))
    assert len(kept) == 7 and kept[0].shape == (1, 2) and all(k.shape == (4, 2) for k in kept[1:])
    assert len({id(k.base) for k in kept[1:]}) == 6
    assert res.nit == 6
