"""How ``planar-redundant`` ends: closed pipes, full disks, signals, and what it leaves behind.

Each test runs the real command in a sub-process (``python -m planar_redundant``) and
checks the files in ``--out``, the exit status, stderr, and the process table: the
results never depend on stdout being writable, every signal ends the processes the
command started, and no staging directory (``.<out>.XXXXXXXX.partial``) survives.
"""

from __future__ import annotations

import glob
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
from pathlib import Path

import pytest

import planar_redundant as pr
from planar_redundant.cli import io as _cli_io

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX signals, /proc and /dev/full")

ROOT = Path(__file__).resolve().parent.parent
#: A quick plan of the paper's line: small GA, pattern search to the end (a success).
QUICK = ["plan", "--path", "line", "--points", "5", "--population", "20", "--generations", "10", "--quiet"]
#: A search that runs until it is stopped; its progress lines on stderr say when the GA is breeding.
ENDLESS = ["plan", "--path", "line", "--formulation", "trajectory", "--generations", "1000000", "--stall-generations", "1000000", "--progress"]
PROMISED = ["figures", "plan.json", "playback.html", "run.json", "trajectory.csv", "trajectory.json"]
#: What a plan interrupted after its search keeps (written together before the figures and the HTML).
KEPT = ["plan.json", "run.json", "trajectory.csv", "trajectory.json"]


def _default_signals() -> None:
    # A test runner started with nohup or as a background job passes SIGHUP / SIGINT ignored,
    # and the command rightly keeps ignored signals ignored: restore the defaults in the child.
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def start(*args: str, cwd: Path, **kwargs: object) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    kwargs.setdefault("stdout", subprocess.PIPE)
    kwargs.setdefault("stderr", subprocess.PIPE)
    return subprocess.Popen([sys.executable, "-m", "planar_redundant", *args], cwd=cwd, env=env, text=True,
                            preexec_fn=_default_signals, **kwargs)  # type: ignore[call-overload]


def wait_for_ga_progress(proc: subprocess.Popen[str]) -> None:
    """Read stderr up to the first GA progress line (``--progress``: a line per stage change, then at most
    one a second), which the planner reports after breeding a generation; the compile notice of a fresh
    install may come first."""
    assert proc.stderr is not None
    while True:
        line = proc.stderr.readline()
        assert line, f"the command ended before its GA reported progress (status {proc.wait()})"
        if line.startswith("ga ") and " gen " in line:  # a generation bred (the stage's first line comes before)
            return


