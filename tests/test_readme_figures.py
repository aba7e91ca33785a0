"""README and docs figures agree with the results files they are generated from (benchmarks/readme_figures.py)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture()
def rf():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import readme_figures
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return readme_figures


def test_readme_blocks_equal_their_results_files() -> None:
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "readme_figures.py"), "--check"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_a_changed_results_file_makes_the_check_fail(rf, tmp_path: Path, monkeypatch) -> None:
    """The check is no tautology: a results file with another number gives another block, in the page
    where that block lives (docs/studies.md for the study throughput), and only there."""
    assert rf.render_all()[1] == []
    for source in rf.RESULTS.glob("*.md"):
        (tmp_path / source.name).write_text(source.read_text())
    study = tmp_path / "bench_study.md"
    study.write_text(re.sub(r"ran [\d.]+x faster", "ran 1.55x faster", study.read_text()))
    monkeypatch.setattr(rf, "RESULTS", tmp_path)
    texts, changed = rf.render_all()
    assert changed == ["docs/studies.md: study-probe"]
    assert "found 1.55x on 2 processes" in texts[ROOT / "docs" / "studies.md"]


def test_blocks_are_found_wherever_they_live(rf, tmp_path: Path) -> None:
    """A block moved to another document is rewritten there; a block lost from every document, or one
    whose name has no generator, is an error naming it."""
    texts, _ = rf.render_all()
    pages = {path: text for path, text in texts.items()}
    owner = next(path for path, text in pages.items() if "<!-- figures:scaling -->" in text)
    block = re.search(r"<!-- figures:scaling -->.*?<!-- /figures:scaling -->", pages[owner], re.S).group(0)
    moved = tmp_path / "elsewhere.md"
    moved.write_text("# Elsewhere\n\n" + block.replace("^0.", "^9.") + "\n")
    rest = [tmp_path / f"{i}.md" for i, path in enumerate(pages)]
    for path, copy in zip(pages, rest, strict=True):
        copy.write_text(pages[path].replace(block, "") if path == owner else pages[path])
    new, changed = rf.render_all([*rest, moved])
    assert changed == [f"{moved}: scaling"] and new[moved] == "# Elsewhere\n\n" + block + "\n"
    with pytest.raises(KeyError, match="scaling"):
        rf.render_all(rest)
    typo = tmp_path / "typo.md"
    typo.write_text("<!-- figures:scalling -->x<!-- /figures:scalling -->\n")
    with pytest.raises(KeyError, match="scalling"):
        rf.render_all([*rest, moved, typo])


def test_the_pictures_run_is_the_tables_run() -> None:
    """The README's picture comes from benchmarks/paper_figures.py's run: its per-via-point errors sum to the
    E_e of the reproduction table (reproduce_table.md) for every line plan, recomputed here from its own table."""
    text = (ROOT / "benchmarks" / "results" / "paper_figures.md").read_text()
    lines = [line for line in text.splitlines() if line.startswith("| ")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    assert head[0] == "via point"
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in lines[1:] if line.split("|")[1].strip().isdigit()]
    sums = {name: sum(float(r[j]) for r in rows) for j, name in enumerate(head) if j}
    table = {}
    for line in (ROOT / "benchmarks" / "results" / "reproduce_table.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| line |"):
            table[cells[1] if cells[2] == "-" else f"{cells[1]} ({cells[2]})"] = float(cells[3])
    assert len(rows) == 20 and set(sums) == set(table)
    for name, total in sums.items():
        # 3 digits in both files: each rounded error (2 digits) and the table's rounded E_e
        assert abs(total - table[name]) <= 0.06 * table[name] + 1e-16, (name, total, table[name])
    assert (ROOT / "benchmarks" / "results" / "line_tracking_error.png").stat().st_size > 10_000
