"""README figures agree with the results files they are generated from (benchmarks/readme_figures.py)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_readme_blocks_equal_their_results_files() -> None:
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "readme_figures.py"), "--check"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_a_changed_results_file_makes_the_check_fail(tmp_path: Path, monkeypatch) -> None:
    """The check is no tautology: a results file with another number gives another README block."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import readme_figures as rf
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    readme = (ROOT / "README.md").read_text()
    assert rf.render(readme)[1] == []
    for source in rf.RESULTS.glob("*.md"):
        (tmp_path / source.name).write_text(source.read_text())
    study = tmp_path / "bench_study.md"
    study.write_text(re.sub(r"ran [\d.]+x faster", "ran 1.55x faster", study.read_text()))
    monkeypatch.setattr(rf, "RESULTS", tmp_path)
    new, changed = rf.render(readme)
    assert changed == ["study-probe"] and "found 1.55x on 2 processes" in new
