"""Tests of planar_redundant.viz (and the joint spline of planar_redundant.motion.interpolate it plays).

Viewer tests talk to real meshcat servers; every server a test starts must be gone
when the test ends, which the autouse fixture checks through /proc as well.
"""

from __future__ import annotations

import gc
import json
import os
import re
import socket
import subprocess
import time
import warnings
from dataclasses import replace

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.model.urdf import planar_chain_urdf
from planar_redundant.motion.interpolate import frame_times, joint_spline, periodic_joints, sample_plan, unwrap_periodic
from planar_redundant.planning.result import Plan
from planar_redundant.viz import scene, server
from planar_redundant.viz._meshcat import meshcat, zmq
from planar_redundant.viz.export import static_html
from planar_redundant.viz.scene import RobotDrawing, SceneStyle, camera_for, ribbon
from planar_redundant.viz.static import SceneRecorder, scene_commands
from planar_redundant.viz.viewer import build_animation

# -- helpers -----------------------------------------------------------------------------------


def make_plan(robot: pr.PlanarRobot, path: pr.Path, q: np.ndarray, method: str = "test") -> Plan:
    """A Plan from given joints (positions from FK), without planning."""
    q = np.asarray(q, dtype=float)
    return Plan(
        robot_name=robot.name, joint_names=list(robot.joint_names), method=method, path=path, q=q,
        positions=robot.fk(q), q_init=q[0].copy(), terms={"E_e": 0.0, "D_j": 0.0, "V_e": 0.0, "V_j": 0.0, "F": 0.0},
        weights=(0.4, 0.1, 0.3, 0.2),
    )


def assert_gone(process: subprocess.Popen) -> None:
    assert process.poll() is not None, f"server pid {process.pid} still running"
    assert server.group_members(process.pid) == [], f"processes left in group {process.pid}"


@pytest.fixture(autouse=True)
def no_server_left_behind():
    before = {id(s) for s in server.live_servers()}
    yield
    left = [s for s in server.live_servers() if id(s) not in before]
    for s in left:
        s.close()
    assert not left, f"servers left running by the test: {left}"


@pytest.fixture(scope="module")
def line_plan(robot) -> Plan:
    return pr.plan(robot, pr.paper.line_path(), "analytic", phi=pr.paper.PHI)


@pytest.fixture(scope="module")
def continuous_robot() -> pr.PlanarRobot:
    return pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], joint_types=["continuous", "revolute", "continuous"]))


# -- interpolation -------------------------------------------------------------------------------


def test_spline_passes_through_via_points_and_starts_and_ends_at_rest(line_plan):
    spline = joint_spline(line_plan.times, line_plan.q)
    np.testing.assert_allclose(spline(line_plan.times), line_plan.q, atol=1e-12)
    np.testing.assert_allclose(spline(line_plan.times[[0, -1]], 1), 0.0, atol=1e-12)


def test_natural_spline_has_zero_acceleration_at_the_ends(line_plan):
    spline = joint_spline(line_plan.times, line_plan.q, bc_type="natural")
    np.testing.assert_allclose(spline(line_plan.times[[0, -1]], 2), 0.0, atol=1e-9)


def test_unwrapping_removes_full_turn_jumps_without_moving_the_arm(robot):
    path = pr.paper.circle_path()
    q = np.zeros((path.n, 3))
    q[:, 0] = np.linspace(0, 3 * np.pi, path.n)  # passes +pi: wrap it like the planner does
    wrapped = (q + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(np.diff(wrapped[:, 0])).max() > np.pi
    unwrapped = unwrap_periodic(wrapped, periodic_joints(robot))
    np.testing.assert_allclose(unwrapped, q, atol=1e-12)
    spline = joint_spline(path.times, wrapped, periodic=periodic_joints(robot))
    frames = spline(frame_times(0.0, path.duration, 30.0))
    assert np.abs(np.diff(frames[:, 0])).max() < 0.2
    np.testing.assert_allclose(robot.fk(spline(path.times)), robot.fk(wrapped), atol=1e-12)


def test_limited_revolute_joints_are_not_unwrapped():
    limited = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3], limits=[(-2.0, 2.0), (-3.2, 3.2)]))
    np.testing.assert_array_equal(periodic_joints(limited), [False, True])


def test_frame_times_step_at_the_frame_rate_and_end_on_the_last_via_point():
    t = frame_times(0.0, 5.0, 30.0)
    assert t[0] == 0.0 and t[-1] == 5.0 and len(t) == 151
    np.testing.assert_allclose(np.diff(t), 1 / 30)
    t = frame_times(0.0, 1.01, 10.0)
    assert t[-1] == 1.01 and np.diff(t).max() <= 0.1 + 1e-12


