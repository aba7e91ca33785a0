"""Seed studies (``pr.study``): records, statistics, files, interruption, and the same records on every executor.

The studies here use a tiny GA budget (population 20, 10 generations): the properties
under test (what a record holds, that it depends on its task only) do not depend on it.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import json
import math
import multiprocessing
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.cli import commands as cli
from planar_redundant.cli import study as study_command
from planar_redundant.model.robot import default_urdf_path
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.optim import GAOptions
from planar_redundant.studies.study import METRICS, Study, StudyInterrupted, parse_seeds

ROOT = Path(__file__).resolve().parent.parent
TINY = GAOptions(population_size=20, max_generations=10, elite_count=1)
SEEDS = (0, 1, 2)
METHODS = ("ga", "gps")


def far_path() -> pr.Path:
    """Via points 5 m away: outside the 1 m reach of the paper's arm (every plan on it fails)."""
    return pr.paths.line((5.0, 0.0), (5.0, 1.0), n=5, duration=1.0, name="far")


def comparable(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Records without their times, NaN spelled out (NaN != NaN would hide equal failure records)."""
    out = []
    for r in records:
        out.append({k: ("nan" if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items() if k != "time"})
    return out


@pytest.fixture(scope="module")
def serial() -> Study:
    """The reference study, run in this process: the paper's line and circle plus an unreachable path."""
    return pr.study(None, [pr.paper.line_path(), pr.paper.circle_path(), far_path()], methods=METHODS, seeds=SEEDS, ga_options=TINY)


def spawn_pool() -> cf.ProcessPoolExecutor:
    # spawn, not fork: the workers inherit nothing, so every task must travel pickled and rebuild its robot.
    return cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))


# -- records ----------------------------------------------------------------------------------
def test_records_hold_one_plan_each_with_its_terms_and_the_papers_setup(serial: Study) -> None:
    """One record per path x method x seed, in task order, whose numbers are those of the same pr.plan call
    with the paper's weights, start configuration and via points (deviation=None)."""
    assert len(serial.records) == serial.total == 3 * len(METHODS) * len(SEEDS)
    assert [(r["path"], r["method"], r["seed"]) for r in serial.records] == [
        (p, m, s) for p in ("line", "circle", "far") for m in METHODS for s in SEEDS]
    assert set(serial.records[0]) == {"path", "method", "formulation", "seed", "success", "E_e", "max_error", "D_j", "V_e", "V_j", "F",
                                      "nfev", "time", "error"}
    robot = pr.PlanarRobot.default()
    for r in serial.records:
        if r["path"] == "far":
            continue
        path = pr.paper.line_path() if r["path"] == "line" else pr.paper.circle_path()
        p = pr.plan(robot, path, r["method"], seed=r["seed"], ga_options=TINY, weights=pr.paper.weights_for(path),
                    q_init=pr.paper.Q_INIT, deviation=None)
        assert r["formulation"] == p.formulation == "sequential"
        assert (r["E_e"], r["D_j"], r["V_e"], r["V_j"], r["F"]) == tuple(p.terms[k] for k in ("E_e", "D_j", "V_e", "V_j", "F"))
        assert r["max_error"] == float(p.errors.max())
        assert r["success"] == p.success and r["nfev"] == p.nfev and r["error"] == ""
        assert r["time"] > 0


def test_a_failed_plan_is_a_record_with_its_error_not_a_crashed_study(serial: Study) -> None:
    """Plans on an unreachable path are records with the error's type and message, NaN numbers and success False."""
    far = [r for r in serial.records if r["path"] == "far"]
    assert len(far) == len(METHODS) * len(SEEDS)
    for r in far:
        assert r["error"].startswith("UnreachableError: ") and "\n" not in r["error"]
        assert r["success"] is False and all(math.isnan(r[k]) for k in ("E_e", "max_error", "D_j", "V_e", "V_j", "F"))
    assert all(r["error"] == "" for r in serial.records if r["path"] != "far")
    rows = {(row["path"], row["method"]): row for row in serial.summary()}
    assert rows[("far", "gps")]["errors"] == len(SEEDS) and rows[("far", "gps")]["success_rate"] == 0.0
    assert math.isnan(rows[("far", "gps")]["E_e_median"])


