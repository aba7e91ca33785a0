"""Compiled (numba) operators of the GA and of GPS, for objectives that are compiled too.

The operators here are the numpy operators of :mod:`~planar_redundant.optim` written
as loops over one small population, so that a whole GA run (or a whole batched
pattern search) runs in compiled code without numpy's per-call overhead. They know
nothing of robots: a caller that owns a compiled objective (the planner's fitness,
:mod:`planar_redundant.kernels.fk`) writes the generation / iteration loop around
them and calls its objective inline.

Random numbers are drawn in the kernels by the run's numpy Generator, compiled by numba
with numpy's algorithms (see :func:`draw_generation` for the order), so that a run is
deterministic per seed and equal to :mod:`~planar_redundant.optim._reference`, the numpy
reference drawing the same numbers from the same generator. Each kernel equals its numpy
operator bit for bit on the same inputs (tests/test_kernels.py):

========================  ===================================================
kernel                    numpy reference
========================  ===================================================
:func:`sus_select`        :func:`~planar_redundant.optim.selection.stochastic_uniform_selection`
:func:`shuffle`           :func:`~planar_redundant.optim._reference.shuffle`
:func:`scattered`         :func:`~planar_redundant.optim.crossover.scattered_crossover` on
                          :func:`~planar_redundant.optim.ga_engine.random_bits`
:func:`reflect`           :func:`~planar_redundant.optim.bounds.reflect_into_bounds`
:func:`ga_breed`          one generation of :func:`~planar_redundant.optim._reference.reference_ga`
:func:`ga_breed_drawn`    the same, fed :func:`draw_generation`'s numbers
:func:`ga_stop`           ``ga_engine._stopping`` (without the time limit)
:func:`gps_accept`        :func:`~planar_redundant.optim.poll.accept_first_or_best`
:func:`gps_stop_all`      ``pattern_search._converged`` (without the time limit)
:func:`gps_move`          ``pattern_search._move``, ``move_to_front``, ``_update_mesh``
:func:`gps_trials`        the trial points of ``pattern_search._poll_step``
========================  ===================================================

Compiled with ``cache=True``: the machine code is written next to this file once per
install and loaded by later processes (see :func:`planar_redundant.kernels.fk.warm_up`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "GA_RUNNING",
    "WORD_MAX",
    "draw_generation",
    "ga_breed",
    "ga_breed_drawn",
    "ga_record",
    "ga_stop",
    "gps_accept",
    "gps_move",
    "gps_stop_all",
    "gps_stop_code",
    "gps_trials",
    "n_words",
    "reflect",
    "scattered",
    "shuffle",
    "stable_order",
    "sus_select",
]

#: ``ga_stop``'s answer while the run goes on (exit flags are 0, 1, 3, 5).
GA_RUNNING = -99

# error_model="numpy": x / 0 gives inf or NaN as in numpy (a zero-width bound), not ZeroDivisionError.
_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


# -- random numbers, drawn by numpy's Generator inside the kernels --------------------------------
# numba compiles numpy's Generator methods with numpy's own algorithms on the generator's bit
# generator: rng.random() / rng.standard_normal() / rng.integers() called in a kernel return
# the numbers the same calls return in numpy, and advance the same state. A generation of
# ga_breed draws, in this order (draw_generation is the same in numpy, for the reference):
#
#   start   1 uniform                      rng.random() / n_parents (the SUS pointer start)
#   shuffle n_parents - 1 uniforms         rng.random(n_parents - 1) (Fisher-Yates)
#   words   ceil(n_xover n / 64) words     the bit generator's raw 64-bit outputs (scattered crossover)
#   noise   n_mutants x n normals          rng.standard_normal((n_mutants, n)) (Gaussian mutation)
#
# so a run draws exactly what it breeds, generation by generation, whatever its length.
#: ``rng.integers(0, WORD_MAX, dtype=uint64, endpoint=True)``: one raw output of the bit generator.
WORD_MAX = 0xFFFFFFFFFFFFFFFF


def n_words(n_xover: int, n: int) -> int:
    """Raw 64-bit words of scattered crossover's coin flips in one generation (one per 64 genes)."""
    return (n_xover * n + 63) // 64