def test_sampled_motion_traces_the_tip_by_forward_kinematics(robot, line_plan):
    motion = sample_plan(robot, line_plan, fps=30.0)
    assert motion.q.shape == (151, 3) and motion.duration == 5.0
    np.testing.assert_allclose(motion.tip, robot.fk(motion.q))
    np.testing.assert_allclose(motion.tip[[0, -1]], line_plan.positions[[0, -1]], atol=1e-12)


def test_interpolation_rejects_bad_options(robot, line_plan):
    with pytest.raises(pr.OptionsError, match="bc_type"):
        joint_spline(line_plan.times, line_plan.q, bc_type="periodic-ish")
    with pytest.raises(pr.OptionsError, match="fps"):
        sample_plan(robot, line_plan, fps=0)
    with pytest.raises(pr.OptionsError, match="times"):
        joint_spline([0.0, 0.0], np.zeros((2, 3)))
    other = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3] * 5))
    with pytest.raises(pr.OptionsError, match="robot's joints"):
        sample_plan(other, line_plan)


# -- scene geometry ------------------------------------------------------------------------------


def test_ribbon_has_the_requested_width_along_a_polyline_with_corners():
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 1, 0]], dtype=float)
    mesh = ribbon(points, np.array([0.0, 0.0, 1.0]), 0.1)
    v = mesh.vertices.reshape(-1, 2, 3)
    np.testing.assert_allclose(v.mean(axis=1), points, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(v[[0, -1], 0] - v[[0, -1], 1], axis=1), 0.1, rtol=1e-6)
    # At a right-angle corner the miter is sqrt(2) longer, so the strip keeps its width.
    np.testing.assert_allclose(np.linalg.norm(v[1, 0] - v[1, 1]), 0.1 * np.sqrt(2), rtol=1e-6)
    assert mesh.faces.shape == (2 * 3, 3)


def test_ribbon_keeps_its_width_where_the_path_turns_back():
    points = np.array([[0, 0, 0], [1, 0, 0], [0.0, 0.01, 0]], dtype=float)
    v = ribbon(points, np.array([0.0, 0.0, 1.0]), 0.1).vertices.reshape(-1, 2, 3)
    assert np.linalg.norm(v[1, 0] - v[1, 1]) > 0.09


@pytest.mark.parametrize("urdf", ["paper", "tests/data/planar_xz.urdf", "tests/data/planar_yz.urdf"], ids=["xy", "xz", "yz"])
def test_camera_looks_straight_at_the_plane_and_frames_every_point(urdf):
    arm = pr.PlanarRobot.default() if urdf == "paper" else pr.PlanarRobot.from_urdf(urdf)
    points = arm.base + np.array([[0.2, 0.1], [0.7, 0.4], [-0.3, 0.6]])
    view = camera_for(arm, points, SceneStyle())
    eye = view.eye / np.linalg.norm(view.eye)
    assert np.dot(eye, arm.normal) > np.cos(2e-3)
    # Screen up is e2 (up to the 1e-3 rad tilt): the eye leans away from e2.
    assert np.dot(view.eye, arm.e2) < 0
    np.testing.assert_allclose(arm.to_plane(view.centre), 0.5 * (points.min(axis=0) + points.max(axis=0)), atol=1e-12)
    # Every point is inside the 75 degree vertical field of view of a 4:3 window.
    rel = arm.to_plane(arm.to_world(points)) - arm.to_plane(view.centre)
    distance = np.linalg.norm(view.eye)
    tan_half = np.tan(np.deg2rad(scene.CAMERA_FOV) / 2)
    assert np.all(np.abs(rel[:, 1]) < distance * tan_half)
    assert np.all(np.abs(rel[:, 0]) < distance * tan_half * 4 / 3)


def test_scene_style_rejects_bad_colours_and_sizes():
    with pytest.raises(pr.OptionsError, match="desired_colour"):
        SceneStyle(desired_colour=(1.2, 0.0, 0.0))
    with pytest.raises(pr.OptionsError, match="traced_width"):
        SceneStyle(traced_width=0.0)


# -- robot drawing -------------------------------------------------------------------------------


def test_urdf_visuals_follow_q_for_continuous_joints(continuous_robot, random_q):
    drawing = RobotDrawing(continuous_robot, SceneStyle())
    assert drawing.kind == "urdf"
    for q in random_q(continuous_robot, (8,), seed=3):
        centres = np.array([T[:3, 3] for _, T, _ in drawing.poses(q)])
        points = continuous_robot.to_world(continuous_robot.joint_positions(q))
        np.testing.assert_allclose(centres, 0.5 * (points[:-1] + points[1:]), atol=1e-12)


