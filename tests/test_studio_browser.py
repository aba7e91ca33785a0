"""The studio page in a real browser: the system Chromium driven by playwright, with real pointer drags.

Chromium is Debian's (``/usr/bin/chromium``, installed by ``make test``), started by playwright
through ``executable_path`` with a new empty profile (playwright's own browser download is not
used). What the page shows is checked against oracles of the test's own: the plan drawn is
re-planned here from the page's scene with ``pr.plan`` (bit for bit), and the clearance of the
re-routed arm is measured with the test's own point-to-segment geometry on the motion sampled
at 1 kHz.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _studio import running_studio

import planar_redundant as pr
from planar_redundant.studio import Scene, read_scene

pytestmark = [pytest.mark.browser, pytest.mark.slow]

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("bench_studio", ROOT / "benchmarks" / "bench_studio.py")
bench = importlib.util.module_from_spec(_spec)  # type: ignore[arg-type]
_spec.loader.exec_module(bench)  # type: ignore[union-attr]

#: The obstacle the paper's line plan runs its links through (as tests/test_cli_obstacles.py's HIT).
HIT_CENTRE, HIT_RADIUS = (-0.042, 0.603), 0.04


@pytest.fixture(scope="module")
def studio():
    if not Path(bench.CHROMIUM).exists():
        pytest.fail(f"Chromium is not installed at {bench.CHROMIUM}: run `make test` (it installs Debian's chromium)")
    with running_studio() as (_proc, url):
        yield url


@pytest.fixture
def page(studio, tmp_path: Path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        context = bench.launch(pw, tmp_path / "profile")  # a new empty user-data-dir
        try:
            page = bench.open_page(context, studio)
            yield page
            assert not page.errors, page.errors
        finally:
            context.close()


def page_plan(page) -> pr.Plan:
    return pr.Plan.from_dict(page.evaluate("() => window.studio.plan.plan"))


def set_field(page, selector: str, value: str) -> None:
    before = bench.drawn(page)
    page.fill(selector, value)
    page.press(selector, "Tab")  # the change event
    bench.wait_drawn(page, before)


def point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from ``p`` (2,) to segments ``a``-``b`` (..., 2) [m] (own closed form: clamp the projection)."""
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[..., None] * ab - p, axis=-1)


def link_clearance(robot: pr.PlanarRobot, plan: pr.Plan, centre, radius: float) -> float:
    """Least distance between the link capsules and a circle along the motion sampled at 1 kHz and offset."""
    t = np.clip(np.arange(0.0, plan.duration, 1e-3) + 3.7e-4, 0.0, plan.duration)
    joints = robot.joint_positions(plan.sample(t)[0])  # (m, n + 1, 2)
    capsule = pr.obstacles.arm_geometry(robot, plan.link_radius).radii
    d = point_segment(np.asarray(centre), joints[:, :-1], joints[:, 1:]) - np.asarray(capsule) - radius
    return float(d.min())


def test_dragging_an_obstacle_onto_the_path_reroutes_the_plan_with_the_clearance_kept(
    page, paper_robot: pr.PlanarRobot
) -> None:
    set_field(page, "#clearance", "0.01")
    before = page_plan(page)
    assert link_clearance(paper_robot, before, HIT_CENTRE, HIT_RADIUS) < 0.01  # the links run through the obstacle
    drawn = bench.drawn(page)
    page.click("#add-circle")
    bench.wait_drawn(page, drawn)
    (obstacle,) = page.evaluate("() => window.studio.scene.obstacles")
    centre, radius = obstacle["center"], obstacle["radius"]
    # Shrink it with its radius handle, then drag it by its body into the arm's way.
    bench.drag(page, [centre[0] + radius, centre[1]], [centre[0] + HIT_RADIUS, centre[1]])
    bench.drag(page, centre, HIT_CENTRE, steps=12)
    (obstacle,) = page.evaluate("() => window.studio.scene.obstacles")
    assert math.dist(obstacle["center"], HIT_CENTRE) < 0.01 and abs(obstacle["radius"] - HIT_RADIUS) < 0.005
    assert page.is_hidden("#error"), page.inner_text("#error")
    after = page_plan(page)
    readout = float(page.get_attribute("#headline", "data-clearance"))
    assert readout >= 0.01 and page.get_attribute("#headline", "data-success") == "true"
    assert readout == after.min_clearance.distance
    assert "min clearance" in page.inner_text("#headline")
    # The motion drawn keeps the clearance by the test's own geometry, densely sampled.
    assert link_clearance(paper_robot, after, obstacle["center"], obstacle["radius"]) >= 0.01 - 1e-6
    assert not np.array_equal(after.q, before.q)
    # What is drawn is what pr.plan gives for the page's scene.
    scene = page.evaluate("() => sceneDocument()")
    want = Scene.from_dict(scene).plan(paper_robot)
    np.testing.assert_array_equal(after.q, want.q)
    # The arm drawn in the plane is the plan's (frames of the view at their times).
    view = page.evaluate("() => window.studio.plan.view")
    q = after.sample(np.array(view["t"]))[0]
    np.testing.assert_allclose(np.array(view["arm"])[:, -1], paper_robot.fk_pinocchio(q), atol=2e-6)


