"""Tests of planar_redundant.viz.plots: figures are rendered and read back, not just written.

Each figure is drawn to PNG with the Agg canvas and loaded with matplotlib.image.imread;
the axes must hold drawn pixels inside their box, the expected number of lines, log
scales where the paper has them, and axis labels with units.
"""

from __future__ import annotations

import io
import re
from dataclasses import replace

import matplotlib.image
import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS
from planar_redundant.planning.result import Plan
from planar_redundant.viz import plots
from planar_redundant.viz.plots import ERROR_FLOOR, paper_figures

#: A small GA: the figures need plans of each method, not good ones.
QUICK_GA = replace(DEFAULT_GA_OPTIONS, population_size=30, max_generations=8)
UNITS = re.compile(r"\[[^\]]+\]")


def render(fig, dpi: float = 72) -> np.ndarray:
    """The figure as an (h, w, 3) float image, read back from PNG bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    buffer.seek(0)
    return matplotlib.image.imread(buffer, format="png")[..., :3]


def drawn_fraction(fig, ax, image: np.ndarray) -> float:
    """Share of non-white pixels inside ``ax``'s box (display pixels at the render dpi)."""
    scale = image.shape[0] / fig.bbox.height
    box = ax.get_window_extent()
    x0, x1 = int(box.x0 * scale) + 2, int(box.x1 * scale) - 2
    # Display y grows upwards, image rows downwards.
    y0, y1 = int(image.shape[0] - box.y1 * scale) + 2, int(image.shape[0] - box.y0 * scale) - 2
    inside = image[y0:y1, x0:x1]
    return float(np.mean(np.any(inside < 0.9, axis=-1)))


def main_axes(fig, label: str):
    return next(ax for ax in fig.axes if ax.get_label() == label)


def lines(fig, prefix: str) -> list:
    return [line for ax in fig.axes for line in ax.get_lines() if (line.get_gid() or "").startswith(prefix)]


def paper_arm_plans() -> dict[str, list[Plan]]:
    robot = pr.PlanarRobot.default()
    line, circle = pr.paper.line_path(), pr.paper.circle_path()
    # The paper's 20 via points (the figures' subject), as in the reproduction.
    common = {"q_init": pr.paper.Q_INIT, "seed": 0, "ga_options": QUICK_GA, "deviation": None}
    plans = [pr.plan(robot, line, "analytic", phi=pr.paper.PHI, deviation=None)]
    for path, weights in ((line, pr.paper.LINE_WEIGHTS), (circle, pr.paper.CIRCLE_WEIGHTS)):
        plans += [pr.plan(robot, path, method, weights=weights, **common) for method in ("ga", "gps")]
        plans.append(pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT, deviation=None))
    with pytest.raises(pr.UnreachableError):  # the circle has no analytic plan: figures must cope
        pr.plan(robot, circle, "analytic", phi=pr.paper.PHI)
    return {"robot": robot, "plans": plans}


def five_link_plans() -> dict:
    robot = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3] * 5))
    path = pr.paths.line((1.0, 0.3), (0.3, 1.0), n=12, duration=4.0, name="diagonal")
    q_init = np.deg2rad([60.0, -30.0, -30.0, 20.0, 20.0])
    plans = [pr.plan(robot, path, m, q_init=q_init, seed=1, ga_options=QUICK_GA, deviation=None) for m in ("ga", "gps")]
    plans.append(pr.plan(robot, path, "pinv", q_init=q_init, deviation=None))
    return {"robot": robot, "plans": plans}


@pytest.fixture(scope="module", params=["3 joints", "5 joints"])
def case(request) -> dict:
    data = paper_arm_plans() if request.param == "3 joints" else five_link_plans()
    data["figures"] = paper_figures(data["plans"], data["robot"])
    return data


def test_every_plan_gets_configuration_and_joint_figures_and_every_path_an_error_figure(case):
    names = set(case["figures"].figures)
    for plan in case["plans"]:
        stem = f"{plan.path.name}_{plan.method}"
        assert {f"{stem}_configuration", f"{stem}_joint_angles", f"{plan.path.name}_tracking_error"} <= names
    assert len(names) == 2 * len(case["plans"]) + len({p.path.name for p in case["plans"]})