def test_urdf_visuals_of_a_reduced_model_follow_their_links():
    xml = open("tests/data/branching.urdf", encoding="utf-8").read()
    cylinder = '<visual><origin xyz="{x} 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.02" length="0.1"/></geometry></visual>'
    xml = xml.replace('<link name="link_a"/>', f'<link name="link_a">{cylinder.format(x=0.15)}</link>')
    xml = xml.replace('<link name="link_b"/>', f'<link name="link_b">{cylinder.format(x=0.1)}</link>')
    arm = pr.PlanarRobot.from_urdf(xml, tip="tip_a")  # joint_b is locked: the model is reduced
    drawing = RobotDrawing(arm, SceneStyle())
    assert drawing.kind == "urdf" and len(drawing.poses(np.zeros(2))) == 2
    q = np.array([0.7, -1.2])
    poses = {name.rsplit("/", 1)[-1]: T for name, T, _ in drawing.poses(q)}
    joints = arm.joint_positions(q)
    link_a = next(T for name, T in poses.items() if name.startswith("link_a"))
    direction = (joints[2] - joints[1]) / np.linalg.norm(joints[2] - joints[1])
    np.testing.assert_allclose(arm.to_plane(link_a[:3, 3]), joints[1] + 0.15 * direction, atol=1e-6)


@pytest.mark.parametrize("kind", ["model", "no_visuals"])
def test_arms_without_visuals_are_drawn_as_cylinders_between_joint_origins(kind, random_q):
    if kind == "model":
        arm = pr.PlanarRobot.from_model(pr.PlanarRobot.default().model)
    else:
        arm = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3, 0.3], visuals=False))
    drawing = RobotDrawing(arm, SceneStyle())
    assert drawing.kind == "cylinders" and drawing.reason
    for q in random_q(arm, (5,), seed=1):
        points = arm.to_world(arm.joint_positions(q))
        for (name, T, scale), a, b in zip(drawing.poses(q), points[:-1], points[1:], strict=True):
            assert name.startswith("robot/links/")
            np.testing.assert_allclose(T[:3, 3], 0.5 * (a + b), atol=1e-12)
            np.testing.assert_allclose(T[:3, 1] * scale[1], b - a, atol=1e-12)  # local y spans the link
            np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)


@pytest.mark.parametrize("kind", ["urdf", "cylinders"])
def test_joint_spheres_sit_on_the_joint_origins(robot, kind, random_q):
    arm = robot if kind == "urdf" else pr.PlanarRobot.from_model(robot.model)
    drawing = RobotDrawing(arm, SceneStyle())
    assert drawing.kind == kind
    for q in random_q(arm, (4,), seed=2):
        joints = [(name, T) for name, T, _ in drawing.node_poses(q) if name.startswith("robot/joints/")]
        assert [name for name, _ in joints] == [f"robot/joints/joint_{k + 1}" for k in range(arm.n_joints)]
        np.testing.assert_allclose([T[:3, 3] for _, T in joints], arm.to_world(arm.joint_positions(q))[:-1], atol=1e-12)


def test_cylinders_of_prismatic_links_stretch_with_the_slider():
    arm = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3], joint_types=["revolute", "prismatic"], visuals=False))
    drawing = RobotDrawing(arm, SceneStyle())
    lengths = [drawing.poses(np.array([0.3, s]))[1][2][1] for s in (0.0, 0.2)]
    assert lengths[1] - lengths[0] == pytest.approx(0.2)
    assert drawing.animates_scale


def test_a_missing_mesh_falls_back_to_cylinders_with_a_warning():
    xml = planar_chain_urdf([0.4, 0.3, 0.3]).replace('<cylinder radius="0.02" length="0.4" />', '<mesh filename="package://nowhere/link.stl"/>')
    arm = pr.PlanarRobot.from_urdf(xml)
    with pytest.warns(UserWarning, match="cannot be loaded"):
        drawing = RobotDrawing(arm, SceneStyle())
    assert drawing.kind == "cylinders" and "nowhere" in drawing.reason


