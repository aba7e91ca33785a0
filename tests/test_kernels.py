"""The compiled kernels (issue 15) against their numpy references, operator by operator, with the same numbers.

Operators (:mod:`planar_redundant.optim._kernels`) are compared with the numpy operators of
:mod:`planar_redundant.optim` on the same inputs and random numbers, bit for bit; the whole
compiled GA with :func:`planar_redundant.optim._reference.reference_ga` fed the same draws,
and the compiled pattern search with :func:`planar_redundant.optim.pattern_search` on the
same objective values; the compiled FK (:mod:`planar_redundant.kernels.fk`) with
``PlanarRobot.fk_unchecked`` and Pinocchio on several arms. Then the planner: every planar
chain takes the fast path and tracks, a plan is one per seed in every process, and what
cannot take the fast path (an obstacle scene, other GA operators, the switch) keeps the
numpy path.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import paper_share_parameters

import planar_redundant as pr
from planar_redundant.kernels import fk as _fk_kernels
from planar_redundant.model.robot import PlanarRobot, default_urdf_path
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.optim import GAOptions, PatternSearchOptions, pattern_search
from planar_redundant.optim import _kernels as K
from planar_redundant.optim._reference import bits_from_words, reference_ga, shuffle
from planar_redundant.optim.bounds import reflect_into_bounds
from planar_redundant.optim.crossover import scattered_crossover
from planar_redundant.optim.ga_engine import random_bits
from planar_redundant.optim.poll import accept_first_or_best
from planar_redundant.optim.scaling import _rank_expectations, rank_scaling
from planar_redundant.optim.selection import _pointer_offsets, stochastic_uniform_selection
from planar_redundant.planning import compiled as _compiled
from planar_redundant.planning.fitness import Fitness

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"


def _arms() -> dict[str, PlanarRobot]:
    return {
        "paper": PlanarRobot.default(),
        "xz_plane": PlanarRobot.from_urdf(DATA / "planar_xz.urdf"),
        "tilted_base": PlanarRobot.from_urdf(DATA / "tilted_base.urdf"),
        "continuous": PlanarRobot.from_urdf(DATA / "continuous.urdf"),
        "prismatic_rpr": PlanarRobot.from_urdf(DATA / "prismatic.urdf"),
        "gantry": PlanarRobot.from_urdf(DATA / "gantry.urdf"),
        "tip_offset": PlanarRobot.from_urdf(default_urdf_path(), tip_offset=(0.05, -0.02, 0.0)),
        "ten_links": PlanarRobot.from_urdf(planar_chain_urdf([0.1] * 10)),
    }


ARMS = _arms()


# -- sin, cos and FK ----------------------------------------------------------------------------
def test_sincos_is_within_one_ulp_of_numpy() -> None:
    """The branch-free sin/cos of the FK kernels agree with numpy's to 1.2e-16 from small to 1e5 rad."""
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-4, 4, 20000), rng.uniform(-1e5, 1e5, 20000), np.arange(-8, 9) * np.pi / 4])
    q = x[:, None]
    tips = _fk_kernels.fk_batch(q, np.ones(1), np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]]), np.zeros(2), np.zeros((1, 2)), False)
    # One link of length 1 along x: the tip is (cos x, sin x).
    assert np.abs(tips[:, 0] - np.cos(x)).max() <= 1.2e-16
    assert np.abs(tips[:, 1] - np.sin(x)).max() <= 1.2e-16


@pytest.mark.parametrize("name", list(ARMS))
def test_compiled_fk_matches_fk_unchecked_and_pinocchio(name: str, random_q) -> None:
    """Tips of the compiled FK equal PlanarRobot.fk_unchecked (to 1e-15 m) and Pinocchio's frame placement (1e-12 m)."""
    robot = ARMS[name]
    q = random_q(robot, (200,), seed=5)
    tips = _fk_kernels.fk_batch(np.ascontiguousarray(q), *_compiled.kinematics(robot))
    np.testing.assert_allclose(tips, robot.fk_unchecked(q), rtol=0, atol=1e-15 * max(1.0, float(np.abs(tips).max())))
    for k in range(0, 200, 40):
        np.testing.assert_allclose(tips[k], robot.fk_pinocchio(q[k]), rtol=0, atol=1e-12)


def test_compiled_fk_beyond_the_fast_range_uses_libm() -> None:
    """Angles beyond 1e5 rad (never met by joints) still give the right tip."""
    robot = ARMS["paper"]
    q = np.array([[2e5, 1.0, -3e5]])
    np.testing.assert_allclose(_fk_kernels.fk_batch(q, *_compiled.kinematics(robot)), robot.fk_unchecked(q), atol=1e-10)


