"""Loading arms as users do: tip offsets against Pinocchio, idle joints, package:// meshes,
example-robot-data by name, URDF path errors, and the CLI's --robot / --tip-offset / --package-dir."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import planar_redundant as pr
from planar_redundant.cli import commands as cli
from planar_redundant.errors import OptionsError, URDFError
from planar_redundant.model.robot import PlanarRobot, example_robot_data_urdf
from planar_redundant.model.urdf import (
    mesh_files,
    missing_meshes,
    package_search_dirs,
    planar_chain_urdf,
    read_urdf,
    validate_urdf,
)
from planar_redundant.viz.scene import RobotDrawing, SceneStyle

ROOT = Path(__file__).resolve().parent.parent
DATA_DIR = ROOT / "tests" / "data"
FK_TOL = 1e-12  # [m]
FD_STEP = 1e-6  # [rad or m]
FD_TOL = 1e-8  # central differences: O(h^2) truncation + O(eps / h) rounding [m/rad]

#: Arms and tool points: (id, URDF text, tip, tip_offset [m] in the tip frame).
ARMS = [
    ("xy_4r", planar_chain_urdf([0.4, 0.3, 0.25, 0.2]), "tool0", (0.08, -0.03, 0.0)),
    # A 3-link arm in the XZ plane (axes along world Y) on a raised, yawed base, with a tool offset.
    ("xz_raised", planar_chain_urdf([0.35, 0.3, 0.2], axis=(0, 1, 0), base_xyz=(0.1, -0.2, 0.8), base_rpy=(0, 0, 0.4)), "tool0",
     (0.05, 0.0, 0.04)),
    ("slider_rr", planar_chain_urdf([0.3, 0.25, 0.2], joint_types=["prismatic", "revolute", "revolute"]), "tool0", (0.1, 0.02, 0.0)),
    ("prismatic_rpr", (DATA_DIR / "prismatic.urdf").read_text(), None, (0.03, 0.07, 0.0)),
    ("continuous", (DATA_DIR / "continuous.urdf").read_text(), None, (-0.05, 0.04, 0.0)),
    ("tilted_base", (DATA_DIR / "tilted_base.urdf").read_text(), None, (0.06, 0.01, -0.02)),
    # A component of the offset along the joint axes: the point moves in a parallel plane.
    ("xy_off_plane", planar_chain_urdf([0.4, 0.3, 0.3]), "tool0", (0.1, 0.0, 0.25)),
    ("xz_off_plane", planar_chain_urdf([0.35, 0.3, 0.2], axis=(0, 1, 0), base_xyz=(0, 0, 0.5)), "tool0", (0.0, -0.3, 0.1)),
]


def _arm(index: int) -> tuple[PlanarRobot, pin.Model, np.ndarray, str]:
    _, xml, tip, offset = ARMS[index]
    robot = PlanarRobot.from_urdf(xml, tip=tip, tip_offset=offset)
    return robot, pin.buildModelFromXML(xml), np.asarray(offset, dtype=float), robot.tip


@pytest.fixture(scope="module", params=range(len(ARMS)), ids=[a[0] for a in ARMS])
def arm(request: pytest.FixtureRequest) -> tuple[PlanarRobot, pin.Model, np.ndarray, str]:
    return _arm(request.param)


def _pinocchio_point(model: pin.Model, robot: PlanarRobot, tip: str, offset: np.ndarray, q: np.ndarray) -> np.ndarray:
    """World position [m] of the tool point: Pinocchio's placement of the tip frame applied to the offset, oMf.act(offset)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, robot.pin_configuration(q))
    return data.oMf[model.getFrameId(tip)].act(offset)