def test_animation_has_one_track_pair_per_robot_node_and_lasts_the_path(robot, line_plan):
    drawing = RobotDrawing(robot, SceneStyle())
    motion = sample_plan(robot, line_plan)
    animation = build_animation(drawing, _path_holder(), motion)
    clips = animation.lower()
    assert len(clips) == 2 * robot.n_joints  # a link visual and a joint sphere per joint
    assert sum("/robot/joints/" in clip["path"] for clip in clips) == robot.n_joints
    for clip in clips:
        assert {t["name"] for t in clip["clip"]["tracks"]} == {".position", ".quaternion"}
        keys = clip["clip"]["tracks"][0]["keys"]
        assert len(keys) == len(motion.times)
        assert keys[-1]["time"] / clip["clip"]["fps"] == pytest.approx(line_plan.times[-1])


def _path_holder():
    """A stand-in for a meshcat node: Animation.at_frame only reads ``.path``."""
    from meshcat.path import Path

    class Node:
        path = Path(("meshcat", "planar_redundant"))

    return Node()


# -- server processes ----------------------------------------------------------------------------


def test_process_group_termination_ends_children_too():
    process = subprocess.Popen(["sh", "-c", "sleep 60 & sleep 60 & wait"], start_new_session=True)
    deadline = time.monotonic() + 5
    while len(server.group_members(process.pid)) < 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert len(server.group_members(process.pid)) == 3
    server.terminate_process_group(process)
    assert_gone(process)
    server.terminate_process_group(process)  # a second call is harmless


def test_a_forgotten_server_is_ended_by_its_finalizer():
    s = server.MeshcatServer.start()
    process = s.process
    assert s.alive
    del s
    gc.collect()
    assert_gone(process)


# -- viewer --------------------------------------------------------------------------------------


def test_viewer_shows_robot_paths_and_camera(robot, line_plan, capsys):
    with pr.viz.Viewer(robot) as viewer:
        assert viewer.url.startswith("http://") and viewer.url in capsys.readouterr().out
        viewer.show(line_plan)
        commands = scene_commands(viewer.static_html())
        objects = {c["path"] for c in commands if c["type"] == "set_object"}
        root = "/meshcat/planar_redundant"
        assert {f"{root}/paths/desired", f"{root}/paths/traced"} <= objects
        assert sum(p.startswith(f"{root}/paths/via/") for p in objects) == line_plan.path.n
        assert sum(p.startswith(f"{root}/robot/visuals/") for p in objects) == robot.n_joints
        camera = next(c for c in commands if c["type"] == "set_property" and c["path"].startswith("/Cameras/default"))
        x, z, minus_y = camera["value"]  # three.js axes: meshcat (x, y, z) -> (x, z, -y)
        eye = np.array([x, -minus_y, z])
        assert np.dot(eye / np.linalg.norm(eye), robot.normal) > np.cos(2e-3)
        colours = {c["path"]: c["object"]["materials"][0]["color"] for c in commands if c["type"] == "set_object" and "/paths/" in c["path"]}
        assert colours[f"{root}/paths/desired"] == colours[f"{root}/paths/via/0"] != colours[f"{root}/paths/traced"]
        # The pose Pinocchio's viewer placed follows q (continuous joints or not): link centres.
        viewer.display(line_plan.q[7])
        data = viewer.drawing.pin_viz.visual_data
        points = robot.to_world(robot.joint_positions(line_plan.q[7]))
        np.testing.assert_allclose([M.translation for M in data.oMg], 0.5 * (points[:-1] + points[1:]), atol=1e-12)
        process = viewer.server.process
    assert_gone(process)


def test_viewer_of_continuous_joints_places_geometry_from_pinocchio_configuration(continuous_robot):
    path = pr.paths.line((0.7, 0.2), (0.2, 0.7), n=5)
    q = np.array([[4.0, 0.5, -4.0]] * 5)  # beyond +-pi: continuous joints are cos/sin in Pinocchio
    with pr.viz.Viewer(continuous_robot, quiet=True) as viewer:
        viewer.show(make_plan(continuous_robot, path, q))
        data = viewer.drawing.pin_viz.visual_data
        points = continuous_robot.to_world(continuous_robot.joint_positions(q[0]))
        np.testing.assert_allclose([M.translation for M in data.oMg], 0.5 * (points[:-1] + points[1:]), atol=1e-12)


def test_play_blocks_for_one_pass_and_ends_at_the_last_via_point(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True, fps=20) as viewer:
        playback = viewer.play(line_plan, speed=10.0)
        assert not playback.running and playback.loops_done == 1 and playback.frames_sent >= 2
        data = viewer.drawing.pin_viz.visual_data
        points = robot.to_world(robot.joint_positions(line_plan.q[-1]))
        np.testing.assert_allclose(data.oMg[-1].translation, 0.5 * (points[-2] + points[-1]), atol=1e-9)


