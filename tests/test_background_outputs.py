"""Figures rendered in a background process (planar_redundant.viz.background): the same files, and no process left behind."""

from __future__ import annotations

import glob
import os
import re
import signal
import time
from pathlib import Path

import pytest
from test_cli_signals import KEPT, QUICK, descendants, finish, running, staging_dirs, start

import planar_redundant as pr
from planar_redundant.viz import background
from planar_redundant.viz.background import BackgroundOutputError, OutputProcess, render


@pytest.fixture(scope="module")
def small_plan() -> tuple[pr.PlanarRobot, pr.Plan]:
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(n=5), q_init=pr.paper.Q_INIT, seed=0,
                   ga_options=pr.optim.GAOptions(population_size=20, max_generations=10))
    return robot, plan


def gone(pid: int) -> bool:
    """The process has exited and been reaped (no zombie left either)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return not running(pid) and not Path(f"/proc/{pid}").exists()


def test_the_background_figures_are_the_in_process_figures(small_plan: tuple[pr.PlanarRobot, pr.Plan], tmp_path: Path) -> None:
    """Same file names, same PNG bytes as pr.plots rendering in this process; the process has exited after wait()."""
    robot, plan = small_plan
    with OutputProcess("figures") as figures:
        pid = figures.pid
        assert pid is not None
        figures.submit(robot, plan, tmp_path / "background")
        figures.wait(timeout=300)
    assert gone(pid)
    render("figures", robot, plan, tmp_path / "here", {})
    here = {p.name: p.read_bytes() for p in (tmp_path / "here").iterdir()}
    there = {p.name: p.read_bytes() for p in (tmp_path / "background").iterdir()}
    assert sorted(here) == sorted(there) and len(here) == 4
    assert all(name.endswith(".png") for name in here)
    assert here == there


def test_closing_without_a_job_ends_the_process() -> None:
    process = OutputProcess("figures")
    pid = process.pid
    assert pid is not None and running(pid)
    process.close()
    assert gone(pid)
    process.close()  # idempotent


def test_an_error_in_the_block_ends_the_process(small_plan: tuple[pr.PlanarRobot, pr.Plan], tmp_path: Path) -> None:
    """Leaving the block by an exception (here after the job was handed over) ends the process at once."""
    robot, plan = small_plan
    with pytest.raises(RuntimeError, match="boom"), OutputProcess("figures") as figures:
        pid = figures.pid
        assert pid is not None
        figures.submit(robot, plan, tmp_path / "figures")
        raise RuntimeError("boom")
    assert gone(pid)


def test_a_failing_render_is_reported_with_the_childs_traceback(small_plan: tuple[pr.PlanarRobot, pr.Plan], tmp_path: Path) -> None:
    robot, _ = small_plan
    with OutputProcess("figures") as figures, pytest.raises(BackgroundOutputError, match=r"status 1.*Traceback"):
        figures.submit(robot, "not a plan", tmp_path / "figures")
        figures.wait(timeout=300)
    assert not (tmp_path / "figures").exists()


def test_a_bad_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="kind='svg'"):
        OutputProcess("svg")


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_the_figures_ends_the_figures_process(tmp_path: Path, signum: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """plan with figures: its figures process runs during the search; a signal after the search ends it too."""
    monkeypatch.setenv(background.ENV, "1")  # whatever the machine's load
    out = tmp_path / "out"
    proc = start(*QUICK, "--out", str(out), cwd=tmp_path)
    seen: set[int] = set()
    try:
        deadline = time.monotonic() + 120
        while not glob.glob(str(tmp_path / ".out.*.partial" / "plan.json")) and time.monotonic() < deadline and proc.poll() is None:
            seen.update(descendants(proc.pid))
            time.sleep(0.005)
        seen.update(descendants(proc.pid))
        assert proc.poll() is None, "the run ended before the figures were written"
        assert seen, "no figures process was started"
        proc.send_signal(signum)
    finally:
        _, err = finish(proc)
    assert proc.returncode == 128 + signum, err
    assert "while writing the figures and HTML: kept the finished plan" in err
    assert sorted(p.name for p in out.iterdir()) == KEPT
    assert staging_dirs(out) == []
    assert all(gone(pid) for pid in seen), [pid for pid in seen if not gone(pid)]


def test_a_plan_with_figures_leaves_no_process_and_writes_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(background.ENV, "1")
    out = tmp_path / "out"
    proc = start(*QUICK, "--no-html", "--out", str(out), cwd=tmp_path)
    seen: set[int] = set()
    try:
        while proc.poll() is None:
            seen.update(descendants(proc.pid))
            time.sleep(0.005)
    finally:
        _, err = finish(proc)
    assert proc.returncode == 0, err
    assert seen and all(gone(pid) for pid in seen)
    assert sorted(p.suffix for p in (out / "figures").iterdir()) == [".png"] * 4


def test_without_a_background_process_the_figures_render_at_wait(small_plan: tuple[pr.PlanarRobot, pr.Plan], tmp_path: Path) -> None:
    robot, plan = small_plan
    with OutputProcess("figures", background=False) as figures:
        assert figures.pid is None
        figures.submit(robot, plan, tmp_path / "inline")
        assert not (tmp_path / "inline").exists()  # nothing before wait()
        figures.wait()
    render("figures", robot, plan, tmp_path / "here", {})
    assert {p.name: p.read_bytes() for p in (tmp_path / "inline").iterdir()} == {
        p.name: p.read_bytes() for p in (tmp_path / "here").iterdir()
    }


def test_the_environment_forces_or_forbids_the_background(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(background.ENV, "1")
    assert background.worthwhile()
    monkeypatch.setenv(background.ENV, "0")
    assert not background.worthwhile()
    monkeypatch.delenv(background.ENV)
    monkeypatch.setattr(os, "getloadavg", lambda: (7.9, 7.0, 6.0))
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1})
    assert not background.worthwhile()  # two cores, both busy
    monkeypatch.setattr(os, "getloadavg", lambda: (0.4, 0.5, 0.5))
    assert background.worthwhile()  # one idle
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0})
    assert not background.worthwhile()  # one core: nothing to overlap on


def test_a_write_error_in_the_background_is_the_parents_output_error(small_plan: tuple[pr.PlanarRobot, pr.Plan], tmp_path: Path) -> None:
    """The background process cannot write (a file where its directory should be): the parent raises the
    same pr.OutputError (exit 2 in the CLI), not a BackgroundOutputError (a bug, exit 1); nothing is written."""
    robot, plan = small_plan
    (tmp_path / "file").write_text("in the way")
    with OutputProcess("figures") as figures, pytest.raises(pr.OutputError) as info:
        figures.submit(robot, plan, tmp_path / "file" / "figures")
        figures.wait(timeout=300)
    blocked = str(tmp_path / "file")
    assert re.fullmatch(rf"cannot write '{re.escape(blocked)}/figures/\w+\.png': '{re.escape(blocked)}' is not a directory", str(info.value))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
