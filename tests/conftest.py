"""Shared fixtures. Keep this small: add fixtures at the end, do not restructure."""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np
import pytest

from planar_redundant.model.robot import PlanarRobot


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels() -> None:
    """Compile (or load) the numba kernels before any test, whatever the order the tests run in: the
    commands that tests start as sub-processes then find them in numba's cache and print no compile
    notice (``make setup`` runs ``planar-redundant warm-up`` for the same reason)."""
    from planar_redundant.cli import commands as cli

    assert cli.main(["warm-up"]) == 0


@pytest.fixture(scope="session")
def paper_robot() -> PlanarRobot:
    """The paper's 3R arm, links 0.4 / 0.3 / 0.3 m about world +Z."""
    return PlanarRobot.default()


@pytest.fixture
def random_q() -> Callable[..., np.ndarray]:
    """``random_q(robot, shape, seed)``: seeded configurations of shape (*shape, n_joints).

    Angles are drawn in [-2 pi, 2 pi] whatever the limits (kinematics must hold beyond
    them); a prismatic joint travels within its limits, or [-0.5, 0.5] m where unlimited.
    """

    def draw(robot: PlanarRobot, shape: tuple[int, ...] = (64,), seed: int = 0) -> np.ndarray:
        rng = np.random.default_rng(seed)
        prismatic = np.array([t == "prismatic" for t in robot.joint_types])
        lower = np.where(prismatic, np.where(np.isfinite(robot.lower), robot.lower, -0.5), -2 * np.pi)
        upper = np.where(prismatic, np.where(np.isfinite(robot.upper), robot.upper, 0.5), 2 * np.pi)
        return rng.uniform(lower, upper, (*shape, robot.n_joints))

    return draw


@pytest.fixture(scope="session")
def robot(paper_robot: PlanarRobot) -> PlanarRobot:
    """The paper's arm under the name most test files use (shared: tests must not modify it)."""
    return paper_robot


def paper_share_parameters() -> tuple[np.ndarray, np.ndarray]:
    """``(prm, q_prev)`` of the compiled share (``_fk_kernels.share_values``) for via point 3 of the
    paper's line, chained to a previous tip 1 cm off via point 2: the GA kernels' test objective."""
    import planar_redundant as pr
    from planar_redundant.planning.fitness import Fitness

    fitness = Fitness(PlanarRobot.default(), pr.paper.line_path().points, pr.paper.Q_INIT, pr.paper.LINE_WEIGHTS)
    prm = np.zeros(11)
    prm[:4] = fitness._c
    prm[4:6] = fitness.targets[3]
    prm[6:8], prm[8], prm[9], prm[10] = fitness.targets[2] + 0.01, fitness.desired_steps[2], 0.05, 1.0
    return prm, np.array(pr.paper.Q_INIT)


#: Set by ``make test`` (and so by .ci/run): a skipped test is a failure there. The compiled engine, the
#: notebook runner and Dask are all installed by the ``dev`` extra, so a skip means a broken set-up that
#: would otherwise pass silently.
CI_ENV = "PLANAR_REDUNDANT_CI"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> object:
    outcome = yield
    report = outcome.get_result()
    if os.environ.get(CI_ENV) == "1" and report.skipped and not hasattr(report, "wasxfail"):
        reason = (report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)).removeprefix("Skipped: ")
        report.outcome = "failed"
        report.longrepr = f"skipped under {CI_ENV}=1 (make test), which allows no skip: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector: pytest.Collector) -> object:
    """The same for a module skipped while collected (``pytest.importorskip`` at module level)."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get(CI_ENV) == "1" and report.skipped:
        reason = (report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)).removeprefix("Skipped: ")
        report.outcome = "failed"
        report.longrepr = f"skipped under {CI_ENV}=1 (make test), which allows no skip: {reason}"