def draw_generation(
    rng: np.random.Generator, n: int, n_xover: int, n_mutants: int
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """One generation's draws in numpy, as :func:`ga_breed` draws them: ``(start, shuffle, words, noise)``.

    Shapes: ``shuffle (n_parents - 1,)``, ``words (n_words,)`` uint64, ``noise (n_mutants, n)``.
    """
    n_parents = 2 * n_xover + n_mutants
    start = rng.random() / n_parents
    uniforms = rng.random(max(n_parents - 1, 0))
    words = rng.bit_generator.random_raw(n_words(n_xover, n))  # = rng.integers(0, WORD_MAX, ..., endpoint=True)
    noise = rng.standard_normal((n_mutants, n))
    return start, uniforms, words, noise


# -- GA operators ----------------------------------------------------------------------------
@_jit
def sus_select(expectation: np.ndarray, start: float, offsets: np.ndarray, out: np.ndarray) -> None:
    """Stochastic uniform selection: ``out[i]`` = the segment of the wheel that ``start + offsets[i]`` falls in.

    ``offsets`` are ``i / n_parents`` (increasing), so one walk along the wheel finds all
    picks; the wheel is ``cumsum(expectation) / n_parents`` and a pointer belongs to the
    first segment whose end is > it (numpy's ``searchsorted(side="right")``), or to the
    last individual when round-off leaves the wheel's end below it.
    """
    count = expectation.shape[0]
    n_parents = out.shape[0]
    wheel = np.empty(count)
    total = 0.0
    for j in range(count):
        total += expectation[j]
        wheel[j] = total / n_parents
    j = 0
    for i in range(n_parents):
        position = start + offsets[i]
        while j < count and wheel[j] <= position:
            j += 1
        out[i] = min(j, count - 1)


@_jit
def shuffle(values: np.ndarray, uniforms: np.ndarray) -> None:
    """Fisher-Yates shuffle of ``values (k,)`` in place with ``uniforms (k - 1,)`` in [0, 1).

    For i = k-1 .. 1: swap ``values[i]`` with ``values[j]``, ``j = floor(u (i + 1))``, u the
    (k-1-i)-th uniform: every permutation has probability 1 / k! (up to the 2^-53 grain of u).
    """
    k = values.shape[0]
    for step in range(k - 1):
        i = k - 1 - step
        j = int(uniforms[step] * (i + 1))
        if j > i:  # u * (i + 1) rounds up to i + 1 only for u within 2^-53 of 1
            j = i
        values[i], values[j] = values[j], values[i]


@_jit
def stable_order(scores: np.ndarray, order: np.ndarray) -> None:
    """``order = argsort(scores, kind="stable")`` for scores without NaN, by counting ranks.

    The rank of ``i`` is ``#{j : s_j < s_i} + #{j < i : s_j = s_i}`` (ties keep their index
    order). The first count, O(P^2) comparisons without a branch that depends on the
    data, vectorises; for the GA's populations (P ~ 100, scores in a new order every
    generation) that is faster than a merge sort, whose comparisons the processor cannot
    predict. The second needs no comparisons: tied scores share the first count, so
    walking ``i`` upwards and handing out ``less_i, less_i + 1, ...`` to the ties of each
    count places them in index order. The kernels' objectives map NaN to +inf, so no
    score is NaN.
    """
    size = scores.shape[0]
    less = np.empty(size, dtype=np.int64)
    for i in range(size):
        value = scores[i]
        count = 0
        for j in range(size):
            count += 1 if scores[j] < value else 0
        less[i] = count
    taken = np.zeros(size, dtype=np.int64)  # ties already placed at each count
    for i in range(size):
        rank = less[i]
        order[rank + taken[rank]] = i
        taken[rank] += 1


@_jit
def scattered(
    pop: np.ndarray, parents: np.ndarray, words: np.ndarray, out: np.ndarray, row0: int, n_children: int
) -> None:
    """Scattered crossover: child ``r`` (row ``row0 + r`` of ``out``) takes gene c from parent
    ``parents[2r]`` where coin ``k = r n + c`` is 1, else from ``parents[2r + 1]``.

    Coin ``k`` is ``random_bits``' unpacking of ``words``: bit ``7 - k mod 8`` (MSB first) of
    byte ``k // 8`` of the little-endian words. All coins are unpacked first, in a loop
    of shifts that vectorises; each gene is then one load from the row its coin picks
    (``second + coin (first - second)``: an index, not a branch on the coin).
    """
    n = pop.shape[1]
    total = n_children * n
    coins = np.empty(total, dtype=np.int64)
    for k in range(total):
        shift = np.uint64(8 * ((k >> 3) & 7) + 7 - (k & 7))
        coins[k] = np.int64((words[k >> 6] >> shift) & np.uint64(1))
    for r in range(n_children):
        first, second = parents[2 * r], parents[2 * r + 1]
        for c in range(n):
            out[row0 + r, c] = pop[second + coins[r * n + c] * (first - second), c]


@_jit
def reflect(x: float, low: float, high: float) -> float:
    """``reflect_into_bounds`` for one coordinate: fold ``x`` into [low, high] by mirror reflection, then clip.

    ``t = (x - l) mod 2w`` and ``x' = l + min(t, 2w - t)``; a zero width gives NaN,
    which the clip (numpy's fmax / fmin) maps to ``l``. Inside: ``x`` unchanged.
    """
    if low <= x <= high:
        return x
    period = 2.0 * (high - low)
    cycles = (x - low) / period
    phase = (cycles - math.floor(cycles)) * period
    other = period - phase
    folded = low + (phase if phase <= other else other)  # NaN (zero width) stays NaN, as np.minimum
    if not folded >= low:  # fmax(folded, low): NaN -> low
        folded = low
    if folded > high:
        folded = high
    return folded


@_jit
def ga_breed(
    pop: np.ndarray,
    scores: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_elites: int,
    n_xover: int,
    expectation_by_rank: np.ndarray,
    offsets: np.ndarray,
    sigma: np.ndarray,
    rng: np.random.Generator,
    next_pop: np.ndarray,
    next_scores: np.ndarray,
) -> None:
    """One generation of MATLAB's GA into ``next_pop``, its numbers drawn from ``rng`` here:
    :func:`ga_breed_drawn` on :func:`draw_generation`'s numbers, drawn in the same order."""
    size, n = pop.shape
    n_parents = offsets.shape[0]
    start = rng.random() / n_parents
    uniforms = np.empty(max(n_parents - 1, 0))
    for j in range(uniforms.shape[0]):
        uniforms[j] = rng.random()
    words = np.empty((n_xover * n + 63) // 64, dtype=np.uint64)  # n_words
    for w in range(words.shape[0]):
        words[w] = rng.integers(0, WORD_MAX, dtype=np.uint64, endpoint=True)
    noise = np.empty((size - n_elites - n_xover, n))
    for m in range(noise.shape[0]):
        for c in range(n):
            noise[m, c] = rng.standard_normal()
    ga_breed_drawn(
        pop,
        scores,
        lower,
        upper,
        n_elites,
        n_xover,
        expectation_by_rank,
        offsets,
        sigma,
        start,
        uniforms,
        words,
        noise,
        next_pop,
        next_scores,
    )


@_jit
def ga_breed_drawn(
    pop: np.ndarray,
    scores: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_elites: int,
    n_xover: int,
    expectation_by_rank: np.ndarray,
    offsets: np.ndarray,
    sigma: np.ndarray,
    start: float,
    uniforms: np.ndarray,
    words: np.ndarray,
    noise: np.ndarray,
    next_pop: np.ndarray,
    next_scores: np.ndarray,
) -> None:
    """One generation of MATLAB's GA (rank scaling, stochastic uniform selection, elites,
    scattered crossover, Gaussian mutation repaired into the box) into ``next_pop``.

    ``next_scores`` gets the elites' scores; the children's rows ``n_elites ..`` are left to
    be scored. ``expectation_by_rank (P,)`` is ``n_parents r^(-1/2) / sum_j j^(-1/2)``,
    ``offsets (n_parents,)`` is ``i / n_parents``, ``sigma (n,)`` the mutation spread of
    this generation; ``start, uniforms, words, noise`` its random numbers
    (:func:`draw_generation`). A loop driven from Python draws them with numpy and calls this
    one: numba's unboxing of a Generator costs about 6 us a call (three ``ctypes.cast``).
    """
    size, n = pop.shape
    n_parents = offsets.shape[0]
    order = np.empty(size, dtype=np.int64)
    stable_order(scores, order)  # argsort(kind="stable"): ties keep their index order
    expectation = np.empty(size)
    for r in range(size):
        expectation[order[r]] = expectation_by_rank[r]
    parents = np.empty(n_parents, dtype=np.int64)
    sus_select(expectation, start, offsets, parents)
    shuffle(parents, uniforms)
    for e in range(n_elites):
        next_pop[e, :] = pop[order[e], :]
        next_scores[e] = scores[order[e]]
    scattered(pop, parents, words, next_pop, n_elites, n_xover)
    row = n_elites + n_xover
    for m in range(size - row):
        parent = parents[2 * n_xover + m]
        for c in range(n):
            next_pop[row + m, c] = reflect(pop[parent, c] + sigma[c] * noise[m, c], lower[c], upper[c])


@_jit
def ga_record(
    pop: np.ndarray,
    scores: np.ndarray,
    generation: int,
    state: np.ndarray,
    fstate: np.ndarray,
    best_x: np.ndarray,
    history: np.ndarray,
) -> None:
    """After generation ``generation`` (0 = the initial population): history, last improvement, best ever.

    ``state`` (int64) is ``[generation, last_improvement, nfev, index, exit_flag]``,
    ``fstate`` ``[best_now, best_f]``, ``history (2, G + 1)`` rows best and mean.
    """
    size = scores.shape[0]
    index = 0
    for r in range(1, size):
        if scores[r] < scores[index]:
            index = r
    best_now = scores[index]
    total = 0.0
    for r in range(size):
        total += scores[r]
    history[0, generation] = best_now
    history[1, generation] = total / size
    state[0] = generation
    state[3] = index
    if generation == 0:
        fstate[0] = best_now
        fstate[1] = best_now
        best_x[:] = pop[index]
        return
    if best_now < fstate[0]:
        state[1] = generation
    fstate[0] = best_now
    if best_now < fstate[1]:  # best ever: with elite_count = 0 MATLAB can lose it
        fstate[1] = best_now
        best_x[:] = pop[index]


@_jit
def ga_stop(
    generation: int,
    last_improvement: int,
    best: float,
    history: np.ndarray,
    max_generations: int,
    stall: int,
    fitness_limit: float,
    function_tolerance: float,
) -> int:
    """MATLAB's gaisdone in its order (the time limit excepted): the exit flag, or ``GA_RUNNING``."""
    if generation >= max_generations:
        return 0
    if generation - last_improvement > stall:
        return 3
    if best <= fitness_limit:
        return 5
    if generation > stall:
        # |best(G - S) - best(G)| / (S max(1, |best(G)|)) <= FunctionTolerance
        change = abs(history[0, generation - stall] - best) / (stall * max(1.0, abs(best)))
        if change <= function_tolerance:
            return 1
    return GA_RUNNING


# -- GPS operators ---------------------------------------------------------------------------
@_jit
def gps_stop_code(
    mesh: float,
    succeeded: bool,
    step: float,
    decrease: float,
    nit: int,
    nfev: int,
    mesh_tolerance: float,
    step_tolerance: float,
    function_tolerance: float,
    max_iterations: int,
    max_evaluations: int,
) -> int:
    """``pattern_search._converged`` for one problem: 0 (go on), or the stop code 1, 2, 3, 10, 11 (first true test)."""
    if mesh < mesh_tolerance:
        return 1
    fine = succeeded and mesh < step_tolerance
    if fine and step < step_tolerance:
        return 2
    if fine and decrease < function_tolerance:
        return 3
    if nit >= max_iterations:
        return 10
    if nfev >= max_evaluations:
        return 11
    return 0


@_jit
def gps_stop_all(
    mesh: np.ndarray,
    succeeded: np.ndarray,
    step: np.ndarray,
    decrease: np.ndarray,
    nit: np.ndarray,
    nfev: np.ndarray,
    mesh_tolerance: float,
    step_tolerance: float,
    function_tolerance: float,
    max_iterations: int,
    max_evaluations: int,
    running: np.ndarray,
    why: np.ndarray,
) -> bool:
    """:func:`gps_stop_code` for every running problem of a batch ``(m,)``: those whose test holds
    stop (``running[p]`` False, ``why[p]`` its code). Returns whether any problem runs on."""
    alive = False
    for p in range(mesh.shape[0]):
        if running[p]:
            code = gps_stop_code(
                mesh[p],
                succeeded[p],
                step[p],
                decrease[p],
                nit[p],
                nfev[p],
                mesh_tolerance,
                step_tolerance,
                function_tolerance,
                max_iterations,
                max_evaluations,
            )
            if code != 0:
                why[p] = code
                running[p] = False
            else:
                alive = True
    return alive


@_jit
def gps_trials(
    x: np.ndarray,
    p: int,
    mesh: float,
    scale: np.ndarray,
    directions: np.ndarray,
    order: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    trials: np.ndarray,
    feasible: np.ndarray,
) -> None:
    """Problem ``p``'s poll (``pattern_search._poll_step``): ``trials[j] = x_p + (mesh s_p) d_{order[p, j]}``
    in polling order, ``feasible[j]`` whether it lies in the box ``[lower_p, upper_p]``."""
    n = x.shape[1]
    for j in range(trials.shape[0]):
        direction = order[p, j]
        inside = True
        for c in range(n):
            t = x[p, c] + (mesh * scale[p, c]) * directions[direction, c]
            trials[j, c] = t
            if not (lower[p, c] <= t <= upper[p, c]):
                inside = False
        feasible[j] = inside


@_jit
def gps_move(
    p: int,
    success: bool,
    trial: np.ndarray,
    value: float,
    position: int,
    x: np.ndarray,
    f: np.ndarray,
    mesh: np.ndarray,
    order: np.ndarray,
    succeeded: np.ndarray,
    step: np.ndarray,
    decrease: np.ndarray,
    expansion: float,
    contraction: float,
    max_mesh_size: float,
    success_order: bool,
) -> None:
    """The end of problem ``p``'s iteration (``pattern_search._move``, ``move_to_front``, ``_update_mesh``).

    A success moves ``x[p]`` to ``trial (n,)`` (value ``value``, polled ``position``-th):
    ``step`` is its length, ``decrease`` the fall of f, the mesh expands (capped at
    ``max_mesh_size``) and, with ``success_order``, that direction moves to the front of
    ``order[p]``, the others keeping their order. A failure contracts the mesh.
    """
    if success:
        squares = 0.0
        for c in range(x.shape[1]):
            delta = trial[c] - x[p, c]
            squares += delta * delta
            x[p, c] = trial[c]
        step[p] = math.sqrt(squares)
        decrease[p] = f[p] - value
        f[p] = value
        if success_order:
            chosen = order[p, position]
            for j in range(position, 0, -1):
                order[p, j] = order[p, j - 1]
            order[p, 0] = chosen
        mesh[p] = min(mesh[p] * expansion, max_mesh_size)
    else:
        mesh[p] = mesh[p] * contraction
        step[p] = 0.0
        decrease[p] = 0.0
    succeeded[p] = success


@_jit
def gps_accept(
    values: np.ndarray, feasible: np.ndarray, current: float, budget: int, complete: bool
) -> tuple[bool, int, int]:
    """``accept_first_or_best`` for one problem: ``(success, position, charged)``.

    Counted trials: the feasible ones, up to the first ``budget`` of them in polling
    order. Complete poll: charge them all and take the (first) best if < ``current``;
    opportunistic: take the first counted one < ``current`` and charge up to it.
    """
    k = values.shape[0]
    rank = 0
    best_position, best_value = 0, math.inf
    first = -1
    first_rank = 0
    for j in range(k):
        if not feasible[j]:
            continue
        rank += 1
        if rank > budget:
            continue
        v = values[j]
        if v < best_value:
            best_value, best_position = v, j
        if first < 0 and v < current:
            first, first_rank = j, rank
    n_counted = min(rank, max(budget, 0))
    if complete:
        return best_value < current, best_position, n_counted
    if first >= 0:
        return True, first, first_rank
    return False, 0, n_counted