# -- tip offset ----------------------------------------------------------------------------------
def test_fk_with_tip_offset_is_pinocchios_frame_placement_applied_to_the_point(arm, random_q):
    """fk, fk_pinocchio and to_world(fk) agree with oMf(tip).act(offset) of an independent Pinocchio model."""
    robot, model, offset, tip = arm
    q = random_q(robot, (40,), seed=3)
    world = np.array([_pinocchio_point(model, robot, tip, offset, qi) for qi in q])
    assert np.max(np.abs(robot.to_world(robot.fk(q)) - world)) < FK_TOL
    assert np.max(np.abs(robot.fk(q) - robot.to_plane(world))) < FK_TOL
    assert np.max(np.abs(robot.fk_pinocchio(q) - robot.fk(q))) < FK_TOL
    assert np.max(np.abs(robot.fk_world_pinocchio(q[0]) - world[0])) < FK_TOL


def test_tool_point_keeps_a_constant_normal_coordinate(arm, random_q):
    """Even an offset with a component along the axes keeps the point in one plane parallel to the arm's: offset is its normal coordinate."""
    robot, model, offset, tip = arm
    q = random_q(robot, (25,), seed=4)
    heights = np.array([_pinocchio_point(model, robot, tip, offset, qi) @ robot.normal for qi in q])
    assert np.max(np.abs(heights - robot.offset)) < FK_TOL


def test_jacobians_with_tip_offset_match_central_differences(arm, random_q):
    """Pinocchio's frame Jacobian of the added frame, the batched Jacobian and finite differences of fk agree."""
    robot, _, _, _ = arm
    for qi in random_q(robot, (6,), seed=5):
        J = robot.jacobian(qi)
        fd = np.empty_like(J)
        for k in range(robot.n_joints):
            step = np.zeros(robot.n_joints)
            step[k] = FD_STEP
            fd[:, k] = (robot.fk(qi + step) - robot.fk(qi - step)) / (2 * FD_STEP)
        assert np.max(np.abs(J - fd)) < FD_TOL
        assert np.max(np.abs(robot.jacobian_batch(qi) - J)) < FK_TOL


def test_joint_positions_end_at_the_tool_point(arm, random_q):
    robot, _, _, _ = arm
    q = random_q(robot, (10,), seed=6)
    assert np.max(np.abs(robot.joint_positions(q)[..., -1, :] - robot.fk(q))) < FK_TOL


def test_tip_offset_is_an_operational_frame_of_the_model():
    """The point is the frame '<tip>_offset' at oMtip * translation(offset); tip still names the user's frame."""
    robot, _, offset, tip = _arm(1)
    assert robot.tip == tip and robot.tip_point_frame == f"{tip}_offset"
    frame = robot.model.frames[robot.model.getFrameId(robot.tip_point_frame)]
    parent = robot.model.frames[robot.model.getFrameId(tip)]
    assert frame.type == pin.FrameType.OP_FRAME and frame.parentJoint == parent.parentJoint
    np.testing.assert_allclose(frame.placement.translation, parent.placement.act(offset), atol=1e-15)
    np.testing.assert_allclose(robot.tip_offset, offset)
    assert "tip 'tool0' at [0.05, 0.0, 0.04] m" in repr(robot)


def test_zero_tip_offset_changes_nothing(paper_robot, random_q):
    """tip_offset=(0, 0, 0) is the tip frame itself: no added frame, identical results bit for bit."""
    zero = PlanarRobot.from_urdf(pr.model.robot.default_urdf_path(), tip="tool0", tip_offset=(0, 0, 0))
    assert zero.tip_point_frame == "tool0" and zero.model.nframes == paper_robot.model.nframes
    q = random_q(zero, (20,), seed=7)
    assert np.array_equal(zero.fk(q), paper_robot.fk(q))
    assert zero.reach() == paper_robot.reach()


def test_tip_offset_moves_the_reach_and_the_link_lengths():
    """On the paper's arm a tool 0.1 m further along the last link adds 0.1 m to the outer radius."""
    robot = PlanarRobot.from_urdf(pr.model.robot.default_urdf_path(), tip="tool0", tip_offset=(0.1, 0, 0))
    np.testing.assert_allclose(robot.reach(), (0.0, 1.1), atol=1e-12)
    np.testing.assert_allclose(robot.link_lengths(), [0.4, 0.3, 0.4], atol=1e-12)


