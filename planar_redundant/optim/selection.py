"""Parent selection from expectations, with the random draws passed in.

Each function takes the random numbers it needs as arguments (the GA driver
draws them from its generator), so the picks are testable by hand.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def _pointer_offsets(n_parents: int) -> np.ndarray:
    # i / n_parents for i = 0 .. n_parents - 1, reused every generation.
    offsets = np.arange(n_parents) / n_parents
    offsets.flags.writeable = False
    return offsets


def _wheel(expectation: np.ndarray, n_parents: int) -> np.ndarray:
    # Lay the expectations end to end on [0, 1]: individual j owns the segment
    # [wheel[j-1], wheel[j]) of length e_j / n_parents.
    return np.cumsum(expectation) / n_parents


def _spin(wheel: np.ndarray, positions: np.ndarray) -> np.ndarray:
    # Index of the segment each position falls in: the first j with
    # position < wheel[j] (MATLAB's test). Round-off can leave wheel[-1] a hair
    # below 1, so a position past it belongs to the last individual.
    picks = np.searchsorted(wheel, positions, side="right")
    np.minimum(picks, wheel.shape[0] - 1, out=picks)
    return picks


def stochastic_uniform_selection(expectation: np.ndarray, n_parents: int, start: float) -> np.ndarray:
    """MATLAB's ``selectionstochunif`` (stochastic universal sampling).

    The wheel (expectations laid on ``[0, 1]``) is read at ``n_parents``
    equally spaced pointers::

        start, start + 1/n_parents, start + 2/n_parents, ...

    so an individual with expectation ``e`` is picked ``floor(e)`` or ``ceil(e)``
    times, with only one random number per generation. The GA driver then
    shuffles the picks (MATLAB's stepGA does the same).

    Args:
        expectation: Expectations, shape ``(P,)``, summing to ``n_parents``.
        n_parents: Number of parents to pick.
        start: First pointer, in ``[0, 1 / n_parents)`` (MATLAB: ``rand / n_parents``).

    Returns:
        Indices of the parents in increasing order, shape ``(n_parents,)``.
    """
    # Pointers are start + i / n_parents (MATLAB accumulates the step, which
    # can differ from this in the last bits).
    positions = start + _pointer_offsets(n_parents)
    return _spin(_wheel(expectation, n_parents), positions)


def roulette_selection(expectation: np.ndarray, n_parents: int, draws: np.ndarray) -> np.ndarray:
    """MATLAB's ``selectionroulette``: one independent spin of the wheel per parent.

    Args:
        expectation: Expectations, shape ``(P,)``, summing to ``n_parents``.
        n_parents: Number of parents to pick.
        draws: Uniform numbers in ``[0, 1)``, shape ``(n_parents,)``.

    Returns:
        Indices of the parents, shape ``(n_parents,)``.
    """
    return _spin(_wheel(expectation, n_parents), draws)


def tournament_selection(expectation: np.ndarray, contestants: np.ndarray) -> np.ndarray:
    """MATLAB's ``selectiontournament``: the contestant with the largest expectation wins.

    Args:
        expectation: Expectations, shape ``(P,)``.
        contestants: Indices drawn uniformly with replacement, shape
            ``(n_parents, tournament_size)``; row ``i`` is tournament ``i``.

    Returns:
        The winner of each tournament (the first one on ties), shape ``(n_parents,)``.
    """
    best = np.argmax(expectation[contestants], axis=1)
    return np.take_along_axis(contestants, best[:, None], axis=1)[:, 0]
