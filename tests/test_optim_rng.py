"""Seeds: one generator per run, the global RNG untouched."""

from __future__ import annotations

import numpy as np
import pytest

from planar_redundant.errors import OptionsError
from planar_redundant.optim._rng import as_generator


def test_int_seed_gives_a_reproducible_generator() -> None:
    assert as_generator(7).random() == as_generator(7).random()


def test_generator_is_used_as_is() -> None:
    rng = np.random.default_rng(1)
    assert as_generator(rng) is rng


def test_none_gives_fresh_entropy() -> None:
    assert isinstance(as_generator(None), np.random.Generator)


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True, np.random.RandomState(0)])
def test_bad_seeds_are_refused(seed: object) -> None:
    with pytest.raises(OptionsError, match=r"seed=.*expected a non-negative int, a numpy.random.Generator or None"):
        as_generator(seed)  # type: ignore[arg-type]


def test_the_global_rng_is_never_touched() -> None:
    from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search

    # The legacy global RNG is used here on purpose, to check that it is left alone.
    np.random.seed(123)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    sphere = lambda x: np.sum(x**2, axis=-1)  # noqa: E731
    ga(sphere, -np.ones(2), np.ones(2), GAOptions(population_size=10, max_generations=5), seed=None)
    pattern_search(sphere, np.ones(2), None, None, PatternSearchOptions(polling_order="random", search="latin_hypercube"))
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002
