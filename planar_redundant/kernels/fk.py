"""Compiled (numba) planar forward kinematics, fitness shares, and the GA / GPS loops over them.

Forward kinematics, for any planar chain (revolute, continuous, prismatic; any plane,
tip offset), from the constants :class:`~planar_redundant.model.robot.PlanarRobot` computes
once (:func:`~planar_redundant.model.plane.poe_coefficients`)::

    Phi_k = sum_{j<=k} s_j q_j                              (s_j = +-1 revolute, 0 prismatic)
    p     = w_0 + sum_k (cos Phi_k a_cos_k + sin Phi_k a_sin_k) + sum_{k prismatic} E_{k-1} q_k d_k

with ``E_{k-1} = exp(i Phi_{k-1})`` (``E_0 = 1``) and ``d_k`` the slider's direction in the
plane: the real form of the POE formula, ``PlanarRobot.fk_unchecked`` within round-off.

Fitness (eq. 8 of the paper): :func:`share_values` is ``Fitness.point``'s share of via
point i, :func:`trajectory_value` ``Fitness.trajectory``'s F, :func:`distance` one
via point's position error (``Fitness.point_errors``).

:func:`ga_run` and :func:`gps_run` are the generation / iteration loops of the
numpy engines (``optim.ga_engine``, ``optim.pattern_search``) written around the
compiled operators of :mod:`planar_redundant.optim._kernels` with the objective
called inline: one kernel call per GA run (or per generation, when a progress
callback wants every generation) and one per batched pattern search.

Why the loops are long: each is one ``@njit`` function on purpose. A GA run or a batched pattern search
is a loop over thousands of generations / iterations whose body calls the operators and the objective;
split into Python-level helpers, every call would cross numba's dispatcher (microseconds each, more than
the work), and numba cannot pass the run's state between compiled functions without boxing it. So the
steps stay in one body, each commented, in the order of the numpy engines they mirror
(the engines are the readable reference, and the tests hold the two equal bit for bit).

numba caches each kernel's machine code keyed by its own file's modification time, so an
edit of :mod:`planar_redundant.optim._kernels` alone leaves the loops here cached with the
old operators inlined: touch this file too (an install rewrites both).
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numba
import numpy as np

from planar_redundant.kernels.obstacles import row_distances
from planar_redundant.optim._kernels import (
    GA_RUNNING,
    ga_breed,
    ga_record,
    ga_stop,
    gps_accept,
    gps_move,
    gps_stop_all,
    gps_trials,
)

__all__ = [
    "SHARE",
    "TRAJECTORY",
    "distance",
    "evaluate_rows",
    "fk_batch",
    "fk_rows",
    "ga_points",
    "ga_run",
    "gps_run",
    "intrusion",
    "no_scene",
    "poll_tips",
    "scene_arguments",
    "share_values",
    "sincos",
    "trajectory_value",
    "warm_up",
]

# error_model="numpy": x / 0 gives inf or NaN as in numpy (a zero-width bound), not ZeroDivisionError.
_jit = numba.njit(cache=True, nogil=True, error_model="numpy")

#: Objective kinds of :func:`ga_run`.
SHARE, TRAJECTORY = 0, 1
#: Objective kinds of :func:`gps_run`: ``hypot(dx, dy)`` (``Fitness.point_errors``) or
#: ``sqrt(dx^2 + dy^2)`` (the restart rounds' errors in ``gps.gps_stage``).
HYPOT, SQRT = 0, 1


# -- sin and cos ---------------------------------------------------------------------------------
# fdlibm's (musl's) kernels: x = k pi/2 + r, |r| <= pi/4, with pi/2 split in two parts
# (the first with 33 bits, so k * _PIO2_1 is exact for |k| < 2^20), then minimax
# polynomials in z = r^2 on [-pi/4, pi/4]. Within 1 ulp of libm's sin and cos, and
# about four times as fast as the two libm calls (they share the reduction); larger
# |x| (never met by joint angles) goes to libm.
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_1T = 6.07710050650619224932e-11
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@_jit
def sincos(x: float) -> tuple[float, float]:
    """``(sin x, cos x)`` for ``|x| <= 1e5`` [rad]; no branch, so that loops over it vectorise."""
    k = math.floor(x * _INVPIO2 + 0.5)
    r = (x - k * _PIO2_1) - k * _PIO2_1T
    z = r * r
    w = z * z
    rs = _S2 + z * (_S3 + z * _S4) + z * w * (_S5 + z * _S6)
    sine = r + z * r * (_S1 + z * rs)
    rc = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    one = 1.0 - hz
    cosine = one + (((1.0 - one) - hz) + z * rc)
    # Quadrant k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s); selects, not
    # branches, so that the compiler can keep them in registers (no mispredictions).
    quadrant = int(k) & 3
    swap = (quadrant & 1) == 1
    first = cosine if swap else sine
    second = sine if swap else cosine
    sin_sign = -1.0 if (quadrant & 2) else 1.0
    cos_sign = -1.0 if ((quadrant + 1) & 2) else 1.0
    return sin_sign * first, cos_sign * second


#: Largest |Phi| [rad] given to :func:`sincos`; beyond it (never met by joint angles), libm.
_SMALL_ANGLE = 1e5


# -- kinematics --------------------------------------------------------------------------------
#: Batches up to this many rows are computed row by row (no scratch arrays to allocate; the
#: pattern search's polls of 2 n trial points); larger ones joint by joint across the rows.
_ROW_BY_ROW = 16


@_jit
def _fk_row(
    q: np.ndarray,
    r: int,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    libm: bool,
) -> tuple[float, float, bool]:
    """The tip sums ``(x, y)`` of row ``r`` of ``q`` without ``w_0``, and whether an angle left
    :func:`sincos`' range (``libm``: use libm's sin and cos instead). The same operations, in
    the same order, as :func:`fk_rows`' loops across rows: the same bits."""
    x = y = 0.0
    phi = 0.0
    cosine, sine = 1.0, 0.0
    large = False
    for k in range(q.shape[1]):
        qk = q[r, k]
        if prismatic and (d[k, 0] != 0.0 or d[k, 1] != 0.0):
            x += qk * (cosine * d[k, 0] - sine * d[k, 1])
            y += qk * (sine * d[k, 0] + cosine * d[k, 1])
        phi = phi + signs[k] * qk
        large |= not abs(phi) <= _SMALL_ANGLE  # NaN too
        if libm:
            sine, cosine = math.sin(phi), math.cos(phi)
        else:
            sine, cosine = sincos(phi)
        x += cosine * a_cos[k, 0] + sine * a_sin[k, 0]
        y += cosine * a_cos[k, 1] + sine * a_sin[k, 1]
    return x, y, large