def test_ga_alone_misses_and_gps_reaches_the_via_points_in_a_small_study(serial: Study) -> None:
    """With a tiny GA the GA alone leaves errors above 1e-9 m and GA + GPS tracks every via point (the paper's claim)."""
    rows = {(row["path"], row["method"]): row for row in serial.summary()}
    for path in ("line", "circle"):
        assert rows[(path, "ga")]["success_rate"] == 0.0 and rows[(path, "ga")]["max_error_q25"] > 1e-6
        assert rows[(path, "gps")]["success_rate"] == 1.0 and rows[(path, "gps")]["max_error_q75"] <= 1e-9


def test_options_given_replace_the_papers_and_lists_of_weights_and_robots_vary() -> None:
    """Given weights replace the paper's; a list of weight tuples and a list of robots add settings, named in the records."""
    line = pr.paper.line_path()
    arm = pr.PlanarRobot.default()
    other = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.35, 0.3, 0.25], name="planar_4r"))
    weights = [(0.25, 0.25, 0.25, 0.25), pr.Weights(0.7, 0.1, 0.1, 0.1)]
    s = pr.study([arm, other, arm], line, methods="gps", seeds=[3], ga_options=TINY, weights=weights, progress=False)
    assert s.varying == ("robot", "weights")
    assert [(r["robot"], r["weights"]) for r in s.records] == [
        (name, w) for name in ("planar_3r", "planar_4r", "planar_3r#2") for w in ((0.25, 0.25, 0.25, 0.25), (0.7, 0.1, 0.1, 0.1))]
    assert len(s.summary()) == 6 and {"robot", "weights"} <= set(s.summary()[0])
    # Weights given: the paper's start configuration still applies to its arm, the given weights replace the line's.
    p = pr.plan(arm, line, "gps", seed=3, ga_options=TINY, weights=weights[0], q_init=pr.paper.Q_INIT, deviation=None)
    assert s.records[0]["F"] == p.terms["F"] and s.records[0]["E_e"] == p.terms["E_e"]
    # The 4R arm is not the paper's: its own neutral start.
    q = pr.plan(other, line, "gps", seed=3, ga_options=TINY, weights=weights[1], deviation=None)
    assert s.records[3]["F"] == q.terms["F"]


def test_a_method_without_ga_has_one_record_per_seed_and_no_formulation() -> None:
    """pinv ignores the formulation: with two formulations it still has one record per seed, formulation ''."""
    s = pr.study(None, pr.paper.line_path(), methods=("pinv", "ga"), seeds=[0, 1], formulation=["sequential", "trajectory"], ga_options=TINY)
    assert [(r["method"], r["formulation"]) for r in s.records] == [
        ("pinv", ""), ("pinv", ""), ("ga", "sequential"), ("ga", "sequential"), ("ga", "trajectory"), ("ga", "trajectory")]
    assert s.records[0]["F"] == s.records[1]["F"]  # no randomness in pinv


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"methods": ["ga", "magic"]}, r"methods=.*expected a non-empty list of"),
    ({"methods": []}, r"methods=.*expected a non-empty list"),
    ({"seeds": None}, r"seeds=None: expected integers >= 0"),
    ({"seeds": [0, -1]}, r"seeds=.*expected integers >= 0"),
    ({"seeds": [True]}, r"seeds=.*expected integers >= 0"),
    ({"seeds": [1, 1]}, r"seeds=.*distinct seeds"),
    ({"executor": "pool"}, r"executor='str': expected None \(serial\) or a concurrent.futures.Executor"),
    ({"seed": 3}, r"seed=3: expected not a study option"),
    ({"generations": 3}, r"plan option='generations': expected one of plan\(\)'s options"),
    ({"weights": [(0.5, 0.5, 0.5, 0.5)]}, r"weights=.*C1 \+ C2 \+ C3 \+ C4 = 1"),
    ({"formulation": "both"}, r"formulation='both': expected one of"),
    ({"q_init": [0.0, 0.0]}, r"q_init=.*\(3,\) joint values"),
    ({"ga_options": {"population_size": 3}}, r"ga_options='dict': expected a GAOptions"),
    ({"progress": 3}, r"progress='int': expected None, True, False or a callable"),
])
def test_bad_arguments_are_refused_before_any_plan(kwargs: dict[str, Any], match: str) -> None:
    """Bad methods, seeds, executor, option names and cheap-to-check option values raise OptionsError naming them."""
    args: dict[str, Any] = {"methods": ("ga",), "seeds": [0], **kwargs}
    with pytest.raises(pr.OptionsError, match=match):
        pr.study(None, pr.paper.line_path(), **args)


