"""Pieces of the GA engine: coin flips for scattered crossover and the stopping order."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim import GAOptions
from planar_redundant.optim.ga_engine import _stopping, random_bits
from planar_redundant.optim.result import History


def test_random_bits_are_fair_coins_and_reproducible() -> None:
    bits = random_bits(np.random.default_rng(0), (200, 300))
    assert bits.dtype == bool and bits.shape == (200, 300)
    assert abs(bits.mean() - 0.5) < 0.01
    assert abs(np.mean(bits[:, 1:] == bits[:, :-1]) - 0.5) < 0.01  # no correlation between neighbours
    assert random_bits(np.random.default_rng(0), (200, 300)).tobytes() == bits.tobytes()


def _history(values: list[float]) -> History:
    history = History(("best", "mean"), 2)
    for value in values:
        history.append(value, value)
    return history


def test_stopping_tests_run_in_matlabs_order() -> None:
    """Generation limit first, then time, stall (3), fitness limit (5), function tolerance (1)."""
    options = GAOptions(max_stall_generations=2, fitness_limit=0.5, time_limit=10.0)
    flat = _history([1.0, 1.0, 1.0, 1.0])
    assert _stopping(3, 0.0, 0, 1.0, flat, options, 3, 2)[0] == 0
    assert _stopping(3, 11.0, 0, 1.0, flat, options, 9, 2)[0] == -5
    assert _stopping(3, 0.0, 0, 0.1, flat, options, 9, 2)[0] == 3
    assert _stopping(3, 0.0, 1, 0.1, flat, options, 9, 2)[0] == 5
    assert _stopping(3, 0.0, 1, 1.0, flat, options, 9, 2)[0] == 1
    falling = _history([4.0, 3.0, 2.0, 1.0])
    assert _stopping(3, 0.0, 3, 1.0, falling, options, 9, 2) is None
    assert _stopping(2, 0.0, 2, 2.0, falling, options, 9, 2) is None  # generation <= S: no tolerance test yet


def test_history_grows_past_its_capacity() -> None:
    history = _history([float(i) for i in range(10)])
    np.testing.assert_array_equal(history.to_dict()["best"], np.arange(10.0))
    assert history.value("mean", 7) == 7.0
