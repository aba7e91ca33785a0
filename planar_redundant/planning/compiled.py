"""The GA and GPS stages on compiled kernels: the planner's fast path (issue 15).

:func:`planar_redundant.planning.stages.ga_stage` and :func:`planar_redundant.planning.gps.gps_stage`
dispatch here when :func:`ga_supported` / :func:`gps_supported` say the run can take
it, and keep their numpy code otherwise. The fast path computes what the numpy path
computes (the same operators, fitness and stopping tests, the same stage records,
progress events and interrupt behaviour), in compiled loops
(:mod:`planar_redundant.kernels.fk` over :mod:`planar_redundant.optim._kernels`).

Random numbers: the kernels draw each generation's numbers from the run's numpy
Generator, with numpy's algorithms as numba compiles them
(:func:`~planar_redundant.optim._kernels.draw_generation`), so a seed gives one plan,
bit for bit, in every process; the draws are not those of the numpy engine (which uses
other calls, e.g. ``permutation``), so for one seed the two paths give different,
equally valid, plans. The pattern search draws nothing.

What takes the fast path: every :class:`~planar_redundant.model.robot.PlanarRobot`
(revolute, continuous, prismatic, any plane, tip offset), both formulations, every
weight and joint limits, obstacles (the penalty ``OBSTACLE_WEIGHT * I`` of the fitness and
of the pattern search, through :mod:`planar_redundant.kernels.obstacles`), with the GA's rank scaling, stochastic uniform selection,
scattered crossover and one population (the paper's Table 1 and MATLAB's defaults),
and GPS without search step in consecutive or success polling order. Anything else
(other GA operators, subpopulations, a time limit, random polling, a search step, an
obstacle scene of another type than :class:`~planar_redundant.obstacles.Scene`, a
subclassed fitness or kinematics) keeps the numpy path, as does everything when ``PLANAR_REDUNDANT_COMPILED=0`` is set or numba
cannot be imported.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from planar_redundant.model.robot import PlanarRobot
from planar_redundant.optim import ga_compiled
from planar_redundant.optim.bounds import as_box
from planar_redundant.optim.ga_compiled import ENV, GARun  # ENV="0" keeps every stage on the numpy path
from planar_redundant.optim.ga_compiled import c_array as _c_array
from planar_redundant.optim.ga_options import GAOptions
from planar_redundant.optim.pattern_search import _result
from planar_redundant.optim.pattern_search_options import PatternSearchOptions
from planar_redundant.optim.poll import mesh_scale, poll_directions
from planar_redundant.optim.result import PatternSearchResult
from planar_redundant.planning.fitness import Fitness
from planar_redundant.planning.result import Stage

if TYPE_CHECKING:
    from planar_redundant.planning.run import Run

__all__ = [
    "ENV",
    "CompiledGA",
    "enabled",
    "ga_stage",
    "ga_supported",
    "gps_search",
    "gps_supported",
    "kinematics",
    "pattern_search_errors",
]

_AVAILABLE: bool | None = None


def enabled() -> bool:
    """Whether the compiled path may be used: numba importable and not switched off by ``PLANAR_REDUNDANT_COMPILED=0``."""
    global _AVAILABLE
    if not ga_compiled.enabled():  # PLANAR_REDUNDANT_COMPILED=0, or no numba
        return False
    if _AVAILABLE is None:
        try:
            from planar_redundant.kernels import fk as _fk_kernels

            _fk_kernels.warm_up()
            _AVAILABLE = True
        except ImportError:
            _AVAILABLE = False
    return _AVAILABLE


def _standard(run: Run) -> bool:
    """The fitness and kinematics are ours, unmodified; an obstacle scene is one the kernels can read."""
    fitness = run.fitness
    scene = getattr(fitness, "scene", None)
    return (
        type(fitness) is Fitness
        and (scene is None or _kernel_scene(scene))
        and isinstance(fitness.robot, PlanarRobot)
        and type(fitness.robot).fk_unchecked is PlanarRobot.fk_unchecked
        and type(fitness.robot)._poe is PlanarRobot._poe
    )


def _kernel_scene(scene: Any) -> bool:
    """An :class:`~planar_redundant.obstacles.Scene` (its compiled distances' arrays, 15 of them)."""
    from planar_redundant.obstacles import Scene

    return type(scene) is Scene and len(getattr(scene, "_kernel_args", ())) == 15


def _scene_arguments(fitness: Fitness) -> tuple[Any, ...] | None:
    """The kernels' obstacle arguments for the fitness' scene (its penalty ``OBSTACLE_WEIGHT * I``), None without."""
    from planar_redundant.kernels.fk import scene_arguments
    from planar_redundant.planning.fitness import OBSTACLE_WEIGHT

    scene = getattr(fitness, "scene", None)
    return None if scene is None else scene_arguments(scene, scene.clearance, OBSTACLE_WEIGHT)


def ga_supported(run: Run) -> bool:
    """The GA stage can take the compiled path (see the module docstring)."""
    options = run.request.ga_options
    n_variables = run.fitness.n_joints * (run.fitness.n_points if run.request.formulation == "trajectory" else 1)
    return (
        options.scaling == "rank"
        and options.selection == "stochastic_uniform"
        and options.crossover == "scattered"
        and len(options.resolve(n_variables).sizes) == 1
        and math.isinf(options.time_limit)
        and _standard(run)
        and enabled()
    )


def gps_supported(run: Run) -> bool:
    """The pattern search stage can take the compiled path (see the module docstring)."""
    options = run.request.ps_options
    return (
        options.search is None and options.polling_order in ("consecutive", "success") and _standard(run) and enabled()
    )


def kinematics(robot: PlanarRobot) -> tuple[Any, ...]:
    """The FK kernels' constants ``(signs, a_cos, a_sin, w0, d, prismatic)`` of ``robot`` (see ``_fk_kernels``)."""
    return robot.kernel_constants()


# -- GA --------------------------------------------------------------------------------------------
#: Generations at most per call of the GA kernel: Python handles a signal (Ctrl-C) between calls.
GENERATIONS_PER_CALL = 256


class CompiledGA(GARun):
    """One compiled GA run over finite bounds ``lower, upper (n,)``: its arrays, sizes and generator
    (:class:`~planar_redundant.optim.ga_compiled.GARun`, shared with ``optim.ga``'s compiled path).

    :meth:`advance` breeds it (``optim.ga_engine.run_ga`` with the operators
    ``ga_supported`` admits); ``best_x``, ``fstate[1]`` (best F), :attr:`nfev`,
    :attr:`generation`, :attr:`exit_flag` and ``history (2, G + 1)`` are its result.
    ``initial (k, n)``: the first rows of the initial population (inside the bounds);
    ``scene``: the kernels' obstacle arguments (``_fk_kernels.scene_arguments``), None for none.
    """

    def __init__(
        self,
        options: GAOptions,
        rng: np.random.Generator,
        lower: np.ndarray,
        upper: np.ndarray,
        initial: np.ndarray | None,
        scene: tuple[Any, ...] | None = None,
    ) -> None:
        from planar_redundant.kernels.fk import no_scene

        self.scene = no_scene() if scene is None else scene  # (scene, penalty, scene_sizes) of the kernels
        super().__init__(options, rng, lower, upper, initial)

    def advance(
        self,
        kind: int,
        until: int,
        kin: tuple[Any, ...],
        prm: np.ndarray,
        vec: np.ndarray,
        targets: np.ndarray,
        steps: np.ndarray,
        on_chunk: Any = None,
    ) -> None:
        """Breed up to generation ``until`` (or the stop), at most :data:`GENERATIONS_PER_CALL` per kernel call.

        ``on_chunk()`` runs after every kernel call: the stage records its counts and
        best-so-far there, so that a signal, which Python handles between those calls, finds
        them up to date (the numpy engine's callback does the same every generation).
        """
        from planar_redundant.kernels.fk import ga_run as kernel

        ga_run: Any = kernel  # numba's Dispatcher stubs do not know the kernel's signature

        while True:
            ga_run(
                kind,
                self.pop,
                self.scores,
                self.next_pop,
                self.next_scores,
                self.best_x,
                self.history,
                self.state,
                self.fstate,
                self.lower,
                self.upper,
                self.elites,
                self.n_xover,
                self.expectation,
                self.offsets,
                self.options,
                self.limits,
                self.rng,
                min(until, self.generation + GENERATIONS_PER_CALL),
                *kin,
                prm,
                vec,
                targets,
                steps,
                *self.scene,
            )
            if on_chunk is not None:
                on_chunk()
            if self.done or self.generation >= until:
                return

    def run_to_end(
        self,
        kind: int,
        kin: tuple[Any, ...],
        prm: np.ndarray,
        vec: np.ndarray,
        targets: np.ndarray,
        steps: np.ndarray,
        step: Any = None,
        on_chunk: Any = None,
    ) -> None:
        """Advance to the stop; with ``step``, one generation at a time and ``step()`` after each;
        else ``on_chunk()`` after every chunk (see :meth:`advance`)."""
        if step is None:
            self.advance(kind, self.max_generations, kin, prm, vec, targets, steps, on_chunk)
            return
        self.advance(kind, 0, kin, prm, vec, targets, steps)  # score generation 0
        while not self.done:
            self.advance(kind, self.generation + 1, kin, prm, vec, targets, steps)
            step()


def ga_stage(run: Run) -> None:
    """The GA stage (``stages.ga_stage``) on the compiled kernels, in the request's formulation."""
    (_ga_trajectory if run.request.formulation == "trajectory" else _ga_sequential)(run)


_NO_ROWS = np.zeros((1, 2))
_NO_STEPS = np.zeros(0)


def _ga_sequential(run: Run) -> None:
    """``stages._ga_sequential`` on the compiled kernels: one GA run per via point, in order.

    Without a progress callback every run is bred in compiled code, many via points per
    kernel call (:func:`_sequential_points`); with one, via point by via point and
    generation by generation (:func:`_sequential_stepped`). Both draw the same numbers in
    the same order: the same plan.
    """
    from planar_redundant.planning.run import sequential_ga_record

    fitness = run.fitness
    n, nj = fitness.n_points, fitness.n_joints
    start = time.perf_counter()
    # The plan so far: via points 0..i solved, the later ones held at i's solution (as the numpy
    # path's run.q); filled in place, so that a long path costs no copy per via point.
    q = np.tile(fitness.q_init, (n, 1))
    run.q = q
    prm = np.zeros(11)  # the share's parameters (_fk_kernels.share_values); no previous via point yet
    prm[:4] = fitness._c
    solve = _sequential_points if run.request.progress is None else _sequential_stepped
    nfev, nit, exits, best = solve(run, q, prm, kinematics(fitness.robot), _scene_arguments(fitness))
    run.q = q
    run.stages.append(sequential_ga_record(nfev, nit, time.perf_counter() - start, exits, best, nj, compiled=True))


def _sequential_points(
    run: Run, q: np.ndarray, prm: np.ndarray, kin: tuple[Any, ...], scene: tuple[Any, ...] | None
) -> tuple[int, int, list[int], list[float]]:
    """Every via point's GA run in :func:`~planar_redundant.kernels.fk.ga_points`, at most
    :data:`GENERATIONS_PER_CALL` generations per call; the counts are recorded after each call
    (what a signal finds). Returns ``(nfev, generations, exit flags, best F per via point)``."""
    from planar_redundant.kernels.fk import ga_points as kernel
    from planar_redundant.kernels.fk import no_scene

    ga_points: Any = kernel  # numba's Dispatcher stubs do not know the kernel's signature

    fitness = run.fitness
    n, nj = q.shape
    setup = ga_compiled.ga_setup(run.request.ga_options, nj)
    pop = np.empty((setup.size, nj))
    buffers = (pop, np.zeros(setup.size), np.empty_like(pop), np.empty(setup.size), np.empty(nj))
    history, state, fstate = np.zeros((2, setup.max_generations + 1)), np.zeros(5, dtype=np.int64), np.zeros(2)
    lower, upper = _c_array(run.lower), _c_array(run.upper)
    targets, steps = _c_array(fitness.targets), _c_array(fitness.desired_steps)
    stats = np.zeros((n, 4))  # per via point: best F, exit flag, nfev, generations
    from planar_redundant.optim._kernels import GA_RUNNING as running

    def live() -> tuple[int, int]:
        # The finished via points' rows of ``stats``, plus the one being bred (``state``, reset per point).
        busy = int(state[4]) == running
        return int(stats[:, 2].sum()) + busy * int(state[2]), int(stats[:, 3].sum()) + busy * int(state[0])

    run.watch(live)
    point = 0
    while point < n:
        point = ga_points(
            *buffers,
            history,
            state,
            fstate,
            lower,
            upper,
            setup.elites,
            setup.n_xover,
            setup.expectation,
            setup.offsets,
            setup.options,
            setup.limits,
            run.rng,
            *kin,
            prm,
            targets,
            steps,
            q,
            point,
            GENERATIONS_PER_CALL,
            stats,
            *(no_scene() if scene is None else scene),
        )
        run.count(int(stats[:point, 2].sum()), int(stats[:point, 3].sum()), points_done=point, points=n)
    return int(stats[:, 2].sum()), int(stats[:, 3].sum()), stats[:, 1].astype(int).tolist(), stats[:, 0].tolist()


def _sequential_stepped(
    run: Run, q: np.ndarray, prm: np.ndarray, kin: tuple[Any, ...], scene: tuple[Any, ...] | None
) -> tuple[int, int, list[int], list[float]]:
    """:func:`_sequential_points` via point by via point, generation by generation, with the
    progress events after each generation."""
    from planar_redundant.kernels.fk import SHARE
    from planar_redundant.kernels.fk import fk_rows as kernel

    fk_rows: Any = kernel  # numba's Dispatcher stubs do not know the kernel's signature

    fitness, options, lower, upper = run.fitness, run.request.ga_options, run.lower, run.upper
    robot = fitness.robot
    n = fitness.n_points
    tip = np.empty((1, 2))
    q_prev = fitness.q_init
    nfev = nit = 0
    solved_error = 0.0
    best_hist, exits = [], []
    for i in range(n):
        prm[4:6] = fitness.targets[i]
        ga = CompiledGA(options, run.rng, lower, upper, np.clip(q_prev, lower, upper)[None], scene)

        def step(
            ga: CompiledGA = ga, i: int = i, solved_error: float = solved_error, nfev: int = nfev, nit: int = nit
        ) -> None:
            run.count(nfev + ga.nfev, nit + ga.generation, points_done=i, points=n)
            best = ga.current_best
            err = float(np.linalg.norm(robot.fk_unchecked(best) - fitness.targets[i]))
            run.progress(
                {
                    "stage": "ga",
                    "point": i,
                    "of_points": n,
                    "generation": ga.generation,
                    "of": options.max_generations,
                    "best": float(ga.scores[int(ga.state[3])]),
                    "E_e": solved_error + err,
                }
            )

        ga.run_to_end(SHARE, kin, prm, _c_array(q_prev), _NO_ROWS, _NO_STEPS, step)
        q[i:] = ga.best_x
        nfev += ga.nfev
        nit += ga.generation
        run.count(nfev, nit, points_done=i + 1, points=n)
        best_hist.append(float(ga.fstate[1]))
        exits.append(ga.exit_flag)
        fk_rows(q[i : i + 1], 0, *kin, tip)  # the solution's tip, for the next share's V_e
        solved_error += math.hypot(tip[0, 0] - fitness.targets[i, 0], tip[0, 1] - fitness.targets[i, 1])
        a_prev = 0.0  # summed in joint order, as ga_points does
        for change in np.abs(q[i] - q_prev).tolist():
            a_prev += change
        q_prev = q[i].copy()
        # The next share's previous tip, desired tip step and previous joint step (Fitness.point).
        prm[6:8] = tip[0]
        prm[8] = fitness.desired_steps[i] if i + 1 < n else 0.0
        prm[9] = a_prev
        prm[10] = 1.0
    return nfev, nit, exits, best_hist


def _ga_trajectory(run: Run) -> None:
    """``stages._ga_trajectory`` on the compiled kernels."""
    from planar_redundant.kernels.fk import TRAJECTORY

    fitness, options = run.fitness, run.request.ga_options
    n, nj = fitness.n_points, fitness.n_joints
    start = time.perf_counter()
    kin = kinematics(fitness.robot)
    ga = CompiledGA(
        run.request.ga_options, run.rng, np.tile(run.lower, n), np.tile(run.upper, n), None, _scene_arguments(fitness)
    )
    prm, vec = _c_array(fitness._c), _c_array(fitness.q_init)
    targets, steps = _c_array(fitness.targets), _c_array(fitness.desired_steps)

    def step() -> None:
        run.q = ga.current_best.reshape(n, nj)
        run.count(ga.nfev, ga.generation)
        run.progress(
            {
                "stage": "ga",
                "generation": ga.generation,
                "of": options.max_generations,
                "best": float(ga.scores[int(ga.state[3])]),
                "E_e": float(fitness.terms(run.q)["E_e"]),
            }
        )

    def record() -> None:
        run.q = ga.current_best.reshape(n, nj)
        run.count(ga.nfev, ga.generation)

    run.watch(lambda: (ga.nfev, ga.generation))  # the kernel's counters, read at an interrupt
    ga.run_to_end(TRAJECTORY, kin, prm, vec, targets, steps, step if run.request.progress is not None else None, record)
    run.q = ga.best_x.reshape(n, nj).copy()
    run.count(ga.nfev, ga.generation)
    run.stages.append(
        Stage(
            "ga",
            nfev=ga.nfev,
            nit=ga.generation,
            wall_time=time.perf_counter() - start,
            exit_reason=ga.message(),
            history={
                "best": ga.history[0, : ga.generation + 1].copy(),
                "mean": ga.history[1, : ga.generation + 1].copy(),
            },
            info={"formulation": "trajectory", "exit_flag": ga.exit_flag, "n_variables": n * nj, "compiled": True},
        )
    )


# -- GPS -------------------------------------------------------------------------------------------
def pattern_search_errors(
    robot: PlanarRobot,
    targets: np.ndarray,
    x0: np.ndarray,
    lower: Any,
    upper: Any,
    options: PatternSearchOptions,
    *,
    kind: int | None = None,
    scene: tuple[Any, ...] | None = None,
    incremental: bool = True,
) -> PatternSearchResult:
    """``optim.pattern_search`` (batched) of the position errors ``|fk(x_i) - targets_i|`` on the compiled kernels.

    Args:
        robot: The arm.
        targets: (m, 2) one target per problem [m].
        x0: (m, n_joints) start points.
        lower, upper: Bounds, (n_joints,) or (m, n_joints), may be infinite.
        options: GPS options without search step, polling order consecutive or success.
        kind: ``_fk_kernels.HYPOT`` (``Fitness.point_errors``, the default) or ``SQRT``.
        scene: The obstacle arguments (``_fk_kernels.scene_arguments``): each error gets the
            penalty ``OBSTACLE_WEIGHT * I(x)``; None for none.
        incremental: Each poll's trial tips from one forward kinematics of its base point
            (``_fk_kernels.poll_tips``; the planner's default). False: every trial in full,
            ``optim.pattern_search``'s run on the same errors bit for bit.

    Returns:
        The batched :class:`~planar_redundant.optim.PatternSearchResult`, with the numpy
        engine's fields, counts and message.
    """
    from planar_redundant.kernels.fk import HYPOT, no_scene
    from planar_redundant.kernels.fk import gps_run as kernel

    gps_run: Any = kernel  # numba's Dispatcher stubs do not know the kernel's signature

    x0 = np.asarray(x0, dtype=float)
    m, n = x0.shape
    low, high = as_box(lower, upper, x0.shape, require_finite=False)
    max_iterations, max_evaluations, _ = options.resolve(n)
    x, low, high = _c_array(np.clip(x0, low, high)), _c_array(low), _c_array(high)
    scale = mesh_scale(x, low, high) if options.scale_mesh else np.ones((m, n))
    directions = _c_array(poll_directions(n, options.poll_method))
    f, mesh = np.empty(m), np.empty(m)
    nfev, nit, why = (np.empty(m, dtype=np.int64) for _ in range(3))
    history = np.empty((2, max_iterations + 1))
    entries = gps_run(
        HYPOT if kind is None else kind,
        x,
        low,
        high,
        _c_array(scale),
        directions,
        _c_array(targets),
        np.array(
            [
                options.initial_mesh_size,
                options.mesh_tolerance,
                options.step_tolerance,
                options.function_tolerance,
                options.expansion_factor,
                options.contraction_factor,
                options.max_mesh_size,
            ],
            dtype=float,
        ),
        np.array([max_iterations, max_evaluations], dtype=np.int64),
        bool(options.complete_poll),
        options.polling_order == "success",
        bool(incremental),
        f,
        nfev,
        nit,
        why,
        mesh,
        history,
        *kinematics(robot),
        *(no_scene() if scene is None else scene),
    )
    solved = {
        "x": x,
        "fun": f,
        "nfev": nfev,
        "nit": nit,
        "why": why,
        "mesh_size": mesh,
        "history": {"best": history[0, :entries].copy(), "max_mesh_size": history[1, :entries].copy()},
        "limits": (max_iterations, max_evaluations),
        "tolerances": {1: options.mesh_tolerance, 2: options.step_tolerance, 3: options.function_tolerance},
    }
    return _result(solved, batched=True)


def gps_search(run: Run, ps_lower: np.ndarray, ps_upper: np.ndarray) -> Any:
    """``search(X0, idx)`` of :func:`planar_redundant.planning.gps.gps_stage` on the compiled kernels: every
    via point's error (``idx`` None), or the restarts' errors of the via points ``idx``."""
    from planar_redundant.kernels.fk import SQRT

    robot, fitness, options = run.request.robot, run.fitness, run.request.ps_options
    scene = _scene_arguments(fitness)

    def search(X0: np.ndarray, idx: np.ndarray | None) -> PatternSearchResult:
        if idx is None:
            return pattern_search_errors(robot, fitness.targets, X0, ps_lower, ps_upper, options, scene=scene)
        return pattern_search_errors(
            robot, fitness.targets[idx], X0, ps_lower, ps_upper, options, kind=SQRT, scene=scene
        )

    return search