def finish(proc: subprocess.Popen[str], timeout: float = 120) -> tuple[str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return out or "", err or ""


def descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (children, their children...), from /proc."""
    found, todo = [], [pid]
    while todo:
        parent = todo.pop()
        for task in glob.glob(f"/proc/{parent}/task/*/children"):
            try:
                kids = [int(k) for k in Path(task).read_text().split()]
            except OSError:
                continue
            found += kids
            todo += kids
    return found


def running(pid: int) -> bool:
    """The process exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[-1].split()[0] != "Z"


def listening_sockets(pids: list[int], port: int) -> set[int]:
    """Inodes of TCP sockets listening on ``port`` that belong to ``pids`` (from /proc/net/tcp*).

    Compared by inode, not by trying to connect: on a shared machine another meshcat
    server may take the freed port at once.
    """
    owned = set()
    for pid in pids:
        for fd in glob.glob(f"/proc/{pid}/fd/*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                owned.add(int(target[8:-1]))
    listening = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            rows = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            fields = row.split()
            local, state, inode = fields[1], fields[3], int(fields[9])
            if state == "0A" and int(local.rsplit(":", 1)[1], 16) == port:  # 0A: LISTEN
                listening.add(inode)
    return listening & owned if pids else listening


def staging_dirs(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.") and p.name.endswith(".partial"))


def assert_complete(out: Path) -> pr.Plan:
    """Every promised file of a successful plan is in ``out`` and whole."""
    assert sorted(p.name for p in out.iterdir()) == PROMISED
    plan = pr.Plan.load(out / "plan.json")
    assert plan.success and not plan.interrupted
    assert json.loads((out / "run.json").read_text())["tip"] == "tool0"
    assert (out / "playback.html").stat().st_size > 1000
    assert any(f.suffix == ".png" for f in (out / "figures").iterdir())
    assert staging_dirs(out) == []
    return plan


# -- stdout that cannot be written -----------------------------------------------------------------
@pytest.mark.parametrize("stderr_too", [False, True], ids=["stdout", "stdout and stderr"])
def test_a_closed_pipe_on_stdout_still_writes_every_file_and_exits_quietly(tmp_path: Path, stderr_too: bool) -> None:
    """`plan ... | head -1`: the reader leaves after one line; every file is written, no traceback, exit status 0."""
    out = tmp_path / "out"
    proc = start(*QUICK, "--out", str(out), cwd=tmp_path, stderr=subprocess.STDOUT if stderr_too else subprocess.PIPE)
    assert proc.stdout is not None
    first = proc.stdout.readline()
    proc.stdout.close()  # what `head -1` does after its line
    try:
        err = proc.stderr.read() if proc.stderr is not None else ""
        proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert first.startswith("planning line")
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "error" not in err
    assert_complete(out)


def test_head_in_a_shell_pipeline_keeps_the_results(tmp_path: Path) -> None:
    """The shell's own `| head -1` with pipefail: status 0 (the work is done), every file written."""
    out = tmp_path / "out"
    command = " ".join([sys.executable, "-m", "planar_redundant", *QUICK, "--out", str(out)])
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run(["bash", "-c", f"set -o pipefail; {command} | head -1"], cwd=tmp_path, env=env, capture_output=True,
                            text=True, timeout=120, preexec_fn=_default_signals)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("planning line") and len(result.stdout.splitlines()) == 1
    assert result.stderr == ""
    assert_complete(out)


def test_a_full_stdout_is_a_warning_not_an_internal_error(tmp_path: Path) -> None:
    """`> /dev/full`: every file written, exit status 0, one warning line on stderr naming the error."""
    out = tmp_path / "out"
    with open("/dev/full", "w") as full:
        proc = start(*QUICK, "--out", str(out), cwd=tmp_path, stdout=full)
        _, err = finish(proc)
    assert proc.returncode == 0, err
    assert err.splitlines() == ["planar-redundant plan: warning: could not write to stdout (No space left on device); the files in --out are complete"]
    assert_complete(out)


def test_info_into_a_full_stdout_or_a_closed_pipe_is_not_a_bug(tmp_path: Path) -> None:
    """info > /dev/full warns (status 0, no traceback); info | head -1 is quiet."""
    urdf = str(ROOT / "urdf" / "planar_3r.urdf")
    with open("/dev/full", "w") as full:
        proc = start("info", urdf, cwd=tmp_path, stdout=full)
        _, err = finish(proc)
    assert proc.returncode == 0 and "Traceback" not in err and "warning: could not write to stdout" in err
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    command = f"{sys.executable} -m planar_redundant info {urdf} | head -1"
    result = subprocess.run(["bash", "-c", f"set -o pipefail; {command}"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and result.stderr == "" and result.stdout.startswith("URDF")


# -- signals during plan ---------------------------------------------------------------------------
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=["SIGTERM", "SIGHUP", "SIGINT"])
def test_a_signal_during_the_search_writes_the_best_plan_with_its_stage_record(tmp_path: Path, signum: int) -> None:
    """SIGTERM / SIGHUP / SIGINT in the GA: status 128 + signum, plan.json whole and interrupted, the running stage recorded, no staging left."""
    out = tmp_path / "out"
    proc = start(*ENDLESS, "--out", str(out), cwd=tmp_path)
    try:
        assert proc.stdout is not None and proc.stderr is not None
        assert proc.stdout.readline().startswith("planning line")  # printed just before the search starts
        wait_for_ga_progress(proc)  # a condition, not a time: the GA has bred a generation
        proc.send_signal(signum)
    finally:
        _, err = finish(proc)
    assert proc.returncode == 128 + signum, err
    assert "Traceback" not in err
    assert err.splitlines()[-1].startswith("planar-redundant plan: interrupted")
    plan = pr.Plan.load(out / "plan.json")
    assert plan.interrupted and not plan.success
    (stage,) = plan.stages  # the GA that was running, not `stages: []`
    assert stage.method == "ga" and stage.exit_reason.startswith("interrupted")
    assert stage.nfev > 0 and stage.nit > 0 and stage.wall_time > 0 and plan.wall_time == stage.wall_time
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "run.json"]
    assert staging_dirs(out) == []


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_while_figures_are_written_keeps_the_finished_plan(tmp_path: Path, signum: int) -> None:
    """Ctrl-C (or SIGTERM) after the search, while figures / HTML are written: plan.json and run.json kept, a clear line, status 128 + signum."""
    out = tmp_path / "out"
    proc = start(*QUICK, "--out", str(out), cwd=tmp_path)
    try:
        # plan.json is staged first; the figures take a second after it.
        deadline = time.monotonic() + 120
        while not glob.glob(str(tmp_path / ".out.*.partial" / "plan.json")) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.005)
        assert proc.poll() is None, "the run ended before the figures were written"
        proc.send_signal(signum)
    finally:
        _, err = finish(proc)
    assert proc.returncode == 128 + signum, err
    assert "Traceback" not in err
    (line,) = err.splitlines()
    assert "interrupted" in line and "while writing the figures and HTML: kept the finished plan" in line
    assert "(plan.json, run.json, trajectory.csv, trajectory.json)" in line
    plan = pr.Plan.load(out / "plan.json")
    assert plan.success and not plan.interrupted  # the search had finished
    assert sorted(p.name for p in out.iterdir()) == KEPT
    assert staging_dirs(out) == []


def test_the_html_export_starts_no_process(tmp_path: Path) -> None:
    """plan --no-figures: the offline HTML is built in-process; no child process appears at any time of the run."""
    out = tmp_path / "out"
    proc = start(*QUICK, "--no-figures", "--out", str(out), cwd=tmp_path)
    seen: set[int] = set()
    try:
        deadline = time.monotonic() + 300
        while proc.poll() is None and time.monotonic() < deadline:
            seen.update(descendants(proc.pid))
            time.sleep(0.002)
    finally:
        _, err = finish(proc)
    assert proc.returncode == 0, err
    assert seen == set(), f"the command started processes {sorted(seen)}"
    assert (out / "playback.html").is_file()


# -- signals during show ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def saved_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small plan of the shipped arm, with its run.json, for show."""
    out = tmp_path_factory.mktemp("show") / "out"
    proc = start(*QUICK, "--no-figures", "--no-html", "--out", str(out), cwd=out.parent)
    _, err = finish(proc)
    assert proc.returncode == 0, err
    return out / "plan.json"


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGINT, 0)],
                         ids=["SIGTERM", "SIGHUP", "SIGINT"])