def test_dragging_the_line_end_outside_the_reach_shows_the_error_and_keeps_the_last_plan(
    page, paper_robot: pr.PlanarRobot
) -> None:
    end = bench.line_end(page)
    bench.drag(page, end, [0.75, 0.8])  # r = 1.10 m > 1 m, still on the editor
    assert page.is_visible("#error")
    message = page.inner_text("#error")
    assert "outside the workspace" in message and "stale" in message
    bad = page.evaluate("() => [...document.querySelectorAll('.via.bad')].map(e => Number(e.dataset.via))")
    assert bad and 19 in bad  # the line's last via point, highlighted
    assert page.evaluate("() => window.studio.stale") is True
    assert "STALE" in page.inner_text("#headline")
    assert page.locator("#editor .stale #arm").count() == 1  # the last good plan is still drawn, marked stale
    # The plan kept is the last good one: the page re-plans while the pointer moves (debounced), so
    # on a loaded machine that may be a point of the drag still inside the reach rather than the
    # plan before it. Whichever it was, it is what pr.plan gives for the scene it answered, whose
    # line ends inside the reach, not where the pointer was released.
    kept = page.evaluate("() => window.studio.planScene")
    kept_end = kept["path"]["shape"]["end"]
    assert math.hypot(*kept_end) <= 1.0 and kept_end != bench.line_end(page)
    np.testing.assert_array_equal(page_plan(page).q, Scene.from_dict(kept).plan(paper_robot).q)
    # Back inside: the error goes, a fresh plan is drawn.
    bench.drag(page, [0.75, 0.8], end)
    assert page.is_hidden("#error")
    assert page.evaluate("() => window.studio.stale") is False


def test_a_saved_scene_loads_back_and_plans_the_same_in_the_page_and_on_the_command_line(
    page, tmp_path: Path, paper_robot: pr.PlanarRobot
) -> None:
    set_field(page, "#seed", "7")
    bench.drag(page, bench.line_end(page), [0.15, 0.85])
    saved = page_plan(page)
    with page.expect_download() as info:
        page.click("#save-scene")
    scene_file = tmp_path / "scene.json"
    info.value.save_as(scene_file)
    scene = read_scene(scene_file)  # what `plan --scene` reads
    assert scene.shape["kind"] == "line" and scene.options["seed"] == 7
    np.testing.assert_array_equal(scene.plan(paper_robot).q, saved.q)
    # Change the page, then load the file back.
    bench.drag(page, bench.line_end(page), [0.3, 0.7])
    set_field(page, "#seed", "3")
    assert not np.array_equal(page_plan(page).q, saved.q)
    bench.load_scene(page, scene_file)
    assert page.input_value("#seed") == "7"
    np.testing.assert_array_equal(page_plan(page).q, saved.q)
    # The command line plans the same file to the same joints.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run(
        [sys.executable, "-m", "planar_redundant", "plan", "--scene", str(scene_file), "--out", str(tmp_path / "out"),
         "--no-figures", "--no-html", "--quiet"],
        capture_output=True, text=True, env=env, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    np.testing.assert_array_equal(pr.Plan.load(tmp_path / "out" / "plan.json").q, saved.q)
    # Downloads: plan.json is the plan drawn; trajectory.csv is its export.
    with page.expect_download() as info:
        page.click("#download-plan")
    info.value.save_as(tmp_path / "plan.json")
    np.testing.assert_array_equal(pr.Plan.load(tmp_path / "plan.json").q, saved.q)
    with page.expect_download() as info:
        page.click("#download-csv")
    info.value.save_as(tmp_path / "trajectory.csv")
    saved.export_trajectory(tmp_path / "expected.csv")
    assert (tmp_path / "trajectory.csv").read_text() == (tmp_path / "expected.csv").read_text()


