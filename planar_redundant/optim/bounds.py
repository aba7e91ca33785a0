"""Bounds: validating box constraints and keeping points inside them.

GA needs finite bounds (they are its initial range and set the mutation spread);
pattern search accepts infinite ones (an unbounded GPS problem is normal).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planar_redundant.errors import OptionsError


def as_box(
    lower: Any,
    upper: Any,
    shape: tuple[int, ...],
    *,
    require_finite: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Validate ``lower``/``upper`` and broadcast them to ``shape``.

    Args:
        lower, upper: Array-likes of shape ``(n,)`` or exactly ``shape``, or ``None``
            for "unbounded on that side" (only when ``require_finite`` is False).
        shape: ``(n,)`` for one problem or ``(m, n)`` for m batched problems.
        require_finite: Refuse infinite entries (GA).

    Returns:
        ``(lower, upper)`` as float arrays of ``shape`` (fresh, writable copies).

    Raises:
        OptionsError: Wrong shape, NaN, an infinite bound where finite ones are
            required, or ``lower > upper`` anywhere.
    """
    n = shape[-1]
    allowed = f"shape ({n},)" + (f" or {shape}" if len(shape) == 2 else "")
    boxes = []
    for name, value, default in (("lower", lower, -np.inf), ("upper", upper, np.inf)):
        if value is None:
            if require_finite:
                raise OptionsError(name, value, f"finite bounds of {allowed}")
            boxes.append(np.full(shape, default))
            continue
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise OptionsError(name, value, f"an array of real numbers of {allowed}") from None
        if array.shape not in ((n,), shape):
            raise OptionsError(name, array, f"{allowed}, got shape {array.shape}")
        if np.isnan(array).any():
            raise OptionsError(name, array, "no NaN entries")
        if require_finite and not np.isfinite(array).all():
            raise OptionsError(name, array, "finite entries (ga creates its population inside the bounds)")
        boxes.append(np.array(np.broadcast_to(array, shape)))
    low, high = boxes
    crossed = low > high
    if crossed.any():
        index = tuple(int(i) for i in np.argwhere(crossed)[0])
        raise OptionsError(
            "lower",
            low,
            f"lower <= upper everywhere (at index {index}: {low[index]:g} > {high[index]:g})",
        )
    return low, high


def reflect_into_bounds(points: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Fold points that left the box back into it by mirror reflection, then clip.

    A coordinate that left ``[l, u]`` (width ``w = u - l``) is mirrored at the bound
    it crossed, as often as needed: with ``t = (x - l) mod 2w`` the folded value is

        x' = l + min(t, 2w - t)          (a triangle wave of period 2w)

    so a point just outside a bound lands just inside it, not on it (clipping
    would pile children up on the bounds). Finally ``x'`` is clipped to ``[l, u]``
    against round-off, and a zero-width coordinate (``l == u``) is set to ``l``.
    Coordinates already inside are returned bit-for-bit unchanged.

    Args:
        points: Points, shape ``(k, n)`` (or anything broadcasting with the bounds).
        lower, upper: Finite bounds broadcastable to ``points``, ``lower <= upper``.

    Returns:
        A new array of ``points.shape`` inside ``[lower, upper]`` (``points`` itself
        when nothing was outside).
    """
    outside = (points < lower) | (points > upper)
    if not outside.any():
        return points
    period = 2.0 * (upper - lower)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # t = (x - l) mod 2w via floor (np.mod is several times slower).
        cycles = (points - lower) / period
        phase = (cycles - np.floor(cycles)) * period
        folded = lower + np.minimum(phase, period - phase)
    # fmax/fmin clip, and map the NaN of a zero (or subnormal) width coordinate to l.
    np.fmax(folded, lower, out=folded)
    np.fmin(folded, upper, out=folded)
    return np.where(outside, folded, points)