def test_from_model_takes_a_tip_offset_and_leaves_the_callers_model_alone(random_q):
    xml = planar_chain_urdf([0.3, 0.2])
    model = pin.buildModelFromXML(xml)
    nframes = model.nframes
    robot = PlanarRobot.from_model(model, tip="tool0", tip_offset=(0.05, 0.05, 0))
    assert model.nframes == nframes and robot.model.nframes == nframes + 1
    q = random_q(robot, (10,), seed=8)
    expected = PlanarRobot.from_urdf(xml, tip="tool0", tip_offset=(0.05, 0.05, 0)).fk(q)
    assert np.max(np.abs(robot.fk(q) - expected)) < FK_TOL


def test_tip_offset_name_does_not_clash_with_an_existing_frame():
    """A URDF that already has a link named '<tip>_offset' gets '<tip>_offset_2' for the point."""
    xml = planar_chain_urdf([0.3, 0.2]).replace("</robot>", '<link name="tool0_offset"/><joint name="extra" type="fixed">'
                                                '<parent link="link_1"/><child link="tool0_offset"/></joint></robot>')
    robot = PlanarRobot.from_urdf(xml, tip="tool0", tip_offset=(0.1, 0, 0))
    assert robot.tip_point_frame == "tool0_offset_2"


@pytest.mark.parametrize("value", [[1.0, 2.0], "0 0 1", [np.nan, 0, 0], [1e7, 0, 0], True, [[0, 0, 1]], {"x": 1}, object()],
                         ids=["two", "str", "nan", "huge", "bool", "nested", "dict", "object"])
def test_bad_tip_offset_is_refused(value):
    with pytest.raises(OptionsError, match=r"tip_offset=.*: expected three finite numbers \(x, y, z\) \[m\] in the tip frame"):
        PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.2]), tip_offset=value)


# -- idle joints ---------------------------------------------------------------------------------
def test_double_pendulum_tip_on_the_last_axis_makes_joint2_idle():
    """example-robot-data's double_pendulum: link2's frame is on joint2's axis (reach 0.1..0.1 m); an offset along the link fixes it."""
    robot = PlanarRobot.from_example_robot_data("double_pendulum")
    assert robot.idle_joints == ["joint2"]
    inner, outer = robot.reach()
    assert inner == pytest.approx(outer)
    fixed = PlanarRobot.from_example_robot_data("double_pendulum", tip_offset=(0, 0, 0.2))
    assert fixed.idle_joints == []
    np.testing.assert_allclose(fixed.reach(), (0.1, 0.3), atol=1e-9)


def test_a_point_moved_onto_the_last_axis_makes_that_joint_idle(paper_robot):
    """The paper's arm with the point pulled back 0.3 m onto joint_3's axis: joint_3 no longer moves it; no joint of the plain arm is idle."""
    assert paper_robot.idle_joints == []
    back = PlanarRobot.from_urdf(pr.model.robot.default_urdf_path(), tip="tool0", tip_offset=(-0.3, 0, 0))
    assert back.idle_joints == ["joint_3"]
    assert np.max(np.abs(back.jacobian_batch(np.array([0.3, -1.2, 2.0]))[:, 2])) < 1e-15


