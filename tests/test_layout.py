"""The package's architecture as tests: parts as packages, imports flowing one way, no circles.

The import graph is read from the source with ``ast`` (every ``import`` statement, at module level or inside
a function: a lazy import is still a tie; imports under ``if TYPE_CHECKING:`` are not executed and do not
count). docs/architecture.md states the same rules for contributors.
"""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import planar_redundant as pr
from planar_redundant import _moved

PACKAGE = Path(pr.__file__).resolve().parent

#: The parts, lowest first: a module may import its own part and the parts listed before it.
LAYERS = ("base", "optim", "kernels", "model", "paths", "motion", "obstacles", "planning", "studies", "viz", "studio", "cli")
#: Modules of the base part (the top level of the package).
BASE = {"errors", "progress", "_validate", "_io", "_threads", "_moved"}


def _modules() -> dict[str, Path]:
    out = {}
    for f in PACKAGE.rglob("*.py"):
        parts = f.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = f
    return out


MODULES = _modules()


def _imports(path: Path) -> set[str]:
    """The package modules ``path`` imports (package-internal, resolved to modules), TYPE_CHECKING blocks excluded."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {
        id(k)
        for n in ast.walk(tree)
        if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test)
        for m in n.body
        for k in ast.walk(m)
    }
    names: set[str] = set()
    for n in ast.walk(tree):
        if id(n) in typing_only:
            continue
        if isinstance(n, ast.Import):
            names.update(a.name for a in n.names)
        elif isinstance(n, ast.ImportFrom) and n.module and n.level == 0:
            names.add(n.module)
            names.update(f"{n.module}.{a.name}" for a in n.names if f"{n.module}.{a.name}" in MODULES)
    resolved = set()
    for m in names:
        if not m.startswith("planar_redundant"):
            continue
        while m not in MODULES and "." in m:
            m = m.rsplit(".", 1)[0]
        resolved.add(m)
    return resolved


def _graph() -> dict[str, set[str]]:
    graph = {}
    for name, path in MODULES.items():
        # A module's own packages are imported before it whatever it writes: not an edge.
        graph[name] = {m for m in _imports(path) if m != name and not name.startswith(m + ".")}
    return graph


def _part(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in BASE:
        return "base"
    if parts[1] == "__main__":
        return "cli"
    return parts[1]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in graph:
                    continue
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    component = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        component.append(w)
                        if w == v:
                            break
                    if len(component) > 1:
                        out.append(sorted(component))
    return out


def test_the_cycle_finder_finds_a_planted_circle() -> None:
    """The oracle itself: a -> b -> c -> a and a self-contained d."""
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]


def test_no_import_circles() -> None:
    cycles = _cycles(_graph())
    assert not cycles, f"import circles: {cycles}"


def test_every_part_imports_only_itself_and_the_parts_below() -> None:
    rank = {p: i for i, p in enumerate(LAYERS)}
    wrong = []
    for module, imported in _graph().items():
        if module in ("planar_redundant", "planar_redundant._moved"):  # the facade and the old paths see everything
            continue
        for m in imported:
            a, b = _part(module), _part(m)
            if rank[b] > rank[a]:
                wrong.append(f"{module} ({a}) -> {m} ({b})")
    assert not wrong, "imports against the grain:\n" + "\n".join(sorted(wrong))


def test_kernels_and_optim_know_no_robot() -> None:
    """The numba kernels import only numba's operators of optim; optim imports nothing above the base."""
    graph = _graph()
    for module, imported in graph.items():
        if _part(module) == "kernels":
            assert imported <= {m for m in MODULES if m.startswith("planar_redundant.kernels")} | {
                "planar_redundant.optim._kernels"
            }, module
        if _part(module) == "optim":
            assert all(_part(m) in ("base", "optim") for m in imported), module


def test_every_module_lives_in_its_part() -> None:
    """The folder list reads as the architecture: at the top level only the base and the package's own files."""
    top = {p.stem for p in PACKAGE.glob("*.py")}
    assert top == BASE | {"__init__", "__main__"}
    parts = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    assert parts == set(LAYERS) - {"base"}


def test_every_part_is_imported_by_the_package_tree() -> None:
    """No module is orphaned: each one is imported by some other module, a test or an entry point."""
    imported = set().union(*_graph().values())
    for name in MODULES:
        if name.count(".") < 2 or name.endswith("__main__"):
            continue
        tests = " ".join(p.read_text(encoding="utf-8") for p in Path(__file__).parent.glob("*.py"))
        assert name in imported or name in tests, f"{name} is imported by nothing"


@pytest.mark.parametrize("old", sorted(_moved.MOVED))
def test_old_module_paths_import_the_moved_module(old: str) -> None:
    """``import planar_redundant.robot`` (before the layout) gives the very module at its new path, with a warning."""
    new = importlib.import_module(_moved.MOVED[old])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sys.modules.pop(old, None) if old != "planar_redundant.study" else None
        module = importlib.import_module(old)
    assert module is new
    if old != "planar_redundant.study":
        assert any(issubclass(w.category, DeprecationWarning) and _moved.MOVED[old] in str(w.message) for w in caught)


def test_old_paths_keep_the_public_functions() -> None:
    """``pr.study`` stays the function, ``pr.robot`` (an old module attribute) resolves to the moved module."""
    assert callable(pr.study) and not isinstance(pr.study, type(pr))
    with pytest.warns(DeprecationWarning, match="planar_redundant.model.robot"):
        sys.modules.pop("planar_redundant.robot", None)
        vars(pr).pop("robot", None)  # set by an earlier ``import planar_redundant.robot``
        assert pr.robot is importlib.import_module("planar_redundant.model.robot")
    assert callable(pr.study)


def test_old_import_lines_work_in_a_fresh_process() -> None:
    """A user's script from before the layout runs unchanged (warnings aside)."""
    code = (
        "import warnings; warnings.simplefilter('ignore')\n"
        "from planar_redundant.robot import PlanarRobot\n"
        "from planar_redundant.paper import line_path\n"
        "from planar_redundant.planner import plan\n"
        "from planar_redundant.study import Study\n"
        "import planar_redundant as pr\n"
        "from planar_redundant.studies import study as s\n"
        "assert callable(pr.study) and s.Study is Study\n"
        "p = plan(PlanarRobot.default(), line_path(n=3), 'analytic')\n"
        "assert p.success, p.message\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
