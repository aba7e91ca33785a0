"""MkDocs hook: files that live outside ``docs/`` but belong in the site, and Sphinx roles in docstrings.

(The notebooks reach the site through the symbolic link ``docs/notebooks -> ../notebooks``:
mkdocs-jupyter renders them without executing them.)

* ``benchmarks/results/*.png`` (figures written by the benchmarks) become ``results/NAME.png``,
  and a page's links ``../benchmarks/results/NAME.png`` (written so that the Markdown also reads on
  GitHub) point there. Only files that exist are added, so a link to a missing figure still fails
  ``mkdocs build --strict``.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[2]
RESULTS_LINK = re.compile(r"\]\(\.\./benchmarks/results/([^)\s]+\.png)\)")


def on_files(files: Files, config) -> Files:
    for figure in sorted((ROOT / "benchmarks" / "results").glob("*.png")):
        files.append(File.generated(config, f"results/{figure.name}", abs_src_path=str(figure)))
    return files


def on_page_markdown(markdown: str, page, config, files: Files) -> str:
    # docs/x.md links ../benchmarks/results/F.png (right on GitHub); in the site F is results/F.png.
    up = posixpath.relpath("results", posixpath.dirname(page.file.src_uri) or ".")
    return RESULTS_LINK.sub(lambda m: f"]({up}/{m.group(1)})", markdown)


# The docstrings cross-reference in Sphinx's roles (:func:`x`, :class:`~a.b.C`), which Markdown leaves
# as ":func:" before the code span: show the code span alone, and for "~a.b.C" its last name, as Sphinx does.
SPHINX_ROLE = re.compile(r":(?:py:)?(?:func|data|class|meth|mod|attr|exc|obj|const):<code>(~?)([^<]*)</code>")


def on_page_content(html: str, page, config, files: Files) -> str:
    return SPHINX_ROLE.sub(lambda m: f"<code>{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}</code>", html)