def test_configuration_figures_draw_one_arm_per_via_point_over_the_path(case):
    for plan in case["plans"]:
        fig = case["figures"].figures[f"{plan.path.name}_{plan.method}_configuration"]
        ax = main_axes(fig, "configuration")
        assert len(lines(fig, "arm")) == plan.path.n
        assert len(lines(fig, "desired")) == len(lines(fig, "reached")) == 1
        assert len(ax.get_lines()) == plan.path.n + 2
        arm = lines(fig, "arm")[0]
        assert len(arm.get_xdata()) == case["robot"].n_joints + 1  # joint origins and the tip
        assert drawn_fraction(fig, ax, render(fig)) > 0.02


def test_joint_angle_figures_have_one_line_per_joint_in_degrees(case):
    robot = case["robot"]
    for plan in case["plans"]:
        fig = case["figures"].figures[f"{plan.path.name}_{plan.method}_joint_angles"]
        ax = main_axes(fig, "joint_angles")
        assert len(ax.get_lines()) == robot.n_joints
        assert [line.get_label() for line in ax.get_lines()] == robot.joint_names
        # Via points are marked on the spline: it passes through them (in degrees).
        line = ax.get_lines()[0]
        marked = np.asarray(line.get_ydata())[line.get_markevery()]
        np.testing.assert_allclose(np.cos(np.deg2rad(marked)), np.cos(plan.q[:, 0]), atol=1e-9)
        assert ax.get_ylabel() == "joint angle [deg]" and ax.get_xlabel() == "time [s]"
        assert drawn_fraction(fig, ax, render(fig)) > 0.02


def test_error_figures_compare_methods_on_a_log_axis(case):
    for path_name in {p.path.name for p in case["plans"]}:
        on_path = [p for p in case["plans"] if p.path.name == path_name]
        fig = case["figures"].figures[f"{path_name}_tracking_error"]
        ax = main_axes(fig, "tracking_error")
        assert ax.get_yscale() == "log"
        assert len(ax.get_lines()) == len(on_path)
        assert all(np.min(line.get_ydata()) >= ERROR_FLOOR for line in ax.get_lines())
        labels = {t.get_text() for t in ax.get_legend().get_texts()}
        assert any(label.startswith("GA+GPS") for label in labels) and "pinv (DLS)" in labels
        assert drawn_fraction(fig, ax, render(fig)) > 0.01


def test_every_axis_is_labelled_with_units(case):
    for name, fig in case["figures"].figures.items():
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                if label:
                    assert UNITS.search(label), f"{name}: axis label {label!r} has no unit"
            if ax.get_label() in ("configuration", "joint_angles", "tracking_error"):
                assert ax.get_xlabel() and ax.get_ylabel(), f"{name}: unlabelled axis"


def test_paper_numbers_point_at_the_paper_figures():
    data = paper_arm_plans()
    figures = paper_figures(data["plans"], data["robot"])
    assert figures.paper["2a"] == "line_analytic_configuration" and figures.paper["2b"] == "line_analytic_joint_angles"
    assert figures.paper["4a"] == "line_gps_configuration" and figures.paper["4c"] == "line_tracking_error"
    assert figures.paper["6b"] == "circle_gps_joint_angles" and figures.paper["5c"] == figures.paper["6c"] == "circle_tracking_error"
    assert figures["3a"] is figures.figures["line_ga_configuration"]
    # The circle has no analytic plan: its error figure compares the other three.
    assert len(main_axes(figures["6c"], "tracking_error").get_lines()) == 3


def test_zero_errors_are_drawn_at_the_floor_and_noted():
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(), "analytic", phi=pr.paper.PHI)
    exact = replace(plan, positions=plan.path.points.copy(), method="gps")
    assert np.all(exact.errors == 0)
    fig = paper_figures([plan, exact], robot).figures["line_tracking_error"]
    ax = main_axes(fig, "tracking_error")
    zero_line = next(line for line in ax.get_lines() if line.get_gid().startswith("error:GA+GPS"))
    np.testing.assert_array_equal(zero_line.get_ydata(), ERROR_FLOOR)
    assert ax.get_ylim()[0] > 0
    note = [t for t in ax.texts if t.get_gid() == "floor_note"]
    assert note and "below 1e-17 m" in note[0].get_text()
    assert drawn_fraction(fig, ax, render(fig)) > 0.01


def test_prismatic_joints_get_a_metre_axis():
    robot = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], joint_types=["revolute", "prismatic", "revolute"]))
    path = pr.paths.line((0.5, 0.3), (0.3, 0.6), n=8, duration=2.0, name="short")
    plan = pr.plan(robot, path, "pinv", q_init=[0.3, 0.1, 0.5])
    fig = paper_figures(plan, robot).figures["short_pinv_joint_angles"]
    assert len(lines(fig, "joint:")) == 3
    metres = main_axes(fig, "joint_positions")
    assert metres.get_ylabel() == "joint position [m]" and [line.get_label() for line in metres.get_lines()] == ["joint_2"]
    assert drawn_fraction(fig, main_axes(fig, "joint_angles"), render(fig)) > 0.02


