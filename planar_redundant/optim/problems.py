"""Standard test objectives, vectorised: ``x`` of shape ``(..., n)`` -> ``(...)``.

Shared by the optimizer tests, the benchmark and anyone checking an optimizer on
problems with known minima.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rastrigin", "rosenbrock", "sphere"]


def sphere(x: np.ndarray) -> np.ndarray:
    """``sum_k x_k^2``; minimum 0 at the origin."""
    return np.sum(x**2, axis=-1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    """``sum_k 100 (x_{k+1} - x_k^2)^2 + (1 - x_k)^2`` (a narrow curved valley); minimum 0 at ``(1, ..., 1)``."""
    return np.sum(100.0 * (x[..., 1:] - x[..., :-1] ** 2) ** 2 + (1.0 - x[..., :-1]) ** 2, axis=-1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    """``10 n + sum_k (x_k^2 - 10 cos(2 pi x_k))`` (a grid of local minima); minimum 0 at the origin."""
    return 10.0 * x.shape[-1] + np.sum(x**2 - 10.0 * np.cos(2.0 * np.pi * x), axis=-1)