def test_looping_play_runs_in_the_background_until_close(robot, line_plan):
    viewer = pr.viz.Viewer(robot, quiet=True)
    try:
        playback = viewer.play(line_plan, loop=True, speed=20.0)
        assert playback.running
        deadline = time.monotonic() + 10
        while playback.loops_done < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert playback.loops_done >= 2 and playback.error is None
    finally:
        viewer.close()
    assert not playback.running
    assert_gone(viewer.server.process)
    viewer.close()  # idempotent
    with pytest.raises(pr.viz.ViewerError, match="closed"):
        viewer.show(line_plan)


def test_drawing_stops_a_running_loop(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True) as viewer:
        playback = viewer.play(line_plan, loop=True)
        viewer.display(line_plan.q[3])
        assert not playback.running


def test_play_needs_a_plan_and_a_positive_speed(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True) as viewer:
        with pytest.raises(pr.viz.ViewerError, match="no plan"):
            viewer.play()
        with pytest.raises(pr.OptionsError, match="speed"):
            viewer.play(line_plan, speed=0.0)
        with pytest.raises(pr.OptionsError, match="q="):
            viewer.display([0.0, 1.0])


def test_server_ends_when_a_with_block_raises(robot):
    with pytest.raises(RuntimeError, match="boom"), pr.viz.Viewer(robot, quiet=True) as viewer:
        process = viewer.server.process
        raise RuntimeError("boom")
    assert_gone(process)


def test_a_second_viewer_takes_other_ports_and_both_work(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True) as first, pr.viz.Viewer(robot, quiet=True) as second:
        assert first.zmq_url != second.zmq_url and first.url != second.url
        first.show(line_plan)
        second.show(line_plan)
        second.close()
        assert_gone(second.server.process)
        first.display(line_plan.q[-1])
        assert first.server.alive


def test_attaching_to_a_running_server_leaves_it_running(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True) as owner:
        with pr.viz.Viewer(robot, zmq_url=owner.zmq_url, quiet=True) as guest:
            assert not guest.server.owned and guest.url == owner.url
            guest.show(line_plan)
        assert owner.server.alive
        owner.display(line_plan.q[0])


def test_attaching_to_a_busy_port_without_meshcat_fails_clearly(robot):
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    try:
        url = f"tcp://127.0.0.1:{listener.getsockname()[1]}"
        with pytest.raises(pr.viz.ViewerError, match="no meshcat server answered"):
            pr.viz.Viewer(robot, zmq_url=url, timeout=0.5)
    finally:
        listener.close()
    with pytest.raises(pr.viz.ViewerError, match="expected an address"):
        pr.viz.Viewer(robot, zmq_url="localhost:6000")


def test_viewer_draws_arms_without_visuals(line_plan):
    arm = pr.PlanarRobot.from_model(pr.PlanarRobot.default().model)
    with pr.viz.Viewer(arm, quiet=True) as viewer:
        viewer.show(line_plan)
        objects = {c["path"] for c in scene_commands(viewer.static_html()) if c["type"] == "set_object"}
        assert sum("/robot/links/" in p for p in objects) == 3


# -- export --------------------------------------------------------------------------------------


@pytest.mark.parametrize("loop", [True, False], ids=["loop", "once"])
def test_export_writes_one_self_contained_page_and_leaves_no_server(robot, line_plan, tmp_path, loop):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResourceWarning)
        out = pr.viz.export_html(robot, line_plan, tmp_path / "sub" / "line.html", loop=loop)
    assert out == tmp_path / "sub" / "line.html" and sorted(p.name for p in out.parent.iterdir()) == ["line.html"]
    html = out.read_text(encoding="utf-8")
    assert "new MeshCat.Viewer" in html and "<script src=" not in html  # meshcat's JavaScript is inlined
    commands = scene_commands(html)
    animation = next(c for c in commands if c["type"] == "set_animation")
    assert animation["options"] == {"play": True, "repetitions": np.inf if loop else 1}
    assert len(animation["animations"]) == 2 * robot.n_joints  # link visuals and joint spheres
    assert server.live_servers() == []


def _children(pid: int) -> set[int]:
    """Pids whose parent is ``pid``, from /proc (threads are not processes: they do not show)."""
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as f:
                    stat = f.read()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.add(int(entry))
    return out