# -- GA operators -------------------------------------------------------------------------------
def _sus(expectation: np.ndarray, n_parents: int, start: float) -> np.ndarray:
    out = np.empty(n_parents, dtype=np.int64)
    K.sus_select(expectation, start, np.ascontiguousarray(_pointer_offsets(n_parents)), out)
    return out


@pytest.mark.parametrize("seed", range(5))
def test_sus_select_equals_stochastic_uniform_selection(seed: int) -> None:
    """The compiled stochastic uniform selection picks exactly the numpy operator's parents, rank and random expectations."""
    rng = np.random.default_rng(seed)
    for size, n_parents in ((100, 176), (7, 11), (20, 20)):
        scores = rng.standard_normal(size)
        for expectation in (rank_scaling(scores, n_parents), rng.random(size) * (n_parents / size) * 2):
            expectation = expectation * (n_parents / expectation.sum())
            for start in (0.0, rng.random() / n_parents, np.nextafter(1.0 / n_parents, 0.0)):
                np.testing.assert_array_equal(
                    _sus(expectation, n_parents, start), stochastic_uniform_selection(expectation, n_parents, start)
                )


def test_stable_order_equals_a_stable_argsort() -> None:
    """The rank-counting order of the elites and of rank scaling is numpy's stable argsort, ties and infinities included."""
    rng = np.random.default_rng(9)
    cases = [rng.standard_normal(100), np.round(rng.random(100), 1), np.array([np.inf, 1.0, np.inf, -np.inf, 1.0]), np.zeros(7), np.ones(1)]
    for scores in cases:
        order = np.empty(scores.shape[0], dtype=np.int64)
        K.stable_order(scores, order)
        np.testing.assert_array_equal(order, np.argsort(scores, kind="stable"))


def test_shuffle_equals_the_reference_and_is_a_permutation() -> None:
    """Fisher-Yates with the same uniforms: the kernel and the reference give the same permutation."""
    rng = np.random.default_rng(1)
    for k in (1, 2, 5, 176):
        values = rng.integers(0, 50, k).astype(np.int64)
        u = rng.random(max(k - 1, 0))
        u[: min(2, u.size)] = np.nextafter(1.0, 0.0)  # the largest uniform must not index past the end
        got = values.copy()
        K.shuffle(got, u)
        np.testing.assert_array_equal(got, shuffle(values, u))
        np.testing.assert_array_equal(np.sort(got), np.sort(values))


def test_shuffle_is_uniform_over_permutations() -> None:
    """All 6 orders of 3 items come out about equally often (chi-square, fixed seed)."""
    rng = np.random.default_rng(2)
    counts: dict[tuple[int, ...], int] = {}
    for _ in range(6000):
        values = np.arange(3, dtype=np.int64)
        K.shuffle(values, rng.random(2))
        counts[tuple(values)] = counts.get(tuple(values), 0) + 1
    assert len(counts) == 6
    expected = 1000.0
    chi2 = sum((c - expected) ** 2 / expected for c in counts.values())
    assert chi2 < 20.5  # p = 0.001 for 5 degrees of freedom


