"""Smoke test of the benchmark scripts: each runs with a tiny ``--quick`` budget and prints its table.

Benchmarks are not tests: nothing here looks at the times they measure.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"


def _run(script: str, *args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(BENCH / script), "--quick", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{script} failed:\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.mark.slow
def test_bench_planner_quick_prints_its_table(tmp_path: Path) -> None:
    out = tmp_path / "bench_planner.md"
    text = _run("bench_planner.py", "--out", str(out))
    assert "| path | solver | formulation | E_e [m] (median) | E_e [m] (worst) | success |" in text
    for solver in ("ours gps", "pymoo GA+PatternSearch", "scipy DE+Powell"):
        for path in ("line", "circle"):
            assert any(line.startswith(f"| {path} | {solver} |") for line in text.splitlines()), (path, solver)
    assert "| stage |" in text and "load average" in text
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_scaling_quick_prints_its_table(tmp_path: Path) -> None:
    out, png = tmp_path / "scaling.md", tmp_path / "scaling.png"
    text = _run("bench_scaling.py", "--out", str(out), "--plot", str(png))
    assert "| sweep | n_points | n_joints | method | time [s] | time per via point [ms] | E_e [m] |" in text
    for method in ("gps", "pinv", "gps+smooth"):
        assert any(f"| {method} |" in line and line.startswith("| points |") for line in text.splitlines()), method
        assert any(f"| {method} |" in line and line.startswith("| joints |") for line in text.splitlines()), method
    assert "slope in via points" in text
    assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_motion_quick_prints_its_tables(tmp_path: Path) -> None:
    out = tmp_path / "bench_motion.md"
    text = _run("bench_motion.py", "--out", str(out))
    assert "| case | method | bound [mm] |" in text and "| case | via points | duration before [s] | retimed [s] |" in text
    assert any(line.startswith("| paper line | gps+smooth | 1 |") for line in text.splitlines())
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_cli_quick_prints_its_tables(tmp_path: Path) -> None:
    out = tmp_path / "bench_cli.md"
    text = _run("bench_cli.py", "--out", str(out))
    """Every row of issue 27's table for this tree, the floors, and the phases of one default command."""
    assert "| what the user runs | after (this tree) | target |" in text
    for what in ("`planar-redundant plan --path line` (defaults: figures, HTML)", "the same with `--no-figures --no-html`",
                 "`import planar_redundant`", "default plan (`gps+smooth`): first in a fresh process / warm",
                 "first `pr.retime` in a process / the second"):  # fmt: skip
        assert any(line.startswith(f"| {what} | ") and line.count(" s") >= 1 for line in text.splitlines()), what
    assert "| numba + its first cached kernel call (numba's registries) |" in text and "Floor of `plan --no-figures" in text
    assert "| robot loading |" in text and "| HTML export |" in text
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_study_quick_prints_its_table(tmp_path: Path) -> None:
    out = tmp_path / "bench_study.md"
    text = _run("bench_study.py", "--out", str(out))
    assert "| executor | workers | plans | start-up [s] | wall [s] (best) | plans/s (best) | plans/s (median) | speed-up (best) |" in text
    rows = [line for line in text.splitlines() if line.startswith(("| 1 process |", "| ProcessPoolExecutor(2) |", "| Dask LocalCluster"))]
    assert len(rows) == 3 and all(row.endswith("| yes |") for row in rows), rows
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_obstacles_quick_prints_its_tables(tmp_path: Path) -> None:
    """bench_obstacles.py --quick runs every method and peer on both paths and writes the report it prints."""
    out = tmp_path / "bench_obstacles.md"
    text = _run("bench_obstacles.py", "--out", str(out))
    lines = text.splitlines()
    assert "| path | method | E_e [m] | D_j [rad^2] | inserted | at via points [m] |" in text
    assert "| path | solver | start | result | E_e [m] | clearance at via points [m] | clearance along motion [m] |" in text
    for path in ("line", "circle"):
        for method in ("gps+smooth", "gps", "pinv"):
            assert any(line.startswith(f"| {path} | {method} |") for line in lines), (path, method)
            assert any(line.startswith(f"| {path} | ours {method} |") for line in lines), (path, method)
        for peer in ("scipy SLSQP | q_init at every via point", "scipy SLSQP | obstacle-free pinv", "pymoo GA", "pymoo ISRES"):
            assert any(line.startswith(f"| {path} | {peer} |") for line in lines), (path, peer)
    assert "load average" in text and "speed probe" in text
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_speed_quick_prints_its_tables(tmp_path: Path) -> None:
    out = tmp_path / "bench_speed.md"
    text = _run("bench_speed.py", "--out", str(out))
    lines = text.splitlines()
    for path in ("line", "circle"):
        for solver in ("ours compiled", "ours numpy path", "pymoo GA+PatternSearch (trajectory)", "pymoo GA+PatternSearch (sequential)"):
            assert any(line.startswith(f"| {path} | {solver} |") for line in lines), (path, solver)
    for arm in ("paper 3R", "10 links", "20 links"):
        assert any(line.startswith(f"| {arm} |") for line in lines), arm
    assert any(line.startswith("| cached kernels") for line in lines)
    assert any(line.startswith("| 1 process |") for line in lines) and any(line.startswith("| 2 processes |") for line in lines)
    assert "load average" in text and "numba" in text
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_user_objective_quick_prints_its_tables(tmp_path: Path) -> None:
    out = tmp_path / "bench_user_objective.md"
    text = _run("bench_user_objective.py", "--out", str(out))
    lines = text.splitlines()
    for case in ("Rastrigin n=3, P=100", "Rastrigin n=30, P=100", "Rastrigin n=3, one problem"):
        assert any(line.startswith(f"| {case} |") for line in lines), case
    for engine in ("numpy", "compiled"):
        assert any(line.startswith(f"| Rastrigin n=3 | {engine} |") for line in lines), engine
    assert "load average" in text and "compiled operators available:" in text
    assert out.read_text() == text