def test_the_3d_view_and_the_time_slider_follow_the_plan(page) -> None:
    page.wait_for_function("() => window.studio.frames3d !== null")
    frames = page.evaluate("() => window.studio.frames3d.frames.length")
    assert frames >= 2
    arm_at = lambda: page.get_attribute("#arm", "points")  # noqa: E731
    first = arm_at()
    page.fill("#time", "1000")
    page.dispatch_event("#time", "input")
    assert page.evaluate("() => window.studio.time") == pytest.approx(page_plan(page).duration)
    assert arm_at() != first
    # The tip node of the meshcat scene is where the plane drawing puts it (same plan, same time).
    tip3d = page.evaluate(
        """() => { const f = window.studio.frames3d, k = f.frames.length - 1, names = window.studio.robot.meshcat.nodes;
                  const j = names.indexOf('robot/joints/joint_' + window.studio.robot.joints.length);
                  return f.frames[k][j].slice(12, 14); }"""
    )
    arm = page.evaluate("() => { const v = window.studio.plan.view; return v.arm[v.arm.length - 1]; }")
    np.testing.assert_allclose(tip3d, arm[-2], atol=1e-5)  # the last joint's origin, world = plane for this arm
    page.click("#play")
    page.wait_for_function("() => window.studio.time > 0.2 && window.studio.time < 4.9")
    page.click("#play")


def test_latency_from_release_to_drawing_is_measured(page, tmp_path: Path) -> None:
    """The measure the README reports (benchmarks/bench_studio.py): every drag gets its latency; no time is asserted."""
    plain = bench.measure(page, drags=3, warm=1)
    scene = tmp_path / "obstacles.json"
    scene.write_text(json.dumps(bench.scene_with_obstacles(page)))
    bench.load_scene(page, scene)
    assert len(page.evaluate("() => window.studio.scene.obstacles")) == 3
    crowded = bench.measure(page, drags=3, warm=1)
    assert len(plain) == len(crowded) == 3 and all(v > 0 and math.isfinite(v) for v in plain + crowded)
    assert float(page.get_attribute("#headline", "data-clearance")) >= 0.01


def test_polygons_are_added_reshaped_by_their_vertices_and_deleted_with_the_pointer(page) -> None:
    drawn = bench.drawn(page)
    page.click("#add-polygon")
    bench.wait_drawn(page, drawn)
    vertices = lambda: page.evaluate("() => window.studio.scene.obstacles[0].vertices")  # noqa: E731
    v = vertices()
    assert len(v) == 3
    inside = np.mean(v, axis=0).tolist()
    before = bench.drawn(page)
    page.keyboard.down("Shift")
    page.mouse.dblclick(*bench.screen(page, inside))
    page.keyboard.up("Shift")
    bench.wait_drawn(page, before)
    assert len(vertices()) == 4
    moved = vertices()[1]
    bench.drag(page, moved, [moved[0] - 0.05, moved[1] + 0.02])
    assert math.dist(vertices()[1], [moved[0] - 0.05, moved[1] + 0.02]) < 0.01
    plan = page_plan(page)
    assert plan.obstacles[0].vertices.shape == (4, 2)  # the plan is made around the polygon as edited
    before = bench.drawn(page)
    page.mouse.dblclick(*bench.screen(page, vertices()[1]))
    bench.wait_drawn(page, before)
    assert len(vertices()) == 3
    before = bench.drawn(page)
    page.mouse.dblclick(*bench.screen(page, np.mean(vertices(), axis=0).tolist()))
    bench.wait_drawn(page, before)
    assert page.evaluate("() => window.studio.scene.obstacles.length") == 0
    assert page_plan(page).obstacles == ()


def test_free_via_points_are_added_dragged_and_deleted_with_the_pointer(page) -> None:
    before = bench.drawn(page)
    page.select_option("#path-kind", "free")
    bench.wait_drawn(page, before)
    points = lambda: page.evaluate("() => window.studio.scene.path.shape.points")  # noqa: E731
    n = len(points())
    assert n == 20
    before = bench.drawn(page)
    page.mouse.dblclick(*bench.screen(page, [0.0, 0.95]))  # empty plane: a via point at the end
    bench.wait_drawn(page, before)
    assert len(points()) == n + 1 and math.dist(points()[-1], [0.0, 0.95]) < 0.01
    plan = page_plan(page)
    assert math.dist(plan.path.points[-1], points()[-1]) < 1e-12  # planned through the point as placed
    bench.drag(page, points()[-1], [-0.05, 0.9])
    assert math.dist(points()[-1], [-0.05, 0.9]) < 0.01
    before = bench.drawn(page)
    page.mouse.dblclick(*bench.screen(page, points()[-1]))
    bench.wait_drawn(page, before)
    assert len(points()) == n