def test_an_executor_that_is_shut_down_is_refused() -> None:
    """An executor that no longer accepts tasks raises OptionsError saying so (no record, no hang)."""
    pool = cf.ThreadPoolExecutor(1)
    pool.shutdown()
    with pytest.raises(pr.OptionsError, match=r"executor='ThreadPoolExecutor': expected an executor that accepts tasks \(cannot schedule"):
        pr.study(None, pr.paper.line_path(), methods="ga", seeds=[0], executor=pool, ga_options=TINY)


def test_bad_robots_and_paths_are_refused() -> None:
    """robot and paths must be a PlanarRobot / Path or non-empty lists of them."""
    with pytest.raises(pr.OptionsError, match=r"robot='an empty list': expected a PlanarRobot, a non-empty list"):
        pr.study([], None, seeds=[0])
    with pytest.raises(pr.OptionsError, match=r"paths='item 1 of type str': expected a planar_redundant.Path, a non-empty list"):
        pr.study(None, [pr.paper.line_path(), "circle"], seeds=[0])


@pytest.mark.parametrize(("text", "seeds"), [("0:4", [0, 1, 2, 3]), ("7", [7]), ("3,1,8", [3, 1, 8]), (" 2:3 ", [2])])
def test_parse_seeds_reads_ranges_single_seeds_and_lists(text: str, seeds: list[int]) -> None:
    """a:b is range(a, b); an integer is that one seed; a comma list is those seeds in that order."""
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["", "a", "1:", "4:2", "2:2", "-1:3", "1:2:3", "1,,2", "1,1", "-3", "1.5"])
def test_parse_seeds_refuses_anything_else(text: str) -> None:
    """Empty or reversed ranges, negative, repeated or non-integer seeds raise OptionsError naming the text."""
    with pytest.raises(pr.OptionsError, match=r"seeds=.*expected a:b"):
        parse_seeds(text)


# -- statistics, files, figure ----------------------------------------------------------------
def _record(method: str, seed: int, e: float, success: bool, error: str = "") -> dict[str, Any]:
    nan = math.nan
    values = dict(E_e=e, max_error=e / 10, D_j=2 * e, V_e=0.0, V_j=0.0, F=3 * e, time=e / 100) if not error else dict(
        E_e=nan, max_error=nan, D_j=nan, V_e=nan, V_j=nan, F=nan, time=0.5)
    return {"path": "line", "method": method, "formulation": "sequential", "seed": seed, "success": success, **values, "nfev": 1, "error": error}


def test_summary_gives_success_rate_median_and_interquartile_range_per_setting() -> None:
    """On E_e = 1, 2, 3, 4, 5 (and a raised plan): median 3, quartiles 2 and 4, IQR 2; the raised plan counts as a failure
    and is left out of the statistics; a setting with one plan has IQR 0."""
    records = [_record("gps", s, e, success=e < 3) for s, e in enumerate([4.0, 1.0, 5.0, 2.0, 3.0])]
    records.append(_record("gps", 9, 0.0, success=False, error="UnreachableError: far"))
    records.append(_record("ga", 0, 8.0, success=False))
    rows = Study(records, total=len(records)).summary()
    assert [(r["path"], r["method"], r["formulation"]) for r in rows] == [("line", "gps", "sequential"), ("line", "ga", "sequential")]
    gps, ga = rows
    assert gps["plans"] == 6 and gps["errors"] == 1 and gps["success_rate"] == pytest.approx(2 / 6)
    assert (gps["E_e_median"], gps["E_e_q25"], gps["E_e_q75"], gps["E_e_iqr"], gps["E_e_min"], gps["E_e_max"]) == (3.0, 2.0, 4.0, 2.0, 1.0, 5.0)
    assert (gps["D_j_median"], gps["D_j_iqr"]) == (6.0, 4.0)
    assert gps["max_error_median"] == pytest.approx(0.3) and gps["time_median"] == pytest.approx(0.03)
    assert gps["F_median"] == 9.0
    assert (ga["plans"], ga["errors"], ga["success_rate"], ga["E_e_median"], ga["E_e_iqr"]) == (1, 0, 0.0, 8.0, 0.0)
    table = Study(records, total=len(records)).to_markdown()
    row = next(line for line in table.splitlines() if line.startswith("| line | gps |"))
    assert row.startswith("| line | gps | sequential | 6 | 33 % (1 raised) | 3.00e+00 [2.00e+00, 4.00e+00] | 3.00e-01 [2.00e-01, 4.00e-01] |")
    assert row.endswith("| 5.00e-01 |")  # the worst max error


