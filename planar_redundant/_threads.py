"""One BLAS thread for the planner's small dense problems.

SciPy's SLSQP solves a dense least-squares subproblem per iteration with a few
hundred rows; with OpenBLAS's default of one thread per core, each call hands
such tiny products to a thread pool, and on a machine whose cores are busy
(a seed study on every core, a CI runner) the threads wait on each other: the
constrained smoothing among obstacles measured 12.8 s instead of 0.33 s on two
loaded cores. Planning is single-threaded by design (studies run plans in
parallel processes), so the planner limits BLAS to one thread while it runs.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["single_blas_thread"]


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """BLAS libraries loaded at entry run one thread inside the block (threadpoolctl); restored after."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield
