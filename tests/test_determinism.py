"""One seed, one result: bit-identical plans across runs and processes, and the global RNGs untouched.

Every stochastic method (``ga``, ``gps``, ``gps+smooth``, in both formulations) and the
optimizers themselves (``optim.ga`` with several operators, ``optim.pattern_search``
with random polling and search steps) are run twice in this process and once in each
of two child processes started with different ``PYTHONHASHSEED`` values; their
fingerprints (every array bit for bit, every count, every message; not wall times)
must agree, and a different seed must give a different fingerprint. numpy's global
RNG and :mod:`random` are never used: their states are unchanged by a plan, and
re-seeding them does not change a plan.
"""

# This file uses numpy's legacy global RNG on purpose: to check that nothing else does.
# ruff: noqa: NPY002
from __future__ import annotations

import hashlib
import json
import os
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.optim import GAOptions, PatternSearchOptions, ga, pattern_search

ROOT = Path(__file__).resolve().parent.parent
TINY_GA = GAOptions(population_size=12, elite_count=1, max_generations=5)
STOCHASTIC = [(m, f) for m in ("ga", "gps", "gps+smooth") for f in pr.FORMULATIONS]
STOCHASTIC_IDS = [f"{m}-{f}" for m, f in STOCHASTIC]


def _digest(*parts: Any) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(str(part.dtype).encode() + str(part.shape).encode() + np.ascontiguousarray(part).tobytes())
        else:
            h.update(repr(part).encode())
    return h.hexdigest()


def plan_fingerprint(plan: pr.Plan) -> str:
    """Everything a plan holds except wall-clock times."""
    parts: list[Any] = [plan.q, plan.positions, plan.q_init, sorted(plan.terms.items()), plan.success, plan.message, plan.seed]
    for stage in plan.stages:
        parts += [stage.method, stage.nfev, stage.nit, stage.exit_reason, json.dumps(stage.info, sort_keys=True, default=str)]
        parts += [(k, np.asarray(v)) for k, v in sorted(stage.history.items())]
    return _digest(*[p for item in parts for p in (item if isinstance(item, tuple) else (item,))])


def result_fingerprint(res: Any) -> str:
    parts = [np.asarray(res.x), np.asarray(res.fun), np.asarray(res.nfev), np.asarray(res.nit), np.asarray(res.exit_flag), res.message]
    parts += [np.asarray(v) for _, v in sorted(res.history.items())]
    return _digest(*parts)


def _robot() -> pr.PlanarRobot:
    return pr.PlanarRobot.default()


def paper_plan(robot: pr.PlanarRobot, method: str, formulation: str, seed: Any) -> pr.Plan:
    path = pr.paper.circle_path(n=7, loops=2) if method == "gps+smooth" else pr.paper.line_path(n=6)
    return pr.plan(robot, path, method, formulation=formulation, weights=pr.paper.weights_for(path), q_init=pr.paper.Q_INIT,
                   seed=seed, ga_options=TINY_GA)


def _sphere_shift(x: np.ndarray) -> np.ndarray:
    return np.sum((x - 0.3) ** 2, axis=-1) + np.sin(5 * x).sum(axis=-1)


GA_VARIANTS = {
    "table1": GAOptions(population_size=20, elite_count=2, max_generations=15),
    "heuristic-tournament": GAOptions(population_size=16, crossover="heuristic", selection="tournament", max_generations=10),
    "subpopulations": GAOptions(population_size=(8, 8, 8), migration_interval=3, migration_direction="both", max_generations=10),
    "roulette-proportional": GAOptions(population_size=16, selection="roulette", scaling="proportional", crossover="arithmetic", max_generations=10),
}
PS_VARIANTS = {
    "random-poll": PatternSearchOptions(polling_order="random", max_iterations=60),
    "random-complete": PatternSearchOptions(polling_order="random", complete_poll=True, poll_method="N+1", max_iterations=60),
    "lhs-search": PatternSearchOptions(polling_order="random", search="latin_hypercube", search_points=6, search_iterations=3, max_iterations=40),
    "ga-search": PatternSearchOptions(polling_order="success", search="ga", search_points=6, search_generations=2, max_iterations=40),
}


def optimizer_fingerprints(seed: int) -> dict[str, str]:
    lower, upper = -2 * np.ones(4), 2 * np.ones(4)
    out = {f"ga:{k}": result_fingerprint(ga(_sphere_shift, lower, upper, o, seed=seed)) for k, o in GA_VARIANTS.items()}
    x0 = np.array([[1.5, -1.0, 0.5, 1.9], [-1.9, 0.0, 1.0, -0.5]])
    for k, o in PS_VARIANTS.items():
        out[f"ps:{k}"] = result_fingerprint(pattern_search(_sphere_shift, x0, lower, upper, o, seed=seed))
        out[f"ps1:{k}"] = result_fingerprint(pattern_search(_sphere_shift, x0[0], lower, upper, o, seed=seed))
    return out


def all_fingerprints(seed: int) -> dict[str, str]:
    """What the child processes compute: every stochastic plan and every optimizer variant."""
    robot = _robot()
    out = {f"plan:{m}:{f}": plan_fingerprint(paper_plan(robot, m, f, seed)) for m, f in STOCHASTIC}
    out.update(optimizer_fingerprints(seed))
    return out


