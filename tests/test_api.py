"""The public API: what ``planar_redundant`` exports, and names that do not hide each other."""

from __future__ import annotations

import ast
import importlib
import types
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr

PACKAGE = Path(pr.__file__).parent


def test_every_name_in_all_resolves_lazy_modules_included() -> None:
    """Each name of ``pr.__all__`` is an attribute; the lazily loaded modules are listed and are modules."""
    for name in pr.__all__:
        assert getattr(pr, name) is not None, name
    for name in ("drift", "plots", "smooth", "viz"):
        assert name in pr.__all__ and name in dir(pr)
        assert isinstance(getattr(pr, name), types.ModuleType)


def test_all_is_sorted_without_duplicates() -> None:
    """``__all__`` in ruff's isort order (constants, classes, then the rest), each name once."""
    names = pr.__all__
    assert len(set(names)) == len(names)

    def group(name: str) -> int:
        return 0 if name.isupper() else 1 if name[:1].isupper() else 2

    assert names == sorted(names, key=lambda n: (group(n), n))


def test_default_options_are_exported_as_the_planner_uses_them() -> None:
    """``pr.DEFAULT_GA_OPTIONS`` / ``pr.DEFAULT_PS_OPTIONS`` are the planner's defaults (Table 1), not copies."""
    assert pr.DEFAULT_GA_OPTIONS is pr.planner.DEFAULT_GA_OPTIONS
    assert pr.DEFAULT_PS_OPTIONS is pr.planner.DEFAULT_PS_OPTIONS
    assert pr.DEFAULT_GA_OPTIONS.population_size == 100


def test_the_results_module_is_not_hidden_by_the_plan_function() -> None:
    """``import planar_redundant.planning.result as m`` gives the module; no module is named like ``pr.plan``."""
    import planar_redundant.planning.result as m

    assert isinstance(m, types.ModuleType) and m.Plan is pr.Plan and m.Stage is pr.Stage
    assert callable(pr.plan) and not isinstance(pr.plan, types.ModuleType)
    with pytest.raises(ModuleNotFoundError, match=r"'planar_redundant\.plan'"):
        importlib.import_module("planar_redundant.plan")


def test_planar_path_and_pathlib_path_keep_their_names() -> None:
    """``pr.Path`` and ``pr.paths.Path`` are the planar path, not ``pathlib.Path``."""
    assert pr.Path is pr.paths.Path
    assert pr.Path is not Path
    assert isinstance(pr.paper.line_path(), pr.Path) and not isinstance(pr.paper.line_path(), Path)


def _imported_modules(source: Path) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(source.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


def test_interpolate_sits_below_the_results() -> None:
    """interpolate.py imports neither the results nor the planner (it reads plans through a protocol)."""
    imported = _imported_modules(PACKAGE / "motion" / "interpolate.py")
    assert not {m for m in imported if m.startswith(("planar_redundant.planning.result", "planar_redundant.planning.planner"))}


def test_interpolate_samples_any_object_with_the_protocols_attributes(robot: pr.PlanarRobot) -> None:
    """sample_plan needs only joint_names, q, times, duration and sample(t): a plain stand-in gives the plan's frames."""
    from planar_redundant.motion.interpolate import sample_plan

    path = pr.paper.line_path(n=4)
    plan = pr.plan(robot, path, "analytic")

    class StandIn:
        joint_names = tuple(plan.joint_names)
        q = plan.q
        times = plan.times
        duration = plan.duration

        def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            return plan.sample(t)

    ours, theirs = sample_plan(robot, plan, fps=10.0), sample_plan(robot, StandIn(), fps=10.0)
    np.testing.assert_array_equal(ours.q, theirs.q)
    np.testing.assert_array_equal(ours.tip, theirs.tip)


def test_jacobian_unchecked_is_public_and_equals_jacobian_batch(robot: pr.PlanarRobot, random_q) -> None:
    """``PlanarRobot.jacobian_unchecked`` (the hot-loop Jacobian) is jacobian_batch without the checks."""
    q = random_q(robot, (5, 3), seed=1)
    np.testing.assert_array_equal(robot.jacobian_unchecked(q), robot.jacobian_batch(q))
    assert robot.jacobian_unchecked(q).shape == (5, 3, 2, robot.n_joints)
