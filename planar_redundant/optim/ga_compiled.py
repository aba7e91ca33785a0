"""The GA on the compiled operators around a Python objective (issue 15).

:func:`~planar_redundant.optim.ga` runs here when the options are those the compiled
operators of :mod:`planar_redundant.optim._kernels` implement (rank scaling,
stochastic uniform selection, scattered crossover, one population: MATLAB's defaults
and the paper's Table 1; any time limit) and :func:`enabled` says numba may be used.
The generation loop stays in Python, because the user's objective is a Python
callable; each generation is::

    sigma_k = Scale (1 - Shrink k / G) (ub - lb)        (one numpy product)
    draw_generation: the generation's random numbers  (four numpy calls)
    ga_breed_drawn: ranks, SUS, shuffle, elites, scattered crossover, reflected mutants  (one kernel call)
    F(children)                                          (one call of the user's objective)
    ga_record: history, last improvement, best ever      (one kernel call)
    callback, then MATLAB's stopping tests (ga_stop, the time limit in Python)

instead of the dozens of small numpy calls of :mod:`~planar_redundant.optim.ga_engine`.

Random numbers: the initial population's uniforms, then each generation's numbers, drawn
by :func:`~planar_redundant.optim._kernels.draw_generation` from the run's numpy Generator:
the numbers ``ga_breed`` draws from it inside the planner's fully compiled GA
(``planar_redundant.planning.compiled.CompiledGA``, a subclass of :class:`GARun`). One seed gives
one run bit for bit; the calls differ from the numpy engine's (which
uses e.g. ``permutation``), so for one seed the two paths give different, equally
valid, results. The run equals
:func:`~planar_redundant.optim._reference.reference_ga` fed the same objective
(tests/test_ga_compiled.py).

This module knows nothing of robots; numba is imported only when a run starts.
"""

from __future__ import annotations

import functools
import os
import time
from typing import Any

import numpy as np

from planar_redundant.optim.ga_engine import Callback, _state
from planar_redundant.optim.ga_options import GAOptions, ResolvedGA
from planar_redundant.optim.objective import Objective, evaluate
from planar_redundant.optim.result import GA_EXIT_FLAGS, GAResult
from planar_redundant.optim.scaling import _rank_expectations
from planar_redundant.optim.selection import _pointer_offsets

__all__ = ["ENV", "GARun", "GASetup", "c_array", "enabled", "ga_setup", "run_ga_compiled", "supported"]

#: Set to "0" to keep every GA and pattern search on the numpy engines.
ENV = "PLANAR_REDUNDANT_COMPILED"

_AVAILABLE: bool | None = None

#: History columns allocated at first (then doubled when full), as ``ga_engine``'s History.
_HISTORY_CAPACITY = 100_000


def enabled() -> bool:
    """Whether the compiled operators may be used: numba importable and not switched off by ``PLANAR_REDUNDANT_COMPILED=0``."""
    global _AVAILABLE
    if os.environ.get(ENV, "1").strip() == "0":
        return False
    if _AVAILABLE is None:
        try:
            from planar_redundant.optim import _kernels  # noqa: F401  (imports numba)

            _AVAILABLE = True
        except ImportError:
            _AVAILABLE = False
    return _AVAILABLE


def supported(options: GAOptions, resolved: ResolvedGA) -> bool:
    """The operators the compiled kernels implement, one population, and numba enabled."""
    return (
        options.scaling == "rank"
        and options.selection == "stochastic_uniform"
        and options.crossover == "scattered"
        and len(resolved.sizes) == 1
        and enabled()
    )


class GASetup:
    """What every GA run of the same options and ``n`` shares: sizes and the kernels' constant arrays."""

    def __init__(self, options: GAOptions, n: int) -> None:
        resolved = options.resolve(n)
        self.n, self.size, self.elites = n, resolved.sizes[0], resolved.elites[0]
        self.n_xover, self.n_mutants = resolved.n_xover[0], resolved.n_mutants[0]
        self.max_generations, self.stall = resolved.max_generations, options.max_stall_generations
        n_parents = 2 * self.n_xover + self.n_mutants
        self.expectation = np.array(_rank_expectations(self.size, n_parents))  # writeable copies: one kernel signature
        self.offsets = np.array(_pointer_offsets(n_parents))
        self.options = np.array(
            [options.mutation_scale, options.mutation_shrink, options.fitness_limit, options.function_tolerance]
        )
        self.limits = np.array([self.max_generations, self.stall], dtype=np.int64)
        self.fitness_limit, self.tolerance = options.fitness_limit, options.function_tolerance


