"""The ``planar-redundant`` command line, run as a user runs it: ``python -m planar_redundant`` in a sub-process.

Exit status 0 on success; 2 with exactly one line on stderr (no traceback) on bad input,
with ``--out`` left byte for byte as it was; 3 for a plan written that is not a success;
130 on Ctrl-C with the best plan so far written and marked interrupted. Pipes, full
disks and other signals: tests/test_cli_signals.py.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.cli import commands as cli
from planar_redundant.cli import io as cli_io

ROOT = Path(__file__).resolve().parent.parent
#: A plan run that takes about a second: small GA, pattern search to the end.
FAST = ["--population", "20", "--generations", "5", "--quiet"]

NOT_PLANAR_URDF = """<?xml version="1.0"?>
<robot name="twisted">
  <link name="base_link"/><link name="link_1"/><link name="link_2"/><link name="tool0"/>
  <joint name="joint_1" type="revolute"><parent link="base_link"/><child link="link_1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="joint_2" type="revolute"><parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.4 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool0_joint" type="fixed"><parent link="link_2"/><child link="tool0"/><origin xyz="0 0.3 0"/></joint>
</robot>
"""



def user_mask(plan: pr.Plan) -> np.ndarray:
    """The via points the user gave (not those inserted for the deviation bound)."""
    return np.ones(plan.path.n, dtype=bool) if plan.inserted is None else ~plan.inserted


def user_points(plan: pr.Plan) -> np.ndarray:
    return plan.path.points[user_mask(plan)]

def run(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``python -m planar_redundant ARGS`` with this checkout importable."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "planar_redundant", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def snapshot(directory: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file and directory below ``directory`` (directories map to "dir")."""
    return {
        str(p.relative_to(directory)): "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(directory.rglob("*"))
    }


@pytest.fixture
def inputs(tmp_path: Path) -> Path:
    """A directory of bad inputs: malformed and non-planar URDFs, bad CSVs."""
    d = tmp_path / "inputs"
    d.mkdir()
    (d / "malformed.urdf").write_text('<robot name="x"><link name="a"></robot>\n')
    (d / "twisted.urdf").write_text(NOT_PLANAR_URDF)
    (d / "bad.csv").write_text("x,y\n0.5,0.5\n0.6,zero\n0.7,0.5\n")
    (d / "four.csv").write_text("0.5,0.5,0,1\n0.6,0.5,0,1\n")
    (d / "nan.csv").write_text("0.5,0.5\nnan,0.5\n")
    (d / "one.csv").write_text("x,y\n0.5,0.5\n")
    (d / "typo.csv").write_text("0.5,O.2\n0.6,0.3\n0.7,0.4\n")
    (d / "names.csv").write_text("a,b\n0.5,0.2\n0.6,0.3\n")
    return d


@pytest.fixture
def existing_out(tmp_path: Path) -> Path:
    """An --out directory that already holds results of an earlier run."""
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    (out / "plan.json").write_text('{"earlier": "run"}\n')
    (out / "playback.html").write_text('<html><div id="meshcat-pane">earlier</div></html>\n')
    (out / "figures" / "line_gps_smooth_motion.png").write_bytes(b"\x89PNG earlier")  # named as ours are
    (out / "notes.txt").write_text("the user's own file\n")
    return out


# -- help --------------------------------------------------------------------------------------
HELP_COMMANDS = ["", "reproduce", "plan", "show", "info", "study", "warm-up", "studio"]


def test_the_help_sweep_covers_every_sub_command() -> None:
    """The parametrisation below is the parser's own list of sub-commands, and the top help names them all."""
    import argparse

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert sorted(sub.choices) == sorted(c for c in HELP_COMMANDS if c)
    usage = parser.format_help()
    assert all(name in usage.split("\n\n")[0] for name in sub.choices), usage


