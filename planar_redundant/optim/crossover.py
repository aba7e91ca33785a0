"""Crossover: one child per consecutive pair of (shuffled) parents.

``first`` and ``second`` are the two parents of each child, row for row,
shape ``(k, n)``; the random draws are arguments so the children are testable.
"""

from __future__ import annotations

import numpy as np


def scattered_crossover(first: np.ndarray, second: np.ndarray, take_first: np.ndarray) -> np.ndarray:
    """MATLAB's ``crossoverscattered``: each gene from one parent or the other.

    Gene ``j`` of a child is ``first[j]`` where ``take_first`` is True and
    ``second[j]`` otherwise. MATLAB draws ``take_first = rand > 0.5``; the GA
    driver draws the same fair coin flips from random bits (cheaper than
    uniform doubles). Children of parents inside a box stay inside it.

    Args:
        first, second: Parents, shape ``(k, n)``.
        take_first: Fair coin flips, shape ``(k, n)`` (bool, or uniforms compared
            with 0.5 by the caller).

    Returns:
        Children, shape ``(k, n)``.
    """
    return np.where(take_first, first, second)


def heuristic_crossover(
    first: np.ndarray,
    second: np.ndarray,
    first_score: np.ndarray,
    second_score: np.ndarray,
    ratio: float,
) -> np.ndarray:
    """MATLAB's ``crossoverheuristic``: step from the worse parent past the better one.

    With ``b`` the better (lower score) and ``w`` the worse parent of a pair
    (``second`` on ties, as MATLAB's ``score1 < score2`` test gives),

        child = w + R (b - w)

    so ``R = 1.2`` (MATLAB's default ratio) lands 20 % beyond the better parent
    along the line through both. Children can leave the bounds; the GA repairs them.

    Args:
        first, second: Parents, shape ``(k, n)``.
        first_score, second_score: Their scores, shape ``(k,)``.
        ratio: ``R``, > 0.

    Returns:
        Children, shape ``(k, n)``.
    """
    first_better = (first_score < second_score)[:, None]
    better = np.where(first_better, first, second)
    worse = np.where(first_better, second, first)
    return worse + ratio * (better - worse)


def arithmetic_crossover(first: np.ndarray, second: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """MATLAB's ``crossoverarithmetic``: a random convex combination of the parents.

    ``child = a first + (1 - a) second`` with one uniform weight ``a`` per child,
    so the child lies on the segment between the parents and is feasible for
    bounds and for linear constraints whenever the parents are.

    Args:
        first, second: Parents, shape ``(k, n)``.
        weights: ``a`` in ``[0, 1)``, shape ``(k, 1)`` (or ``(k, n)`` for per-gene weights).

    Returns:
        Children, shape ``(k, n)``.
    """
    return second + weights * (first - second)