@_jit
def fk_rows(
    q: np.ndarray,
    row0: int,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    out: np.ndarray,
) -> None:
    """Tips ``out[r] = (x, y)`` [m] of the configurations ``q[r] (n_joints,)`` for rows ``r >= row0``.

    Joint by joint, each loop over the rows, so that LLVM vectorises it across them: the
    angle ``Phi_k``, its sine and cosine, and the tip's sums of the module docstring. The
    running sums live in arrays of their own (not rows of one scratch array, nor ``q``):
    LLVM vectorises a loop only when it can tell that what it reads and what it writes
    do not overlap, which for rows of one array it cannot. Small batches go row by row
    (:func:`_fk_row`, the same bits). Rows with an angle beyond :func:`sincos`' range
    (never met by joints) are computed again with libm.
    """
    m, nj = q.shape
    count = max(m - row0, 0)
    if count <= _ROW_BY_ROW:
        for r in range(row0, m):
            x, y, large = _fk_row(q, r, signs, a_cos, a_sin, d, prismatic, False)
            if large:
                x, y, large = _fk_row(q, r, signs, a_cos, a_sin, d, prismatic, True)
            out[r, 0] = x + w0[0]
            out[r, 1] = y + w0[1]
        return
    phi, xs, ys = np.zeros(count), np.zeros(count), np.zeros(count)
    cosine, sine = np.ones(count), np.zeros(count)  # of Phi_{k-1}, for a slider's direction
    column = np.empty(count)
    large = False
    for k in range(nj):
        for r in range(count):
            column[r] = q[row0 + r, k]
        if prismatic and (d[k, 0] != 0.0 or d[k, 1] != 0.0):
            # E_{k-1} q_k d_k with E_{k-1} = cos Phi_{k-1} + i sin Phi_{k-1} (E_0 = 1)
            dx, dy = d[k, 0], d[k, 1]
            for r in range(count):
                xs[r] += column[r] * (cosine[r] * dx - sine[r] * dy)
                ys[r] += column[r] * (sine[r] * dx + cosine[r] * dy)
        sk, cx, cy, sx, sy = signs[k], a_cos[k, 0], a_cos[k, 1], a_sin[k, 0], a_sin[k, 1]
        for r in range(count):
            angle = phi[r] + sk * column[r]
            phi[r] = angle
            large |= not abs(angle) <= _SMALL_ANGLE  # NaN too
            s, c = sincos(angle)
            cosine[r] = c
            sine[r] = s
            xs[r] += c * cx + s * sx
            ys[r] += c * cy + s * sy
    if large:
        for r in range(count):
            xs[r], ys[r], _ = _fk_row(q, row0 + r, signs, a_cos, a_sin, d, prismatic, True)
    for r in range(count):
        out[row0 + r, 0] = xs[r] + w0[0]
        out[row0 + r, 1] = ys[r] + w0[1]


@_jit
def fk_batch(
    q: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
) -> np.ndarray:
    """Tips ``(m, 2)`` [m] of configurations ``q (m, n_joints)``: ``PlanarRobot.fk_unchecked`` compiled."""
    out = np.empty((q.shape[0], 2))
    fk_rows(q, 0, signs, a_cos, a_sin, w0, d, prismatic, out)
    return out


# -- fitness -----------------------------------------------------------------------------------
@_jit
def distance(dx: float, dy: float, kind: int) -> float:
    """``hypot(dx, dy)`` (kind HYPOT, numpy's) or ``sqrt(dx^2 + dy^2)`` (kind SQRT; vectorises) [m]."""
    if kind == HYPOT:
        return math.hypot(dx, dy)
    return math.sqrt(dx * dx + dy * dy)


