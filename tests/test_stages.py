"""The planner's stage tables: each method runs its stages in order and records one Stage per step."""

from __future__ import annotations

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.planning import planner
from planar_redundant.planning.stages import Run, ga_bounds

TINY_GA = pr.optim.GAOptions(population_size=12, elite_count=1, max_generations=3)


@pytest.mark.parametrize("method", sorted(planner._PIPELINES))
def test_a_pipeline_records_its_stages_in_table_order(paper_robot: pr.PlanarRobot, method: str) -> None:
    """stages = the table's stage names (ga_stage -> "ga"), then the motion steps asked for."""
    path = pr.paper.line_path(n=6)
    p = pr.plan(paper_robot, path, method, seed=0, ga_options=TINY_GA, q_init=pr.paper.Q_INIT, deviation=None)
    names = [stage.__name__.removesuffix("_stage") for stage in planner._PIPELINES[method]]
    assert [s.method for s in p.stages] == names


@pytest.mark.parametrize("method", sorted(planner._DIRECT))
def test_a_direct_method_records_one_stage_and_no_seed(paper_robot: pr.PlanarRobot, method: str) -> None:
    p = pr.plan(paper_robot, pr.paper.line_path(n=6), method, seed=3, q_init=pr.paper.Q_INIT, deviation=None)
    assert [s.method for s in p.stages] == [method] and p.seed is None and p.formulation == ""


def test_every_method_has_exactly_one_table_entry() -> None:
    assert sorted([*planner._DIRECT, *planner._PIPELINES]) == sorted(pr.planner.METHODS)


def test_a_run_starts_with_every_via_point_at_q_init_and_the_ga_box(paper_robot: pr.PlanarRobot) -> None:
    """Run.start: q is q_init repeated (the best plan before any stage), the box is ga_bounds'."""
    path = pr.paper.line_path(n=5)
    request = pr.planning.request.PlanRequest.from_arguments(
        paper_robot, path, "gps", formulation="sequential", weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0,
        ga_options=None, ps_options=None, phi=pr.paper.PHI, elbow="up", tolerance=1e-9, restarts=3, cyclic=None,
        deviation=None, velocity=None, acceleration=None, progress=None)
    run = Run.start(request)
    np.testing.assert_array_equal(run.q, np.tile(pr.paper.Q_INIT, (5, 1)))
    lower, upper = ga_bounds(paper_robot, request.q_init, path.points)
    np.testing.assert_array_equal(run.lower, lower)
    np.testing.assert_array_equal(run.upper, upper)
    assert run.stages == [] and run.running is None


def test_deviation_and_retime_are_their_own_steps_after_the_stages(paper_robot: pr.PlanarRobot) -> None:
    """An exact plan with a deviation bound and limits ends with "deviation" then "retime"."""
    p = pr.plan(paper_robot, pr.paper.line_path(n=6), "analytic", q_init=pr.paper.Q_INIT, velocity=2.0, acceleration=5.0)
    assert [s.method for s in p.stages] == ["analytic", "deviation", "retime"]


@pytest.mark.parametrize("formulation", ["trajectory", "sequential"])
def test_an_interrupt_right_after_a_compiled_chunk_keeps_its_counts(
    paper_robot: pr.PlanarRobot, formulation: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C between a GA kernel's return and the stage's count (where Python handles a signal): the
    interrupted stage still records every generation bred, read from the kernel's own counters."""
    from planar_redundant.planning import compiled as _compiled

    if not _compiled.enabled():
        pytest.fail("the compiled engine is off (PLANAR_REDUNDANT_COMPILED=0 or no numba)")
    calls = []

    def count_then_interrupt(self: Run, nfev: int, nit: int, **info: object) -> None:
        calls.append((nfev, nit))
        raise KeyboardInterrupt  # before the count is stored

    monkeypatch.setattr(Run, "count", count_then_interrupt)
    options = pr.optim.GAOptions(population_size=20, max_generations=600, max_stall_generations=600)
    with pytest.raises(pr.PlanInterrupted) as caught:
        pr.plan(paper_robot, pr.paper.line_path(n=4), "gps", formulation=formulation, seed=0, ga_options=options,
                q_init=pr.paper.Q_INIT, deviation=None)
    (stage,) = caught.value.plan.stages
    assert stage.method == "ga" and stage.exit_reason.startswith("interrupted")
    # The first chunk: 256 generations of the trajectory GA; whole via points' GAs of the sequential one.
    ((nfev, nit),) = calls
    assert (stage.nfev, stage.nit) == (nfev, nit) and nit > 0
    if formulation == "trajectory":
        assert nit == _compiled.GENERATIONS_PER_CALL