# -- in one process ---------------------------------------------------------------------------
@pytest.mark.parametrize(("method", "formulation"), STOCHASTIC, ids=STOCHASTIC_IDS)
def test_same_seed_gives_a_bit_identical_plan_and_another_seed_another(robot: pr.PlanarRobot, method: str, formulation: str) -> None:
    a = paper_plan(robot, method, formulation, 11)
    b = paper_plan(robot, method, formulation, 11)
    c = paper_plan(robot, method, formulation, 12)
    assert plan_fingerprint(a) == plan_fingerprint(b)
    assert a.q.tobytes() == b.q.tobytes() and a.positions.tobytes() == b.positions.tobytes()
    assert plan_fingerprint(a) != plan_fingerprint(c)
    # A Generator made from the seed is the same stream as the seed itself.
    g = paper_plan(robot, method, formulation, np.random.default_rng(11))
    assert g.q.tobytes() == a.q.tobytes() and g.seed is None and a.seed == 11


@pytest.mark.parametrize("variant", sorted(GA_VARIANTS) + sorted(PS_VARIANTS))
def test_optimizers_repeat_bit_for_bit_with_one_seed(variant: str) -> None:
    lower, upper = -2 * np.ones(4), 2 * np.ones(4)
    x0 = np.array([[1.5, -1.0, 0.5, 1.9], [-1.9, 0.0, 1.0, -0.5]])
    if variant in GA_VARIANTS:
        def run(seed: Any) -> Any:
            return ga(_sphere_shift, lower, upper, GA_VARIANTS[variant], seed=seed)
    else:
        def run(seed: Any) -> Any:
            return pattern_search(_sphere_shift, x0, lower, upper, PS_VARIANTS[variant], seed=seed)
    assert result_fingerprint(run(5)) == result_fingerprint(run(5)) == result_fingerprint(run(np.random.default_rng(5)))
    if variant != "random-complete":  # a complete poll takes the best point whatever the order: the seed rarely matters
        assert result_fingerprint(run(5)) != result_fingerprint(run(6))


def test_no_seed_means_fresh_entropy(robot: pr.PlanarRobot) -> None:
    a, b = paper_plan(robot, "ga", "sequential", None), paper_plan(robot, "ga", "sequential", None)
    assert a.seed is None and a.q.tobytes() != b.q.tobytes()


# -- the global RNGs ---------------------------------------------------------------------------
@pytest.fixture(autouse=True)
def _restore_global_rngs():
    """Tests here seed the global RNGs; leave them as they were for the rest of the session."""
    saved_numpy, saved_random = np.random.get_state(), random.getstate()
    yield
    np.random.set_state(saved_numpy)
    random.setstate(saved_random)


def _global_states() -> tuple[Any, Any]:
    state = np.random.get_state()
    return (state[0], state[1].copy(), *state[2:]), random.getstate()


def _same_state(a: tuple[Any, Any], b: tuple[Any, Any]) -> bool:
    (na, ra), (nb, rb) = a, b
    return na[0] == nb[0] and np.array_equal(na[1], nb[1]) and na[2:] == nb[2:] and ra == rb


@pytest.mark.parametrize("method", pr.METHODS)
def test_planning_never_touches_the_global_rngs(robot: pr.PlanarRobot, method: str) -> None:
    np.random.seed(1234)
    random.seed(1234)
    before = _global_states()
    for formulation in pr.FORMULATIONS:
        paper_plan(robot, method, formulation, 3)
    if method == "gps":
        optimizer_fingerprints(3)
    assert _same_state(before, _global_states())


@pytest.mark.parametrize(("method", "formulation"), STOCHASTIC, ids=STOCHASTIC_IDS)
def test_reseeding_the_global_rngs_changes_nothing(robot: pr.PlanarRobot, method: str, formulation: str) -> None:
    np.random.seed(1)
    random.seed(1)
    a = plan_fingerprint(paper_plan(robot, method, formulation, 21))
    np.random.seed(2)
    random.seed(2)
    np.random.random(17)  # and advance them
    b = plan_fingerprint(paper_plan(robot, method, formulation, 21))
    assert a == b


def test_the_global_rng_check_can_fail() -> None:
    """The state comparison sees one draw from the global RNG (so the tests above can fail)."""
    before = _global_states()
    np.random.random()
    assert not _same_state(before, _global_states())


# -- across processes -----------------------------------------------------------------------------
@pytest.mark.slow
def test_same_seed_gives_the_same_bits_in_other_processes() -> None:
    """Two child processes with different hash seeds compute every fingerprint; they equal this process's."""
    code = (
        "import json, sys; sys.path.insert(0, {tests!r}); import test_determinism as t; "
        "print(json.dumps(t.all_fingerprints(7)))"
    ).format(tests=str(ROOT / "tests"))
    outputs = []
    for hash_seed in ("0", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH", "")]))}
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=str(ROOT), timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        outputs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    here = all_fingerprints(7)
    assert len(here) == len(STOCHASTIC) + len(GA_VARIANTS) + 2 * len(PS_VARIANTS)
    assert outputs[0] == outputs[1] == here
