"""Playback checked in a real browser: headless Chromium screenshots, judged by their pixels.

Chromium renders WebGL with SwiftShader (no GPU needed). ``--virtual-time-budget``
lets the page run for that many milliseconds of virtual time before the screenshot,
so an early and a late budget show the animation at two moments. The suite installs
nothing: ``make test`` (and so ``.ci/run``) installs Debian's ``chromium`` first; if
it is missing these tests fail, saying so, rather than skip.
"""

from __future__ import annotations

import re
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


def screenshot(url: str, png: Path, budget_ms: int, timeout: float = 60.0, attempts: int = 3) -> np.ndarray:
    """Render ``url`` headless after ``budget_ms`` of virtual time; the (h, w, 3) uint8 picture.

    Headless Chromium with a virtual-time budget now and then never exits on a loaded machine
    (seen once in a CI run: 180 s, while the same page rendered in 2 s before and after); such a
    hang gets one more try in a fresh profile, and the test fails if that one hangs too.
    """
    for attempt in range(1, attempts + 1):
        with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
            command = [
                chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader", f"--virtual-time-budget={budget_ms}", f"--screenshot={png}",
                f"--window-size={WINDOW[0]},{WINDOW[1]}", "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--no-first-run", f"--user-data-dir={profile}", url,
            ]  # fmt: skip
            # Its own session, so that on a timeout exactly this browser's process group is ended.
            browser = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
            try:
                _, stderr = browser.communicate(timeout=timeout)
                break
            except subprocess.TimeoutExpired:
                if attempt == attempts:
                    pytest.fail(f"Chromium did not finish within {timeout:g} s rendering {url} ({attempts} attempts)")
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


def luminance(rgb: np.ndarray) -> np.ndarray:
    """WCAG relative luminance of sRGB colours (..., 3) in [0, 1]."""
    c = np.asarray(rgb, dtype=float)
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return linear @ np.array([0.2126, 0.7152, 0.0722])