@_jit
def share_values(
    q: np.ndarray, row0: int, tips: np.ndarray, prm: np.ndarray, q_prev: np.ndarray, scores: np.ndarray
) -> None:
    """Via point i's share of F for rows ``r >= row0`` of ``q (m, n_joints)`` with tips ``(m, 2)``:
    ``Fitness.point(i, q_prev, p_prev, a_prev)(q)`` into ``scores``.

    ``prm = [C1, C2, C3, C4, t_x, t_y, p_x, p_y, desired step, a_prev, has previous (0/1)]``.
    NaN reads as +inf (``optim.objective.evaluate``). Loops over the rows, joint by joint, so
    that they vectorise.
    """
    m, nj = q.shape
    sums = np.zeros((2, m))  # sum_k (q_k - q_prev,k)^2 and sum_k |q_k - q_prev,k| per row
    squares, absolute = sums[0], sums[1]
    for k in range(nj):
        previous = q_prev[k]
        for r in range(row0, m):
            step = q[r, k] - previous
            squares[r] += step * step
            absolute[r] += abs(step)
    c1, c2, c3, c4 = prm[0], prm[1], prm[2], prm[3]
    tx, ty, px, py, desired, a_prev = prm[4], prm[5], prm[6], prm[7], prm[8], prm[9]
    chained = prm[10] != 0.0
    for r in range(row0, m):
        x, y = tips[r, 0], tips[r, 1]
        f = c1 * math.sqrt((x - tx) * (x - tx) + (y - ty) * (y - ty))
        f += c2 * squares[r]
        if chained:
            tip_step = math.sqrt((x - px) * (x - px) + (y - py) * (y - py)) - desired
            f += c3 * (tip_step * tip_step)
            joint_step = absolute[r] - a_prev
            f += c4 * (joint_step * joint_step)
        scores[r] = math.inf if math.isnan(f) else f


@_jit
def trajectory_value(
    q: np.ndarray, tips: np.ndarray, prm: np.ndarray, q_init: np.ndarray, targets: np.ndarray, desired_steps: np.ndarray
) -> float:
    """F of eq. (8) for one flat trajectory ``q (n * n_joints,)`` with tips ``(n, 2)``: ``Fitness.trajectory``.

    ``prm = [C1, C2, C3, C4]``; ``targets (n, 2)``, ``desired_steps (n - 1,)``.
    """
    n = targets.shape[0]
    nj = q_init.shape[0]
    e_e = d_j = v_e = v_j = 0.0
    a_prev = 0.0
    for i in range(n):
        x, y = tips[i, 0], tips[i, 1]
        e_e += distance(x - targets[i, 0], y - targets[i, 1], SQRT)
        a = 0.0
        for k in range(nj):
            step = q[i * nj + k] - (q_init[k] if i == 0 else q[(i - 1) * nj + k])
            d_j += step * step
            a += abs(step)
        if i > 0:
            v_e += (distance(x - tips[i - 1, 0], y - tips[i - 1, 1], SQRT) - desired_steps[i - 1]) ** 2
            v_j += (a - a_prev) ** 2
        a_prev = a
    f = prm[0] * e_e + prm[1] * d_j + prm[2] * v_e + prm[3] * v_j
    return math.inf if math.isnan(f) else f


@_jit
def intrusion(q: np.ndarray, scene: tuple[Any, ...], clearance: float, dist: np.ndarray, swork: np.ndarray) -> float:
    """``Scene.intrusion`` of one configuration: ``sum_pairs max(0, clearance - d)`` [m].

    ``scene`` is ``Scene._kernel_args`` (``obstacles._kernels.row_distances``' arrays);
    ``dist (n_pairs,)`` and ``swork`` (``work_size`` floats) are scratch.
    """
    row_distances(
        q,
        scene[0],
        scene[1],
        scene[2],
        scene[3],
        scene[4],
        scene[5],
        scene[6],
        scene[7],
        scene[8],
        scene[9],
        scene[10],
        scene[11],
        scene[12],
        scene[13],
        scene[14],
        dist,
        swork,
    )
    total = 0.0
    for p in range(dist.shape[0]):
        gap = clearance - dist[p]
        total += gap if gap > 0.0 else 0.0
    return total


@_jit
def _score_rows(
    kind: int,
    pop: np.ndarray,
    row0: int,
    scores: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    prm: np.ndarray,
    vec: np.ndarray,
    targets: np.ndarray,
    desired_steps: np.ndarray,
    tips: np.ndarray,
    scene: tuple[Any, ...],
    penalty: np.ndarray,
    dist: np.ndarray,
    swork: np.ndarray,
) -> None:
    """Scores of rows ``row0 ..`` of ``pop``: shares (kind SHARE) or trajectories (kind TRAJECTORY).

    With obstacles (``dist`` not empty) the penalty ``OBSTACLE_WEIGHT * I(q)`` of the fitness
    is added, ``penalty = [clearance, OBSTACLE_WEIGHT]`` (``Fitness.point``, ``Fitness._terms``).
    """
    obstacles = dist.shape[0] > 0
    if kind == SHARE:
        fk_rows(pop, row0, signs, a_cos, a_sin, w0, d, prismatic, tips)
        share_values(pop, row0, tips, prm, vec, scores)
        if obstacles:
            for r in range(row0, pop.shape[0]):
                scores[r] += penalty[1] * intrusion(pop[r], scene, penalty[0], dist, swork)
        return
    n, nj = targets.shape[0], vec.shape[0]
    for r in range(row0, pop.shape[0]):
        rows = pop[r].reshape((n, nj))
        fk_rows(rows, 0, signs, a_cos, a_sin, w0, d, prismatic, tips)
        scores[r] = trajectory_value(pop[r], tips, prm, vec, targets, desired_steps)
        if obstacles:
            summed = 0.0  # I_o: the intrusions of every via point, summed
            for i in range(n):
                summed += intrusion(rows[i], scene, penalty[0], dist, swork)
            scores[r] += penalty[1] * summed


