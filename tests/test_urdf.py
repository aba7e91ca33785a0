"""URDF as data: validation messages, the generated chains, the shipped arm, describe_urdf."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from planar_redundant.errors import OptionsError, URDFError
from planar_redundant.model.robot import PlanarRobot
from planar_redundant.model.urdf import describe_urdf, leaf_links, planar_chain_urdf, read_urdf, validate_urdf

DATA_DIR = Path(__file__).resolve().parent / "data"
PAPER_URDF = Path(__file__).resolve().parent.parent / "urdf" / "planar_3r.urdf"


def _two_links(body: str) -> str:
    return f'<robot name="r"><link name="a"/><link name="b"/>{body}</robot>'


def _joint(attrs: str = 'type="revolute"', inner: str = '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/>') -> str:
    return _two_links(f'<joint name="j" {attrs}><parent link="a"/><child link="b"/>{inner}</joint>')


# -- validation ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("xml", "match"),
    [
        ("", r"malformed XML \(no element found"),
        ('<robot name="r"><link name="a"></robot>', r"malformed XML \(mismatched tag"),
        ("<model/>", r"root element is <model>, expected <robot>"),
        ('<robot name="r"/>', r"no <link> element"),
        ('<robot name="r"><link/></robot>', r"a <link> has no name attribute"),
        ('<robot name="r"><link name="a"/><link name="a"/></robot>', r"duplicate link names \['a'\]"),
        (_joint('type="hinge"'), r"joint 'j': type='hinge', expected one of \['revolute', 'continuous'"),
        (_two_links('<joint name="j" type="fixed"><parent link="a"/></joint>'), r"needs both <parent link=\.\.\.> and <child link=\.\.\.>"),
        (_two_links('<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>'), r"child link 'c' is not a <link> of this robot"),
        (_two_links('<joint name="j" type="fixed"><parent link="a"/><child link="a"/></joint>'), r"parent and child are the same link 'a'"),
        (_joint(inner='<origin xyz="0 nan 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/>'), r"xyz='0 nan 0' must be finite numbers"),
        (_joint(inner='<origin xyz="0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/>'), r"xyz='0 0' has 2 numbers, expected 3"),
        (_joint(inner='<origin rpy="0 x 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/>'), r"rpy='0 x 0' is not 3 numbers"),
        (_joint(inner='<axis xyz="0 0 0"/><limit lower="-1" upper="1"/>'), r"axis xyz='0 0 0' has zero length, expected a direction"),
        (_joint(inner='<axis xyz="0 0 1"/>'), r"a revolute joint needs <limit lower=\.\.\. upper=\.\.\.>"),
        (_joint(inner='<axis xyz="0 0 1"/><limit lower="1" upper="-1"/>'), r"limit lower=1\.0 > upper=-1\.0, expected lower <= upper"),
        (_joint(inner='<axis xyz="0 0 1"/><limit lower="0" upper="1" effort="lots"/>'), r"effort='lots' is not 1 number"),
        (
            '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
            '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>',
            r"links form several trees \(root links \['a', 'c'\]\)",
        ),
        (
            _two_links(
                '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
                '<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint>'
            ),
            r"links form a cycle",
        ),
        (
            '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
            '<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>'
            '<joint name="k" type="fixed"><parent link="b"/><child link="c"/></joint></robot>',
            r"joint 'k': link 'c' already has a parent joint; a URDF must be a tree",
        ),
        (
            _two_links(
                '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
                '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
            ),
            r"duplicate joint name 'j'",
        ),
        (
            '<robot name="r"><link name="a"><visual><origin xyz="inf 0 0"/><geometry><box size="1 1 1"/></geometry></visual></link></robot>',
            r"link 'a' <visual><origin>: xyz='inf 0 0' must be finite",
        ),
    ],
    ids=[
        "empty", "unclosed-tag", "not-robot", "no-link", "nameless-link", "duplicate-link", "unknown-type", "no-child",
        "unknown-child", "self-joint", "nan-origin", "short-origin", "text-rpy", "zero-axis", "revolute-no-limit",
        "lower-above-upper", "text-effort", "forest", "cycle", "two-parents", "duplicate-joint", "inf-visual",
    ],
)
def test_validate_urdf_names_the_defect(xml, match):
    with pytest.raises(URDFError, match=match):
        validate_urdf(xml)


def test_validate_urdf_prefixes_the_source():
    with pytest.raises(URDFError, match=r"^arm\.urdf: root element is <model>"):
        validate_urdf("<model/>", "arm.urdf")


def test_read_urdf_file_string_and_missing():
    text, path = read_urdf(PAPER_URDF)
    assert path == str(PAPER_URDF) and "<robot" in text
    assert read_urdf('  <robot name="r"/>') == ('  <robot name="r"/>', None)
    with pytest.raises(URDFError, match=r"nowhere\.urdf: URDF file not found \(expected an existing \.urdf file"):
        read_urdf(DATA_DIR / "nowhere.urdf")


def test_every_test_urdf_is_valid():
    """All data files but the deliberately broken one pass validation."""
    for path in sorted(DATA_DIR.glob("*.urdf")):
        if path.name == "malformed.urdf":
            continue
        validate_urdf(path.read_text(), str(path))


# -- leaves and description ----------------------------------------------------------------
def test_leaf_links_of_a_tree():
    root = ET.fromstring((DATA_DIR / "branching.urdf").read_text())
    assert leaf_links(root) == ["tip_a", "tip_b"]


def test_describe_urdf_lists_joints_links_and_leaves():
    info = describe_urdf(DATA_DIR / "branching.urdf")
    assert info["name"] == "branching" and info["leaves"] == ["tip_a", "tip_b"]
    joints = {j["name"]: j for j in info["joints"]}
    assert joints["joint_b"] == {
        "name": "joint_b", "type": "revolute", "parent": "link_1", "child": "link_b", "axis": [1.0, 0.0, 0.0], "lower": -1.0, "upper": 1.0
    }
    assert joints["tip_a_joint"]["axis"] is None  # fixed joints have no axis
    assert info["links"] == ["base_link", "link_1", "link_a", "tip_a", "link_b", "tip_b"]


# -- the shipped arm -----------------------------------------------------------------------
def test_shipped_arm_matches_the_paper():
    """urdf/planar_3r.urdf: revolute joints about +Z, links 0.4 / 0.3 / 0.3 m, limits +-pi, tip tool0,
    and a cylinder of a distinct colour on each link for the viewer."""
    info = describe_urdf(PAPER_URDF)
    movable = [j for j in info["joints"] if j["type"] != "fixed"]
    assert [j["type"] for j in movable] == ["revolute"] * 3
    assert all(j["axis"] == [0.0, 0.0, 1.0] for j in movable)
    assert all(j["lower"] == pytest.approx(-math.pi) and j["upper"] == pytest.approx(math.pi) for j in movable)
    assert info["leaves"] == ["tool0"]
    robot = PlanarRobot.default()
    np.testing.assert_allclose(robot.link_lengths(), [0.4, 0.3, 0.3], atol=1e-15)
    root = ET.fromstring(PAPER_URDF.read_text())
    colours = {m.get("name"): m.find("color").get("rgba") for m in root.findall("material")}
    for name in ("link_1", "link_2", "link_3"):
        (visual,) = root.find(f"link[@name='{name}']").findall("visual")
        assert visual.find("geometry/cylinder") is not None
        assert visual.find("material").get("name") in colours
    assert len(set(colours.values())) == 3


def test_shipped_arm_is_what_planar_chain_urdf_generates():
    """The file says it was generated: regenerating it gives the same kinematics, visuals and inertias."""
    generated = ET.fromstring(planar_chain_urdf([0.4, 0.3, 0.3], name="planar_3r", tube_wall=0.002))
    shipped = ET.fromstring(PAPER_URDF.read_text())
    assert ET.tostring(generated) == ET.tostring(shipped)


# -- generated chains ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "axis", [(0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 0, -1), (1, 1, 1), (0.2, -0.3, 0.9)], ids=["z", "y", "x", "minus-z", "diagonal", "oblique"]
)
def test_generated_chains_load_as_planar_arms(axis, random_q):
    """planar_chain_urdf with any axis, a tilted base and mixed joint types loads, agrees with
    Pinocchio, and has the requested link lengths and limits."""
    urdf = planar_chain_urdf(
        [0.4, 0.3, 0.2], joint_types=["revolute", "prismatic", "continuous"], axis=axis, base_xyz=(0.1, 0.2, 0.3), base_rpy=(0.1, 0.2, 0.3)
    )
    robot = PlanarRobot.from_urdf(urdf)
    assert robot.joint_types == ["revolute", "prismatic", "continuous"] and robot.tip == "tool0"
    np.testing.assert_allclose(robot.lower, [-math.pi, 0.0, -np.inf])
    np.testing.assert_allclose(robot.upper, [math.pi, 0.3, np.inf])
    np.testing.assert_allclose(robot.link_lengths(), [0.4, 0.3, 0.2], atol=1e-14)
    q = random_q(robot, (40,), seed=1)
    assert np.max(np.abs(robot.fk(q) - robot.fk_pinocchio(q))) < 1e-12


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"lengths": []}, r"lengths=\[\]: expected one or more finite link lengths > 0"),
        ({"lengths": [0.3, -0.1]}, r"lengths=\[ 0\.3, -0\.1\]: expected one or more finite link lengths"),
        ({"lengths": [0.3], "joint_types": ["spherical"]}, r"joint_types=\['spherical'\]: expected 1 of 'revolute'"),
        ({"lengths": [0.3, 0.3], "joint_types": ["revolute"]}, r"expected 2 of 'revolute', 'continuous', 'prismatic'"),
        ({"lengths": [0.3], "axis": (0, 0, 0)}, r"axis=\[0\., 0\., 0\.\]: expected a finite non-zero 3-vector"),
    ],
    ids=["no-links", "negative-length", "bad-type", "types-length", "zero-axis"],
)
def test_planar_chain_urdf_refuses_bad_options(kwargs, match):
    with pytest.raises(OptionsError, match=match):
        planar_chain_urdf(**kwargs)


def test_shipped_arm_passes_yourdfpy_and_loads_without_importing_it():
    """The shipped file is parsed by yourdfpy here, so loading it need not (0.5 s of imports at every CLI start)."""
    import subprocess
    import sys

    from planar_redundant.model.robot import default_urdf_path

    validate_urdf(default_urdf_path().read_text(encoding="utf-8"), "shipped", second_opinion=True)
    code = "import sys, planar_redundant as pr; pr.PlanarRobot.default(); print('yourdfpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"
    # Any other URDF still gets yourdfpy's second opinion.
    code = ("import sys, planar_redundant as pr; from planar_redundant.model.urdf import planar_chain_urdf; "
            "pr.PlanarRobot.from_urdf(planar_chain_urdf([0.3, 0.2])); print('yourdfpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "True"


def test_a_mimic_joint_of_the_arm_is_refused_naming_it():
    """A joint coupled by <mimic> would be planned as an independent one: refused, naming both joints."""
    xml = planar_chain_urdf([0.4, 0.3, 0.3])
    coupled = xml.replace('<joint name="joint_3" type="revolute">',
                          '<joint name="joint_3" type="revolute"><mimic joint="joint_2" multiplier="0.5"/>')
    assert coupled != xml
    PlanarRobot.from_urdf(xml)
    with pytest.raises(URDFError, match=r"joint 'joint_3' mimics joint 'joint_2' \(<mimic>\): coupled joints"):
        PlanarRobot.from_urdf(coupled)