def test_coincident_joints_and_tip_are_all_idle_but_sliders_never():
    """Two revolute joints on one axis carrying the tip on that axis: both idle; a slider before them still moves it."""
    xml = planar_chain_urdf([0.3, 0.2, 0.2], joint_types=["prismatic", "revolute", "revolute"], visuals=False)
    robot = PlanarRobot.from_urdf(xml, tip="tool0", tip_offset=(-0.2, 0, 0))
    assert robot.idle_joints == ["joint_3"]
    # joint_3's origin (the first 0.2 m origin) moved onto joint_2: the point is on both axes.
    together = xml.replace('<origin xyz="0.2 0.0 0.0" rpy="0.0 0.0 0.0" />', '<origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0" />', 1)
    assert together != xml
    arm = PlanarRobot.from_urdf(together, tip="tool0", tip_offset=(-0.2, 0, 0))
    assert arm.idle_joints == ["joint_2", "joint_3"]


# -- example-robot-data --------------------------------------------------------------------------
def test_example_robot_data_is_a_runtime_dependency():
    """pyproject's dependencies (not only the dev extra) name the loaders, which pin their data release."""
    text = (ROOT / "pyproject.toml").read_text()
    try:
        import tomllib  # Python >= 3.11

        dependencies = tomllib.loads(text)["project"]["dependencies"]
    except ModuleNotFoundError:  # Python 3.10 (no skip: make test allows none): the [project] list by hand
        block = re.search(r"^dependencies = \[(.*?)^\]", text, re.S | re.M)
        assert block is not None
        dependencies = re.findall(r'"([^"]+)"', block.group(1))
    assert any(d.startswith("example-robot-data-loaders") for d in dependencies)


@pytest.mark.parametrize("name", ["asr_twodof", "double_pendulum", "double_pendulum_continuous", "double_pendulum_simple"])
def test_the_planar_example_robots_named_in_messages_load(name):
    from planar_redundant.model.robot import PLANAR_EXAMPLE_ROBOTS

    assert name in PLANAR_EXAMPLE_ROBOTS and name in cli._PLANAR_EXAMPLES
    robot = PlanarRobot.from_example_robot_data(name)
    assert robot.n_joints >= 2
    assert example_robot_data_urdf(name).is_file()


def test_unknown_example_robot_suggests_close_names():
    with pytest.raises(OptionsError, match=r"name='double_pendlum': expected one of example-robot-data's robots .*did you mean \['double_pendulum'"):
        example_robot_data_urdf("double_pendlum")


def test_example_robot_data_urdf_is_the_loaders_file():
    from example_robot_data.robots_loader import ROBOTS

    loader = ROBOTS["double_pendulum"]()
    assert example_robot_data_urdf("double_pendulum") == Path(loader.df_path).resolve()


# -- package:// meshes ---------------------------------------------------------------------------
def _no_ros_env(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)


def _drawing_kind(robot: PlanarRobot) -> str:
    """The viewer's drawing of ``robot``, refusing any warning (a missing mesh warns and falls back to cylinders)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return RobotDrawing(robot, SceneStyle()).kind


def test_example_robot_data_urdf_loaded_by_path_finds_its_meshes(monkeypatch):
    """double_pendulum's URDF file by path: its package://example-robot-data/... meshes resolve, no cylinder fallback."""
    _no_ros_env(monkeypatch)
    path = example_robot_data_urdf("double_pendulum")
    robot = PlanarRobot.from_urdf(path)
    xml = path.read_text()
    assert any(m.startswith("package://example-robot-data/") for m in mesh_files(xml))
    assert missing_meshes(xml, robot.package_dirs, path) == []
    assert pin.buildGeomFromUrdfString(robot.model, xml, pin.VISUAL, package_dirs=robot.package_dirs).ngeoms > 0
    assert _drawing_kind(robot) == "urdf"


def test_example_robot_data_urdf_copied_elsewhere_finds_the_installed_meshes(tmp_path, monkeypatch):
    """A copy of the URDF outside the data tree: the installed example-robot-data share directory is searched."""
    _no_ros_env(monkeypatch)
    copy = tmp_path / "double_pendulum.urdf"
    shutil.copy(example_robot_data_urdf("double_pendulum"), copy)
    robot = PlanarRobot.from_urdf(copy)
    assert missing_meshes(copy.read_text(), robot.package_dirs, copy) == []
    assert _drawing_kind(robot) == "urdf"


