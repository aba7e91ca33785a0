"""Playback checked in a real browser: headless Chromium screenshots, judged by their pixels.

Chromium renders WebGL with SwiftShader (no GPU needed). ``--virtual-time-budget``
lets the page run for that many milliseconds of virtual time before the screenshot,
so an early and a late budget show the animation at two moments. The suite installs
nothing: ``make test`` (and so ``.ci/run``) installs Debian's ``chromium`` first; if
it is missing these tests fail, saying so, rather than skip.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.colors
import matplotlib.image
import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.viz import SceneStyle, server

pytestmark = [pytest.mark.browser, pytest.mark.slow]

WINDOW = (800, 600)
STYLE = SceneStyle()


def chromium() -> str:
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("Chromium is not installed: run `make test` (it installs Debian's `chromium` package) or `sudo apt-get install chromium`")


def screenshot(url: str, png: Path, budget_ms: int, timeout: float = 180.0) -> np.ndarray:
    """Render ``url`` headless after ``budget_ms`` of virtual time; the (h, w, 3) uint8 picture."""
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        command = [
            chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
            f"--virtual-time-budget={budget_ms}", f"--screenshot={png}", f"--window-size={WINDOW[0]},{WINDOW[1]}",
            "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
            f"--user-data-dir={profile}", url,
        ]  # fmt: skip
        # Its own session, so that on a timeout exactly this browser's process group is ended.
        browser = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        try:
            _, stderr = browser.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            server.terminate_process_group(browser)
            pytest.fail(f"Chromium did not finish within {timeout:g} s rendering {url}")
        finally:
            server.terminate_process_group(browser)
    if not png.is_file():
        pytest.fail(f"Chromium wrote no screenshot (exit code {browser.returncode}): {stderr.decode(errors='replace')[-2000:]}")
    image = matplotlib.image.imread(png)[..., :3]
    assert image.shape[:2] == (WINDOW[1], WINDOW[0])
    return np.round(image * 255).astype(np.uint8)


def colour_mask(image: np.ndarray, rgb: tuple[float, float, float], tolerance: int = 30) -> np.ndarray:
    """Pixels within ``tolerance`` (per channel, 0-255) of an unlit colour (the paths use unlit materials)."""
    target = np.round(np.asarray(rgb) * 255)
    return np.all(np.abs(image.astype(int) - target) <= tolerance, axis=-1)


def hue_mask(image: np.ndarray, rgb: tuple[float, float, float], window_deg: float = 15.0) -> np.ndarray:
    """Saturated pixels whose hue is near that of ``rgb``: a lit, shaded link keeps its hue."""
    hsv = matplotlib.colors.rgb_to_hsv(image / 255.0)
    hue = matplotlib.colors.rgb_to_hsv(np.asarray(rgb, dtype=float))[0]
    distance = np.abs((hsv[..., 0] - hue + 0.5) % 1.0 - 0.5) * 360
    return (distance <= window_deg) & (hsv[..., 1] >= 0.5) & (hsv[..., 2] >= 0.2)


def robot_masks(image: np.ndarray, n_links: int) -> list[np.ndarray]:
    paths = colour_mask(image, STYLE.desired_colour) | colour_mask(image, STYLE.traced_colour)
    return [hue_mask(image, STYLE.link_colours[k]) & ~paths for k in range(n_links)]


def check_scene(image: np.ndarray, n_links: int) -> np.ndarray:
    """Assert the robot's link colours and both path colours are drawn; return the robot's pixel mask."""
    assert np.mean(np.all(image == 255, axis=-1)) > 0.5, "the background is not mostly white"
    assert colour_mask(image, STYLE.desired_colour).sum() > 500, "desired path / via points missing"
    assert colour_mask(image, STYLE.traced_colour).sum() > 200, "traced path missing"
    masks = robot_masks(image, n_links)
    for k, mask in enumerate(masks):
        assert mask.sum() > 300, f"link {k + 1} (colour {STYLE.link_colours[k]}) missing: {mask.sum()} pixels"
    return np.any(masks, axis=0)


def assert_moved(early: np.ndarray, late: np.ndarray) -> None:
    union = (early | late).sum()
    changed = (early ^ late).sum() / union
    assert changed > 0.3, f"the robot did not move: only {changed:.0%} of its pixels changed"


@pytest.fixture(scope="module")
def paper_line_plan() -> tuple[pr.PlanarRobot, pr.Plan]:
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(), "gps", weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0)
    return robot, plan


def test_exported_html_plays_the_paper_line_by_itself(paper_line_plan, tmp_path):
    robot, plan = paper_line_plan
    html = pr.viz.export_html(robot, plan, tmp_path / "line.html", loop=False)
    assert server.live_servers() == []
    early = screenshot(html.as_uri(), tmp_path / "early.png", budget_ms=300)
    late = screenshot(html.as_uri(), tmp_path / "late.png", budget_ms=8000)  # past the 5 s path: the last pose
    assert_moved(check_scene(early, robot.n_joints), check_scene(late, robot.n_joints))


def test_live_viewer_shows_the_pose_it_is_given(paper_line_plan, tmp_path):
    robot, plan = paper_line_plan
    with pr.viz.Viewer(robot, quiet=True) as viewer:
        viewer.show(plan)
        first = screenshot(viewer.url, tmp_path / "first.png", budget_ms=2000)
        viewer.display(plan.q[-1])
        last = screenshot(viewer.url, tmp_path / "last.png", budget_ms=2000)
        process = viewer.server.process
    assert process.poll() is not None
    assert_moved(check_scene(first, robot.n_joints), check_scene(last, robot.n_joints))