@pytest.mark.parametrize("command", HELP_COMMANDS, ids=lambda c: c or "top")
def test_help_works_for_every_sub_command(command: str, tmp_path: Path) -> None:
    """--help exits 0 and prints the usage of the (sub-)command."""
    result = run(*([command] if command else []), "--help", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert f"usage: planar-redundant {command}".strip() in result.stdout
    assert result.stderr == ""


# -- plan: success -----------------------------------------------------------------------------
def test_small_plan_writes_files_that_load(tmp_path: Path) -> None:
    """A small GA + GPS run on the paper's circle exits 0, is quiet off a terminal, and writes a plan, figures and playback."""
    out = tmp_path / "out"
    result = run("plan", "--path", "circle", "--method", "gps", "--seed", "0", *FAST, "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress bar when stderr is not a terminal
    plan = pr.Plan.load(out / "plan.json")
    assert plan.method == "gps" and plan.success and not plan.interrupted
    # `--path circle` alone is the paper's circle (plus the via points inserted for the 1 mm deviation bound)
    assert pr.paths.Path(user_points(plan), plan.path.times[user_mask(plan)], "circle") == pr.paper.circle_path()
    assert plan.weights == pr.paper.CIRCLE_WEIGHTS.as_tuple()
    np.testing.assert_allclose(plan.q_init, pr.paper.Q_INIT)
    assert plan.errors.max() < 1e-9
    run_record = json.loads((out / "run.json").read_text())
    assert run_record["tip"] == "tool0" and run_record["urdf"] is None
    assert (out / "playback.html").stat().st_size > 1000
    figures = list((out / "figures").iterdir())
    assert any(f.suffix == ".png" for f in figures) and not any(f.suffix == ".svg" for f in figures)  # plan: PNG only
    assert any(f.name.endswith("_motion.png") for f in figures)
    assert not list(tmp_path.glob(".out.*")), "the staging directory is removed"


def test_plan_from_csv_with_header_on_a_urdf_in_the_xz_plane(tmp_path: Path) -> None:
    """--path points.csv and --urdf of a generated 4-link arm moving in the world XZ plane."""
    urdf = tmp_path / "arm_xz.urdf"
    urdf.write_text(pr.urdf.planar_chain_urdf([0.3, 0.25, 0.2, 0.15], axis=(0, 1, 0), name="arm_xz"))
    points = tmp_path / "points.csv"
    points.write_text("x,y\n# a zig-zag\n0.5,0.2\n0.55,0.3\n0.5,0.4\n\n0.55,0.5\n")
    out = tmp_path / "out"
    result = run("plan", "--urdf", str(urdf), "--path", str(points), "--duration", "2", *FAST, "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    plan = pr.Plan.load(out / "plan.json")
    np.testing.assert_array_equal(user_points(plan), [[0.5, 0.2], [0.55, 0.3], [0.5, 0.4], [0.55, 0.5]])
    assert plan.path.duration == 2.0 and plan.joint_names == ["joint_1", "joint_2", "joint_3", "joint_4"]
    assert plan.errors.max() < 1e-9
    assert json.loads((out / "run.json").read_text())["urdf"] == str(urdf.resolve())


def test_plan_options_reach_the_optimizers(tmp_path: Path) -> None:
    """GA flags change the GA's budget (3 generations of at most 20 evaluations per via point) and the paper's defaults."""
    out = tmp_path / "out"
    result = run("plan", "--path", "line", "--points", "5", "--method", "ga", "--population", "20", "--generations", "3",
                 "--elite-count", "1", "--crossover-fraction", "0.5", "--weights", "0.7", "0.1", "0.1", "0.1",
                 "--q-init", "60", "-30", "-30", "--quiet", "--out", str(out), cwd=tmp_path)
    # The GA alone does not reach the tolerance: the files are written, the exit status says "not a success".
    assert result.returncode == cli.EXIT_NOT_SUCCESS == 3, result.stderr
    plan = pr.Plan.load(out / "plan.json")
    assert plan.weights == (0.7, 0.1, 0.1, 0.1) and plan.path.n == 5
    np.testing.assert_allclose(plan.q_init, np.deg2rad([60, -30, -30]))  # --q-init is in degrees, plan.json in rad
    (ga_stage,) = plan.stages
    assert ga_stage.nit == 5 * 3 and 0 < ga_stage.nfev <= 5 * 20 * (3 + 1)
    assert "note: not a success (exit status 3)" in result.stdout and "--method gps" in result.stdout
    assert (out / "playback.html").is_file() and (out / "figures").is_dir()


def test_a_plan_that_meets_the_tolerance_exits_0_and_one_that_misses_it_exits_3(tmp_path: Path) -> None:
    """Exit status for scripts: the same gps run is a success at --tolerance 1e-9 (0) and not at 1e-30 (3); both write plan.json."""
    common = ["plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html"]
    ok = run(*common, "--out", str(tmp_path / "ok"), cwd=tmp_path)
    strict = run(*common, "--tolerance", "1e-30", "--out", str(tmp_path / "strict"), cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert strict.returncode == 3, strict.stderr
    assert pr.Plan.load(tmp_path / "ok" / "plan.json").success
    assert not pr.Plan.load(tmp_path / "strict" / "plan.json").success
    assert "not a success" in strict.stdout and "not a success" not in ok.stdout


def test_no_figures_and_no_html_skip_them(tmp_path: Path) -> None:
    """--no-figures --no-html: plan.json and run.json only, and the summary says so."""
    out = tmp_path / "out"
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "run.json", "trajectory.csv", "trajectory.json"]
    assert result.stdout.splitlines()[-1].endswith("/: plan.json, run.json, trajectory.csv, trajectory.json")


def test_stage_lines_say_why_each_stage_stopped_in_words(tmp_path: Path) -> None:
    """The stage lines name the reasons (and the flags to change them), not the optimizers' exit flag numbers."""
    out = tmp_path / "out"
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    ga_line = next(line for line in result.stdout.splitlines() if line.startswith("  ga "))
    gps_line = next(line for line in result.stdout.splitlines() if line.startswith("  gps "))
    assert "exit flag" not in result.stdout
    assert "one GA per via point (4): 4 ran all --generations" in ga_line  # 5 generations cannot converge
    assert "one search per via point (4):" in gps_line and "--mesh-tolerance" in gps_line


# -- bad input ---------------------------------------------------------------------------------
BAD_INPUTS = {
    "missing URDF": (["--urdf", "{inputs}/absent.urdf", "--path", "line"], "not found"),
    "malformed URDF": (["--urdf", "{inputs}/malformed.urdf", "--path", "line"], "malformed XML"),
    "non-planar URDF": (["--urdf", "{inputs}/twisted.urdf", "--path", "line"], "parallel"),
    "unknown tip": (["--tip", "hand", "--path", "line"], "'hand'"),
    "unreachable path": (["--path", "circle", "--center", "2", "2"], "outside the workspace"),
    "negative radius": (["--path", "circle", "--radius", "-0.1"], "--radius"),
    "one via point": (["--path", "line", "--points", "1"], "at least 2"),
    "NaN coordinate": (["--path", "line", "--start", "nan", "0.4"], "finite"),
    "not a number": (["--path", "line", "--duration", "soon"], "--duration"),
    "zero duration": (["--path", "line", "--duration", "0"], "--duration"),
    "bad CSV value": (["--path", "{inputs}/bad.csv"], "bad.csv line 3"),
    "CSV with 4 columns": (["--path", "{inputs}/four.csv"], "line 1"),
    "CSV with NaN": (["--path", "{inputs}/nan.csv"], "line 2"),
    "CSV with one point": (["--path", "{inputs}/one.csv"], "at least 2"),
    "missing CSV": (["--path", "{inputs}/absent.csv"], "absent.csv"),
    "unknown method": (["--path", "line", "--method", "simplex"], "invalid choice"),
    "flag of another path": (["--path", "line", "--radius", "0.2"], "--radius does not apply"),
    "weights not summing to 1": (["--path", "line", "--weights", "0.5", "0.5", "0.5", "0.5"], "sum"),
    "crossover rate 1.2": (["--path", "line", "--crossover-fraction", "1.2"], "--crossover-fraction: expected a fraction in [0, 1]"),
    "elite count >= population": (["--path", "line", "--population", "4", "--elite-count", "4"], "--elite-count 4 must be below --population 4"),
    "default elite count >= population": (["--path", "line", "--population", "1"], "--elite-count 2 (the default"),
    "negative seed": (["--path", "line", "--seed", "-1"], "argument --seed: expected an integer >= 0, got '-1'"),
    "zero generations": (["--path", "line", "--generations", "0"], "argument --generations: expected an integer >= 1"),
    "q-init of the wrong length": (["--path", "line", "--q-init", "60", "-30"], "--q-init: expected 3 values, one per joint (joint_1 [deg]"),
    "q-init outside the limits": (["--path", "line", "--q-init", "270", "0", "0"], "--q-init: joint_1 = 270 deg is outside its limits [-180, 180] deg"),
    "CSV typo in the first number": (["--path", "{inputs}/typo.csv"], "typo.csv line 1, field 2: 'O.2' is not a number"),
    "CSV header of other names": (["--path", "{inputs}/names.csv"], "names.csv line 1: header 'a,b' does not name the columns"),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS), ids=list(BAD_INPUTS))
def test_bad_input_exits_2_with_one_line_and_leaves_out_untouched(case: str, inputs: Path, existing_out: Path) -> None:
    """Every kind of bad input: status 2, exactly one stderr line naming the problem, no traceback, --out unchanged."""
    args, expected = BAD_INPUTS[case]
    before = snapshot(existing_out)
    result = run("plan", *[a.format(inputs=inputs) for a in args], "--quiet", "--out", str(existing_out), cwd=existing_out.parent)
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert lines[0].startswith("planar-redundant plan: error: ")
    assert expected in lines[0]
    assert snapshot(existing_out) == before
    assert sorted(p.name for p in existing_out.parent.iterdir()) == ["inputs", "out"], "no staging directory left behind"


@pytest.mark.parametrize("command", [["info", "{inputs}/malformed.urdf"], ["info", "{inputs}/twisted.urdf"], ["show", "{inputs}/bad.csv"],
                                     ["reproduce"]], ids=["info malformed", "info non-planar", "show non-plan", "reproduce no --out"])
def test_other_commands_report_bad_input_on_one_line(command: list[str], inputs: Path) -> None:
    """info, show and reproduce follow the same rule: status 2 and one line."""
    result = run(*[c.format(inputs=inputs) for c in command], cwd=inputs)
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.splitlines()) == 1 and "Traceback" not in result.stderr


def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    """--out naming an existing file: status 2, the file untouched."""
    target = tmp_path / "results"
    target.write_text("keep me")
    result = run("plan", "--path", "line", *FAST, "--out", str(target), cwd=tmp_path)
    assert result.returncode == 2 and "not a directory" in result.stderr
    assert target.read_text() == "keep me"


def test_a_failure_while_writing_leaves_out_untouched(existing_out: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """A bug after planning (here in the HTML export): status 1, traceback and hint, --out byte-identical, no staging left."""
    import planar_redundant.viz

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("export exploded")

    monkeypatch.setattr(planar_redundant.viz, "export_html", broken)
    before = snapshot(existing_out)
    code = cli.main(["plan", "--path", "line", "--points", "4", *FAST, "--out", str(existing_out)])
    err = capsys.readouterr().err
    assert code == 1
    assert "Traceback" in err and "export exploded" in err and "bug" in err
    assert snapshot(existing_out) == before
    assert sorted(p.name for p in existing_out.parent.iterdir()) == ["out"]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX resource limits")
def test_a_write_error_exits_2_with_one_line_naming_the_file_in_out(existing_out: Path) -> None:
    """A file too large for the process's limit (EFBIG: the disk-full case, reproducible): exit 2, one line on
    stderr naming the file in --out (not the staging directory) and the OS's reason, no traceback; --out as it
    was, no staging directory left."""
    import resource

    def limit_file_size() -> None:  # in the child: as `trap '' XFSZ; ulimit -f 100`
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (100 * 1024, 100 * 1024))

    before = snapshot(existing_out)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    result = subprocess.run(
        [sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--points", "4", *FAST, "--rate", "2000",
         "--no-figures", "--no-html", "--out", "out"],
        cwd=existing_out.parent, env=env, capture_output=True, text=True, timeout=300, preexec_fn=limit_file_size,
    )
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert re.fullmatch(r"planar-redundant plan: error: cannot write 'out/trajectory\.(csv|json)': File too large", lines[0])
    assert snapshot(existing_out) == before
    assert sorted(p.name for p in existing_out.parent.iterdir()) == ["out"]


def test_successful_run_replaces_its_own_outputs_as_a_whole_and_keeps_the_users_files(existing_out: Path) -> None:
    """On success, plan.json and playback.html are replaced and figures/ is the new run's only (the earlier
    run's figure is gone); the user's own file stays."""
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--out", str(existing_out), cwd=existing_out.parent)
    assert result.returncode == 0, result.stderr
    assert len(user_points(pr.Plan.load(existing_out / "plan.json"))) == 4
    assert (existing_out / "notes.txt").read_text() == "the user's own file\n"
    figures = sorted(p.name for p in (existing_out / "figures").iterdir())
    assert figures and all(name.startswith("line_") for name in figures), figures
    assert (existing_out / "figures" / "line_gps_smooth_motion.png").read_bytes() != b"\x89PNG earlier"
    assert "earlier" not in (existing_out / "playback.html").read_text()
    assert sorted(p.name for p in existing_out.parent.iterdir()) == ["out"]


def test_a_run_without_figures_or_html_removes_the_earlier_ones(existing_out: Path) -> None:
    """--no-figures --no-html into an --out of an earlier run: its figures/ and playback.html (another plan's)
    are removed, the user's file stays, a user's directory named like an output file is not touched."""
    (existing_out / "trajectory.csv").mkdir()  # not the kind of entry plan writes there: the user's
    (existing_out / "trajectory.csv" / "mine.txt").write_text("mine")
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", "out",
                 cwd=existing_out.parent)
    assert result.returncode == 2 and "in the way" in result.stderr  # plan refuses to write over it, as before
    (existing_out / "trajectory.csv" / "mine.txt").unlink()
    (existing_out / "trajectory.csv").rmdir()
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", "out",
                 cwd=existing_out.parent)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in existing_out.iterdir()) == [
        "notes.txt", "plan.json", "run.json", "trajectory.csv", "trajectory.json"]
    assert sorted(p.name for p in existing_out.parent.iterdir()) == ["out"]