@pytest.mark.slow
def test_bench_dynamics_quick_prints_its_tables(tmp_path: Path) -> None:
    out = tmp_path / "bench_dynamics.md"
    text = _run("bench_dynamics.py", "--out", str(out))
    for case in ("paper line", "paper circle", "vertical 4-link line"):
        assert f"| {case} | v, a, tau |" in text
    assert "| case | motors [N m] |" in text and out.read_text() == text
    assert (tmp_path / "bench_dynamics_circle.png").stat().st_size > 10_000
    assert (tmp_path / "bench_dynamics.json").is_file()


@pytest.mark.slow
def test_bench_global_quick_prints_its_tables(tmp_path: Path) -> None:
    """bench_global.py --quick runs ours, the local pipeline and the networkx peer on three scenes, and the growth rows."""
    out, fig = tmp_path / "bench_global.md", tmp_path / "bench_global.png"
    text = _run("bench_global.py", "--out", str(out), "--plot", str(fig))
    lines = text.splitlines()
    assert (
        "| scene | solver | result | E_e [m] | clearance along the motion [m] | deviation [m] | D_j [rad^2] | time [s] |"
        in text
    )
    for solver in ("ours gps+smooth", "ours gps", "ours before (local)", "networkx DP"):
        assert any(f"| {solver} |" in line for line in lines), solver
    assert any(
        f"(impassable) | ours gps+smooth | {said} |" in line for line in lines for said in ("named error", "refused before search")
    )
    for key in ("via points", "obstacles", "resolution"):
        assert f"Growth with {key}" in text
    assert out.read_text() == text and fig.stat().st_size > 10_000


@pytest.mark.slow
def test_paper_figures_writes_its_pictures_and_numbers(tmp_path: Path) -> None:
    text = _run("paper_figures.py", "--out", str(tmp_path))
    assert "the same to its 3 digits" in text  # its run agrees with the committed reproduce_table.md
    assert (tmp_path / "paper_figures.md").read_text() == text
    for picture in ("line_tracking_error.png", "drift.png"):
        assert (tmp_path / picture).stat().st_size > 10_000, picture