def test_save_writes_png_and_svg_for_every_figure(tmp_path):
    robot = pr.PlanarRobot.default()
    plans = {"analytic": pr.plan(robot, pr.paper.line_path(), "analytic", phi=pr.paper.PHI)}
    figures = paper_figures(plans, robot)
    written = figures.save(tmp_path / "figures")
    assert len(written) == 2 * len(figures)
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == sorted(p.name for p in written)  # no temp files
    for path in written:
        if path.suffix == ".png":
            image = matplotlib.image.imread(path)
            assert image.ndim == 3 and image.shape[0] > 200 and np.mean(image[..., :3] < 0.9) > 0.01
        else:
            text = path.read_text(encoding="utf-8")
            assert text.startswith("<?xml") and "<svg" in text
    with pytest.raises(pr.OptionsError, match="formats"):
        figures.save(tmp_path, formats=("gif",))


def test_bad_inputs_are_refused_with_the_reason():
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(), "analytic", phi=pr.paper.PHI)
    with pytest.raises(pr.OptionsError, match="one or more Plan"):
        paper_figures([], robot)
    with pytest.raises(pr.OptionsError, match="str not Plan"):
        paper_figures([plan, "plan.json"], robot)
    with pytest.raises(pr.OptionsError, match="robot's joints"):
        paper_figures(plan, pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3] * 5)))
    with pytest.raises(pr.OptionsError, match="error_floor"):
        paper_figures(plan, robot, error_floor=0.0)
    with pytest.raises(pr.OptionsError, match=r"snapshots=True: expected a number of configurations >= 1"):
        plots.configuration_figure(robot, plan, snapshots=True)  # booleans are no numbers


def _titles(figures) -> list[str]:
    return [ax.get_title() for fig in figures.figures.values() for ax in fig.axes if ax.get_title()]


def test_paper_titles_only_for_the_paper_paths_on_the_paper_arm(tmp_path):
    """'(Fig. 4a)' names the paper's line on the paper's arm; a user's path or arm gets a plain title."""
    robot = pr.PlanarRobot.default()
    paper_plan = pr.plan(robot, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT)
    gps_like = replace(paper_plan, method="gps")
    figures = paper_figures([gps_like], robot)
    assert figures.paper == {"4a": "line_gps_configuration", "4b": "line_gps_joint_angles", "4c": "line_tracking_error"}
    assert "(Fig. 4a)" in figures["4a"].axes[0].get_title()
    # The same geometry under another name, and read back from JSON, is still the paper's line.
    renamed = replace(gps_like, path=replace(gps_like.path, name="my_line"))
    assert set(paper_figures([renamed], robot).paper) == {"4a", "4b", "4c"}
    gps_like.save(tmp_path / "plan.json")
    assert set(paper_figures([Plan.load(tmp_path / "plan.json")], robot).paper) == {"4a", "4b", "4c"}
    # A user's own line called "line", on the paper's arm.
    own_line = pr.paths.line((0.7, 0.3), (0.2, 0.8), n=20, name="line")
    own = replace(pr.plan(robot, own_line, "pinv", q_init=pr.paper.Q_INIT), method="gps")
    figures = paper_figures([own], robot)
    assert figures.paper == {} and not any("Fig." in t for t in _titles(figures))
    # The paper's line with fewer via points, or over another duration, is not the paper's.
    for path in (pr.paper.line_path(n=10), pr.paper.line_path(duration=4.0)):
        other = replace(pr.plan(robot, path, "pinv", q_init=pr.paper.Q_INIT), method="gps")
        assert paper_figures([other], robot).paper == {}
    # The paper's line on an arm of other dimensions (or with a slider) is not the paper's figure.
    for arm in (
        pr.PlanarRobot.from_urdf(planar_chain_urdf([0.5, 0.3, 0.3])),
        pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], base_xyz=(0.1, 0.0, 0.0))),
        pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], joint_types=["revolute", "prismatic", "revolute"])),
    ):
        plan = replace(pr.plan(arm, pr.paper.line_path(), "pinv", q_init=[1.0, 0.1, -0.5]), method="gps")
        figures = paper_figures([plan], arm)
        assert figures.paper == {} and not any("Fig." in t for t in _titles(figures)), arm.link_lengths()


