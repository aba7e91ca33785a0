"""pr.paper: the reproduction table, and Ctrl-C keeping the runs already finished."""

from __future__ import annotations

import pytest

import planar_redundant as pr


def test_interrupted_reproduction_keeps_the_finished_runs() -> None:
    calls = {"n": 0}

    def progress(info: dict) -> None:
        calls["n"] += 1
        if calls["n"] == 50:
            raise KeyboardInterrupt

    with pytest.raises(pr.PlanInterrupted) as info:
        pr.paper.reproduce(progress=progress)
    stop = info.value
    assert stop.plan.interrupted and stop.plan.method == "ga"
    # analytic (two phi profiles) and pinv ran before the first GA, which was interrupted.
    assert sorted(stop.table.plans) == [("line", "analytic", ""), ("line", "analytic", "radial"), ("line", "pinv", "")]
    assert all(p.success for p in stop.table.plans.values())


@pytest.mark.slow
def test_reproduction_table_has_every_run_and_gps_tracks_exactly() -> None:
    table = pr.paper.reproduce(seed=0)
    assert len(table.rows) == 2 * len(pr.paper.DEFAULT_RUNS)
    circle_cubic = next(r for r in table.rows if r["path"] == "circle" and r["method"] == "analytic" and not r["formulation"])
    assert circle_cubic["error"].startswith("UnreachableError") and circle_cubic["indices"] == [2, 3, 4, 5, 6, 7, 8]
    for r in table.rows:
        if r["method"] in ("gps", "gps+smooth"):
            assert r["E_e"] <= 1e-12, r
    # The other half of the paper's claim, at the paper's budget: the GA alone (sequential, seed 0) stays
    # centimetres off at its worst via point on both paths (README: 2 to 4 cm), far from tracking.
    for name in ("line", "circle"):
        ga_row = next(r for r in table.rows if r["path"] == name and r["method"] == "ga" and r["formulation"] == "sequential")
        assert 0.005 <= ga_row["max_error"] <= 0.2, ga_row
        assert ga_row["E_e"] >= 1e6 * max(r["E_e"] for r in table.rows if r["path"] == name and r["method"] == "gps")
    markdown = table.to_markdown()
    assert markdown.count("\n") == len(table.rows) + 1
    assert "(via points 2, 3, 4, 5, 6, 7, 8)" in markdown


def test_reproduction_times_no_one_time_cost(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every (method, formulation) is planned once on a 3-point line before the first timed row, so that
    no row counts compiling or loading the kernels or importing a solver (issue 23: 133,904 ms in row 1)."""
    from planar_redundant.planning import planner

    calls: list[tuple[int, str, str]] = []
    real = planner.plan

    def spy(robot, path, method="gps", **kw):
        calls.append((path.n, method, kw.get("formulation", "sequential")))
        return real(robot, path, method, **kw)

    monkeypatch.setattr(planner, "plan", spy)
    runs = [("pinv", ""), ("gps", "sequential"), ("gps", "trajectory")]
    table = pr.paper.reproduce(runs=runs, paths=[pr.paper.line_path()])
    assert calls[:3] == [(3, "pinv", "sequential"), (3, "gps", "sequential"), (3, "gps", "trajectory")]
    assert [c[0] for c in calls[3:]] == [20, 20, 20]
    assert len(table.rows) == 3 and all(r["time_ms"] > 0 for r in table.rows)
