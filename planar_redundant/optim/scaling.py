"""Fitness scaling: raw scores (lower is better) -> expected number of children.

A scaling function maps the ``P`` raw scores of a population to expectations
``e_i >= 0`` with ``sum(e) = n_parents``: individual ``i`` is expected to be
chosen ``e_i`` times as a parent by the selection step.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def _rank_expectations(count: int, n_parents: int) -> np.ndarray:
    # n_parents * r^(-1/2) / sum_j j^(-1/2), r = 1..count: the same every
    # generation, so computed once per (population size, n_parents).
    raw = 1.0 / np.sqrt(np.arange(1, count + 1, dtype=float))
    expectation = raw * (n_parents / raw.sum())
    expectation.flags.writeable = False
    return expectation


def rank_scaling(scores: np.ndarray, n_parents: int, order: np.ndarray | None = None) -> np.ndarray:
    """MATLAB's ``fitscalingrank``: expectation proportional to 1 / sqrt(rank).

    The population is sorted by score (ascending, since we minimise; ties keep
    their index order); the individual of rank ``r`` (1 = best) gets the raw
    expectation ``1 / sqrt(r)``, and the expectations are rescaled to sum to
    ``n_parents``:

        e_(r) = n_parents * r^(-1/2) / sum_{j=1..P} j^(-1/2)

    Only the order of the scores matters, so ``+inf`` scores (infeasible or NaN
    points) simply rank last.

    Args:
        scores: Raw scores, shape ``(P,)``.
        n_parents: Total expectation.
        order: ``argsort(scores, kind="stable")`` if the caller already has it.

    Returns:
        Expectations, shape ``(P,)``, in the order of ``scores``.
    """
    if order is None:
        order = np.argsort(scores, kind="stable")
    expectation = np.empty(scores.shape[0])
    expectation[order] = _rank_expectations(scores.shape[0], n_parents)
    return expectation


def proportional_scaling(scores: np.ndarray, n_parents: int) -> np.ndarray:
    """MATLAB's ``fitscalingprop``: expectation proportional to the mirrored score.

    Because we minimise, scores are first mirrored about their mean,
    ``s'_i = 2 mean(s) - s_i``, so that lower scores get more children; if any
    ``s'_i`` is negative the whole vector is shifted up by ``-min(s')``; then
    ``e = n_parents * s' / sum(s')``.

    Deliberate differences from MATLAB: individuals with a non-finite score get
    expectation 0 and the mean is taken over the finite ones (MATLAB would
    produce NaN); if fewer than one finite score remains, or all mirrored scores
    are 0 (a flat population), every individual gets ``n_parents / P``.

    Args:
        scores: Raw scores, shape ``(P,)``.
        n_parents: Total expectation.

    Returns:
        Expectations, shape ``(P,)``.
    """
    finite = np.isfinite(scores)
    count = scores.shape[0]
    if not finite.any():
        return np.full(count, n_parents / count)
    mirrored = np.where(finite, 2.0 * scores[finite].mean() - scores, 0.0)
    lowest = mirrored[finite].min()
    if lowest < 0.0:
        mirrored[finite] -= lowest
    total = mirrored.sum()
    if not total > 0.0:
        return np.full(count, n_parents / count)
    return mirrored * (n_parents / total)