def test_scattered_crossover_reads_the_coin_flips_random_bits_makes() -> None:
    """Same raw words: the compiled crossover takes each gene from the parent numpy's random_bits + scattered_crossover take."""
    for shape in ((78, 3), (5, 13), (1, 1), (40, 60)):
        rng = np.random.default_rng(sum(shape))
        pop = rng.standard_normal((50, shape[1]))
        parents = rng.integers(0, 50, 2 * shape[0]).astype(np.int64)
        state = rng.bit_generator.state
        bits = random_bits(rng, shape)
        rng.bit_generator.state = state
        words = rng.bit_generator.random_raw((shape[0] * shape[1] + 63) // 64)
        np.testing.assert_array_equal(bits, bits_from_words(words, shape))
        out = np.full((shape[0] + 3, shape[1]), np.nan)
        K.scattered(pop, parents, words, out, 3, shape[0])
        np.testing.assert_array_equal(out[3:], scattered_crossover(pop[parents[0::2]], pop[parents[1::2]], bits))


def test_reflect_equals_reflect_into_bounds() -> None:
    """Mirror reflection into the box, coordinate by coordinate: inside, just outside, far outside, zero width."""
    rng = np.random.default_rng(4)
    lower = np.array([-1.0, 0.0, 2.0, -np.pi, 5.0])
    upper = np.array([1.0, 1e-300, 2.0, np.pi, 5.5])
    points = np.vstack([rng.uniform(-30, 30, (400, 5)), lower - 1e-17, upper + 1e-12, lower, upper])
    expected = reflect_into_bounds(points, lower, upper)
    got = np.array([[K.reflect(x, lo, hi) for x, lo, hi in zip(row, lower, upper, strict=True)] for row in points])
    np.testing.assert_array_equal(got, expected)
    assert np.all((got >= lower) & (got <= upper))


def test_one_compiled_generation_equals_the_numpy_operators() -> None:
    """ga_breed: elites, rank scaling, SUS, shuffle, scattered crossover and reflected Gaussian mutants as numpy composes them."""
    rng = np.random.default_rng(6)
    size, n, elites, n_xover, n_mut = 30, 4, 2, 22, 6
    n_parents = 2 * n_xover + n_mut
    lower, upper = np.array([-1.0, -2.0, 0.0, -np.pi]), np.array([1.0, 2.0, 0.5, np.pi])
    pop = rng.uniform(lower, upper, (size, n))
    scores = rng.standard_normal(size)
    scores[[3, 9]] = scores[5]  # ties keep their index order
    sigma = np.array([0.9, 1.1, 0.3, 2.0])
    next_pop, next_scores = np.empty_like(pop), np.full(size, np.nan)
    state = rng.bit_generator.state
    K.ga_breed(
        pop, scores, lower, upper, elites, n_xover, np.ascontiguousarray(_rank_expectations(size, n_parents)),
        np.ascontiguousarray(_pointer_offsets(n_parents)), sigma, rng, next_pop, next_scores,
    )
    after = rng.bit_generator.state
    rng.bit_generator.state = state
    start, uniforms, words, noise = K.draw_generation(rng, n, n_xover, n_mut)
    assert rng.bit_generator.state == after  # the kernel drew exactly one generation's numbers
    order = np.argsort(scores, kind="stable")
    parents = shuffle(stochastic_uniform_selection(rank_scaling(scores, n_parents, order), n_parents, start), uniforms)
    children = scattered_crossover(pop[parents[0 : 2 * n_xover : 2]], pop[parents[1 : 2 * n_xover : 2]], bits_from_words(words, (n_xover, n)))
    mutants = reflect_into_bounds(pop[parents[2 * n_xover :]] + sigma * noise, lower, upper)
    np.testing.assert_array_equal(next_pop, np.vstack([pop[order[:elites]], children, mutants]))
    np.testing.assert_array_equal(next_scores[:elites], scores[order[:elites]])
    # ga_breed_drawn fed those numbers (what a loop driven from Python calls) breeds the same generation.
    drawn_pop, drawn_scores = np.empty_like(pop), np.full(size, np.nan)
    K.ga_breed_drawn(
        pop, scores, lower, upper, elites, n_xover, np.ascontiguousarray(_rank_expectations(size, n_parents)),
        np.ascontiguousarray(_pointer_offsets(n_parents)), sigma, start, uniforms, words, noise, drawn_pop, drawn_scores,
    )
    np.testing.assert_array_equal(drawn_pop, next_pop)
    np.testing.assert_array_equal(drawn_scores[:elites], next_scores[:elites])


def _share_objective(robot: PlanarRobot, prm: np.ndarray, q_prev: np.ndarray, scene: tuple | None = None):
    """The compiled share as a numpy-callable objective (so that both GAs see the same numbers)."""
    kin = _compiled.kinematics(robot)
    return lambda X: _fk_kernels.evaluate_rows(_fk_kernels.SHARE, X, kin, prm, q_prev, np.zeros((1, 2)), np.zeros(0), scene)


@pytest.mark.parametrize(
    "options",
    [
        pr.planner.DEFAULT_GA_OPTIONS,
        GAOptions(population_size=17, elite_count=0, max_generations=120, max_stall_generations=7, mutation_shrink=0.5),
        GAOptions(population_size=12, elite_count=3, crossover_fraction=0.0, max_generations=30),
        GAOptions(population_size=12, elite_count=1, crossover_fraction=1.0, max_generations=30, fitness_limit=0.05),
    ],
    ids=["table1", "no-elites-stall", "mutation-only", "crossover-only-fitness-limit"],
)
def test_compiled_ga_equals_the_numpy_reference_fed_the_same_draws(options: GAOptions) -> None:
    """A whole compiled GA run (draws in the kernel, stopping tests, best ever) equals reference_ga bit for bit."""
    robot = ARMS["paper"]
    prm, q_prev = paper_share_parameters()
    lower, upper = robot.lower.copy(), robot.upper.copy()
    initial = q_prev[None]
    compiled = _compiled.CompiledGA(options, np.random.default_rng(11), lower, upper, initial)
    compiled.run_to_end(_fk_kernels.SHARE, _compiled.kinematics(robot), prm, q_prev, np.zeros((1, 2)), np.zeros(0))
    ref = reference_ga(_share_objective(robot, prm, q_prev), lower, upper, options, np.random.default_rng(11), initial)
    assert (compiled.generation, compiled.nfev, compiled.exit_flag) == (ref["nit"], ref["nfev"], ref["exit_flag"])
    np.testing.assert_array_equal(compiled.best_x, ref["x"])
    assert compiled.fstate[1] == ref["fun"]
    np.testing.assert_array_equal(compiled.pop, ref["population"])
    np.testing.assert_array_equal(compiled.scores, ref["scores"])
    np.testing.assert_array_equal(compiled.history[0, : compiled.generation + 1], ref["best"])
    np.testing.assert_allclose(compiled.history[1, : compiled.generation + 1], ref["mean"], rtol=1e-13)
    assert compiled.message() == ref["message"]


def test_compiled_ga_stepped_one_generation_at_a_time_is_the_same_run() -> None:
    """With a progress callback the GA is advanced generation by generation: same run as in one call."""
    robot = ARMS["paper"]
    prm = np.array([0.4, 0.1, 0.3, 0.2, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    q_prev = np.zeros(3)
    kin = _compiled.kinematics(robot)
    runs = []
    for stepped in (False, True):
        ga = _compiled.CompiledGA(pr.planner.DEFAULT_GA_OPTIONS, np.random.default_rng(5), robot.lower, robot.upper, None)
        seen: list[int] = []

        def step(ga: _compiled.CompiledGA = ga, seen: list[int] = seen) -> None:
            seen.append(ga.generation)

        ga.run_to_end(_fk_kernels.SHARE, kin, prm, q_prev, np.zeros((1, 2)), np.zeros(0), step if stepped else None)
        runs.append((ga.best_x.copy(), ga.nfev, ga.generation, ga.exit_flag))
        if stepped:
            assert seen == list(range(1, ga.generation + 1))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    assert runs[0][1:] == runs[1][1:]


# -- GPS ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("complete", [True, False])
def test_gps_accept_equals_accept_first_or_best(complete: bool) -> None:
    """Acceptance and counting of one problem's poll, with dropped points and budgets, as the numpy operator."""
    rng = np.random.default_rng(7)
    values = rng.standard_normal((300, 6))
    values[rng.random(values.shape) < 0.1] = np.inf
    feasible = rng.random(values.shape) < 0.8
    current = rng.standard_normal(300)
    budget = rng.integers(-1, 8, 300)
    success, position, charged = accept_first_or_best(values, feasible, current, budget, complete)
    for p in range(300):
        got = K.gps_accept(values[p], feasible[p], current[p], int(budget[p]), complete)
        assert got[0] == success[p] and got[2] == charged[p]
        if success[p]:
            assert got[1] == position[p]


def _errors_objective(robot: PlanarRobot, targets: np.ndarray):
    """Position errors from the compiled FK, numpy's hypot: the objective values the compiled GPS computes."""
    kin = _compiled.kinematics(robot)

    def fun(X: np.ndarray) -> np.ndarray:
        tips = _fk_kernels.fk_batch(np.ascontiguousarray(X.reshape(-1, X.shape[-1])), *kin).reshape(*X.shape[:-1], 2)
        return np.hypot(tips[..., 0] - targets[:, None, 0], tips[..., 1] - targets[:, None, 1])

    return fun


@pytest.mark.parametrize(
    "options",
    [
        pr.planner.ps_limits(pr.planner.DEFAULT_PS_OPTIONS, 3),
        PatternSearchOptions(max_iterations=200),
        PatternSearchOptions(polling_order="success", poll_method="N+1", scale_mesh=True, max_function_evaluations=150),
        PatternSearchOptions(
            complete_poll=True, expansion_factor=3.0, contraction_factor=0.25, max_mesh_size=2.0, step_tolerance=1e-3, function_tolerance=1e-2
        ),
    ],
    ids=["planner", "matlab-defaults", "success-n+1-scaled-budget", "complete-tolerances"],
)
def test_compiled_pattern_search_equals_pattern_search_on_the_same_values(options: PatternSearchOptions) -> None:
    """Batched GPS with bounds (some infinite): the same points, values, counts, flags, meshes and message."""
    robot = ARMS["paper"]
    rng = np.random.default_rng(8)
    targets = robot.fk_unchecked(rng.uniform(-2, 2, (9, 3)))
    x0 = rng.uniform(-2.5, 2.5, (9, 3))
    lower = np.array([-np.inf, -2.8, -np.pi])
    upper = np.array([np.inf, 2.8, 3.0])
    ref = pattern_search(_errors_objective(robot, targets), x0, lower, upper, options)
    got = _compiled.pattern_search_errors(robot, targets, x0, lower, upper, options, incremental=False)
    np.testing.assert_array_equal(got.x, ref.x)
    np.testing.assert_array_equal(got.fun, ref.fun)
    for field in ("nfev", "nit", "exit_flag", "mesh_size"):
        np.testing.assert_array_equal(getattr(got, field), getattr(ref, field), err_msg=field)
    assert got.message == ref.message
    np.testing.assert_array_equal(got.history["max_mesh_size"], ref.history["max_mesh_size"])
    np.testing.assert_allclose(got.history["best"], ref.history["best"], rtol=1e-12, atol=1e-300)


# -- the planner ------------------------------------------------------------------------------------
def _path_for(robot: PlanarRobot, n: int = 12) -> tuple[pr.Path, np.ndarray]:
    """A reachable path: the tips of a straight joint motion inside the limits, and its start."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -1.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 1.0)
    q_a, q_b = lo + 0.55 * (hi - lo), lo + 0.7 * (hi - lo)  # away from the stretched-out singularity
    t = np.linspace(0.0, 1.0, n)[:, None]
    return pr.paths.from_points(robot.fk(q_a + t * (q_b - q_a))), q_a


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("formulation", ["sequential", "trajectory"])
def test_every_planar_chain_takes_the_compiled_path_and_tracks(name: str, formulation: str) -> None:
    """Revolute, continuous, prismatic, any plane, tip offset, 10 links; both formulations: compiled stages, E_e <= 1e-12 m."""
    robot = ARMS[name]
    path, q_a = _path_for(robot, n=6 if formulation == "trajectory" else 12)
    plan = pr.plan(robot, path, "gps", formulation=formulation, q_init=q_a, seed=1, deviation=None)
    # The searches are compiled (a slow-down stage may follow, where the trajectory GA's joints move fast).
    assert [s.info.get("compiled") for s in plan.stages if s.method in ("ga", "gps")] == [True, True]
    assert plan.total_error <= 1e-12, (name, plan.message)
    assert np.all(robot.within_limits(plan.q)), name


@pytest.mark.parametrize("weights", [(1.0, 0.0, 0.0, 0.0), (0.25, 0.25, 0.25, 0.25), (0.0, 0.0, 0.5, 0.5)])
def test_compiled_ga_minimises_the_same_fitness_as_numpy(weights: tuple[float, ...]) -> None:
    """Every weight: the compiled sequential GA's shares are Fitness.point's (its best F is that share at its best point)."""
    robot = ARMS["paper"]
    path = pr.paper.line_path()
    plan = pr.plan(robot, path, "ga", weights=weights, q_init=pr.paper.Q_INIT, seed=2, deviation=None)
    fitness = Fitness(robot, path.points, pr.paper.Q_INIT, weights)
    q = plan.q
    best = plan.stages[0].history["point_best"]
    for i in range(path.n):
        q_prev = pr.paper.Q_INIT if i == 0 else q[i - 1]
        p_prev = None if i == 0 else robot.fk(q[i - 1])
        a_prev = None if i == 0 else float(np.abs(q[i - 1] - (pr.paper.Q_INIT if i == 1 else q[i - 2])).sum())
        np.testing.assert_allclose(fitness.point(i, q_prev, p_prev, a_prev)(q[i][None])[0], best[i], rtol=1e-12, atol=1e-15)


def test_paper_line_and_circle_reach_1e12_on_the_compiled_path() -> None:
    """E_e of the paper's line and circle with pr.plan(robot, path, "gps", deviation=None) is <= 1e-12 m."""
    robot = ARMS["paper"]
    for path in (pr.paper.line_path(), pr.paper.circle_path()):
        plan = pr.plan(robot, path, "gps", deviation=None)
        assert plan.stages[0].info.get("compiled") and plan.stages[1].info.get("compiled")
        assert plan.total_error <= 1e-12, path.name


_DIGEST = (
    "import hashlib, planar_redundant as pr\n"
    "p = pr.plan(pr.PlanarRobot.default(), pr.paper.line_path(), 'gps', seed=42, deviation=None)\n"
    "print(hashlib.sha256(p.q.tobytes() + repr([(s.nfev, s.nit, s.exit_reason) for s in p.stages]).encode()).hexdigest())\n"
)


def test_a_compiled_plan_is_one_per_seed_across_runs_and_processes() -> None:
    """Bit for bit: two plans in this process and one in a fresh subprocess; another seed differs."""
    robot = ARMS["paper"]
    path = pr.paper.line_path()
    first, second = (pr.plan(robot, path, "gps", seed=42, deviation=None) for _ in range(2))
    np.testing.assert_array_equal(first.q, second.q)
    assert [(s.nfev, s.nit) for s in first.stages] == [(s.nfev, s.nit) for s in second.stages]
    import hashlib

    here = hashlib.sha256(first.q.tobytes() + repr([(s.nfev, s.nit, s.exit_reason) for s in first.stages]).encode()).hexdigest()
    env = {**os.environ, "PYTHONHASHSEED": "123", "PYTHONPATH": str(ROOT)}
    child = subprocess.run([sys.executable, "-c", _DIGEST], capture_output=True, text=True, env=env, timeout=300, check=True)
    assert child.stdout.strip() == here
    other = pr.plan(robot, path, "gps", seed=43, deviation=None)
    assert not np.array_equal(other.q, first.q)


def test_progress_does_not_change_the_plan() -> None:
    """With a progress callback (the GA stepped generation by generation) the plan is the same, and every generation is reported."""
    robot = ARMS["paper"]
    path = pr.paper.line_path(n=5)
    events: list[dict] = []
    quiet = pr.plan(robot, path, "gps", seed=3, deviation=None)
    loud = pr.plan(robot, path, "gps", seed=3, deviation=None, progress=events.append)
    np.testing.assert_array_equal(quiet.q, loud.q)
    ga_events = [e for e in events if e["stage"] == "ga" and "generation" in e]  # not the stage's first event
    assert len(ga_events) == quiet.stages[0].nit
    assert {e["point"] for e in ga_events} == set(range(path.n))


class _OtherScene:
    """A scene-like object the kernels cannot read (not an obstacles.Scene)."""

    empty = False


def test_other_operators_or_an_unknown_scene_keep_the_numpy_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """Subpopulations, tournament selection, a time limit, random polling, a scene of another type, the switch: numpy stages."""
    from planar_redundant.obstacles import Circle, Scene

    robot = ARMS["paper"]
    path = pr.paper.line_path(n=4)
    tiny = dict(population_size=20, elite_count=2, max_generations=10)
    run = pr.planning.stages.Run.start(pr.planning.request.PlanRequest.from_arguments(robot, path, "gps", **_request_defaults()))
    assert _compiled.ga_supported(run) and _compiled.gps_supported(run)
    run.fitness = Fitness(robot, path.points, run.fitness.q_init, run.fitness.weights, Scene(robot, [Circle((-0.8, -0.8), 0.05)], 0.01))
    assert run.fitness.scene is not None and _compiled.ga_supported(run) and _compiled.gps_supported(run)
    run.fitness.scene = _OtherScene()
    assert not _compiled.ga_supported(run) and not _compiled.gps_supported(run)
    for options in (GAOptions(**{**tiny, "population_size": (10, 10)}), GAOptions(**tiny, selection="tournament"), GAOptions(**tiny, time_limit=60.0)):
        plan = pr.plan(robot, path, "gps", seed=0, deviation=None, ga_options=options)
        assert "compiled" not in plan.stages[0].info and plan.stages[1].info.get("compiled")
    plan = pr.plan(robot, path, "gps", seed=0, deviation=None, ps_options=PatternSearchOptions(polling_order="random"))
    assert plan.stages[0].info.get("compiled") and "compiled" not in plan.stages[1].info
    monkeypatch.setenv(_compiled.ENV, "0")
    plan = pr.plan(robot, path, "gps", seed=0, deviation=None)
    assert all("compiled" not in s.info for s in plan.stages) and plan.total_error <= 1e-12


# -- obstacles --------------------------------------------------------------------------------------
POST = ((-0.042, 0.603), 0.04)


def _post_scene(robot: PlanarRobot, clearance: float = 0.01):
    from planar_redundant.obstacles import Circle, Scene

    return Scene(robot, [Circle(*POST)], clearance)


def test_compiled_intrusion_equals_scene_intrusion(random_q) -> None:
    """The penalty's intrusion, one configuration at a time in the kernel, is Scene.intrusion's (bit for bit)."""
    robot = ARMS["paper"]
    scene = _post_scene(robot, 0.05)
    args, penalty, sizes = _fk_kernels.scene_arguments(scene, scene.clearance, 100.0)
    q = random_q(robot, (300,), seed=12)
    dist, swork = np.empty(sizes[0]), np.empty(sizes[1])
    got = np.array([_fk_kernels.intrusion(np.ascontiguousarray(row), args, penalty[0], dist, swork) for row in q])
    np.testing.assert_array_equal(got, scene.intrusion(q))
    assert (got > 0).any() and (got == 0).any()


def test_compiled_ga_with_obstacles_equals_the_numpy_reference() -> None:
    """A compiled GA whose share carries the obstacle penalty equals reference_ga on Fitness.point's share + penalty."""
    from planar_redundant.planning.fitness import OBSTACLE_WEIGHT

    robot = ARMS["paper"]
    scene = _post_scene(robot, 0.05)
    fitness = Fitness(robot, pr.paper.line_path().points, pr.paper.Q_INIT, pr.paper.LINE_WEIGHTS)
    prm = np.zeros(11)
    prm[:4], prm[4:6] = fitness._c, fitness.targets[12]
    q_prev = np.array(pr.paper.Q_INIT)
    lower, upper = robot.lower.copy(), robot.upper.copy()
    options = GAOptions(population_size=40, elite_count=2, max_generations=80)
    arguments = _fk_kernels.scene_arguments(scene, scene.clearance, OBSTACLE_WEIGHT)
    compiled = _compiled.CompiledGA(options, np.random.default_rng(13), lower, upper, None, arguments)
    compiled.run_to_end(_fk_kernels.SHARE, _compiled.kinematics(robot), prm, q_prev, np.zeros((1, 2)), np.zeros(0))
    plain = _share_objective(robot, prm, q_prev)

    def with_penalty(X: np.ndarray) -> np.ndarray:
        return plain(X) + OBSTACLE_WEIGHT * scene.intrusion(X)

    ref = reference_ga(with_penalty, lower, upper, options, np.random.default_rng(13))
    assert (compiled.generation, compiled.nfev, compiled.exit_flag) == (ref["nit"], ref["nfev"], ref["exit_flag"])
    np.testing.assert_array_equal(compiled.best_x, ref["x"])
    np.testing.assert_array_equal(compiled.scores, ref["scores"])
    assert compiled.fstate[1] == ref["fun"]


def test_compiled_pattern_search_with_obstacles_equals_pattern_search() -> None:
    """GPS on error + OBSTACLE_WEIGHT * I(x): the compiled search equals the numpy one on the same values."""
    from planar_redundant.planning.fitness import OBSTACLE_WEIGHT

    robot = ARMS["paper"]
    scene = _post_scene(robot, 0.05)
    rng = np.random.default_rng(14)
    targets = robot.fk_unchecked(rng.uniform(-2, 2, (7, 3)))
    x0 = rng.uniform(-2.5, 2.5, (7, 3))
    errors = _errors_objective(robot, targets)

    def with_penalty(X: np.ndarray) -> np.ndarray:
        return errors(X) + OBSTACLE_WEIGHT * scene.intrusion(X)

    options = PatternSearchOptions(max_iterations=300, complete_poll=True)
    ref = pattern_search(with_penalty, x0, None, None, options)
    got = _compiled.pattern_search_errors(
        robot, targets, x0, None, None, options, scene=_fk_kernels.scene_arguments(scene, scene.clearance, OBSTACLE_WEIGHT), incremental=False
    )
    np.testing.assert_array_equal(got.x, ref.x)
    np.testing.assert_array_equal(got.fun, ref.fun)
    np.testing.assert_array_equal(got.nfev, ref.nfev)


def test_a_plan_among_obstacles_takes_the_compiled_path_and_keeps_the_clearance(monkeypatch: pytest.MonkeyPatch) -> None:
    """pr.plan(..., obstacles=, clearance=): the global search (compiled kernels), then the compiled GPS; and the
    local pipeline's GA (kept for comparison) compiled among obstacles too; on target, every via point clear."""
    from planar_redundant.obstacles import Circle
    from planar_redundant.planning import planner

    robot = ARMS["paper"]
    path = pr.paper.line_path()
    plan = pr.plan(robot, path, "gps", seed=0, q_init=pr.paper.Q_INIT, obstacles=[Circle(*POST)], clearance=0.01)
    assert [s.method for s in plan.stages[:2]] == ["global", "gps"] and plan.stages[1].info.get("compiled")
    assert plan.total_error <= 1e-12
    assert _post_scene(robot).min_distance(plan.q).min() >= 0.01 - 1e-12
    monkeypatch.setitem(planner._AMONG_OBSTACLES, "gps", planner._LOCAL["gps"])
    plan = pr.plan(robot, path, "gps", seed=0, q_init=pr.paper.Q_INIT, obstacles=[Circle(*POST)], clearance=0.01)
    assert plan.stages[0].info.get("compiled") and plan.stages[1].info.get("compiled")
    assert plan.total_error <= 1e-12
    assert _post_scene(robot).min_distance(plan.q).min() >= 0.01 - 1e-12


def _request_defaults() -> dict:
    import inspect

    from planar_redundant.planning.request import PlanRequest

    params = inspect.signature(PlanRequest.from_arguments).parameters
    defaults = inspect.signature(pr.plan).parameters
    return {k: defaults[k].default for k in params if k in defaults and k not in ("robot", "path", "method")}


def test_draw_generation_draws_what_a_compiled_generator_draws() -> None:
    """numba's Generator methods are numpy's: uniforms, raw words and normals drawn in a kernel equal
    draw_generation's from the same state, and leave the generator in the same state."""
    import numba

    @numba.njit
    def draws(rng, uniforms, words, noise):  # the calls ga_breed makes, in its order
        start = rng.random()
        for j in range(uniforms.shape[0]):
            uniforms[j] = rng.random()
        for w in range(words.shape[0]):
            words[w] = rng.integers(0, K.WORD_MAX, dtype=np.uint64, endpoint=True)
        for m in range(noise.shape[0]):
            for c in range(noise.shape[1]):
                noise[m, c] = rng.standard_normal()
        return start

    n, n_xover, n_mut = 3, 76, 19
    rng, twin = np.random.default_rng(21), np.random.default_rng(21)
    uniforms, words, noise = np.empty(2 * n_xover + n_mut - 1), np.empty(K.n_words(n_xover, n), np.uint64), np.empty((n_mut, n))
    start = draws(rng, uniforms, words, noise)
    expected = K.draw_generation(twin, n, n_xover, n_mut)
    assert start / (2 * n_xover + n_mut) == expected[0]
    for got, want in zip((uniforms, words, noise), expected[1:], strict=True):
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(words, np.random.default_rng(21).bit_generator.random_raw(1 + uniforms.size + words.size)[-words.size :])
    assert rng.bit_generator.state == twin.bit_generator.state
    assert K.n_words(0, 5) == 0 and K.n_words(76, 3) == 4 and K.n_words(64, 1) == 1


@pytest.mark.parametrize("name", list(ARMS))
def test_poll_tips_from_one_forward_kinematics_match_fk_unchecked(name: str) -> None:
    """A 2N poll's trial tips by angle addition on the base point's suffix sums equal the full forward
    kinematics within 1e-15 m, for every chain (revolute, continuous, prismatic, planes, offset, 10 links),
    meshes from 1e-12 to 1 and a direction that moves two joints (computed in full)."""
    from planar_redundant.optim.poll import poll_directions

    robot = ARMS[name]
    kin, n = _compiled.kinematics(robot), robot.n_joints
    rng = np.random.default_rng(len(name))
    directions = np.vstack([poll_directions(n, "2N"), np.r_[1.0, -1.0, np.zeros(n - 2)]])
    joint = np.array([np.flatnonzero(row)[0] if np.count_nonzero(row) == 1 else -1 for row in directions])
    assert joint[-1] == -1 and np.all(joint[:-1] >= 0)
    for _ in range(100):
        x = rng.uniform(-2.0, 2.0, n)
        trials = x + 10.0 ** rng.uniform(-12, 0) * directions
        tips = np.full((trials.shape[0], 2), np.nan)
        assert _fk_kernels.poll_tips(x, trials, joint, *kin, np.empty((n, 6)), tips)
        np.testing.assert_allclose(tips, robot.fk_unchecked(trials), rtol=0, atol=1e-15)
    revolute = np.flatnonzero(robot.axis_signs)
    if revolute.size:  # an angle beyond sincos' range: the caller polls in full
        x[revolute[0]] = 1e6
        assert not _fk_kernels.poll_tips(x, trials, joint, *kin, np.empty((n, 6)), tips)


@pytest.mark.parametrize("name", ["paper", "prismatic_rpr", "ten_links"])
def test_incremental_pattern_search_reaches_the_full_searchs_tolerance(name: str) -> None:
    """The planner's pattern search (incremental polls, every move confirmed in full) stops on the mesh
    tolerance like the full search, with f the exact error at x and about as many iterations."""
    from planar_redundant.planning.request import DEFAULT_PS_OPTIONS, ps_limits

    robot = ARMS[name]
    path, q_a = _path_for(robot, n=12)
    start = pr.plan(robot, path, "ga", q_init=q_a, seed=1, deviation=None).q
    options = ps_limits(DEFAULT_PS_OPTIONS, robot.n_joints)
    runs = [
        _compiled.pattern_search_errors(robot, path.points, start, robot.lower, robot.upper, options, incremental=inc)
        for inc in (True, False)
    ]
    for res in runs:
        assert np.all(np.asarray(res.exit_flag) == 1), res.message  # mesh tolerance
        tips = _fk_kernels.fk_batch(np.ascontiguousarray(res.x), *_compiled.kinematics(robot))
        np.testing.assert_array_equal(res.fun, np.hypot(*(tips - path.points).T))  # f: the exact error at x
        assert np.max(res.fun) <= 1e-14
    assert np.sum(runs[0].nit) <= 1.5 * np.sum(runs[1].nit)
