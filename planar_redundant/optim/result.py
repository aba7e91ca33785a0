"""Results of the solvers, the state passed to GA callbacks, and exit flags.

Exit flags follow MATLAB's codes: positive means converged, 0 means a budget
(generations, iterations, evaluations) ran out, negative means stopped early.
``success`` is ``exit_flag > 0`` (as in MATLAB and scipy, a run cut short by
its budget is not reported as a success).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: ``ga`` exit flags and their meaning.
GA_EXIT_FLAGS: dict[int, str] = {
    1: "relative change of the best score over max_stall_generations below function_tolerance",
    3: "best score did not improve for more than max_stall_generations generations",
    5: "fitness_limit reached",
    0: "max_generations reached",
    -1: "stopped by the callback",
    -5: "time_limit exceeded",
}

#: ``pattern_search`` exit flags and their meaning.
PATTERN_SEARCH_EXIT_FLAGS: dict[int, str] = {
    1: "mesh size below mesh_tolerance",
    2: "last step and mesh size below step_tolerance",
    3: "last decrease of f below function_tolerance and mesh size below step_tolerance",
    0: "max_iterations or max_function_evaluations reached",
}

IntOrArray = int | np.ndarray
FloatOrArray = float | np.ndarray


@dataclass(frozen=True, kw_only=True)
class OptimizeResult:
    """What every solver returns (scipy's field names, MATLAB's exit flags).

    Attributes:
        x: Best point, shape ``(n,)`` (``(m, n)`` for batched pattern search).
        fun: Objective at ``x`` (float, or ``(m,)``).
        nfev: Objective evaluations, counted per point (int, or ``(m,)``).
        nit: Generations or iterations (int, or ``(m,)``).
        exit_flag: MATLAB exit code (int, or ``(m,)``), see the ``*_EXIT_FLAGS`` tables.
        message: Why the run stopped (one summary line for batched runs).
        success: ``exit_flag > 0`` (bool, or ``(m,)``).
        history: Per generation / iteration, numpy arrays (see each solver).
    """

    x: np.ndarray
    fun: FloatOrArray
    nfev: IntOrArray
    nit: IntOrArray
    exit_flag: IntOrArray
    message: str
    success: bool | np.ndarray
    history: dict[str, np.ndarray] = field(repr=False)


@dataclass(frozen=True, kw_only=True)
class PatternSearchResult(OptimizeResult):
    """Result of :func:`~planar_redundant.optim.pattern_search`.

    ``history`` holds, per iteration (index 0 = the start point), ``"best"``: the
    sum over problems of the current f, and ``"max_mesh_size"``: the largest mesh
    size of the problems still running.

    Attributes:
        mesh_size: Final mesh size (float, or ``(m,)``).
    """

    mesh_size: FloatOrArray


@dataclass(frozen=True, kw_only=True)
class GAResult(OptimizeResult):
    """Result of :func:`~planar_redundant.optim.ga`.

    ``history`` holds ``"best"`` and ``"mean"`` score of the population for each
    generation, index 0 being the initial population (length ``nit + 1``).

    Attributes:
        population: Final population, shape ``(P, n)``.
        scores: Its scores, shape ``(P,)``.
        hybrid: The pattern search run from the GA's best point, if requested.
        hybrid_accepted: Whether ``x``/``fun`` come from ``hybrid`` (it was strictly
            better). The GA's own best is then ``population[argmin(scores)]``.
    """

    population: np.ndarray = field(repr=False)
    scores: np.ndarray = field(repr=False)
    hybrid: PatternSearchResult | None = None
    hybrid_accepted: bool = False


@dataclass(frozen=True)
class GAState:
    """What a GA callback sees after each generation.

    ``population`` and ``scores`` are read-only views of the solver's buffers,
    valid during the call only (the buffers are reused two generations later):
    copy them to keep them. This keeps callbacks from holding one population
    per generation in memory by accident. ``best_x`` is a copy and may be kept.

    Attributes:
        generation: Generations done so far (1 after the first).
        best_x: Best individual of this generation, shape ``(n,)``.
        best_f: Its score.
        population: Current population, shape ``(P, n)``.
        scores: Its scores, shape ``(P,)``.
        nfev: Evaluations so far.
        elapsed: Wall time since the start [s].
    """

    generation: int
    best_x: np.ndarray
    best_f: float
    population: np.ndarray
    scores: np.ndarray
    nfev: int
    elapsed: float


class History:
    """Growable per-iteration record of a few scalars, kept in numpy arrays.

    Capacity doubles when full, so appending is amortised O(1) and memory stays
    proportional to the number of iterations actually run.
    """

    def __init__(self, names: tuple[str, ...], capacity: int) -> None:
        self._data = np.empty((len(names), max(int(capacity), 1)))
        self._names = names
        self._size = 0

    def append(self, *values: float) -> None:
        """Record one row (one value per name)."""
        if self._size == self._data.shape[1]:
            grown = np.empty((self._data.shape[0], 2 * self._data.shape[1]))
            grown[:, : self._size] = self._data
            self._data = grown
        self._data[:, self._size] = values
        self._size += 1

    def value(self, name: str, index: int) -> float:
        """The value of ``name`` recorded at row ``index``."""
        return float(self._data[self._names.index(name), index])

    def to_dict(self) -> dict[str, np.ndarray]:
        """The recorded rows as ``{name: array of length size}`` (copies)."""
        return {name: self._data[i, : self._size].copy() for i, name in enumerate(self._names)}
