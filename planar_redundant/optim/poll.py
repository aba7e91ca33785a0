"""Pieces of a GPS poll: positive bases, mesh scaling, ordering and acceptance.

A poll around ``x`` with mesh size ``delta`` and per-coordinate scale ``s``
tries the points

    x + delta * s * d        for every direction d of the positive basis,

all in one batched call; which of them count and which one is accepted follows
MATLAB's rules (see :func:`accept_first_or_best`).
"""

from __future__ import annotations

import numpy as np


def poll_directions(n: int, method: str) -> np.ndarray:
    """Directions of a positive basis, in MATLAB's polling order.

    ``"2N"``: ``+e_1 ... +e_n, -e_1 ... -e_n``; ``"N+1"``: ``e_1 ... e_n`` and
    ``-(1, ..., 1)``. Both positively span R^n, so if no poll point improves,
    ``x`` is a mesh-local minimum.

    Args:
        n: Number of variables.
        method: ``"2N"`` or ``"N+1"``.

    Returns:
        Directions, shape ``(2n, n)`` or ``(n + 1, n)``.
    """
    eye = np.eye(n)
    if method == "2N":
        return np.vstack((eye, -eye))
    return np.vstack((eye, -np.ones((1, n))))


def mesh_scale(x0: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """MATLAB's ScaleMesh factors: a power of two per coordinate.

    Bounded coordinate (both bounds finite): the power of two nearest the
    geometric mean of the bound magnitudes,

        s_i = 2^round((log2 |lb_i| + log2 |ub_i|) / 2)       (+-pi gives 4)

    Unbounded problem: ``s_i = 2^round(log2 |x0_i|)`` when every ``|x0_i| >= eps``,
    else all ones. Cases the MATLAB notes leave open, decided here: a bound at 0
    is left out of the mean (both at 0 gives 1); coordinates with an infinite
    bound use the unbounded rule, applied to those coordinates together.

    Args:
        x0: Start points, shape ``(m, n)``.
        lower, upper: Bounds, shape ``(m, n)``, may be infinite.

    Returns:
        Scale factors, shape ``(m, n)``.
    """
    bounded = np.isfinite(lower) & np.isfinite(upper)
    with np.errstate(divide="ignore"):
        log_low, log_high = np.log2(np.abs(lower)), np.log2(np.abs(upper))
    low_ok, high_ok = np.isfinite(log_low), np.isfinite(log_high)
    count = low_ok.astype(float) + high_ok
    total = np.where(low_ok, log_low, 0.0) + np.where(high_ok, log_high, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        exponent = np.where(count > 0, total / np.maximum(count, 1.0), 0.0)
    scale = np.where(bounded, np.exp2(np.round(exponent)), 1.0)

    free = ~bounded
    magnitude = np.abs(x0)
    usable = np.all((magnitude >= np.finfo(float).eps) | ~free, axis=1, keepdims=True)
    with np.errstate(divide="ignore"):
        from_x0 = np.exp2(np.round(np.log2(np.where(free, magnitude, 1.0))))
    return np.where(free & usable, from_x0, scale)


def move_to_front(order: np.ndarray, rows: np.ndarray, positions: np.ndarray) -> None:
    """Polling order "success": move the successful direction to the front.

    For each problem ``rows[i]``, the direction at ``positions[i]`` of its order
    goes first and the others keep their relative order (so the order is a
    move-to-front list, as MATLAB reorders its direction matrix).

    Args:
        order: Direction indices per problem, shape ``(m, k)``, modified in place.
        rows: Problems whose poll succeeded, shape ``(r,)``.
        positions: Position of the accepted direction in each one's order, ``(r,)``.
    """
    if rows.size == 0:
        return
    k = order.shape[1]
    keys = np.broadcast_to(np.arange(1, k + 1), (rows.size, k)).copy()
    keys[np.arange(rows.size), positions] = 0
    permutation = np.argsort(keys, axis=1, kind="stable")
    order[rows] = np.take_along_axis(order[rows], permutation, axis=1)


def accept_first_or_best(
    values: np.ndarray,
    candidate: np.ndarray,
    current: np.ndarray,
    budget: np.ndarray,
    complete: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which trial point each problem accepts, and how many evaluations it counts.

    The trial points of all problems were evaluated in one call, but counting
    and acceptance follow MATLAB's sequential rules, column by column in
    polling order:

    * only ``candidate`` points count (feasible points of running problems),
      and only the first ``budget`` of them (so ``max_function_evaluations`` is
      never exceeded); the others are as if never evaluated;
    * complete poll: all counted points are charged; the best one is accepted
      if it is strictly below ``current``;
    * opportunistic poll: the first counted point strictly below ``current`` is
      accepted and only the points up to and including it are charged (as if
      evaluation had stopped there); with no such point all counted points are
      charged.

    Args:
        values: Objective values, shape ``(m, k)``, columns in polling order.
        candidate: Which points may count, shape ``(m, k)``.
        current: Current value per problem, shape ``(m,)``.
        budget: Evaluations left per problem, shape ``(m,)``.
        complete: Complete (True) or opportunistic (False).

    Returns:
        ``(success, position, charged)``: shape ``(m,)`` each; ``position`` is the
        accepted column (meaningful where ``success``).
    """
    rows = np.arange(values.shape[0])
    rank = np.cumsum(candidate, axis=1)  # 1-based index of each candidate in polling order
    counted = candidate & (rank <= budget[:, None])
    n_counted = np.minimum(rank[:, -1], np.maximum(budget, 0))
    if complete:
        masked = np.where(counted, values, np.inf)
        position = masked.argmin(axis=1)
        return masked[rows, position] < current, position, n_counted
    improving = counted & (values < current[:, None])
    position = improving.argmax(axis=1)  # the first True, or 0 if none
    success = improving[rows, position]
    return success, position, np.where(success, rank[rows, position], n_counted)