def test_export_starts_no_process_and_opens_no_socket(robot, line_plan, tmp_path, monkeypatch):
    """No meshcat server: nothing may be spawned (Popen refuses) and no child process appears."""

    def refuse(*args, **kwargs):
        raise AssertionError(f"export_html started a process: {args[:1]}")

    before = _children(os.getpid())
    monkeypatch.setattr(subprocess.Popen, "__init__", refuse)
    monkeypatch.setattr(zmq.Context, "socket", refuse)
    out = pr.viz.export_html(robot, line_plan, tmp_path / "line.html")
    monkeypatch.undo()
    assert _children(os.getpid()) <= before
    assert server.live_servers() == []
    assert len(scene_commands(out.read_text(encoding="utf-8"))) > line_plan.path.n


def _final_state(commands: list[dict]) -> dict[tuple[str, str, str], str]:
    """What the page ends up showing: the last command per (type, node, property), uuids blanked out."""
    state = {}
    for c in commands:
        text = json.dumps(c, sort_keys=True, default=lambda ext: [ext.type, ext.data.hex()])  # umsgpack.Ext: arrays
        state[c["type"], c["path"], c.get("property", "")] = re.sub(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}", "<uuid>", text)
    return state


@pytest.mark.parametrize("arm", ["urdf", "cylinders"])
def test_serverless_page_holds_the_scene_a_server_exports(robot, line_plan, arm):
    """The in-process page and meshcat's server-side static export of the same animated scene agree command for command."""
    arm = robot if arm == "urdf" else pr.PlanarRobot.from_model(robot.model)
    with pr.viz.Viewer(arm, quiet=True) as viewer:
        viewer.animate(line_plan, loop=False)
        served = scene_commands(viewer.static_html())
    built = scene_commands(static_html(arm, line_plan, loop=False))
    # The server also keeps the properties set by the viewer's first, empty view (then set again): same end state.
    assert _final_state(built) == _final_state(served)
    # Same order of nodes as the server's tree walk.
    assert [c["path"] for c in built if c["type"] == "set_object"] == [c["path"] for c in served if c["type"] == "set_object"]


def test_scene_recorder_keeps_the_last_state_of_each_node_like_the_server():
    import meshcat.geometry as mg

    vis = meshcat.Visualizer(window=SceneRecorder())
    vis["a/box"].set_object(mg.Box([1, 1, 1]))
    vis["a/box"].set_property("visible", False)
    vis["a/box"].set_object(mg.Box([2, 2, 2]))  # a new object drops the properties set before
    vis["a/box"].set_transform(np.eye(4))
    vis["a/gone"].set_object(mg.Sphere(1.0))
    vis["a/gone"].delete()
    commands = scene_commands(vis.static_html())
    assert [(c["type"], c["path"]) for c in commands] == [("set_object", "/meshcat/a/box"), ("set_transform", "/meshcat/a/box")]
    assert commands[0]["object"]["geometries"][0]["width"] == 2
    vis.delete()
    assert scene_commands(vis.static_html()) == []
    with pytest.raises(pr.viz.ViewerError, match="no viewer to open"):
        vis.open()


def test_viewer_export_writes_the_plan_without_touching_the_live_scene(robot, line_plan, tmp_path):
    with pr.viz.Viewer(robot, quiet=True) as viewer:
        with pytest.raises(pr.viz.ViewerError, match="no plan to export"):
            viewer.export_html(tmp_path / "none.html")
        viewer.show(line_plan)
        out = viewer.export_html(tmp_path / "line.html", loop=False)
        assert not any(c["type"] == "set_animation" for c in scene_commands(viewer.static_html()))
    animation = next(c for c in scene_commands(out.read_text(encoding="utf-8")) if c["type"] == "set_animation")
    assert animation["options"] == {"play": True, "repetitions": 1}


def test_export_rejects_a_bad_frame_rate_and_a_plan_for_other_joints(robot, line_plan, tmp_path):
    with pytest.raises(pr.OptionsError, match="fps"):
        pr.viz.export_html(robot, line_plan, tmp_path / "x.html", fps=0)
    with pytest.raises(pr.OptionsError, match=r"fps=True: expected a frame rate > 0 \[1/s\]"):
        pr.viz.export_html(robot, line_plan, tmp_path / "x.html", fps=True)  # booleans are no numbers
    other = pr.PlanarRobot.from_urdf(planar_chain_urdf([0.4, 0.3], name="two"))
    with pytest.raises(pr.OptionsError, match="joints"):
        pr.viz.export_html(other, line_plan, tmp_path / "x.html")
    assert list(tmp_path.iterdir()) == []


def _plain_urdf() -> str:
    """The paper's arm with its materials taken out: Pinocchio would draw it light grey."""
    xml = open(pr.model.robot.default_urdf_path(), encoding="utf-8").read()
    xml = re.sub(r'<material name="colour_\d" />', "", xml)
    return re.sub(r'<material name="colour_\d">.*?</material>', "", xml, flags=re.S)


