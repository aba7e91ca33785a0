"""The README's examples run, and what their comments say they print is what they print.

Every ```python block of README.md is executed in a fresh namespace in a temporary working directory
(they write files). The README is the front page: five ten-line examples (the paper, your own arm,
obstacles, retime, study), each checked here against an oracle of its own where it promises something.
"""

from __future__ import annotations

import csv
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"^```python\n(.*?)^```", README, re.S | re.M)
USES = ("paper", "own arm", "obstacles", "retime", "study")


def _block(use: str) -> str:
    return BLOCKS[USES.index(use)]


def _run(use: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> tuple[dict, str]:
    monkeypatch.setenv("MPLBACKEND", "agg")
    monkeypatch.chdir(tmp_path)
    scope: dict = {"__name__": "readme"}
    with warnings.catch_warnings():
        # The front page teaches public paths only, none of the old module paths (planar_redundant._moved).
        warnings.filterwarnings("error", message=r"planar_redundant\.\S+ moved to", category=DeprecationWarning)
        exec(compile(_block(use), f"README.md ({use})", "exec"), scope)
    return scope, capsys.readouterr().out


def test_the_readme_is_a_front_page() -> None:
    """The two commands, one picture, one example per main use, and links into every docs page."""
    assert len(BLOCKS) == len(USES)
    assert all(len([line for line in block.splitlines() if line.strip()]) <= 10 for block in BLOCKS)
    assert "make reproduce" in README and "make test" in README
    assert len(re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README)) == 1
    linked = set(re.findall(r"\]\(docs/([^)#]+)\)", README))
    for target in linked:
        assert (ROOT / "docs" / target).is_file(), target
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").glob("*.md")}
    assert pages <= linked | {"index.md"} | {"reference/index.md"}, sorted(pages - linked)


def test_paper(tmp_path, monkeypatch, capsys) -> None:
    _, out = _run("paper", tmp_path, monkeypatch, capsys)
    shown = re.search(r"E_e=(\S+) m\s+D_j=(\S+)", _block("paper"))
    assert shown is not None and f"E_e={shown.group(1)} m" in out and f"D_j={shown.group(2)}" in out
    # the same numbers as the results table's row (docs/results.md, generated from a reproduce run)
    row = next(line for line in (ROOT / "docs" / "results.md").read_text().splitlines()
               if line.startswith("| circle | gps | sequential |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[3] == f"{float(shown.group(1)):.2e}" and cells[5] == shown.group(2)
    assert (tmp_path / "plan.json").is_file() and (tmp_path / "playback.html").stat().st_size > 10_000
    assert list((tmp_path / "figures").glob("*.png"))


def test_own_arm(tmp_path, monkeypatch, capsys) -> None:
    scope, out = _run("own arm", tmp_path, monkeypatch, capsys)
    assert out.splitlines()[0] == re.search(r"print\(arm.reach\(\)\)\s+# (\([^)]*\))", _block("own arm")).group(1)
    arm, plan, path = scope["arm"], scope["plan"], scope["path"]
    # the tracking error recomputed from the joints with the robot's forward kinematics
    assert plan.success and np.linalg.norm(arm.fk(plan.q) - path.points, axis=1).max() < 1e-12


def test_obstacles(tmp_path, monkeypatch, capsys) -> None:
    scope, out = _run("obstacles", tmp_path, monkeypatch, capsys)
    comment = re.search(r"# True (.*?) \(\.\.\.\)", _block("obstacles")).group(1)
    assert out.startswith(f"True {comment}")
    robot, plan, post = scope["robot"], scope["plan"], scope["post"]
    # own geometry: the links as segments between joint origins (2 cm capsules: the shipped arm's
    # collision cylinders), at 1 kHz, kept 1 cm clear of the post
    t = np.linspace(0.0, plan.duration, int(plan.duration * 1000) + 1)
    joints = robot.joint_positions(plan.sample(t)[0])
    a, b = joints[:, :-1], joints[:, 1:]
    c = np.asarray(post.center)
    s = np.clip(np.einsum("tki,tki->tk", c - a, b - a) / np.einsum("tki,tki->tk", b - a, b - a), 0.0, 1.0)
    d = np.linalg.norm(a + s[..., None] * (b - a) - c, axis=-1) - 0.02 - post.radius
    assert d.min() >= 0.01 - 1e-4


def test_retime(tmp_path, monkeypatch, capsys) -> None:
    scope, out = _run("retime", tmp_path, monkeypatch, capsys)
    fast = scope["fast"]
    before, after = out.splitlines()[0].split(" -> ")
    assert float(before) == 5.0 and f"{float(after):.2f}" == re.search(r"about (\S+) s", _block("retime")).group(1)
    # the limits on a denser, offset sampling than the example's
    _, qd, qdd = fast.sample(np.linspace(0.0, fast.duration, 20_001)[1:-1] - 1e-7)
    assert np.abs(qd).max() <= 1.0 * (1 + 1e-6) and np.abs(qdd).max() <= 5.0 * (1 + 1e-6)
    with open(tmp_path / "trajectory.csv") as f:
        rows = list(csv.reader(row for row in f if not row.startswith("#")))
    assert rows[0][0] == "t" and float(rows[-1][0]) == pytest.approx(fast.duration, abs=0.01)


def test_study(tmp_path, monkeypatch, capsys) -> None:
    scope, out = _run("study", tmp_path, monkeypatch, capsys)
    s = scope["s"]
    assert len(s.records) == 2 * 2 * 10
    gps = [r for r in s.records if r["method"] == "gps"]
    assert all(r["success"] for r in gps) and not any(r["success"] for r in s.records if r["method"] == "ga")
    assert "| line | gps | sequential | 10 | 100 % |" in out
    for name in ("study.csv", "study.json", "study.md"):
        assert (tmp_path / "study" / name).is_file()
    assert (tmp_path / "study.png").is_file()


def test_the_docs_home_page_repeats_the_readme() -> None:
    """docs/index.md carries the README's introduction and its two commands (links adjusted to the site),
    and includes the five examples from README.md itself: the two front pages cannot drift apart."""
    home = (ROOT / "docs" / "index.md").read_text()
    intro = README.split("## The two commands")[0].split("\n", 2)[2].strip()
    commands = README.split("## The two commands")[1].split("\n## ")[0].strip().replace("](docs/", "](")
    assert intro in home and commands in home
    assert '--8<-- "README.md:examples"' in home and "<!-- --8<-- [start:examples] -->" in README