@pytest.fixture
def workspace(tmp_path: Path) -> tuple[Path, Path, str]:
    """ws/mypkg/meshes/link.stl (a real STL) and an arm URDF outside ws using package://mypkg/meshes/link.stl."""
    stl = example_robot_data_urdf("double_pendulum").parent.parent / "meshes" / "link1.stl"
    meshes = tmp_path / "ws" / "mypkg" / "meshes"
    meshes.mkdir(parents=True)
    shutil.copy(stl, meshes / "link.stl")
    uri = "package://mypkg/meshes/link.stl"
    xml = planar_chain_urdf([0.3, 0.2], visuals=False).replace(
        '<link name="link_1" />', f'<link name="link_1"><visual><geometry><mesh filename="{uri}"/></geometry></visual></link>'
    )
    assert uri in xml
    (tmp_path / "elsewhere").mkdir()
    urdf = tmp_path / "elsewhere" / "arm.urdf"
    urdf.write_text(xml)
    return tmp_path / "ws", urdf, uri


def test_package_mesh_is_missing_without_a_package_dir(workspace, monkeypatch):
    """Nothing tells where mypkg is: the mesh is reported missing and the viewer falls back to cylinders with a warning."""
    _no_ros_env(monkeypatch)
    _, urdf, uri = workspace
    robot = PlanarRobot.from_urdf(urdf)
    assert missing_meshes(urdf.read_text(), robot.package_dirs, urdf) == [uri]
    with pytest.warns(UserWarning, match="visual geometry cannot be loaded"):
        assert RobotDrawing(robot, SceneStyle()).kind == "cylinders"


def test_package_dirs_argument_resolves_package_meshes(workspace, monkeypatch):
    _no_ros_env(monkeypatch)
    ws, urdf, _ = workspace
    robot = PlanarRobot.from_urdf(urdf, package_dirs=[ws])
    assert robot.package_dirs[0] == str(ws)
    assert missing_meshes(urdf.read_text(), robot.package_dirs, urdf) == []
    assert _drawing_kind(robot) == "urdf"


@pytest.mark.parametrize("entry", ["ws", "ws/mypkg"], ids=["workspace", "package-itself"])
def test_ros_package_path_resolves_package_meshes(workspace, monkeypatch, entry):
    """ROS_PACKAGE_PATH may list the directory holding the package, or the package directory itself."""
    _no_ros_env(monkeypatch)
    ws, urdf, _ = workspace
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join(["/nonexistent", str(ws.parent / entry)]))
    robot = PlanarRobot.from_urdf(urdf)
    assert missing_meshes(urdf.read_text(), robot.package_dirs, urdf) == []
    assert _drawing_kind(robot) == "urdf"


def test_ament_prefix_path_share_resolves_package_meshes(workspace, monkeypatch, tmp_path):
    _no_ros_env(monkeypatch)
    ws, urdf, _ = workspace
    prefix = tmp_path / "install"
    shutil.copytree(ws, prefix / "share")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    robot = PlanarRobot.from_urdf(urdf)
    assert str(prefix / "share") in robot.package_dirs
    assert missing_meshes(urdf.read_text(), robot.package_dirs, urdf) == []


def test_urdf_inside_its_package_finds_its_meshes(workspace, monkeypatch):
    """ws/mypkg/urdf/arm.urdf naming package://mypkg/...: the enclosing directory named mypkg locates the package."""
    _no_ros_env(monkeypatch)
    ws, urdf, _ = workspace
    inside = ws / "mypkg" / "urdf" / "deep" / "deeper" / "arm.urdf"  # deeper than the URDF's 3 parents
    inside.parent.mkdir(parents=True)
    shutil.copy(urdf, inside)
    robot = PlanarRobot.from_urdf(inside)
    assert str(ws) in robot.package_dirs
    assert _drawing_kind(robot) == "urdf"


