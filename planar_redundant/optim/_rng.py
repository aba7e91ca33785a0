"""One random generator per run, created once from the user's seed."""

from __future__ import annotations

import numpy as np

from planar_redundant._validate import integer

#: What every public solver accepts as ``seed``.
SeedLike = int | np.random.Generator | None


def as_generator(seed: SeedLike) -> np.random.Generator:
    """Return the generator for ``seed``; never touches numpy's global RNG.

    Args:
        seed: ``None`` (fresh OS entropy), a non-negative ``int``, or a
            ``numpy.random.Generator`` that is used as is (so its state advances).

    Raises:
        OptionsError: For any other type, a bool, or a negative integer.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(
        integer("seed", seed, 0, expected="a non-negative int, a numpy.random.Generator or None")
    )