@functools.lru_cache(maxsize=32)
def ga_setup(options: GAOptions, n: int) -> GASetup:
    """The (cached) :class:`GASetup` of ``options`` for ``n`` variables."""
    return GASetup(options, n)


def c_array(value: Any, dtype: Any = float) -> np.ndarray:
    """A writeable C-ordered copy of one dtype: the one array type the kernels are compiled (and cached) for."""
    return np.array(value, dtype=dtype, order="C", copy=True)


class GARun:
    """One GA run on the compiled operators over finite bounds ``lower, upper (n,)``: arrays, sizes, generator.

    Generation 0 is created here (``optim.population.uniform_creation``'s formula, the
    rows of ``initial (k, n)`` on top); nothing is scored. ``state`` (int64) ``[generation, last_improvement, nfev, index, exit_flag]``,
    ``fstate`` ``[best_now, best_f]`` and ``history (2, columns)`` (best, mean) are the
    kernels' record (:func:`~planar_redundant.optim._kernels.ga_record`); ``history_columns``
    defaults to ``max_generations + 1`` (what a kernel that breeds to the end writes into).
    :func:`run_ga_compiled` drives it from Python; ``planar_redundant.planning.compiled.CompiledGA``
    from a compiled loop with the planner's fitness inline.
    """

    def __init__(
        self,
        options: GAOptions,
        rng: np.random.Generator,
        lower: np.ndarray,
        upper: np.ndarray,
        initial: np.ndarray | None,
        history_columns: int | None = None,
    ) -> None:
        from planar_redundant.optim._kernels import GA_RUNNING

        n = lower.shape[0]
        setup = self.setup = ga_setup(options, n)
        self.elites, self.n_xover, self.n_mutants = setup.elites, setup.n_xover, setup.n_mutants
        self.max_generations, self.stall = setup.max_generations, setup.stall
        self.expectation, self.offsets, self.options, self.limits = (
            setup.expectation,
            setup.offsets,
            setup.options,
            setup.limits,
        )
        self.fitness_limit, self.tolerance = setup.fitness_limit, setup.tolerance
        self.lower, self.upper = c_array(lower), c_array(upper)
        self.rng, self.n = rng, n
        # Generation 0 as optim.population.uniform_creation, the given first rows on top.
        self.pop = self.lower + self.rng.random((setup.size, n)) * (self.upper - self.lower)
        if initial is not None:
            self.pop[: initial.shape[0]] = initial
        self.scores = np.zeros(setup.size)
        self.next_pop, self.next_scores = np.empty_like(self.pop), np.empty(setup.size)
        self.best_x = np.empty(n)
        columns = self.max_generations + 1 if history_columns is None else history_columns
        self.history = np.zeros((2, max(1, min(columns, self.max_generations + 1))))
        self.state = np.array([0, 0, 0, 0, GA_RUNNING], dtype=np.int64)
        self.fstate = np.zeros(2)
        self.running = GA_RUNNING

    @property
    def generation(self) -> int:
        return int(self.state[0])

    @property
    def nfev(self) -> int:
        return int(self.state[2])

    @property
    def exit_flag(self) -> int:
        return int(self.state[4])

    @property
    def done(self) -> bool:
        return self.exit_flag != self.running

    @property
    def current_best(self) -> np.ndarray:
        """The best individual of the current generation (``GAState.best_x``)."""
        return self.pop[int(self.state[3])].copy()

    def message(self) -> str:
        """``ga_engine._stopping``'s message for the exit flag (0, 1, 3 or 5)."""
        flag, best = self.exit_flag, float(self.fstate[0])
        if flag == 0:
            return f"{GA_EXIT_FLAGS[0]} ({self.max_generations})"
        if flag == 3:
            return f"{GA_EXIT_FLAGS[3]} ({self.stall}); best {best:.6g}"
        if flag == 5:
            return f"{GA_EXIT_FLAGS[5]}: best {best:.6g} <= {self.fitness_limit:g}"
        generation = self.generation
        change = abs(float(self.history[0, generation - self.stall]) - best) / (self.stall * max(1.0, abs(best)))
        return f"{GA_EXIT_FLAGS[1]} ({change:.3g} <= {self.tolerance:g})"