def test_via_points_are_numbered_from_zero_like_the_planner_messages():
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(n=7), "analytic", phi=pr.paper.PHI, deviation=None)
    fig = paper_figures(plan, robot).figures["line_tracking_error"]
    ax = main_axes(fig, "tracking_error")
    (line,) = ax.get_lines()
    np.testing.assert_array_equal(line.get_xdata(), np.arange(7))  # via point #i at x = i
    np.testing.assert_allclose(line.get_ydata(), np.maximum(plan.errors, ERROR_FLOOR))
    assert "from 0" in ax.get_xlabel()
    render(fig)
    assert "0" in [t.get_text() for t in ax.get_xticklabels()]


def test_log_axis_labels_are_plain_unicode_powers_of_ten():
    formatter = plots._SuperscriptLogFormatter(labelOnlyBase=False)
    assert formatter(1e-15) == "10\u207b\u00b9\u2075"
    assert formatter(1.0) == "10\u2070" and formatter(1e3) == "10\u00b3" and formatter(2e-16) == "2\u00d710\u207b\u00b9\u2076"
    fig = paper_figures(pr.plan(pr.PlanarRobot.default(), pr.paper.line_path(), "analytic", phi=pr.paper.PHI)).figures["line_tracking_error"]
    ax = main_axes(fig, "tracking_error")
    render(fig)
    labels = [t.get_text() for t in ax.get_yticklabels() + ax.get_yticklabels(minor=True) if t.get_text()]
    assert labels and not any("$" in label for label in labels)
    assert all(re.fullmatch(r"(\d(\.\d+)?\u00d7)?10[\u207b\u2070\u00b9\u00b2\u00b3\u2074-\u2079]+", label) for label in labels), labels


def test_saving_several_formats_lays_the_figure_out_once_and_the_same(tmp_path):
    """The first format is what savefig alone writes, the others keep its layout, and the layout engine stays on."""
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paper.line_path(), "analytic", phi=pr.paper.PHI)
    fig, twin = (paper_figures(plan, robot).figures["line_analytic_configuration"] for _ in range(2))
    engine = fig.get_layout_engine()
    png, svg = plots.render_formats(fig, ("png", "svg"), dpi=80)
    assert fig.get_layout_engine() is engine
    alone = io.BytesIO()
    twin.savefig(alone, format="png", dpi=80)
    assert alone.getvalue() == png
    # The SVG is drawn where the PNG's layout put the axes; laid out on its own renderer (72 dpi text metrics)
    # it lands within 2 px at 80 dpi (0.004 of the figure).
    positions = [ax.get_position().bounds for ax in fig.axes]
    twin.savefig(io.BytesIO(), format="svg")
    np.testing.assert_allclose([ax.get_position().bounds for ax in twin.axes], positions, atol=4e-3)
    assert svg.startswith(b"<?xml") and b"<svg" in svg


def test_motion_figure_shows_velocities_accelerations_limits_and_deviation() -> None:
    robot = pr.PlanarRobot.default()
    plan = pr.retime(pr.plan(robot, pr.paper.line_path(), "pinv", q_init=pr.paper.Q_INIT), velocity=1.0, acceleration=5.0)
    fig = pr.plots.motion_figure(robot, plan)
    gids = {line.get_gid() for ax in fig.axes for line in ax.get_lines()}
    assert {"velocity:joint_1", "acceleration:joint_3", "deviation", "limit:joint_2"} <= gids
    (dev,) = [line for line in fig.axes[2].get_lines() if line.get_gid() == "deviation"]
    assert np.max(dev.get_ydata()) == pytest.approx(plan.deviation * 1e3, rel=0.05)
    velocity = next(line for line in fig.axes[0].get_lines() if line.get_gid() == "velocity:joint_1")
    t = velocity.get_xdata()
    np.testing.assert_allclose(velocity.get_ydata(), plan.sample(t)[1][:, 0])
    figures = pr.plots.paper_figures([plan], robot, motion=True)
    assert any(name.endswith("_motion") for name in figures.figures)


# -- obstacles ---------------------------------------------------------------------------------
ELL = np.array([[0.3, 0.1], [0.45, 0.1], [0.45, 0.3], [0.4, 0.3], [0.4, 0.15], [0.3, 0.15]])