def test_package_search_dirs_order_and_no_extras_without_package_uris(tmp_path, monkeypatch):
    """Given dirs first; a URDF without package:// gets no environment or example-robot-data directories."""
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    plain = planar_chain_urdf([0.3])
    assert package_search_dirs(plain, None, [str(tmp_path)]) == [str(tmp_path)]
    with_uri = '<robot name="r"><link name="a"><visual><geometry><mesh filename="package://p/m.stl"/></geometry></visual></link></robot>'
    dirs = package_search_dirs(with_uri, None, [str(tmp_path)])
    assert dirs[0] == str(tmp_path) and str(tmp_path / "ros") in dirs


# -- URDF path errors ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("given", "hint"),
    [
        (DATA_DIR / "prismatc.urdf", r"; did you mean prismatic\.urdf\?$"),
        (Path("/nonexistent_dir_for_test/arm.urdf"), r"; its directory /nonexistent_dir_for_test does not exist$"),
        ("double_pendulum", r"; 'double_pendulum' is an example-robot-data model: load it with --robot double_pendulum or "
                            r"PlanarRobot\.from_example_robot_data\('double_pendulum'\)$"),
        (DATA_DIR / "nowhere.urdf", r"cwd [^)]*\)$"),  # nothing close: no guess
    ],
    ids=["typo", "missing-folder", "robot-name", "no-guess"],
)
def test_a_missing_urdf_says_what_was_probably_meant(given, hint):
    with pytest.raises(URDFError, match=r"URDF file not found \(expected an existing \.urdf file.*" + hint):
        PlanarRobot.from_urdf(given)


def test_a_directory_given_as_urdf_lists_the_urdf_files_inside(tmp_path):
    (tmp_path / "b.urdf").write_text("<robot/>")
    (tmp_path / "a.urdf").write_text("<robot/>")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(URDFError, match=r": is a directory, not a URDF file; it holds a\.urdf, b\.urdf: pass one of them"):
        read_urdf(tmp_path)


def test_a_ros_package_directory_lists_its_urdf_subdirectory(tmp_path):
    (tmp_path / "urdf").mkdir()
    (tmp_path / "urdf" / "arm.urdf").write_text("<robot/>")
    with pytest.raises(URDFError, match=r"is a directory, not a URDF file; it holds urdf/arm\.urdf"):
        PlanarRobot.from_urdf(tmp_path)


def test_an_empty_directory_says_it_holds_no_urdf(tmp_path):
    with pytest.raises(URDFError, match=r"is a directory, not a URDF file; it holds no \.urdf file"):
        read_urdf(tmp_path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="POSIX FIFOs")
def test_a_fifo_is_not_a_regular_file(tmp_path):
    fifo = tmp_path / "arm.urdf"
    os.mkfifo(fifo)
    with pytest.raises(URDFError, match=r"arm\.urdf: is not a regular file"):
        read_urdf(fifo)