def contrast(a: np.ndarray, b: np.ndarray) -> float:
    """WCAG contrast ratio of two colours (1 = none, 21 = black on white)."""
    la, lb = sorted((float(luminance(a)), float(luminance(b))), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def check_scene(image: np.ndarray, n_links: int) -> np.ndarray:
    """Assert the background, the robot's link colours and both path colours are drawn; return the robot's pixel mask."""
    assert colour_mask(image, STYLE.background, tolerance=3).mean() > 0.5, f"the background is not mostly {STYLE.background}"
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


def test_an_arm_without_materials_reads_against_the_background(paper_line_plan, tmp_path):
    """URDF visuals without a material are drawn in the link colours, and links, joints and paths contrast with the background."""
    _, plan = paper_line_plan
    xml = open(pr.model.robot.default_urdf_path(), encoding="utf-8").read()
    xml = re.sub(r'<material name="colour_\d">.*?</material>|<material name="colour_\d" />', "", xml, flags=re.S)
    plain = pr.PlanarRobot.from_urdf(xml, tip="tool0")
    html = pr.viz.export_html(plain, plan, tmp_path / "plain.html", loop=False)
    image = screenshot(html.as_uri(), tmp_path / "plain.png", budget_ms=8000)
    masks = robot_masks(image, plain.n_joints)
    check_scene(image, plain.n_joints)
    for k, mask in enumerate(masks):
        seen = np.median(image[mask], axis=0) / 255
        assert contrast(seen, STYLE.background) > 2.5, f"link {k + 1} drawn {seen} hardly contrasts with the background"
    # The joints: off-white spheres, bright and unsaturated where lit.
    hsv = matplotlib.colors.rgb_to_hsv(image / 255.0)
    joints = (hsv[..., 1] < 0.25) & (hsv[..., 2] > 0.7)
    assert joints.sum() > 100, f"joint spheres missing: {joints.sum()} pixels"
    assert contrast(np.median(image[joints], axis=0) / 255, STYLE.background) > 3
    for colour in (STYLE.desired_colour, STYLE.traced_colour):
        assert contrast(np.asarray(colour), STYLE.background) > 3


def test_a_white_meshed_arm_reads_against_the_background(tmp_path):
    """example-robot-data's asr_twodof (white and blue COLLADA meshes, their own materials) stands out from the background."""
    robot = pr.PlanarRobot.from_example_robot_data("asr_twodof")
    angles = np.linspace(0.2, 1.0, 8)
    path = pr.paths.from_points(robot.base + 0.8 * robot.reach()[1] * np.stack([np.cos(angles), np.sin(angles)], axis=1), 2.0)
    plan = pr.plan(robot, path, "pinv", q_init=robot.neutral())
    html = pr.viz.export_html(robot, plan, tmp_path / "asr.html", loop=False)
    image = screenshot(html.as_uri(), tmp_path / "asr.png", budget_ms=4000)
    paths = colour_mask(image, STYLE.desired_colour) | colour_mask(image, STYLE.traced_colour)
    arm = ~colour_mask(image, STYLE.background, tolerance=12) & ~paths
    arm[:25, WINDOW[0] // 2:] = False  # meshcat's "Open Controls" bar
    assert arm.mean() > 0.05, f"the arm covers only {arm.mean():.1%} of the view"
    # Its white parts (light, unsaturated pixels) in particular: on a white page they would vanish.
    hsv = matplotlib.colors.rgb_to_hsv(image / 255.0)
    white = arm & (hsv[..., 1] < 0.15) & (hsv[..., 2] > 0.6)
    assert white.mean() > 0.02, f"white parts cover only {white.mean():.1%} of the view"
    for part in (arm, white):
        seen = np.median(image[part], axis=0) / 255
        assert contrast(seen, STYLE.background) > 3, f"the arm ({seen}) hardly contrasts with the background"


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


def test_obstacles_show_in_their_own_colour_against_the_background(paper_line_plan, tmp_path):
    """A circle and an L-shaped polygon: drawn in the obstacle colour (unlit: that exact colour), about their true size,
    contrasting with the background and leaving the links, joints and paths as they were."""
    from dataclasses import replace

    robot, plan = paper_line_plan
    ell = np.array([[0.3, 0.1], [0.45, 0.1], [0.45, 0.3], [0.4, 0.3], [0.4, 0.15], [0.3, 0.15]])
    obstacles = (pr.obstacles.Circle((0.6, 0.1), 0.05, "post"), pr.obstacles.Polygon(ell, "ell"))
    html = pr.viz.export_html(robot, replace(plan, obstacles=obstacles), tmp_path / "obstacles.html", loop=False)
    image = screenshot(html.as_uri(), tmp_path / "obstacles.png", budget_ms=8000)
    check_scene(image, robot.n_joints)
    seen = colour_mask(image, STYLE.obstacle_colour, tolerance=12)
    # Their areas (pi 0.05^2 + 0.0225 m^2) in pixels of the view, to within a quarter (edges, perspective).
    view = pr.viz.scene.camera_for(robot, np.concatenate([plan.targets, robot.joint_positions(plan.q).reshape(-1, 2), ell]), STYLE)
    metres_per_pixel = 2 * view.half_extent[1] / WINDOW[1]
    expected = (np.pi * 0.05**2 + 0.0225) / metres_per_pixel**2
    assert 0.75 * expected < seen.sum() < 1.25 * expected, (seen.sum(), expected)
    assert contrast(np.asarray(STYLE.obstacle_colour), STYLE.background) > 3
    for colour in (*STYLE.link_colours, STYLE.desired_colour, STYLE.traced_colour, STYLE.joint_colour):
        assert np.abs(np.subtract(colour, STYLE.obstacle_colour)).max() > 0.2, f"{colour} is too close to the obstacle colour"