def test_a_users_own_figures_directory_is_kept_where_no_run_wrote_before(tmp_path: Path) -> None:
    """--out into a directory this command never wrote (no plan.json, run.json ...): the user's figures/ and
    playback.html there are theirs, and stay, files and all."""
    out = tmp_path / "mine"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "sketch.png").write_bytes(b"not ours")
    (out / "playback.html").write_text("my page")
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", str(out),
                 cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (out / "figures" / "sketch.png").read_bytes() == b"not ours"
    assert (out / "playback.html").read_text() == "my page"
    assert (out / "plan.json").is_file()
    # Runs with figures merge theirs into the user's figures/; a later one without removes its own only.
    for _ in range(2):
        result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-html", "--out", str(out), cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        names = sorted(p.name for p in (out / "figures").iterdir())
        assert "sketch.png" in names and any(n.startswith("line_") for n in names), names
    (out / "figures" / "notes.txt").write_text("mine")
    result = run("plan", "--path", "line", "--points", "4", *FAST, "--no-figures", "--no-html", "--out", str(out),
                 cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["notes.txt", "sketch.png"]  # ours gone
    assert (out / "playback.html").read_text() == "my page"  # not a playback page: the user's


def test_staged_output_replaces_owned_outputs_only_when_files_are_moved_in(tmp_path: Path) -> None:
    """cli.io.staged_output(owned=...): an interrupted block that kept files replaces the owned outputs (the
    unfinished figures/ is removed); one that kept nothing leaves --out as it was; a symbolic link is kept."""
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "line_ga_configuration.png").write_bytes(b"old")
    (out / "playback.html").write_text('<div id="meshcat-pane"></div>')
    (out / "plan.json").write_text("old")  # the record of an earlier run: its figures/ and page are its own
    (tmp_path / "elsewhere").mkdir()
    (out / "linked").symlink_to(tmp_path / "elsewhere")
    owned = ("plan.json", "figures/", "playback.html", "linked/")
    before = snapshot(out)
    with pytest.raises(KeyboardInterrupt), cli_io.staged_output(out, keep_on_interrupt=("plan.json",), owned=owned) as tmp:
        (tmp / "figures").mkdir()
        (tmp / "figures" / "half.png").write_bytes(b"unfinished")
        raise KeyboardInterrupt
    assert snapshot(out) == before  # nothing kept: nothing replaced
    kept: list[str] = []
    with pytest.raises(KeyboardInterrupt), cli_io.staged_output(out, keep_on_interrupt=("plan.json",), kept=kept, owned=owned) as tmp:
        (tmp / "plan.json").write_text("new")
        (tmp / "figures").mkdir()
        (tmp / "figures" / "half.png").write_bytes(b"unfinished")
        raise KeyboardInterrupt
    assert kept == ["plan.json"]
    assert sorted(p.name for p in out.iterdir()) == ["linked", "plan.json"]
    assert (out / "linked").is_symlink() and (tmp_path / "elsewhere").is_dir()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere", "out"]  # no staging directory left




