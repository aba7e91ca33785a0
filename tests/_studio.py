"""Starting and ending a real ``planar-redundant studio`` process for the studio tests."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx

from planar_redundant.viz.server import terminate_process_group

ROOT = Path(__file__).resolve().parent.parent


def start_studio(*args: str) -> tuple[subprocess.Popen[str], str]:
    """``python -m planar_redundant studio --no-browser --port 0 ARGS``, and the URL it prints."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "planar_redundant", "studio", "--no-browser", "--port", "0", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,  # so that a failing test can end exactly this process group
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    match = re.search(r"(http://\S+/)", line)
    if match is None:
        terminate_process_group(proc)
        raise AssertionError(f"the studio printed no URL: {line!r} {proc.stderr.read() if proc.stderr else ''}")
    return proc, match.group(1)


def wait_ready(url: str, timeout: float = 600.0) -> None:
    """Until the planning worker is warm (the first run of a checkout compiles numba's kernels)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with contextlib.suppress(httpx.HTTPError):
            if httpx.get(url + "api/status", timeout=5).json()["ready"]:
                return
        time.sleep(0.2)
    raise AssertionError(f"the studio at {url} did not get ready within {timeout:g} s")


@contextlib.contextmanager
def running_studio(*args: str) -> Iterator[tuple[subprocess.Popen[str], str]]:
    proc, url = start_studio(*args)
    try:
        wait_ready(url)
        yield proc, url
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                pass
        terminate_process_group(proc)


def children(pid: int) -> list[int]:
    """Pids of the live processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        with contextlib.suppress(OSError):
            stat = Path(f"/proc/{entry}/stat").read_text()
            fields = stat.rsplit(")", 1)[-1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(entry))
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[-1].split()[0] != "Z"