def run_ga_compiled(
    fun: Objective,
    lower: np.ndarray,
    upper: np.ndarray,
    options: GAOptions,
    rng: np.random.Generator,
    initial_population: np.ndarray | None = None,
    callback: Callback | None = None,
) -> GAResult:
    """``ga_engine.run_ga`` for one population with the compiled operators (validated inputs, :func:`supported`).

    Args:
        fun: Objective ``(m, n) -> (m,)``, called once on the initial population and
            once per generation on the children (rows ``elites ..``), read-only;
            NaN counts as ``+inf`` (``optim.objective.evaluate``).
        lower, upper: Finite bounds ``(n,)``.
        options: Rank scaling, stochastic uniform selection, scattered crossover, one population.
        rng: The run's generator.
        initial_population: Optional first rows ``(k, n)``, inside the bounds.
        callback: Called after each generation with a :class:`~planar_redundant.optim.GAState`;
            returning ``True`` stops the run (exit flag -1).

    Returns:
        The result, without hybrid step; ``population`` and ``scores`` are the final generation.
    """
    from planar_redundant.optim._kernels import draw_generation
    from planar_redundant.optim._kernels import ga_breed_drawn as breed_kernel
    from planar_redundant.optim._kernels import ga_record as record_kernel
    from planar_redundant.optim._kernels import ga_stop as stop_kernel

    # numba's Dispatcher stubs do not know the kernels' signatures.
    ga_breed_drawn: Any = breed_kernel
    ga_record: Any = record_kernel
    ga_stop: Any = stop_kernel

    started = time.perf_counter()
    run = GARun(options, rng, lower, upper, initial_population, _HISTORY_CAPACITY + 1)
    size, elites, n_xover = run.pop.shape[0], run.elites, run.n_xover
    n_children = size - elites
    max_generations, stall = run.max_generations, run.stall
    scale, shrink, fitness_limit, tolerance = (
        options.mutation_scale,
        options.mutation_shrink,
        run.fitness_limit,
        run.tolerance,
    )
    time_limit = options.time_limit
    width = run.upper - run.lower
    state, fstate = run.state, run.fstate

    run.scores[:] = evaluate(fun, run.pop, (size,))
    state[2] = size
    ga_record(run.pop, run.scores, 0, state, fstate, run.best_x, run.history)
    generation = 0
    while True:
        generation += 1
        if generation == run.history.shape[1]:  # ga_record writes column `generation`: grow first
            grown = np.zeros((2, min(2 * generation, max_generations + 1)))
            grown[:, :generation] = run.history
            run.history = grown
        # sigma_k = Scale (1 - Shrink k / G) (ub - lb): optim.mutation.gaussian_mutation_sigma, operation for operation.
        sigma = scale * (1.0 - shrink * generation / max_generations) * width
        # The generation's numbers drawn here, in numpy, as ga_breed draws them in a kernel (the same
        # numbers): handing the Generator to a kernel from Python costs more than drawing them.
        start, uniforms, words, noise = draw_generation(run.rng, run.n, n_xover, run.n_mutants)
        ga_breed_drawn(
            run.pop,
            run.scores,
            run.lower,
            run.upper,
            elites,
            n_xover,
            run.expectation,
            run.offsets,
            sigma,
            start,
            uniforms,
            words,
            noise,
            run.next_pop,
            run.next_scores,
        )
        run.next_scores[elites:] = evaluate(fun, run.next_pop[elites:], (n_children,))
        # Ping-pong: the next generation becomes the current one; the old buffers are bred into next.
        run.pop, run.next_pop = run.next_pop, run.pop
        run.scores, run.next_scores = run.next_scores, run.scores
        state[2] += n_children
        ga_record(run.pop, run.scores, generation, state, fstate, run.best_x, run.history)
        # ga_engine._stop: the callback first, then MATLAB's gaisdone in its order.
        elapsed = time.perf_counter() - started
        if callback is not None and callback(
            _state(generation, run.pop, run.scores, int(state[3]), int(state[2]), elapsed)
        ):
            flag, message = -1, f"stopped by the callback at generation {generation}"
            break
        if generation < max_generations and elapsed > time_limit:
            flag, message = -5, f"{GA_EXIT_FLAGS[-5]} ({elapsed:.3g} s > {time_limit:g} s)"
            break
        state[4] = ga_stop(
            generation, state[1], fstate[0], run.history, max_generations, stall, fitness_limit, tolerance
        )
        if state[4] != run.running:
            flag, message = int(state[4]), run.message()
            break
    state[4] = flag
    return GAResult(
        x=run.best_x.copy(),
        fun=float(fstate[1]),
        nfev=int(state[2]),
        nit=generation,
        exit_flag=flag,
        message=message,
        success=flag > 0,
        history={"best": run.history[0, : generation + 1].copy(), "mean": run.history[1, : generation + 1].copy()},
        population=run.pop,
        scores=run.scores,
    )