def evaluate_rows(
    kind: int,
    X: np.ndarray,
    kin: tuple[Any, ...],
    prm: np.ndarray,
    vec: np.ndarray,
    targets: np.ndarray,
    desired_steps: np.ndarray,
    scene: tuple[tuple[Any, ...], np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """The scores ``(m,)`` of :func:`_score_rows` for every row of ``X (m, n)``, from Python: the GA
    kernels' objective as a numpy callable (tests feed it to the numpy reference and to ``optim.ga``).

    ``kin`` is ``_compiled.kinematics(robot)``; ``scene`` :func:`scene_arguments`' triple, None for none.
    """
    X = np.ascontiguousarray(X, dtype=float)
    scores = np.empty(X.shape[0])
    tips = np.empty((X.shape[0] if kind == SHARE else targets.shape[0], 2))
    scene_args, penalty, sizes = no_scene() if scene is None else scene
    dist, swork = np.empty(sizes[0]), np.empty(sizes[1])
    _score_rows(kind, X, 0, scores, *kin, prm, vec, targets, desired_steps, tips, scene_args, penalty, dist, swork)
    return scores


# -- the GA loop ---------------------------------------------------------------------------------
@_jit
def ga_run(
    kind: int,
    pop: np.ndarray,
    scores: np.ndarray,
    next_pop: np.ndarray,
    next_scores: np.ndarray,
    best_x: np.ndarray,
    history: np.ndarray,
    state: np.ndarray,
    fstate: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_elites: int,
    n_xover: int,
    expectation_by_rank: np.ndarray,
    offsets: np.ndarray,
    options: np.ndarray,
    limits: np.ndarray,
    rng: np.random.Generator,
    until: int,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    prm: np.ndarray,
    vec: np.ndarray,
    targets: np.ndarray,
    desired_steps: np.ndarray,
    scene: tuple[Any, ...],
    penalty: np.ndarray,
    scene_sizes: np.ndarray,
) -> None:
    """Advance one GA run (``optim.ga_engine.run_ga``'s loop) up to generation ``until`` or its stop.

    ``rng`` is the run's numpy Generator: each generation draws its numbers from it
    (``optim._kernels.draw_generation``), as numpy would.

    ``state`` (int64) ``[generation, last_improvement, nfev, index, exit_flag]``: a fresh
    run has generation 0 and nfev 0 (``pop`` the initial population, not yet scored).
    ``options = [mutation scale, shrink, fitness limit, function tolerance]``,
    ``limits = [max_generations, max_stall_generations]``. The exit flag stays
    ``GA_RUNNING`` until a stopping test holds. ``scene, penalty, scene_sizes = [n_pairs,
    work size]``: the obstacles (see :func:`_score_rows`; no pairs, no penalty).
    """
    size, n = pop.shape
    max_generations, stall = limits[0], limits[1]
    # The tips, per row (SHARE) or per via point (TRAJECTORY).
    tips = np.empty((size if kind == SHARE else targets.shape[0], 2))
    dist, swork = np.empty(scene_sizes[0]), np.empty(scene_sizes[1])
    if state[2] == 0:
        _score_rows(
            kind,
            pop,
            0,
            scores,
            signs,
            a_cos,
            a_sin,
            w0,
            d,
            prismatic,
            prm,
            vec,
            targets,
            desired_steps,
            tips,
            scene,
            penalty,
            dist,
            swork,
        )
        state[2] = size
        ga_record(pop, scores, 0, state, fstate, best_x, history)
    sigma = np.empty(n)
    while state[4] == GA_RUNNING and state[0] < until:
        g = state[0] + 1
        # sigma_k = Scale (1 - Shrink k / G) (ub - lb), as optim.mutation.gaussian_mutation_sigma
        factor = options[0] * (1.0 - options[1] * g / max_generations)
        for c in range(n):
            sigma[c] = factor * (upper[c] - lower[c])
        ga_breed(
            pop,
            scores,
            lower,
            upper,
            n_elites,
            n_xover,
            expectation_by_rank,
            offsets,
            sigma,
            rng,
            next_pop,
            next_scores,
        )
        _score_rows(
            kind,
            next_pop,
            n_elites,
            next_scores,
            signs,
            a_cos,
            a_sin,
            w0,
            d,
            prismatic,
            prm,
            vec,
            targets,
            desired_steps,
            tips,
            scene,
            penalty,
            dist,
            swork,
        )
        state[2] += size - n_elites
        pop[:, :] = next_pop
        scores[:] = next_scores
        ga_record(pop, scores, g, state, fstate, best_x, history)
        state[4] = ga_stop(g, state[1], fstate[0], history, max_generations, stall, options[2], options[3])


@_jit
def ga_points(
    pop: np.ndarray,
    scores: np.ndarray,
    next_pop: np.ndarray,
    next_scores: np.ndarray,
    best_x: np.ndarray,
    history: np.ndarray,
    state: np.ndarray,
    fstate: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_elites: int,
    n_xover: int,
    expectation_by_rank: np.ndarray,
    offsets: np.ndarray,
    options: np.ndarray,
    limits: np.ndarray,
    rng: np.random.Generator,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    prm: np.ndarray,
    targets: np.ndarray,
    desired_steps: np.ndarray,
    q: np.ndarray,
    point: int,
    budget: int,
    stats: np.ndarray,
    scene: tuple[Any, ...],
    penalty: np.ndarray,
    scene_sizes: np.ndarray,
) -> int:
    """The sequential formulation's GA runs, one per via point, from via point ``point`` on, until
    every via point is solved or ``budget`` generations have been bred; returns the next via point.

    Via point i's run (``_compiled._ga_sequential``'s loop, compiled): generation 0 drawn as
    ``lower + rng.random((P, n)) (upper - lower)`` with the previous solution ``q[i]``
    (clipped into the box) as its first row, then :func:`ga_run` on the share of via point i
    (``prm``: weights, target, previous tip, desired tip step, previous joint step; see
    :func:`share_values`). Its best individual goes to ``q[i:]`` (the plan so far, the later via
    points held at it) and ``stats[i] = [best F, exit flag, nfev, generations]``; ``prm``
    is left ready for via point i + 1. The buffers ``pop .. fstate`` are reused run after run.
    """
    n_points, nj = q.shape
    size = pop.shape[0]
    tip = np.empty((1, 2))
    q_prev = np.empty(nj)
    bred = 0
    while point < n_points and bred < budget:
        i = point
        q_prev[:] = q[i]
        # Generation 0 as optim.population.uniform_creation (numpy's rng.random((P, n)), row by row).
        for r in range(size):
            for c in range(nj):
                pop[r, c] = lower[c] + rng.random() * (upper[c] - lower[c])
        for c in range(nj):
            pop[0, c] = min(max(q_prev[c], lower[c]), upper[c])  # np.clip
        state[:] = 0
        state[4] = GA_RUNNING
        fstate[:] = 0.0
        prm[4], prm[5] = targets[i, 0], targets[i, 1]
        ga_run(
            SHARE,
            pop,
            scores,
            next_pop,
            next_scores,
            best_x,
            history,
            state,
            fstate,
            lower,
            upper,
            n_elites,
            n_xover,
            expectation_by_rank,
            offsets,
            options,
            limits,
            rng,
            limits[0],
            signs,
            a_cos,
            a_sin,
            w0,
            d,
            prismatic,
            prm,
            q_prev,
            targets,
            desired_steps,
            scene,
            penalty,
            scene_sizes,
        )
        for row in range(i, n_points):
            q[row, :] = best_x
        fk_rows(q[i : i + 1], 0, signs, a_cos, a_sin, w0, d, prismatic, tip)
        a_prev = 0.0  # sum_k |q_i,k - q_i-1,k|, summed in joint order (as stages' record)
        for c in range(nj):
            a_prev += abs(q[i, c] - q_prev[c])
        stats[i, 0], stats[i, 1], stats[i, 2], stats[i, 3] = fstate[1], state[4], state[2], state[0]
        # The next share's previous tip, desired tip step and previous joint step (Fitness.point).
        prm[6], prm[7] = tip[0, 0], tip[0, 1]
        prm[8] = desired_steps[i] if i + 1 < n_points else 0.0
        prm[9] = a_prev
        prm[10] = 1.0
        bred += state[0]
        point += 1
    return point


@_jit
def poll_tips(
    x: np.ndarray,
    trials: np.ndarray,
    joint: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    suffix: np.ndarray,
    tips: np.ndarray,
) -> bool:
    """Tips of a poll's trial points from one forward kinematics of their base point ``x (n,)``.

    Trial ``j`` (row of ``trials (k, n)``) differs from ``x`` in joint ``joint[j]`` only
    (-1: in several; its tip is computed in full). Turning revolute joint ``i`` by
    ``Delta`` turns every angle ``Phi_k``, k >= i, by ``theta = s_i Delta``, so with the
    suffix sums of the tip's terms and of their derivatives in ``Phi``::

        S_i = sum_{k>=i} (cos Phi_k a_cos_k + sin Phi_k a_sin_k) + sum_{k>i} E_{k-1} q_k d_k
        T_i = dS_i / dtheta = sum_{k>=i} (cos Phi_k a_sin_k - sin Phi_k a_cos_k) + sum_{k>i} J E_{k-1} q_k d_k
        p'  = p + (cos theta - 1) S_i + sin theta T_i,     cos theta - 1 = -2 sin^2(theta / 2)

    (angle addition, exact in exact arithmetic); moving slider ``i`` by ``Delta`` moves the tip
    by ``Delta E_{i-1} d_i``. A poll then costs n + k sines and cosines instead of k n,
    within a few ulps of |S| of :func:`fk_rows` (tests/test_kernels.py). ``suffix (n, 6)``
    is scratch. Returns False, computing nothing, when an angle of ``x`` is beyond
    :func:`sincos`' range (the caller then uses :func:`fk_rows`).
    """
    n = x.shape[0]
    # Forward pass: Phi_k, the tip p (fk_rows' sums, in its order), and per joint its term
    # R_k and dR_k/dtheta in columns 0-3, cos and sin Phi_k in columns 4-5.
    px = py = 0.0
    phi = 0.0
    cosine, sine = 1.0, 0.0
    for k in range(n):
        qk = x[k]
        if prismatic and (d[k, 0] != 0.0 or d[k, 1] != 0.0):
            ex = cosine * d[k, 0] - sine * d[k, 1]
            ey = sine * d[k, 0] + cosine * d[k, 1]
            px += qk * ex
            py += qk * ey
            if k > 0:  # the slider's term turns with the joints before it: into S_i, i < k
                suffix[k - 1, 0] += qk * ex
                suffix[k - 1, 1] += qk * ey
                suffix[k - 1, 2] -= qk * ey
                suffix[k - 1, 3] += qk * ex
        phi = phi + signs[k] * qk
        if not abs(phi) <= _SMALL_ANGLE:  # NaN too
            return False
        sine, cosine = sincos(phi)
        rx = cosine * a_cos[k, 0] + sine * a_sin[k, 0]
        ry = cosine * a_cos[k, 1] + sine * a_sin[k, 1]
        px += rx
        py += ry
        suffix[k, 0] = rx
        suffix[k, 1] = ry
        suffix[k, 2] = cosine * a_sin[k, 0] - sine * a_cos[k, 0]
        suffix[k, 3] = cosine * a_sin[k, 1] - sine * a_cos[k, 1]
        suffix[k, 4] = cosine
        suffix[k, 5] = sine
    base_x, base_y = px + w0[0], py + w0[1]
    # Backward pass: the suffix sums S_i, T_i in rows i.
    for k in range(n - 2, -1, -1):
        for col in range(4):
            suffix[k, col] += suffix[k + 1, col]
    for j in range(trials.shape[0]):
        i = joint[j]
        if i < 0:
            x_, y_, large = _fk_row(trials, j, signs, a_cos, a_sin, d, prismatic, False)
            if large:
                x_, y_, large = _fk_row(trials, j, signs, a_cos, a_sin, d, prismatic, True)
            tips[j, 0] = x_ + w0[0]
            tips[j, 1] = y_ + w0[1]
            continue
        delta = trials[j, i] - x[i]
        if signs[i] != 0.0:
            half_sin, half_cos = sincos(0.5 * signs[i] * delta)
            cm1 = -2.0 * half_sin * half_sin  # cos theta - 1, without cancellation
            sn = 2.0 * half_sin * half_cos
            tips[j, 0] = base_x + (cm1 * suffix[i, 0] + sn * suffix[i, 2])
            tips[j, 1] = base_y + (cm1 * suffix[i, 1] + sn * suffix[i, 3])
        else:  # a slider: the tip moves by Delta E_{i-1} d_i
            c0, s0 = (suffix[i - 1, 4], suffix[i - 1, 5]) if i > 0 else (1.0, 0.0)
            tips[j, 0] = base_x + delta * (c0 * d[i, 0] - s0 * d[i, 1])
            tips[j, 1] = base_y + delta * (s0 * d[i, 0] + c0 * d[i, 1])
    return True


# -- the GPS loop --------------------------------------------------------------------------------
@_jit
def gps_run(
    kind: int,
    x: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    scale: np.ndarray,
    directions: np.ndarray,
    targets: np.ndarray,
    options: np.ndarray,
    limits: np.ndarray,
    complete: bool,
    success_order: bool,
    incremental: bool,
    f: np.ndarray,
    nfev: np.ndarray,
    nit: np.ndarray,
    why: np.ndarray,
    mesh: np.ndarray,
    history: np.ndarray,
    signs: np.ndarray,
    a_cos: np.ndarray,
    a_sin: np.ndarray,
    w0: np.ndarray,
    d: np.ndarray,
    prismatic: bool,
    scene: tuple[Any, ...],
    penalty: np.ndarray,
    scene_sizes: np.ndarray,
) -> int:
    """Batched GPS on the via points' position errors (``optim.pattern_search._solve`` without search step).

    ``x (m, n)`` start points inside the boxes ``lower, upper (m, n)`` (modified: the
    solutions); ``scale (m, n)`` the ScaleMesh factors; ``directions (k, n)`` the poll
    basis in polling order; ``targets (m, 2)``. ``options = [initial mesh, mesh_tolerance,
    step_tolerance, function_tolerance, expansion, contraction, max_mesh_size]``,
    ``limits = [max_iterations, max_function_evaluations]``. Outputs ``f, nfev, nit,
    why (stop code), mesh (m,)`` and ``history (2, H)`` (sum of f, largest running mesh per
    iteration); returns the number of history entries. With obstacles (``scene_sizes[0]``
    pairs) each error gets the penalty ``OBSTACLE_WEIGHT * I(x)`` (``Fitness.point_errors``).

    ``incremental``: a poll's tips from one forward kinematics of its base point
    (:func:`poll_tips`: n + k sines and cosines instead of k n, within a few ulps of the
    full ones), and each accepted point's error evaluated again in full, so that ``f`` is
    always the objective's exact value at ``x``. Without it, every trial's tip in full:
    the numpy engine's run bit for bit (``optim.pattern_search`` on the same objective).
    """
    m, n = x.shape
    k = directions.shape[0]
    max_iterations, max_evaluations = limits[0], limits[1]
    order = np.empty((m, k), dtype=np.int64)
    for p in range(m):
        for j in range(k):
            order[p, j] = j
    running = np.ones(m, dtype=np.bool_)
    succeeded = np.zeros(m, dtype=np.bool_)
    step = np.zeros(m)
    decrease = np.zeros(m)
    trials = np.empty((k, n))
    values = np.empty(k)
    feasible = np.empty(k, dtype=np.bool_)
    tips = np.empty((max(m, k), 2))
    dist, swork = np.empty(scene_sizes[0]), np.empty(scene_sizes[1])
    obstacles = scene_sizes[0] > 0
    # The joint each poll direction moves alone (-1: several), and poll_tips' scratch.
    single = np.full(k, -1, dtype=np.int64)
    for j in range(k):
        moved = 0
        for c in range(n):
            if directions[j, c] != 0.0:
                moved += 1
                single[j] = c
        if moved != 1:
            single[j] = -1
    joint = np.empty(k, dtype=np.int64)
    suffix = np.empty((n, 6))
    penalties = np.zeros(k)
    fk_rows(x, 0, signs, a_cos, a_sin, w0, d, prismatic, tips)
    total = 0.0
    for p in range(m):
        value = distance(tips[p, 0] - targets[p, 0], tips[p, 1] - targets[p, 1], kind)
        if obstacles:
            value += penalty[1] * intrusion(x[p], scene, penalty[0], dist, swork)
        f[p] = math.inf if math.isnan(value) else value
        nfev[p] = 1  # evaluation 1 is x0
        nit[p] = 0
        why[p] = 0
        mesh[p] = options[0]
        total += f[p]
    history[0, 0] = total
    history[1, 0] = options[0]
    h = 1
    while True:
        alive = gps_stop_all(
            mesh,
            succeeded,
            step,
            decrease,
            nit,
            nfev,
            options[1],
            options[2],
            options[3],
            max_iterations,
            max_evaluations,
            running,
            why,
        )
        if not alive:
            break
        for p in range(m):
            if not running[p]:
                succeeded[p] = False
                step[p] = 0.0
                decrease[p] = 0.0
                continue
            nit[p] += 1
            # Trial points x + (mesh s) d, in polling order; those outside the box are dropped.
            gps_trials(x, p, mesh[p], scale, directions, order, lower, upper, trials, feasible)
            # Every trial's tip in one pass (the dropped ones' values are never read).
            fast = False
            if incremental:
                for j in range(k):
                    joint[j] = single[order[p, j]]
                fast = poll_tips(x[p], trials, joint, signs, a_cos, a_sin, w0, d, prismatic, suffix, tips)
            if not fast:
                fk_rows(trials, 0, signs, a_cos, a_sin, w0, d, prismatic, tips)
            for j in range(k):
                value = distance(tips[j, 0] - targets[p, 0], tips[j, 1] - targets[p, 1], kind)
                if obstacles and feasible[j]:
                    penalties[j] = penalty[1] * intrusion(trials[j], scene, penalty[0], dist, swork)
                    value += penalties[j]
                values[j] = math.inf if (math.isnan(value) or not feasible[j]) else value
            success, position, charged = gps_accept(values, feasible, f[p], max_evaluations - nfev[p], complete)
            nfev[p] += charged
            accepted = values[position]
            if success and fast:
                # The poll chose on tips within a few ulps; the move is made only if the chosen
                # point's error in full is below f too, so that f stays the objective's exact
                # value and decreases strictly (no success made of round-off, which at the
                # noise floor would keep the mesh from ever contracting).
                x_, y_, large = _fk_row(trials, position, signs, a_cos, a_sin, d, prismatic, False)
                if large:
                    x_, y_, large = _fk_row(trials, position, signs, a_cos, a_sin, d, prismatic, True)
                exact = distance(x_ + w0[0] - targets[p, 0], y_ + w0[1] - targets[p, 1], kind)
                if obstacles:
                    exact += penalties[position]  # exact already: computed from the trial itself
                accepted = math.inf if math.isnan(exact) else exact
                success = accepted < f[p]
            gps_move(
                p,
                success,
                trials[position],
                accepted,
                position,
                x,
                f,
                mesh,
                order,
                succeeded,
                step,
                decrease,
                options[4],
                options[5],
                options[6],
                success_order,
            )
        total = 0.0
        largest = 0.0
        for p in range(m):
            total += f[p]
            if running[p] and mesh[p] > largest:
                largest = mesh[p]
        if h < history.shape[1]:
            history[0, h] = total
            history[1, h] = largest
            h += 1
    return h


# -- obstacles ------------------------------------------------------------------------------------
def scene_arguments(scene: Any, clearance: float, weight: float) -> tuple[tuple[Any, ...], np.ndarray, np.ndarray]:
    """``(scene, penalty, scene_sizes)`` of :func:`ga_run` / :func:`gps_run` for an obstacle ``Scene``.

    ``scene._kernel_args`` copied into writeable C arrays (the one argument type the kernels are
    cached for), ``[clearance, weight]`` and ``[n_pairs, work size]``.
    """
    from planar_redundant.kernels.obstacles import work_size

    args = tuple(np.array(v, order="C", copy=True) if isinstance(v, np.ndarray) else int(v) for v in scene._kernel_args)
    n_joints, n_capsules, n_polygons = args[0].shape[0], args[4].shape[0], args[13]
    sizes = np.array([scene.n_pairs, work_size(n_joints, n_capsules, n_polygons)], dtype=np.int64)
    return args, np.array([float(clearance), float(weight)]), sizes


def no_scene() -> tuple[tuple[Any, ...], np.ndarray, np.ndarray]:
    """The obstacle arguments for no obstacles: empty arrays of the scene's types, no pairs."""
    f1, f2 = np.zeros(1), np.zeros((1, 2))
    i1, i2 = np.zeros(0, dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    args = (f1, np.zeros(1, dtype=np.bool_), f2, f2.copy(), np.zeros((0, 2)), np.zeros((0, 2)), i1, i1.copy())
    args += (np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3, 2)), i1.copy(), i1.copy(), 0, i2)
    return args, np.zeros(2), np.zeros(2, dtype=np.int64)


# -- first use -----------------------------------------------------------------------------------
_WARM = False
#: Seconds the kernels below take to compile on an empty cache, measured on a quiet 2-core machine
#: (ga_run 20 s with the scoring, breeding and obstacle functions it shares with ga_points, ga_points
#: 9 s, gps_run 5 s, fk_rows 2 s): what the notice announces.
COMPILE_SECONDS = 35


def warm_up() -> None:
    """Compile every kernel once per install, with a one-line notice on stderr; else nothing.

    numba writes the machine code to ``__pycache__`` next to this file; a kernel with no
    cached code (first use after installing) takes a few seconds to compile, so all are
    compiled together, announced. When every kernel is cached, each is loaded at its first
    call instead: a process loads only the kernels it runs (a sequential plan: ``ga_points``
    and ``gps_run``), about 40 ms each.
    """
    global _WARM
    if _WARM:
        return
    from planar_redundant.kernels import pinv

    kernels = (fk_rows, ga_run, ga_points, gps_run, pinv.follow, pinv.solve)
    if any(not kernel.stats.cache_hits and not kernel.signatures and not _cached(kernel) for kernel in kernels):
        print(
            f"planar_redundant: compiling the numba kernels (once per install; about {COMPILE_SECONDS} s on a quiet "
            "2-core machine, `planar-redundant warm-up` does it ahead) ...",
            file=sys.stderr,
            flush=True,
        )
        start = time.perf_counter()
        _exercise()
        print(f"planar_redundant: compiled in {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)
    _WARM = True


def _cached(kernel: Any) -> bool:
    """Whether numba's cache holds machine code for ``kernel`` (an index file next to the module)."""
    try:
        return bool(kernel._cache._cache_file._load_index())
    except Exception:  # a private API: when it moves, say nothing rather than fail
        return True


def _exercise() -> None:
    """Call each kernel once with the argument types the planner uses (loads or compiles them)."""
    n, size = 2, 4
    z = np.zeros(n)
    a = np.zeros((n, 2))
    w0 = np.zeros(2)
    fk_rows(np.zeros((1, n)), 0, z, a, a, w0, a, False, np.zeros((1, 2)))
    pop = np.zeros((size, n))
    state = np.zeros(5, dtype=np.int64)
    state[4] = GA_RUNNING
    ga_run(
        SHARE,
        pop,
        np.zeros(size),
        np.zeros((size, n)),
        np.zeros(size),
        np.zeros(n),
        np.zeros((2, 2)),
        state,
        np.zeros(2),
        -np.ones(n),
        np.ones(n),
        1,
        1,
        np.full(size, 0.75),
        np.arange(3) / 3.0,
        np.array([1.0, 1.0, -np.inf, 1e-6]),
        np.array([1, 50], dtype=np.int64),
        np.random.default_rng(0),
        0,
        z,
        a,
        a,
        w0,
        a,
        False,
        np.zeros(11),
        z,
        np.zeros((1, 2)),
        np.zeros(0),
        *no_scene(),
    )
    pop = np.zeros((size, n))
    state = np.zeros(5, dtype=np.int64)
    ga_points(
        pop,
        np.zeros(size),
        np.zeros((size, n)),
        np.zeros(size),
        np.zeros(n),
        np.zeros((2, 2)),
        state,
        np.zeros(2),
        -np.ones(n),
        np.ones(n),
        1,
        1,
        np.full(size, 0.75),
        np.arange(4) / 4.0,  # 1 crossover child (2 parents) and 2 mutants: 4 parents
        np.array([1.0, 1.0, -np.inf, 1e-6]),
        np.array([1, 50], dtype=np.int64),
        np.random.default_rng(0),
        z,
        a,
        a,
        w0,
        a,
        False,
        np.zeros(11),
        np.zeros((1, 2)),
        np.zeros(0),
        np.zeros((1, n)),
        0,
        1,
        np.zeros((1, 4)),
        *no_scene(),
    )
    m = 1
    gps_run(
        HYPOT,
        np.zeros((m, n)),
        -np.ones((m, n)),
        np.ones((m, n)),
        np.ones((m, n)),
        np.vstack((np.eye(n), -np.eye(n))),
        np.zeros((m, 2)),
        np.array([1.0, 1.0, 1.0, 1.0, 2.0, 0.5, np.inf]),
        np.array([0, 0], dtype=np.int64),
        True,
        False,
        True,
        np.zeros(m),
        np.zeros(m, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.zeros(m),
        np.zeros((2, 2)),
        z,
        a,
        a,
        w0,
        a,
        False,
        *no_scene(),
    )
    # The compiled inverse kinematics (planar_redundant.paths.ik: the branch choice, the deviation bound).
    from planar_redundant.kernels import pinv

    rows, ones = np.zeros((1, n)), np.ones(n)
    pinv.solve(rows, np.zeros((1, 2)), -ones, ones, z, a, a, w0, a, 1, 1e-14, 1e-4, 0.25)
    pinv.follow(rows, np.zeros((2, 2)), -ones, ones, z, a, a, w0, a, 1e-14, 1e-4, 0.25)