def test_save_writes_csv_json_and_markdown_that_read_back_bit_for_bit(serial: Study, tmp_path: Path) -> None:
    """save(): the CSV rows are the records (floats by repr, NaN as nan), the JSON loads back to the same records,
    the Markdown holds the summary table; no temporary file is left beside them."""
    files = serial.save(tmp_path / "out", name="paper")
    assert [f.name for f in files] == ["paper.csv", "paper.json", "paper.md"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["paper.csv", "paper.json", "paper.md"]
    with open(files[0], newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(serial.records)
    for row, r in zip(rows, serial.records, strict=True):
        assert row["path"] == r["path"] and int(row["seed"]) == r["seed"] and row["error"] == r["error"]
        assert (row["success"] == "true") == r["success"]
        for k in ("E_e", "max_error", "D_j", "F", "time"):
            assert float(row[k]) == r[k] or (math.isnan(r[k]) and row[k] == "nan")
    loaded = Study.load(files[1])
    assert comparable(loaded.records) == comparable(serial.records)
    assert [r["time"] for r in loaded.records] == [r["time"] for r in serial.records]
    doc = json.loads(files[1].read_text())
    assert doc["format"] == "planar_redundant.study/1" and doc["total"] == serial.total and len(doc["summary"]) == 6
    assert serial.to_markdown() in files[2].read_text()


def test_save_refuses_a_file_in_the_way_and_writes_nothing(serial: Study, tmp_path: Path) -> None:
    """save() into a path that is a file raises OptionsError and leaves the file as it was."""
    target = tmp_path / "taken"
    target.write_text("keep")
    with pytest.raises(pr.OptionsError, match=r"directory=.*expected a directory"):
        serial.save(target)
    assert target.read_text() == "keep" and sorted(p.name for p in tmp_path.iterdir()) == ["taken"]
    with pytest.raises(pr.OptionsError, match=r"name='../x': expected a file name stem"):
        serial.save(tmp_path, name="../x")


def test_load_refuses_what_is_not_a_study_file(tmp_path: Path) -> None:
    """Study.load of another JSON raises PlanarRedundantError naming the file."""
    f = tmp_path / "other.json"
    f.write_text(json.dumps({"format": "planar_redundant.plan/2"}))
    with pytest.raises(pr.PlanarRedundantError, match=r"other.json: format 'planar_redundant.plan/2', expected 'planar_redundant.study/1'"):
        Study.load(f)
    f.write_text("{not json")
    with pytest.raises(pr.PlanarRedundantError, match=r"other.json: not a study file \(JSONDecodeError"):
        Study.load(f)
    with pytest.raises(pr.PlanarRedundantError, match=r"missing.json: not a study file \(FileNotFoundError"):
        Study.load(tmp_path / "missing.json")


def test_figure_draws_each_setting_and_metric_on_a_log_axis(serial: Study) -> None:
    """figure(): one row per path (plans that raised are left out), one column per metric, log y axes, a tick per method."""
    fig = serial.figure(metrics=("E_e", "D_j"))
    axes = fig.axes
    assert len(axes) == 2 * 2  # line and circle (far has no plan to draw) x two metrics
    assert all(ax.get_yscale() == "log" for ax in axes)
    assert [t.get_text() for t in axes[0].get_xticklabels()] == list(METHODS)
    assert axes[0].get_title() == "line, sequential: E_e [m]"
    with pytest.raises(pr.OptionsError, match=r"metrics=.*expected a non-empty list of"):
        serial.figure(metrics=("speed",))
    assert set(METRICS) == {"E_e", "max_error", "D_j", "F", "time"}


# -- progress and Ctrl-C ----------------------------------------------------------------------
def test_progress_counts_every_plan_and_failures() -> None:
    """A progress callable gets done = 1..total and the running count of failed plans."""
    seen: list[dict[str, Any]] = []
    pr.study(None, [pr.paper.line_path(), far_path()], methods=("ga",), seeds=[0, 1], ga_options=TINY, progress=seen.append)
    assert [(d["done"], d["total"], d["failed"]) for d in seen] == [(1, 4, 0), (2, 4, 0), (3, 4, 1), (4, 4, 2)]


def test_the_bar_draws_on_stderr_only_when_asked_or_on_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    """progress=True draws 'study  k/n plans' on stderr (stdout stays clean); None on a non-terminal draws nothing."""
    pr.study(None, pr.paper.line_path(), methods=("ga",), seeds=[0, 1], ga_options=TINY, progress=True)
    out, err = capsys.readouterr()
    assert out == "" and "study  2/2 plans  [####################]" in err
    pr.study(None, pr.paper.line_path(), methods=("ga",), seeds=[0], ga_options=TINY)
    assert capsys.readouterr() == ("", "")


def test_ctrl_c_in_a_serial_study_keeps_the_finished_records(serial: Study) -> None:
    """KeyboardInterrupt after two plans: StudyInterrupted whose study holds those two records, marked interrupted."""

    def stop(info: dict[str, Any]) -> None:
        if info["done"] == 2:
            raise KeyboardInterrupt

    with pytest.raises(StudyInterrupted) as caught:
        pr.study(None, [pr.paper.line_path(), pr.paper.circle_path(), far_path()], methods=METHODS, seeds=SEEDS, ga_options=TINY, progress=stop)
    partial = caught.value.study
    assert partial.interrupted and partial.total == serial.total and len(partial.records) == 2
    assert comparable(partial.records) == comparable(serial.records[:2])


@pytest.mark.slow
def test_ctrl_c_on_a_pool_cancels_pending_plans_and_keeps_the_finished(serial: Study) -> None:
    """KeyboardInterrupt after the first plan on a pool: the plans not started are cancelled, the finished ones kept
    (each equal to the serial run's record for its task), and the pool still works afterwards."""

    def stop(info: dict[str, Any]) -> None:
        raise KeyboardInterrupt

    paths = [pr.paper.line_path(), pr.paper.circle_path(), far_path()]
    with spawn_pool() as pool:
        with pytest.raises(StudyInterrupted) as caught:
            pr.study(None, paths, methods=METHODS, seeds=SEEDS, ga_options=TINY, executor=pool, progress=stop)
        partial = caught.value.study
        assert partial.interrupted and 1 <= len(partial.records) < serial.total
        by_task = {(r["path"], r["method"], r["seed"]): r for r in comparable(serial.records)}
        assert all(by_task[(r["path"], r["method"], r["seed"])] == r for r in comparable(partial.records))
        assert pool.submit(int, "7").result() == 7


# -- executors --------------------------------------------------------------------------------
@pytest.mark.slow
def test_a_process_pool_gives_the_serial_records_bit_for_bit(serial: Study) -> None:
    """ProcessPoolExecutor(2) (spawned workers): the same records, failures included, in the same order, apart from times."""
    paths = [pr.paper.line_path(), pr.paper.circle_path(), far_path()]
    with spawn_pool() as pool:
        pooled = pr.study(None, paths, methods=METHODS, seeds=SEEDS, ga_options=TINY, executor=pool)
    assert comparable(pooled.records) == comparable(serial.records)
    assert pooled.meta["executor"] == "ProcessPoolExecutor"


def test_a_thread_pool_gives_the_serial_records(serial: Study) -> None:
    """ThreadPoolExecutor(2): each thread plans on its own copy of the robot, so the records are the serial run's."""
    paths = [pr.paper.line_path(), pr.paper.circle_path(), far_path()]
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = pr.study(None, paths, methods=METHODS, seeds=SEEDS, ga_options=TINY, executor=pool)
    assert comparable(threaded.records) == comparable(serial.records)


@pytest.mark.slow
def test_a_robot_built_without_a_urdf_travels_pickled() -> None:
    """A PlanarRobot.from_model arm (no URDF text) gives the same records on a pool as serially."""
    model = pin.buildModelFromUrdf(str(default_urdf_path()))
    arm = pr.PlanarRobot.from_model(model, tip="tool0", tip_offset=(0.05, 0.0, 0.0))
    assert arm.urdf_xml is None
    args = {"methods": ("gps",), "seeds": [0, 1], "ga_options": TINY}
    here = pr.study(arm, pr.paper.line_path(), **args)
    with spawn_pool() as pool:
        there = pr.study(arm, pr.paper.line_path(), executor=pool, **args)
    assert comparable(there.records) == comparable(here.records) and all(r["success"] for r in here.records)


# -- command line -----------------------------------------------------------------------------
def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "planar_redundant", "study", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)


TINY_FLAGS = ["--population", "20", "--generations", "10", "--quiet"]


@pytest.mark.slow
def test_cli_study_prints_the_table_and_writes_its_files(tmp_path: Path) -> None:
    """`study --seeds 0:2 --methods ga,gps --path line --path FILE.csv --workers 2`: exit 0, the summary on stdout, and
    study.csv / .json / .md / .png in --out with one row per plan (the CSV path named by its file)."""
    points = tmp_path / "arc.csv"
    points.write_text("x,y\n0.6,0.3\n0.55,0.4\n0.5,0.5\n")
    proc = run_cli("--seeds", "0:2", "--methods", "ga,gps", "--path", "line", "--path", str(points), "--workers", "2", *TINY_FLAGS,
                   "--out", "out", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "| path | method | formulation | plans | success |" in proc.stdout and "| arc | gps | sequential | 2 | 100 % |" in proc.stdout
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["study.csv", "study.json", "study.md", "study.png"]
    loaded = Study.load(tmp_path / "out" / "study.json")
    assert [(r["path"], r["method"], r["seed"]) for r in loaded.records] == [
        (p, m, s) for p in ("line", "arc") for m in ("ga", "gps") for s in (0, 1)]


def test_cli_study_reads_a_csv_headed_by_the_arms_plane_axes_as_plan_does(tmp_path: Path) -> None:
    """An arm in the world XZ plane: `study --path xz.csv` with the header `x,z` (which `plan` accepts) plans
    the file's via points, the same path as `plan` reads."""
    urdf = tmp_path / "arm_xz.urdf"
    urdf.write_text(planar_chain_urdf([0.3, 0.25, 0.2, 0.15], axis=(0, 1, 0), name="arm_xz"))
    points = tmp_path / "xz.csv"
    points.write_text("x,z\n0.6,0.1\n0.5,0.4\n0.3,0.6\n0.2,0.8\n")
    proc = run_cli("--urdf", str(urdf), "--path", str(points), "--seeds", "0", "--methods", "ga", *TINY_FLAGS,
                   "--out", "out", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (record,) = Study.load(tmp_path / "out" / "study.json").records
    assert record["path"] == "xz" and not record["error"]
    # The same reader as plan's, with the plane's axes: the file's points, in order, at arc-length times.
    arm = pr.PlanarRobot.from_urdf(urdf)
    path = study_command._study_path(str(points), 2.0, arm)
    expected = pr.paths.from_points([[0.6, 0.1], [0.5, 0.4], [0.3, 0.6], [0.2, 0.8]], 2.0, name="xz")
    np.testing.assert_array_equal(path.points, expected.points)
    np.testing.assert_array_equal(path.times, expected.times)


@pytest.mark.parametrize(("args", "match"), [
    (["--seeds", "3:1"], r"argument --seeds: '3:1': expected a:b"),
    (["--seeds", "x"], r"argument --seeds: 'x': expected a:b"),
    (["--methods", "ga,fast"], r"argument --methods: 'fast': expected a comma list of"),
    (["--workers", "0"], r"--workers 0: expected a number of processes >= 1"),
    (["--workers", "2", "--scheduler", "tcp://x:1"], r"argument --scheduler: not allowed with argument --workers"),
    (["--path", "missing.csv"], r"--path 'missing.csv': expected 'line', 'circle' or an existing CSV file"),
])
def test_cli_study_bad_input_is_one_line_on_stderr_and_exit_2(tmp_path: Path, args: list[str], match: str) -> None:
    """Bad --seeds, --methods, --workers, conflicting flags or a missing CSV: exit 2, one stderr line, nothing written."""
    seeds = [] if "--seeds" in args else ["--seeds", "0"]
    proc = run_cli(*args, *seeds, "--quiet", "--out", "out", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("planar-redundant study: error: "), proc.stderr
    assert re.search(match, lines[0]), lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_cli_study_ctrl_c_writes_the_finished_plans_and_exits_130(tmp_path: Path) -> None:
    """A terminal's Ctrl-C (SIGINT to the whole process group, workers included) during `study --workers 2`:
    exit 130, one line on stderr (no worker traceback), and study.json / study.csv holding the plans finished so far."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]), MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "planar_redundant", "study", "--seeds", "0:2000", "--methods", "gps", "--path", "line", "--workers", "2",
           *TINY_FLAGS, "--out", "out"]
    # A new process group, as a terminal gives a command; SIGINT restored in case this shell ignores it.
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().startswith("study: 2000 plans")
        time.sleep(4.0)
        os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    lines = stderr.splitlines()
    assert len(lines) == 1 and re.fullmatch(r"planar-redundant study: interrupted: the \d+ of 2000 plans finished so far are in out/study.csv",
                                            lines[0]), stderr
    partial = Study.load(tmp_path / "out" / "study.json")
    assert partial.interrupted and partial.total == 2000 and len(partial.records) < 2000
    assert f"the {len(partial.records)} of 2000 plans" in lines[0]
    with open(tmp_path / "out" / "study.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == len(partial.records)
    assert [r["seed"] for r in partial.records] == sorted(r["seed"] for r in partial.records)


def test_cli_study_refuses_an_unreachable_scheduler(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--scheduler at an address where no scheduler listens: exit 2 with one line naming the address."""
    capsys.readouterr()
    code = cli.main(["study", "--seeds", "0", "--methods", "ga", "--scheduler", "tcp://127.0.0.1:9", "--quiet", "--out", str(tmp_path / "o")])
    assert code == 2 and not (tmp_path / "o").exists()
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("planar-redundant study: ") and "tcp://127.0.0.1:9" in lines[0], lines


# -- Dask ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def dask_cluster():
    """A real Dask LocalCluster: two worker processes, one thread each; closed after this module's Dask tests."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        yield cluster
    finally:
        cluster.close()


@pytest.mark.slow
def test_a_dask_local_cluster_gives_the_serial_records_bit_for_bit(serial: Study, dask_cluster: Any) -> None:
    """distributed.Client(cluster).get_executor() with two worker processes: the serial run's records, failures included."""
    from distributed import Client

    paths = [pr.paper.line_path(), pr.paper.circle_path(), far_path()]
    with Client(dask_cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        on_dask = pr.study(None, paths, methods=METHODS, seeds=SEEDS, ga_options=TINY, executor=client.get_executor())
    assert comparable(on_dask.records) == comparable(serial.records)
    assert on_dask.meta["executor"] == "ClientExecutor"


@pytest.mark.slow
def test_cli_study_on_a_dask_scheduler_writes_the_serial_records(dask_cluster: Any, tmp_path: Path) -> None:
    """`study --scheduler ADDRESS`: the records in study.json equal those of the same study run serially."""
    code = cli.main(["study", "--seeds", "0:2", "--methods", "gps", "--path", "line", "--scheduler", dask_cluster.scheduler_address,
                     *TINY_FLAGS, "--out", str(tmp_path / "out")])
    assert code == 0
    written = Study.load(tmp_path / "out" / "study.json")
    ga = dataclasses.replace(pr.planner.DEFAULT_GA_OPTIONS, population_size=20, max_generations=10)  # what --population / --generations give
    here = pr.study(None, pr.paper.line_path(), methods="gps", seeds=[0, 1], ga_options=ga)
    assert comparable(written.records) == comparable(here.records)
    assert np.all([r["success"] for r in written.records])