@pytest.fixture(scope="module")
def obstacle_plan() -> Plan:
    """A pinv plan on a short line among a circle and an L-shaped polygon, 1 cm clearance."""
    robot = pr.PlanarRobot.default()
    obstacles = [pr.obstacles.Circle((-0.1, 0.45), 0.04, "post"), pr.obstacles.Polygon(ELL, "ell")]
    return pr.plan(robot, pr.paths.line((0.8, 0.4), (0.1, 0.9), n=6), "pinv", q_init=pr.paper.Q_INIT, obstacles=obstacles, clearance=0.01)


def patches(fig, prefix: str) -> list:
    return [p for ax in fig.axes for p in ax.patches if (p.get_gid() or "").startswith(prefix)]


def test_configuration_figure_fills_the_obstacles_and_dashes_the_clearance(obstacle_plan):
    """Each obstacle is a filled patch under the arms; the clearance is a dashed outline at that distance from it."""
    robot = pr.PlanarRobot.default()
    fig = plots.configuration_figure(robot, obstacle_plan)
    (post,) = patches(fig, "obstacle:post")
    (ell,) = patches(fig, "obstacle:ell")
    assert post.get_fill() and ell.get_fill() and post.center == (-0.1, 0.45) and post.radius == 0.04
    np.testing.assert_array_equal(ell.get_xy()[: len(ELL)], ELL)
    arms = lines(fig, "arm")
    assert max(post.get_zorder(), ell.get_zorder()) < min(a.get_zorder() for a in arms)
    (ring,) = patches(fig, "clearance:post")
    assert not ring.get_fill() and ring.get_linestyle() == "--" and ring.radius == pytest.approx(0.05)
    outlines = patches(fig, "clearance:ell")
    assert len(outlines) == 1 and not outlines[0].get_fill() and outlines[0].get_linestyle() == "--"
    # Every point of the outline is 1 cm from the polygon (to the grid's resolution) and outside it.
    from planar_redundant.obstacles.distance import point_segment

    xy = outlines[0].get_xy()
    d = point_segment(xy[:, None], ELL[None], np.roll(ELL, -1, axis=0)[None]).min(axis=1)
    cell = (np.ptp(ELL, axis=0).max() + 0.04) / 240
    assert np.abs(d - 0.01).max() < cell and not pr.obstacles.Polygon(ELL).contains(xy).any()
    # Drawn: the circle's fill shows at its centre (grey, not the white background).
    image = render(fig, dpi=100)
    ax = main_axes(fig, "configuration")
    fig.canvas.draw()
    x, y = ax.transData.transform(post.center) * image.shape[0] / fig.bbox.height
    pixel = image[int(image.shape[0] - y), int(x)]
    np.testing.assert_allclose(pixel, float(plots.OBSTACLE_FACE), atol=0.06)
    labels = ax.get_legend_handles_labels()[1]
    assert "obstacle" in labels and "clearance 0.01 m" in labels


def test_clearance_outline_adds_the_link_radius_and_is_left_out_at_zero(obstacle_plan):
    robot = pr.PlanarRobot.default()
    thick = replace(obstacle_plan, link_radius=0.02)
    (ring,) = patches(plots.configuration_figure(robot, thick), "clearance:post")
    assert ring.radius == pytest.approx(0.04 + 0.01 + 0.02)
    bare = replace(obstacle_plan, clearance=0.0)
    fig = plots.configuration_figure(robot, bare)
    assert len(patches(fig, "obstacle:")) == 2 and patches(fig, "clearance:") == []
    assert patches(plots.configuration_figure(robot, replace(obstacle_plan, obstacles=())), "") == []


def test_motion_figure_shows_the_clearance_along_time(obstacle_plan):
    """Among obstacles the motion figure has a fourth panel: the least distance [mm] against time, the clearance dashed."""
    robot = pr.PlanarRobot.default()
    fig = plots.motion_figure(robot, obstacle_plan)
    assert len(fig.axes) == 4
    (line,) = [ln for ln in lines(fig, "clearance") if ln.get_gid() == "clearance"]
    assert np.min(line.get_ydata()) == pytest.approx(obstacle_plan.min_clearance.distance * 1e3, abs=0.05)
    (limit,) = lines(fig, "clearance_limit")
    assert limit.get_ydata()[0] == pytest.approx(10.0)
    assert "[mm]" in fig.axes[3].get_ylabel()
    assert len(plots.motion_figure(robot, replace(obstacle_plan, obstacles=(), clearance=None)).axes) == 3


def test_draw_obstacles_refuses_a_negative_clearance():
    fig = plots._new_figure((3, 3))
    with pytest.raises(pr.OptionsError, match="clearance"):
        plots.draw_obstacles(fig.add_subplot(), [pr.obstacles.Circle((0, 0), 1)], clearance=-1.0)
