"""Under ``make test`` (PLANAR_REDUNDANT_CI=1) a skipped test fails: nothing is left out silently."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _run(tmp_path: Path, ci: bool, *files: str) -> subprocess.CompletedProcess:
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_skipping.py").write_text(
        "import pytest\n\n"
        "pytestmark = pytest.mark.skipif(True, reason='engine switched off')\n\n"
        "def test_a():\n    pass\n"
    )
    (tmp_path / "test_missing.py").write_text(
        "import pytest\n\nnope = pytest.importorskip('no_such_module_xyz')\n\ndef test_b():\n    pass\n"
    )
    (tmp_path / "test_xfail.py").write_text(
        "import pytest\n\n@pytest.mark.xfail(strict=True, reason='known')\ndef test_c():\n    assert False\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PLANAR_REDUNDANT_CI"}
    if ci:
        env["PLANAR_REDUNDANT_CI"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rA", *files],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )


def test_skips_fail_under_make_test_and_pass_otherwise(tmp_path: Path) -> None:
    files = ("test_skipping.py", "test_xfail.py")
    plain = _run(tmp_path, False, *files)
    assert plain.returncode == 0, plain.stdout + plain.stderr
    assert "1 skipped, 1 xfailed" in plain.stdout
    ci = _run(tmp_path, True, *files)
    assert ci.returncode == 1, ci.stdout + ci.stderr
    assert ci.stdout.strip().splitlines()[-1].startswith("1 xfailed, 1 error"), ci.stdout  # an xfail stays one
    assert "allows no skip: engine switched off" in ci.stdout


def test_a_missing_dev_dependency_fails_collection_under_make_test(tmp_path: Path) -> None:
    assert "1 skipped" in _run(tmp_path, False, "test_missing.py").stdout  # (exit 5: no test collected)
    ci = _run(tmp_path, True, "test_missing.py")
    assert ci.returncode != 0 and "allows no skip: could not import 'no_such_module_xyz'" in ci.stdout, ci.stdout


def test_make_test_sets_the_variable() -> None:
    makefile = (HERE.parent / "Makefile").read_text()
    recipe = makefile.split("\ntest:", 1)[1].split("\n\n", 1)[0]
    assert "PLANAR_REDUNDANT_CI=1 $(BIN)/python -m pytest" in recipe