def test_every_signal_ends_the_meshcat_server_of_show(saved_plan: Path, tmp_path: Path, signum: int, status: int) -> None:
    """show loops until stopped; SIGTERM / SIGHUP (128 + signum) and Ctrl-C (0, the documented way) all end its server and free the port."""
    proc = start("show", str(saved_plan), cwd=tmp_path)
    try:
        assert proc.stdout is not None
        url = proc.stdout.readline().split()[-1]
        assert url.startswith("http://"), url
        assert proc.stdout.readline().startswith("playing in a loop")
        children = descendants(proc.pid)
        assert children, "show started a meshcat server"
        port = urllib.parse.urlparse(url).port
        assert port is not None
        ours = listening_sockets(children, port)
        assert ours, "the server show started listens on the port it printed"
        time.sleep(0.5)
        proc.send_signal(signum)
    finally:
        _, err = finish(proc, timeout=60)
    assert proc.returncode == status, err
    assert "Traceback" not in err
    deadline = time.monotonic() + 10  # the server is reaped by show itself; allow the kernel a moment
    while any(running(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [pid for pid in children if running(pid)], "a process started by show outlived it"
    assert not ours & listening_sockets([], port), "the port is still held by the server's socket"


# -- staging directories ---------------------------------------------------------------------------
def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def _staging(parent: Path, name: str, owner: dict | None, age: float = 0.0) -> Path:
    d = parent / name
    (d / "figures").mkdir(parents=True)
    (d / "plan.json").write_text("{}")
    if owner is not None:
        (d / _cli_io.OWNER_FILE).write_text(json.dumps(owner))
    if age:
        old = time.time() - age
        os.utime(d, (old, old))
    return d


def test_stale_staging_directories_of_dead_runs_are_removed_and_live_ones_kept(tmp_path: Path) -> None:
    """A run removes `.out.XXXXXXXX.partial` of dead processes on this host (and old ones without owner), nothing else."""
    host = socket.gethostname()
    dead = _staging(tmp_path, ".out.deadbeef.partial", {"host": host, "pid": _dead_pid()})
    legacy_old = _staging(tmp_path, ".out.old_0001.partial", None, age=2 * _cli_io.UNOWNED_STALE_AFTER)
    kept = [
        _staging(tmp_path, ".out.liveproc.partial", {"host": host, "pid": os.getpid()}),  # this test is running
        _staging(tmp_path, ".out.otherhst.partial", {"host": host + "-elsewhere", "pid": _dead_pid()}),
        _staging(tmp_path, ".out.freshnew.partial", None),  # no owner yet, just created
        _staging(tmp_path, ".out.tooshort7.partial", {"host": host, "pid": _dead_pid()}),  # not tempfile's 8 characters
        _staging(tmp_path, ".other.deadbeef.partial", {"host": host, "pid": _dead_pid()}),  # another --out
    ]
    out = tmp_path / "out"
    proc = start(*QUICK, "--no-figures", "--no-html", "--out", str(out), cwd=tmp_path)
    _, err = finish(proc)
    assert proc.returncode == 0, err
    assert not dead.exists() and not legacy_old.exists()
    assert all(d.is_dir() and (d / "plan.json").is_file() for d in kept)
    assert sorted(p.name for p in out.iterdir()) == KEPT


def test_staging_directory_records_its_owner_and_never_reaches_out(tmp_path: Path) -> None:
    """While a block runs its directory names this process; the owner file is not moved into --out."""
    out = tmp_path / "out"
    with _cli_io.staged_output(out) as tmp:
        owner = json.loads((tmp / _cli_io.OWNER_FILE).read_text())
        assert owner == {"host": socket.gethostname(), "pid": os.getpid()}
        assert _cli_io.remove_stale_staging(out) == []  # ours, in use
        (tmp / "plan.json").write_text("{}")
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]
    assert staging_dirs(out) == []


# -- the signal guard itself -----------------------------------------------------------------------
def test_signal_guard_raises_once_defers_inside_critical_steps_and_restores_handlers() -> None:
    """SIGTERM raises Terminated(15) (status 143); inside deferred_signals it waits for the block's end; later signals are ignored; old handlers come back."""
    before = signal.getsignal(signal.SIGTERM)
    with _cli_io.SignalGuard() as guard:
        reached_end_of_block = False
        with pytest.raises(_cli_io.Terminated) as caught:
            with _cli_io.deferred_signals():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)  # the handler runs here, and only records the signal
                reached_end_of_block = True
        assert reached_end_of_block and caught.value.signum == signal.SIGTERM
        assert isinstance(caught.value, KeyboardInterrupt)  # so the planner keeps its best plan
        assert guard.status() == 143
        os.kill(os.getpid(), signal.SIGHUP)  # while unwinding: ignored, not raised
        time.sleep(0.05)
        assert guard.received == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) == before


def test_signal_guard_keeps_a_signal_ignored_at_start_ignored() -> None:
    """A signal ignored when the command starts (nohup's SIGHUP) stays ignored: no handler is installed for it."""
    previous = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        with _cli_io.SignalGuard():
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.05)
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, previous)