def test_visuals_without_a_material_take_the_link_colour_of_their_joint(line_plan):
    arm = pr.PlanarRobot.from_urdf(_plain_urdf(), tip="tool0")
    drawing = RobotDrawing(arm, SceneStyle())
    assert drawing.kind == "urdf" and len(drawing.recoloured) == 3
    commands = scene_commands(static_html(arm, line_plan))
    colours = [c["object"]["materials"][0]["color"] for c in commands if c["type"] == "set_object" and "/robot/visuals/" in c["path"]]
    rgb = np.array([[(c >> 16) & 255, (c >> 8) & 255, c & 255] for c in colours]) / 255
    np.testing.assert_allclose(rgb, scene.LINK_COLOURS[:3], atol=1.5 / 255)  # Pinocchio truncates to 8 bits
    # A URDF that names its materials keeps them.
    assert RobotDrawing(pr.PlanarRobot.default(), SceneStyle()).recoloured == []


def test_page_background_is_the_scene_background(robot, line_plan):
    style = SceneStyle(background=(0.2, 0.4, 0.6))
    html = static_html(robot, line_plan, style=style)
    backgrounds = {c["property"]: c["value"] for c in scene_commands(html) if c["path"] == "/Background"}
    assert backgrounds == {"top_color": [0.2, 0.4, 0.6], "bottom_color": [0.2, 0.4, 0.6]}
    assert "background: #336699" in html


def test_page_title_names_robot_path_and_method_safely(robot, line_plan):
    odd = replace(line_plan, path=replace(line_plan.path, name="a<b>&c"))
    html = static_html(robot, odd)
    assert f"<title>{robot.name}: a&lt;b&gt;&amp;c, analytic</title>" in html


# -- obstacles ---------------------------------------------------------------------------------

#: A non-convex (L-shaped) polygon and a circle, in plane coordinates [m] relative to the base.
OBSTACLE_L = np.array([[0.3, 0.1], [0.45, 0.1], [0.45, 0.3], [0.4, 0.3], [0.4, 0.15], [0.3, 0.15]])


def _obstacles(arm: pr.PlanarRobot) -> tuple:
    return (pr.obstacles.Circle(arm.base + np.array([-0.2, 0.5]), 0.04, "post"), pr.obstacles.Polygon(arm.base + OBSTACLE_L, "ell"))


@pytest.mark.parametrize("urdf", ["paper", "tests/data/planar_xz.urdf", "tests/data/planar_yz.urdf"], ids=["xy", "xz", "yz"])
def test_obstacles_are_solids_across_the_plane_of_the_arm(urdf):
    """Circles are cylinders on the plane's normal at robot.to_world(centre); polygons prisms whose caps cover the
    polygon once on each side and whose faces point out; both obstacle_height arm lengths thick, centred on the plane."""
    arm = pr.PlanarRobot.default() if urdf == "paper" else pr.PlanarRobot.from_urdf(urdf)
    style = SceneStyle()
    height = style.obstacle_height * scene.arm_length(arm)
    post, ell = _obstacles(arm)
    recorder = SceneRecorder()
    root = meshcat.Visualizer(window=recorder)[scene.ROOT]
    assert scene.draw_obstacles(root, arm, [post, ell], style) == ["obstacles/0", "obstacles/1"]
    commands = {(c["type"], c["path"]): c for c in scene_commands(recorder.get_scene())}
    cylinder = commands["set_object", f"{scene.ROOT}/obstacles/0"]["object"]
    geometry = cylinder["geometries"][0]
    assert geometry["type"] == "CylinderGeometry" and geometry["radiusTop"] == pytest.approx(0.04) and geometry["height"] == pytest.approx(height)
    assert cylinder["materials"][0]["color"] == scene.hex_colour(style.obstacle_colour)
    T = np.array(commands["set_transform", f"{scene.ROOT}/obstacles/0"]["matrix"], dtype=float).reshape(4, 4).T  # column-major
    np.testing.assert_allclose(T[:3, 1], arm.normal, atol=1e-12)  # meshcat's cylinder axis: local y
    np.testing.assert_allclose(T[:3, 3], arm.to_world(post.center), atol=1e-12)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)

    mesh = scene.obstacle_mesh(arm, ell, height)
    tri = mesh.vertices.astype(float)[mesh.faces]  # (m, 3, 3)
    along = (tri - arm.to_world(np.zeros(2))) @ arm.normal
    assert set(np.round(along.ravel() / height, 5)) == {-0.5, 0.5}
    np.testing.assert_allclose(np.unique(np.round(arm.to_plane(tri.reshape(-1, 3)), 5), axis=0), np.unique(np.round(ell.vertices, 5), axis=0))
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    cap = np.abs(normal @ arm.normal) > 1e-12
    area = 0.5 * np.abs(normal[cap] @ arm.normal)
    x, y = ell.vertices.T
    polygon_area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    assert area.sum() == pytest.approx(2 * polygon_area, rel=1e-5)
    # Caps face away from the plane; side faces point out of the polygon.
    assert np.all(np.sign(normal[cap] @ arm.normal) == np.sign(along[cap].mean(axis=1)))
    centre = tri[~cap].mean(axis=1)
    step = 1e-3 * normal[~cap] / np.linalg.norm(normal[~cap], axis=1, keepdims=True)
    assert not ell.contains(arm.to_plane(centre + step)).any() and ell.contains(arm.to_plane(centre - step)).all()


