"""Provenance lines, load and machine speed for the benchmark reports (shared by the scripts)."""

from __future__ import annotations

import datetime
import hashlib
import os
import platform
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def provenance(versions: dict[str, str] | None = None) -> list[str]:
    """Date, commit, whether the package differs from it, a hash of its sources as run, the machine."""

    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return "?"

    digest = hashlib.sha1()
    for f in sorted((ROOT / "planar_redundant").rglob("*.py")):
        digest.update(f.relative_to(ROOT).as_posix().encode())
        digest.update(f.read_bytes())
    dirty = git("status", "--porcelain", "--", "planar_redundant")
    extra = "".join(f", {name} {version}" for name, version in (versions or {}).items())
    return [
        f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}",
        f"- git commit: {git('rev-parse', 'HEAD')} (planar_redundant/ {'has uncommitted changes' if dirty else 'clean'}); "
        f"sha1 of planar_redundant/**/*.py as run: {digest.hexdigest()[:12]}",
        f"- machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, numpy {np.__version__}{extra}",
    ]


def load() -> str:
    """The 1 / 5 / 15 minute load averages."""
    return "/".join(f"{v:.2f}" for v in os.getloadavg())


def speed_probe() -> str:
    """Milliseconds for a fixed workload of small numpy calls, like the optimizers' (best of 3).

    On a shared virtual machine the same code runs up to 2x slower at times
    while the load average stays the same; this shows how fast the machine was.
    """
    rng = np.random.default_rng(0)
    X, A = rng.standard_normal((100, 3)), rng.standard_normal((3, 2))
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(5000):
            np.cos(X) @ A
        best = min(best, time.perf_counter() - t)
    return f"{best * 1e3:.1f} ms"


def write_report(text: str, out: Path | None) -> None:
    """Also write the printed report to ``out`` (Markdown), when given."""
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)


def collector() -> tuple[list[str], Callable[[str], None]]:
    """``(lines, emit)``: ``emit(line)`` prints a report line at once and keeps it in ``lines`` for the file."""
    lines: list[str] = []

    def emit(line: str = "") -> None:
        print(line, flush=True)
        lines.append(line)

    return lines, emit


def fmt_time(t: float) -> str:
    """A wall time [s] for a table: 3 decimals below 10 s, 1 above."""
    return f"{t:.3f}" if t < 10 else f"{t:.1f}"