def test_an_unreadable_file_says_why(tmp_path, monkeypatch):
    """A file that exists but cannot be read (permissions; simulated, since root reads anything): the reason, no traceback."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(planar_chain_urdf([0.3]))

    def refuse(self: Path) -> bytes:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", refuse)
    with pytest.raises(URDFError, match=r"arm\.urdf: cannot read the URDF file \(Permission denied\)"):
        read_urdf(urdf)


def test_a_binary_file_is_not_utf8_text(tmp_path):
    mesh = tmp_path / "link.stl"
    mesh.write_bytes(b"\x80\x81binary")
    with pytest.raises(URDFError, match=r"link\.stl: is not UTF-8 text \(byte 0x80 at offset 0\): expected a URDF XML file"):
        PlanarRobot.from_urdf(mesh)


def test_a_text_file_that_is_not_xml(tmp_path):
    csv = tmp_path / "path.csv"
    csv.write_text("x,y\n0.1,0.2\n")
    with pytest.raises(URDFError, match=r"path\.csv: not XML: it starts with 'x,y'; expected a URDF document <robot name=\.\.\.>"):
        PlanarRobot.from_urdf(csv)


@pytest.mark.parametrize(
    ("xml", "match"),
    [
        ('<sdf version="1.6"><model name="m"/></sdf>', r"root element is <sdf>, expected <robot> \(an SDF model: convert it to URDF\)"),
        ('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="x.xacro"/><link name="a"/></robot>',
         r"a xacro file \(it has xacro: elements\): expand it to plain URDF first"),
    ],
    ids=["sdf", "xacro"],
)
def test_xml_that_is_not_a_urdf(xml, match):
    with pytest.raises(URDFError, match=match):
        validate_urdf(xml)


# -- command line --------------------------------------------------------------------------------
def _cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_robot_warns_about_the_idle_joint_and_suggests_a_tip_offset(capsys):
    code, out, _ = _cli(capsys, "info", "--robot", "double_pendulum")
    assert code == 0
    assert "(example-robot-data's double_pendulum)" in out and "0.1 m <= r <= 0.1 m" in out
    assert "warning joint 'joint2' does not move the tip (the origin of 'link2' lies on its axis)" in out
    assert "--tip-offset X Y Z [m, in the frame of link2]" in out
    assert "meshes  3 visual mesh files, all found" in out
    code, out, _ = _cli(capsys, "info", "--robot", "double_pendulum", "--tip-offset", "0", "0", "0.2")
    assert code == 0 and "warning" not in out
    assert "point   (0, 0, 0.2) m in link2's frame" in out and "0.1 m <= r <= 0.3 m" in out


def test_info_explains_plane_coordinates_and_units(capsys):
    code, out, _ = _cli(capsys, "info", str(ROOT / "urdf" / "planar_3r.urdf"))
    assert code == 0
    assert "a world point p has plane coordinates (p.e1, p.e2) [m]" in out
    assert "origin is the world origin projected onto the tip's plane (0 m along the normal)" in out
    code, out, _ = _cli(capsys, "info", "--robot", "double_pendulum_continuous")
    assert "no limits" in out
    code, out, _ = _cli(capsys, "info", "--robot", "double_pendulum")
    assert "limits [0, 0] rad: empty, treated as none" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], r"expected a URDF file \(info FILE\.urdf\) or an example-robot-data name \(info --robot NAME\)"),
        (["--robot", "double_pendlum"], r"--robot 'double_pendlum': expected one of example-robot-data's robots .*did you mean"),
        (["--robot", "double_pendulum", "--package-dir", "/nonexistent/dir"], r"--package-dir '/nonexistent/dir': expected an existing directory"),
        (["{root}"], r"is a directory, not a URDF file; it holds .*urdf/planar_3r\.urdf"),
    ],
    ids=["neither", "unknown-robot", "bad-package-dir", "directory"],
)
def test_info_bad_robot_arguments_exit_2_with_one_line(capsys, args, message):
    code, _, err = _cli(capsys, "info", *[a.format(root=ROOT) for a in args])
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert re.search(message, err), err


def test_info_urdf_and_robot_together_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["info", str(ROOT / "urdf" / "planar_3r.urdf"), "--robot", "double_pendulum"])
    assert stop.value.code == 2
    assert "argument --robot: not allowed with argument FILE.urdf" in capsys.readouterr().err


def test_info_reports_missing_meshes_and_package_dir_finds_them(capsys, workspace, monkeypatch):
    _no_ros_env(monkeypatch)
    ws, urdf, uri = workspace
    code, out, _ = _cli(capsys, "info", str(urdf))
    assert code == 0 and f"meshes  1 visual mesh files, 1 not found ({uri})" in out and "--package-dir DIR" in out
    code, out, _ = _cli(capsys, "info", str(urdf), "--package-dir", str(ws))
    assert code == 0 and "meshes  1 visual mesh files, all found" in out


def test_plan_with_robot_warns_about_idle_joints_on_stderr(capsys, tmp_path):
    """plan --robot double_pendulum without an offset: the warning comes before the (here unreachable) path is refused."""
    code, _, err = _cli(capsys, "plan", "--robot", "double_pendulum", "--path", "line", "--out", str(tmp_path / "out"), "--quiet")
    assert code == 2
    assert "warning: joint 'joint2' does not move the tip" in err and "outside the workspace" in err


def test_plan_with_robot_and_tip_offset_records_them_and_show_replays_them(capsys, tmp_path):
    """plan --robot NAME --tip-offset X Y Z: run.json keeps both, and show's arm (from run.json) is the same arm."""
    out = tmp_path / "out"
    code, _, err = _cli(capsys, "plan", "--robot", "double_pendulum", "--tip-offset", "0", "0", "0.2", "--path", "circle",
                        "--center", "0", "0.035", "--radius", "0.2", "--points", "4", "--duration", "0.5", "--deviation", "none",
                        "--population", "20", "--generations", "5", "--quiet", "--out", str(out))
    assert code == 0, err
    record = json.loads((out / "run.json").read_text())
    assert record["robot"] == "double_pendulum" and record["urdf"] is None and record["tip_offset"] == [0.0, 0.0, 0.2]
    plan = pr.Plan.load(out / "plan.json")
    robot = cli._show_robot(cli.build_parser().parse_args(["show", str(out / "plan.json")]))
    np.testing.assert_array_equal(robot.tip_offset, [0, 0, 0.2])
    assert robot.joint_names == plan.joint_names and robot.idle_joints == []
    assert np.max(np.abs(robot.fk(plan.q) - plan.targets)) < 1e-9
    # Flags given to show win over the record.
    other = cli._show_robot(cli.build_parser().parse_args(["show", str(out / "plan.json"), "--tip-offset", "0", "0", "0.1"]))
    np.testing.assert_array_equal(other.tip_offset, [0, 0, 0.1])


