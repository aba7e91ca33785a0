"""Creating a population and moving migrants between subpopulations."""

from __future__ import annotations

import numpy as np

from planar_redundant.optim._checks import matlab_round


def uniform_creation(lower: np.ndarray, upper: np.ndarray, draws: np.ndarray) -> np.ndarray:
    """MATLAB's ``gacreationuniform``: ``lower + u (upper - lower)``, u ~ U[0, 1).

    Args:
        lower, upper: Finite bounds, broadcastable to ``draws``.
        draws: Uniform numbers in ``[0, 1)``, shape ``(P, n)``.

    Returns:
        Individuals, shape ``(P, n)``, inside ``[lower, upper]``.
    """
    return lower + draws * (upper - lower)


def migration_count(fraction: float, source_size: int, destination_size: int) -> int:
    """Migrants from one subpopulation to the next: ``min(round(f P_src), round(f P_dst))``."""
    return min(matlab_round(fraction * source_size), matlab_round(fraction * destination_size))


def migrate(
    population: np.ndarray,
    scores: np.ndarray,
    sizes: tuple[int, ...],
    fraction: float,
    direction: str,
) -> None:
    """Copy the best individuals of each subpopulation over the worst of its neighbour.

    Subpopulations are consecutive blocks of ``sizes`` rows. For each source
    ``i`` in turn (MATLAB's migrate), the best ``n`` of ``i`` replace the worst
    ``n`` of ``i + 1`` (the last wraps to the first), with
    ``n = min(round(f P_i), round(f P_{i+1}))``; with ``direction="both"`` the
    best of ``i`` then also replace the worst of ``i - 1``. Migrations are done
    in sequence, so a later one sees the earlier ones' migrants. Scores travel
    with their individuals (no re-evaluation). With one subpopulation nothing
    happens.

    Args:
        population: Shape ``(P, n)``, modified in place.
        scores: Shape ``(P,)``, modified in place.
        sizes: Subpopulation sizes, summing to ``P``.
        fraction: Migration fraction in [0, 1].
        direction: ``"forward"`` or ``"both"``.
    """
    count = len(sizes)
    if count < 2 or fraction <= 0.0:
        return
    offsets = np.concatenate(([0], np.cumsum(sizes)))
    for source in range(count):
        targets = [(source + 1) % count]
        if direction == "both":
            targets.append((source - 1) % count)
        for target in targets:
            n_migrants = migration_count(fraction, sizes[source], sizes[target])
            if n_migrants == 0:
                continue
            src = slice(offsets[source], offsets[source + 1])
            dst = slice(offsets[target], offsets[target + 1])
            best = offsets[source] + np.argsort(scores[src], kind="stable")[:n_migrants]
            worst = offsets[target] + np.argsort(scores[dst], kind="stable")[::-1][:n_migrants]
            population[worst] = population[best]
            scores[worst] = scores[best]
