"""What a program imports is what it uses (issue 27): each check runs in a fresh interpreter.

``import planar_redundant`` loads only the exceptions; Pinocchio comes with the robot, numba with
the first plan, toppra with the first retime, matplotlib with ``pr.plots``, meshcat with ``pr.viz``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numpy", "pinocchio", "coal", "numba", "scipy", "scipy.optimize", "toppra", "matplotlib", "meshcat")


def loaded_after(code: str) -> set[str]:
    """The heavy modules in ``sys.modules`` after running ``code`` in a new interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300, check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_import_planar_redundant_loads_none_of_the_heavy_dependencies() -> None:
    assert loaded_after("import planar_redundant") == set()


def test_the_public_names_still_resolve_and_load_what_they_need() -> None:
    """``pr.PlanarRobot`` brings Pinocchio (and its coal) but not numba, toppra, matplotlib or meshcat."""
    loaded = loaded_after("import planar_redundant as pr\nrobot = pr.PlanarRobot.default()\nassert pr.Path is pr.paths.Path")
    assert {"numpy", "pinocchio"} <= loaded
    assert not loaded & {"numba", "toppra", "matplotlib", "meshcat", "scipy.optimize"}


def test_a_plan_does_not_load_the_figures_playback_or_retiming_libraries() -> None:
    loaded = loaded_after(
        "import planar_redundant as pr\n"
        "pr.plan(pr.PlanarRobot.default(), pr.paper.line_path(n=4), q_init=pr.paper.Q_INIT, seed=0,"
        " ga_options=pr.optim.GAOptions(population_size=10, max_generations=3))"
    )
    assert not loaded & {"toppra", "matplotlib", "meshcat", "scipy.optimize"}


@pytest.mark.parametrize(("name", "module"), [("plots", "matplotlib"), ("viz.export_html", "meshcat")])
def test_lazy_modules_load_their_library_on_first_use(name: str, module: str) -> None:
    assert module in loaded_after(f"import planar_redundant as pr\npr.{name}")


def test_pr_study_stays_the_function_whatever_imports_its_module_first() -> None:
    """Importing the study module (as the CLI does), also by its old path, must not replace the function ``pr.study``."""
    code = (
        "import sys, types, warnings\nimport planar_redundant as pr\n"
        "import planar_redundant.studies.study\n"
        "from planar_redundant.studies.study import parse_seeds\n"
        "warnings.simplefilter('ignore', DeprecationWarning)\n"
        "import planar_redundant.study  # the old path (planar_redundant._moved) binds a module named study\n"
        "assert callable(pr.study) and not isinstance(pr.study, types.ModuleType), pr.study\n"
        "assert pr.study is sys.modules['planar_redundant.studies.study'].study\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)


def test_a_retime_loads_toppra_but_not_matplotlib_and_toppra_can_still_plot() -> None:
    """toppra's top-level ``import matplotlib.pyplot`` is deferred (planar_redundant.motion._toppra): a retime
    loads no matplotlib, a later ``import matplotlib.pyplot`` is the real module, and toppra's ``plt`` reaches it."""
    code = (
        "import sys\nimport planar_redundant as pr\n"
        "robot = pr.PlanarRobot.default()\n"
        "plan = pr.plan(robot, pr.paper.line_path(n=4), q_init=pr.paper.Q_INIT, seed=0,"
        " ga_options=pr.optim.GAOptions(population_size=10, max_generations=3))\n"
        "pr.retime(plan, velocity=1.0, acceleration=5.0)\n"
        "assert 'toppra' in sys.modules and 'matplotlib' not in sys.modules, sorted(sys.modules)\n"
        "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
        "import toppra.algorithm.algorithm as algorithm, toppra.parametrizer as parametrizer\n"
        "assert type(plt).__name__ == 'module' and plt.__file__.endswith('pyplot.py')\n"
        "assert algorithm.plt.figure is plt.figure and parametrizer.plt.subplots is plt.subplots\n"
        "assert sys.modules['matplotlib.pyplot'] is plt and matplotlib.pyplot is plt\n"
    )
    assert "toppra" in loaded_after(code)