def test_show_once_plays_a_robot_plan_with_its_meshes(tmp_path):
    """show --once on a --robot plan, as a user runs it: status 0, no cylinder fallback warning on stderr."""
    out = tmp_path / "out"
    assert cli.main(["plan", "--robot", "double_pendulum", "--tip-offset", "0", "0", "0.2", "--path", "line", "--start", "0", "0.3",
                     "--end", "0.15", "0.2", "--points", "3", "--duration", "0.3", "--population", "20", "--generations", "5",
                     "--quiet", "--out", str(out)]) == 0
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    result = subprocess.run([sys.executable, "-m", "planar_redundant", "show", str(out / "plan.json"), "--once"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "meshcat viewer at http://" in result.stdout
    assert "cylinder" not in result.stderr and "warning" not in result.stderr.lower()


def test_inverted_model_limits_name_their_unit():
    """A hand-built model with lower > upper: the message gives both limits with their unit."""
    model = pin.buildModelFromXML(planar_chain_urdf([0.3, 0.2], joint_types=["revolute", "prismatic"]))
    model.lowerPositionLimit[0], model.upperPositionLimit[0] = 1.0, 0.5
    with pytest.raises(URDFError, match=r"joint 'joint_1' has lower limit 1\.0 rad > upper limit 0\.5 rad"):
        PlanarRobot.from_model(model)
    model = pin.buildModelFromXML(planar_chain_urdf([0.3, 0.2], joint_types=["revolute", "prismatic"]))
    model.lowerPositionLimit[1], model.upperPositionLimit[1] = 0.2, 0.1
    with pytest.raises(URDFError, match=r"joint 'joint_2' has lower limit 0\.2 m > upper limit 0\.1 m"):
        PlanarRobot.from_model(model)