# -- Ctrl-C ------------------------------------------------------------------------------------
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_during_the_search_writes_the_best_plan_marked_interrupted(tmp_path: Path) -> None:
    """SIGINT during a long GA: status 130, plan.json complete, loadable and marked interrupted."""
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--formulation", "trajectory",
           "--generations", "1000000", "--stall-generations", "1000000", "--quiet", "--out", str(out)]
    # A shell's background job may inherit SIGINT ignored: restore the default so Python installs its handler.
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().startswith("planning line")  # printed just before the search starts
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
    plan = pr.Plan.load(out / "plan.json")
    assert plan.interrupted and not plan.success
    assert plan.q.shape == (20, 3) and np.all(np.isfinite(plan.q))
    assert not list(out.glob(".*.tmp"))


# -- progress on a terminal --------------------------------------------------------------------
@pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals")
def test_progress_bar_is_drawn_on_a_terminal(tmp_path: Path) -> None:
    """With stderr on a (pseudo-)terminal, the bar shows generations and best F; --quiet silences it."""
    import pty

    seen = {}
    for quiet in (False, True):
        master, slave = pty.openpty()
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        cmd = [sys.executable, "-m", "planar_redundant", "plan", "--path", "line", "--points", "4", "--population", "20",
               "--generations", "30", "--out", str(tmp_path / f"out{quiet}")] + (["--quiet"] if quiet else [])
        proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=slave)
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        proc.wait(timeout=120)
        os.close(master)
        assert proc.returncode == 0
        seen[quiet] = b"".join(chunks).decode(errors="replace")
    assert "gen" in seen[False] and "best F" in seen[False] and "\r" in seen[False]
    assert seen[True].strip() == ""