def test_playback_draws_the_plan_obstacles_and_frames_them(robot, line_plan):
    """The static page of a plan with obstacles holds one node per obstacle; the camera backs off to show them."""
    far = pr.obstacles.Polygon(np.array([[-0.9, -0.3], [-0.7, -0.3], [-0.7, -0.1]]), "far")
    with_obstacles = replace(line_plan, obstacles=(*_obstacles(robot), far))
    commands = scene_commands(static_html(robot, with_obstacles, loop=False))
    nodes = [c["path"] for c in commands if c["type"] == "set_object" and "/obstacles/" in c["path"]]
    assert nodes == [f"{scene.ROOT}/obstacles/{k}" for k in range(3)]
    assert not any("/obstacles/" in c["path"] for c in scene_commands(static_html(robot, line_plan, loop=False)))

    def eye(cmds):
        camera = next(c for c in cmds if c["type"] == "set_property" and c["path"].startswith("/Cameras/default"))
        return np.linalg.norm(camera["value"])

    assert eye(commands) > 1.2 * eye(scene_commands(static_html(robot, line_plan, loop=False)))


def test_live_viewer_draws_obstacles_and_removes_them_with_the_plan(robot, line_plan):
    with pr.viz.Viewer(robot, quiet=True) as viewer:
        viewer.show(replace(line_plan, obstacles=_obstacles(robot)))
        objects = {c["path"] for c in scene_commands(viewer.static_html()) if c["type"] == "set_object"}
        assert {f"{scene.ROOT}/obstacles/0", f"{scene.ROOT}/obstacles/1"} <= objects
        viewer.show(line_plan)
        objects = {c["path"] for c in scene_commands(viewer.static_html()) if c["type"] == "set_object"}
        assert not any("/obstacles/" in p for p in objects)
        process = viewer.server.process
    assert_gone(process)


def test_scene_style_rejects_a_bad_obstacle_colour_and_height():
    with pytest.raises(pr.OptionsError, match="obstacle_colour"):
        SceneStyle(obstacle_colour=(1.2, 0.0, 0.0))
    with pytest.raises(pr.OptionsError, match="obstacle_height"):
        SceneStyle(obstacle_height=0.0)


def test_an_animated_urdf_mesh_keeps_its_mesh_scale() -> None:
    """A visual with <mesh scale> != 1: the playback animation carries a scale track with it (meshcat's animation
    drops the scale of a matrix, while Pinocchio's own display multiplies the placement by meshScale)."""
    import meshcat

    from planar_redundant.motion.interpolate import sample_plan
    from planar_redundant.viz.scene import RobotDrawing, SceneStyle, build_animation

    robot = pr.PlanarRobot.default()
    drawing = RobotDrawing(robot, SceneStyle())
    assert drawing.visual_model is not None
    drawing.visual_model.geometryObjects[0].meshScale = np.array([0.5, 2.0, 3.0])
    plan = pr.plan(robot, pr.paper.line_path(n=4), "pinv", deviation=None)
    motion = sample_plan(robot, plan, 10.0)
    vis = meshcat.Visualizer.__new__(meshcat.Visualizer)  # no server: the animation only records
    vis.path = meshcat.path.Path(("meshcat",))
    animation = build_animation(drawing, vis, motion)
    scaled = [clip for path, clip in animation.clips.items() if path.lower().endswith(drawing._names[0])]
    assert scaled and "scale" in scaled[0].tracks
    assert scaled[0].tracks["scale"].values[0] == [0.5, 2.0, 3.0]
    others = [clip for path, clip in animation.clips.items() if clip not in scaled and "visuals" in path.lower()]
    assert others and all("scale" not in clip.tracks for clip in others)  # unit scales add no track
