"""The documentation site builds strictly, and the examples its pages mark runnable run.

``mkdocs build --strict`` (mkdocs.yml: Material, mkdocstrings, mkdocs-jupyter) fails on any warning:
a link to a missing page, anchor or figure, an API reference (``::: planar_redundant.X``) that names
nothing, a docstring mkdocstrings cannot render, a page left out of the navigation. A Python block
of a page preceded by the line ``<!-- runnable -->`` is executed, the page's runnable blocks in order
in one namespace (later blocks use earlier names), in a temporary working directory (they write
files); the other blocks are illustrations (a Dask scheduler, your own URDF file ...).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
RUNNABLE = re.compile(r"^<!-- runnable -->\n```python\n(.*?)^```", re.S | re.M)
#: pages whose examples must stay runnable (a marker removed by mistake fails the test)
MUST_RUN = {"python.md", "motion.md", "dynamics.md", "global-search.md"}

pytest.importorskip("mkdocs")


def _build(config: Path, site: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1", PYTHONPATH=os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p))
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
                          capture_output=True, text=True, timeout=600, env=env, cwd=config.parent)


@pytest.mark.slow  # a full mkdocs build (15-20 s)
def test_the_site_builds_strictly(tmp_path: Path) -> None:
    site = tmp_path / "site"
    proc = _build(ROOT / "mkdocs.yml", site)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    # The API reference is generated from the docstrings under the public names ...
    planning = (site / "reference" / "planning" / "index.html").read_text()
    for name in ("planar_redundant.plan", "planar_redundant.Plan", "planar_redundant.retime"):
        assert f'id="{name}"' in planning, name
    doc = pr_plan_docstring_line()
    assert doc in planning, doc  # the docstring's text, not only the headings
    obstacles = (site / "reference" / "obstacles" / "index.html").read_text()
    assert 'id="planar_redundant.obstacles.Circle"' in obstacles
    # ... every notebook is a page (rendered, not executed: stored without outputs) ...
    for notebook in sorted((ROOT / "notebooks").glob("*.ipynb")):
        page = site / "notebooks" / notebook.stem / "index.html"
        assert page.is_file(), page
        cells = json.loads(notebook.read_text())["cells"]
        code = next(c for c in cells if c["cell_type"] == "code" and "".join(c["source"]).strip())
        identifiers = re.findall(r"[A-Za-z_]\w{5,}", "".join(code["source"]))  # highlighted: one span a token
        html = page.read_text()
        assert identifiers and all(name in html for name in identifiers), notebook.name
        assert not any(c.get("outputs") for c in cells if c["cell_type"] == "code")  # rendered, not executed
    # ... and the benchmarks' figures linked from the pages are in the site.
    for figure in ("study_paper.png", "bench_dynamics_circle.png", "bench_global.png"):
        assert (site / "results" / figure).is_file(), figure


@pytest.mark.slow  # a full mkdocs build (15-20 s)
def test_a_broken_reference_or_link_fails_the_build(tmp_path: Path) -> None:
    """The strict build is no formality: a copy of the docs with a link to a missing page and an API
    reference to a name that does not exist fails, naming both."""
    copy = tmp_path / "copy"
    copy.mkdir()
    shutil.copy2(ROOT / "mkdocs.yml", copy / "mkdocs.yml")
    shutil.copytree(DOCS, copy / "docs", symlinks=True)
    for item in ("notebooks", "planar_redundant", "benchmarks"):
        (copy / item).symlink_to(ROOT / item, target_is_directory=True)
    (copy / "README.md").symlink_to(ROOT / "README.md")  # the home page's snippets (the README's examples)
    # limits.md comes before reference/errors.md in the navigation: its warning is logged before the
    # reference aborts the build, so one build shows both.
    limits = copy / "docs" / "limits.md"
    limits.write_text(limits.read_text() + "\nSee [the missing page](no-such-page.md).\n")
    errors = copy / "docs" / "reference" / "errors.md"
    errors.write_text(errors.read_text() + "\n::: planar_redundant.NoSuchError\n")
    proc = _build(copy / "mkdocs.yml", tmp_path / "site")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "no-such-page.md" in out and "planar_redundant.NoSuchError" in out, out[-3000:]


def _resolves(dotted: str) -> bool:
    """``planar_redundant.a.b.C.d``: the longest importable module prefix, then attributes."""
    import importlib

    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        try:
            with warnings.catch_warnings():  # the old module paths (planar_redundant._moved) warn, and resolve
                warnings.simplefilter("ignore", DeprecationWarning)
                obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        try:
            for name in parts[k:]:
                obj = getattr(obj, name)
        except AttributeError:
            return False
        return True
    return False


def test_the_pages_name_files_and_modules_that_exist() -> None:
    """Prose names files (`planning/smooth.py`) and dotted names (`planar_redundant.motion.physics`) that no
    build checks: each must exist, in the checkout, the package, optim/ or tests/, or import."""
    roots = [ROOT, ROOT / "planar_redundant", ROOT / "planar_redundant" / "optim", ROOT / "tests"]
    stale = []
    for page in sorted(DOCS.rglob("*.md")):
        text = page.read_text()
        stale += [(page.name, f) for f in re.findall(r"`([\w./-]+\.py)`", text)
                  if not any((root / f).is_file() for root in roots)]
        stale += [(page.name, d) for d in re.findall(r"`(planar_redundant(?:\.\w+)+)`", text) if not _resolves(d)]
    assert not stale, stale


def pr_plan_docstring_line() -> str:
    import html

    import planar_redundant as pr

    return html.escape(pr.plan.__doc__.strip().splitlines()[0].split("``")[0].strip(), quote=False)


def _runnable_pages() -> dict[str, list[str]]:
    pages = {}
    for page in sorted(DOCS.rglob("*.md")):
        blocks = RUNNABLE.findall(page.read_text())
        if blocks:
            pages[str(page.relative_to(DOCS))] = blocks
    return pages


def test_the_pages_that_must_run_have_runnable_examples() -> None:
    assert MUST_RUN <= set(_runnable_pages()), sorted(MUST_RUN - set(_runnable_pages()))


@pytest.mark.parametrize("page", sorted(_runnable_pages()))
def test_runnable_examples_run(page: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MPLBACKEND", "agg")
    monkeypatch.chdir(tmp_path)
    scope: dict = {"__name__": f"docs_{page}"}
    with warnings.catch_warnings():
        # An example on an old module path (planar_redundant._moved) would teach a path that goes next release.
        warnings.filterwarnings("error", message=r"planar_redundant\.\S+ moved to", category=DeprecationWarning)
        for i, code in enumerate(_runnable_pages()[page]):
            exec(compile(code, f"docs/{page} (runnable block {i + 1})", "exec"), scope)
    import matplotlib.pyplot as plt

    plt.close("all")
