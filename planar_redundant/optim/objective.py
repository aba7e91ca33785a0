"""Calling the user's batched objective: shape checks and NaN handling.

Both solvers minimise an objective evaluated on a whole batch of points at once.
The helpers here make that call, check what comes back and apply one rule to
invalid values:

* the result must have exactly the expected shape (no silent broadcasting or
  ravelling): otherwise :class:`ObjectiveError`;
* ``NaN`` is read as ``+inf`` (the point is treated as infeasible: it never
  becomes the incumbent, and GA ranks it last), ``-inf`` is kept;
* the array passed to ``fun`` is a read-only view, so an objective that writes
  into its input fails loudly instead of corrupting the population.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from planar_redundant.errors import PlanarRedundantError

#: A batched objective ``(..., n) -> (...)``.
Objective = Callable[[np.ndarray], Any]


class ObjectiveError(PlanarRedundantError, ValueError):
    """The objective returned something unusable (wrong shape, not real numbers).

    Attributes:
        shape: Shape of what the objective returned, or ``None`` if it was not an array.
        expected: The shape that was required.
    """

    def __init__(self, message: str, shape: tuple[int, ...] | None, expected: tuple[int, ...]) -> None:
        self.shape = shape
        self.expected = expected
        super().__init__(message)


def evaluate(fun: Objective, points: np.ndarray, out_shape: tuple[int, ...]) -> np.ndarray:
    """Evaluate ``fun`` once on ``points`` and return float values of ``out_shape``.

    Args:
        fun: The user's objective.
        points: Batch of points, shape ``out_shape + (n,)``. Passed read-only.
        out_shape: Required shape of the returned values, e.g. ``(k,)`` or ``(m, k)``.

    Returns:
        Array of ``out_shape`` with ``NaN`` replaced by ``+inf`` (a fresh array
        whenever a replacement was needed, so the caller's data is never modified).

    Raises:
        ObjectiveError: If the values cannot be read as real numbers or have
            another shape.
    """
    view = points.view()
    view.flags.writeable = False
    raw = fun(view)
    try:
        # Always a copy: the objective may return a view of its (read-only)
        # input or a buffer of its own that it reuses on the next call.
        values = np.array(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ObjectiveError(
            f"objective returned {type(raw).__name__}, which is not an array of real numbers",
            None,
            out_shape,
        ) from exc
    if values.shape != out_shape:
        raise ObjectiveError(
            f"objective returned shape {values.shape} for points of shape {points.shape}: expected {out_shape} (one value per point)",
            values.shape,
            out_shape,
        )
    values[np.isnan(values)] = np.inf
    return values
