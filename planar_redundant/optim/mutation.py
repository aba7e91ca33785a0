"""Gaussian mutation with a spread that shrinks over the generations."""

from __future__ import annotations

import numpy as np


def gaussian_mutation_sigma(
    scale: float,
    shrink: float,
    generation: int,
    max_generations: int,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """Standard deviation per gene of MATLAB's ``mutationgaussian`` at ``generation``.

        sigma_k = Scale * (1 - Shrink * k / MaxGenerations) * (ub0 - lb0)

    with ``k`` the generation being produced (1 for the first step) and
    ``[lb0, ub0]`` the initial range (here: the bounds). With ``Shrink = 1`` the
    spread falls linearly from ``(1 - 1/G) * range`` to 0 at the last generation.

    Args:
        scale, shrink: MATLAB's ``Scale`` (>= 0) and ``Shrink`` (in [0, 1]).
        generation: ``k``, >= 1.
        max_generations: ``G``.
        lower, upper: Initial range, shape ``(n,)``.

    Returns:
        ``sigma``, shape ``(n,)`` [units of x].
    """
    return scale * (1.0 - shrink * generation / max_generations) * (upper - lower)


def gaussian_mutation(parents: np.ndarray, sigma: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """Mutants ``parent + sigma * N(0, 1)`` gene by gene.

    MATLAB does not keep Gaussian mutants inside the bounds; the GA driver
    repairs them with :func:`~planar_redundant.optim.bounds.reflect_into_bounds`.

    Args:
        parents: Parents, shape ``(k, n)``.
        sigma: Spread per gene, shape ``(n,)``.
        noise: Standard normal draws, shape ``(k, n)``.

    Returns:
        Mutants, shape ``(k, n)``.
    """
    return parents + sigma * noise