# -- info and show -----------------------------------------------------------------------------
def test_info_prints_joints_limits_plane_tips_and_reach(tmp_path: Path) -> None:
    """info on the shipped arm names its joints, the plane normal, the tip and the 0..1 m reach."""
    result = run("info", str(ROOT / "urdf" / "planar_3r.urdf"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    for expected in ("joint_1", "joint_2", "joint_3", "revolute", "-180.0, 180.0", "normal (0, 0, 1)", "tool0", "0 m <= r <= 1 m"):
        assert expected in result.stdout, expected


def test_info_lists_every_tip_candidate_of_a_tree(tmp_path: Path) -> None:
    """A tree with two leaves: both are listed; the planar one gets a plane and a reach, the other the reason."""
    result = run("info", str(ROOT / "tests" / "data" / "branching.urdf"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "tip_a, tip_b" in result.stdout
    assert "tip tip_a: planar chain" in result.stdout and "tip tip_b: not usable" in result.stdout


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_show_prints_the_url_and_closes_the_server_on_ctrl_c(tmp_path: Path) -> None:
    """show: a meshcat URL on stdout, looping playback, Ctrl-C -> status 0 and nothing listening any more."""
    import socket
    import urllib.parse

    out = tmp_path / "out"
    assert run("plan", "--path", "line", "--points", "4", *FAST, "--out", str(out), cwd=tmp_path).returncode == 0
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "planar_redundant", "show", str(out / "plan.json")], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stdout is not None
        url = None
        deadline = time.monotonic() + 60
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            if "http://" in line:
                url = line[line.index("http://"):].split()[0]
        assert url is not None, proc.stderr.read() if proc.stderr else ""
        assert proc.stdout.readline().startswith("playing")
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, stderr
    address = urllib.parse.urlparse(url)
    with pytest.raises(OSError), socket.create_connection((address.hostname, address.port), timeout=2):
        pass


class _FakeViewer:
    """Stands in for pr.viz.Viewer (no meshcat server): records what show plays."""

    played: ClassVar[list[tuple[float, bool]]] = []

    def __init__(self, robot: pr.PlanarRobot, quiet: bool = False) -> None:
        self.url = "http://127.0.0.1:7000/static/"

    def show(self, plan: pr.Plan) -> None:
        pass

    def play(self, plan: pr.Plan, loop: bool = False) -> Any:
        _FakeViewer.played.append((plan.duration, loop))
        return type("Playback", (), {"wait": lambda self, timeout=None: True, "error": None})()

    def close(self) -> None:
        pass


def test_show_says_the_plans_duration_not_the_paths(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """A retimed plan lasts its own duration, not the path's: show --once and the loop message say so."""
    robot = pr.PlanarRobot.default()
    plan = pr.retime(pr.plan(robot, pr.paper.line_path(n=4), method="analytic"), velocity=0.3)
    assert abs(plan.duration - plan.path.duration) > 0.1
    plan.save(tmp_path / "plan.json")
    monkeypatch.setattr(pr.viz, "Viewer", _FakeViewer)
    assert cli.main(["show", str(tmp_path / "plan.json"), "--once"]) == 0
    assert cli.main(["show", str(tmp_path / "plan.json")]) == 0
    out = capsys.readouterr().out
    assert f"playing once ({plan.duration:g} s)" in out
    assert f"playing in a loop ({plan.duration:g} s per pass)" in out
    assert _FakeViewer.played[-2:] == [(plan.duration, False), (plan.duration, True)]


def test_studio_help_points_to_the_page_that_describes_the_api(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["studio", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "described in docs/studio.md" in text and "README" not in text
    assert "POST /api/plan" in (ROOT / "docs" / "studio.md").read_text()


# -- CSV reader ----------------------------------------------------------------------------------
def test_csv_reader_accepts_header_comments_blank_lines_and_spaces(tmp_path: Path) -> None:
    """Header, # comments, blank lines and spaces around values are fine."""
    f = tmp_path / "p.csv"
    f.write_text("x [m], y [m]\n# start\n 0.1 , 0.2\n\n0.3,0.4\n")
    np.testing.assert_array_equal(cli.read_points_csv(f), [[0.1, 0.2], [0.3, 0.4]])


def test_csv_reader_names_the_bad_line(tmp_path: Path) -> None:
    """A non-numeric line after the header is refused with its line number."""
    f = tmp_path / "p.csv"
    f.write_text("x,y\n0.1,0.2\nx,y\n")
    with pytest.raises(pr.InvalidPathError, match=r"p\.csv line 3, field 1: 'x' is not a number; expected two numbers"):
        cli.read_points_csv(f)


# -- reproduce -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_reproduce_end_to_end(tmp_path: Path) -> None:
    """reproduce: the table on stdout and in table.md / table.json, every plan, figures for both paths, both playbacks."""
    out = tmp_path / "results"
    result = run("reproduce", "--out", str(out), "--quiet", cwd=tmp_path, timeout=900)
    assert result.returncode == 0, result.stderr
    assert "| path | method |" in result.stdout
    table = json.loads((out / "table.json").read_text())
    assert table["seed"] == 0
    keys = {(r["path"], r["method"], r["formulation"]) for r in table["rows"]}
    assert {("line", "gps", "sequential"), ("circle", "gps", "sequential"), ("line", "analytic", "")} <= keys
    assert "| line | gps | sequential |" in (out / "table.md").read_text()
    plans = sorted((out / "plans").glob("*.json"))
    assert len(plans) == len([r for r in table["rows"] if not r.get("error")])
    gps = pr.Plan.load(out / "plans" / "line_gps_sequential.json")
    assert gps.success and gps.errors.max() < 1e-9
    for name in ("line", "circle"):
        assert (out / f"{name}.html").stat().st_size > 1000
        for figure in (f"{name}_gps_sequential_configuration", f"{name}_gps_sequential_joint_angles", f"{name}_tracking_error"):
            assert (out / "figures" / f"{figure}.png").stat().st_size > 0 and (out / "figures" / f"{figure}.svg").stat().st_size > 0


def test_csv_with_a_time_column_allows_a_pause(tmp_path: Path) -> None:
    """x,y,t rows: explicit times, so a repeated point (a pause) is accepted."""
    f = tmp_path / "pause.csv"
    f.write_text("x,y,t\n0.8,0.4,0\n0.5,0.6,1.0\n0.5,0.6,1.5\n0.1,0.9,3\n")
    np.testing.assert_array_equal(cli.read_points_csv(f)[:, 2], [0.0, 1.0, 1.5, 3.0])
    mixed = tmp_path / "mixed.csv"
    mixed.write_text("0.8,0.4,0\n0.5,0.6\n")
    with pytest.raises(pr.InvalidPathError, match=r"mixed\.csv line 2: expected 3 columns"):
        cli.read_points_csv(mixed)


@pytest.mark.parametrize(("text", "message"), [
    ("x,y,t\n0.8,0.4,1\n0.5,0.6,2\n", r"late\.csv line 2: t=1\.0 s at the first via point: expected 0"),
    ("x,y,t\n0.8,0.4,0\n0.5,0.6,2\n\n# back in time\n0.1,0.9,1\n",
     r"late\.csv line 6: t=1\.0 s is not after t=2\.0 s of line 3: expected strictly increasing times"),
    ("0.8,0.4,0\n0.5,0.6,2\n0.1,0.9,2\n", r"late\.csv line 3: t=2\.0 s is not after t=2\.0 s of line 2"),
])
def test_csv_times_that_do_not_start_at_0_or_increase_name_the_file_and_line(
    tmp_path: Path, text: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """The t column's errors name the file and the line, as the other CSV errors (they said times[0]=1.0)."""
    f = tmp_path / "late.csv"
    f.write_text(text)
    with pytest.raises(pr.InvalidPathError, match=message):
        pr.paths.read_csv(f)
    assert cli.main(["plan", "--path", str(f), "--quiet", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0]), err
    assert not (tmp_path / "out").exists()


def test_the_command_ends_without_teardown_but_exits_normally_under_a_profiler(tmp_path: Path) -> None:
    """planar_redundant.cli.run ends the process at once after its work (os._exit): the exit status is main's,
    stdout is flushed; under cProfile (a profiler writes its data at exit) the exit is a normal one."""
    urdf = str(ROOT / "urdf" / "planar_3r.urdf")
    ok = run("info", urdf, cwd=tmp_path)
    assert ok.returncode == 0 and "planar_3r" in ok.stdout, ok.stderr
    bad = run("info", urdf, "--tip", "no_such_link", cwd=tmp_path)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    prof = tmp_path / "cli.prof"
    proc = subprocess.run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "planar_redundant", "info", urdf],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0 and prof.stat().st_size > 0
