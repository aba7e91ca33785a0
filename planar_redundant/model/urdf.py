"""URDF as data: validation before Pinocchio parses it, and generated planar chains.

Pinocchio's URDF parser (urdfdom) reports many defects only as a generic
``ValueError`` and a C++ trace on stderr, and accepts some that make no
kinematic sense (NaN origins, zero-length axes). :func:`validate_urdf` checks a
document first and raises :class:`~planar_redundant.errors.URDFError` with a
message naming the element and the value. yourdfpy is used as the URDF data
model: :func:`planar_chain_urdf` builds N-link arms with it for tests,
benchmarks and notebooks, and :func:`describe_urdf` inspects a file for the
``info`` command.
"""

from __future__ import annotations

import functools
import io
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from planar_redundant._validate import boolean
from planar_redundant.errors import OptionsError, URDFError

__all__ = [
    "describe_urdf",
    "leaf_links",
    "mesh_files",
    "missing_meshes",
    "package_search_dirs",
    "planar_chain_urdf",
    "read_urdf",
    "tube_inertial",
    "validate_urdf",
]

#: Joint types of the URDF specification.
URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def read_urdf(source: str | os.PathLike[str] | bytes) -> tuple[str, str | None]:
    """Return ``(xml_text, path_or_None)`` for a file path or an XML string.

    Args:
        source: Path to a ``.urdf`` file, or the XML itself (anything that
            starts with ``<`` after leading whitespace is taken as XML; UTF-8
            ``bytes`` are decoded first).

    Raises:
        URDFError: The file does not exist or cannot be read, or ``source`` is
            neither a path nor XML text.
    """
    if isinstance(source, (bytes, bytearray)):
        try:
            source = bytes(source).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise URDFError(f"URDF bytes are not UTF-8 text ({exc})") from None
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return source, None
    if isinstance(source, str) and not source.strip():
        raise URDFError("empty URDF: expected a path to a .urdf file or the URDF XML")
    if not isinstance(source, (str, os.PathLike)):
        raise URDFError(f"urdf={type(source).__name__}: expected a path to a .urdf file or the URDF XML as a string")
    path = Path(source)
    shown = _shorten(str(path))
    try:
        # A long string that is neither XML nor a path makes stat() fail (ENAMETOOLONG).
        is_file = path.is_file()
    except (OSError, ValueError):
        is_file = False
    if not is_file:
        try:
            is_dir = path.is_dir()
        except (OSError, ValueError):
            is_dir = False
        if is_dir:
            found = _urdf_files_in(path)
            inside = (
                f"it holds {', '.join(found)}: pass one of them"
                if found
                else "it holds no .urdf file (nor does any sub-directory)"
            )
            raise URDFError(f"is a directory, not a URDF file; {inside}", shown)
        try:
            exists = path.exists()
        except (OSError, ValueError):
            exists = False
        if exists:  # a FIFO, a device...
            raise URDFError("is not a regular file: expected a .urdf file or XML text starting with '<'", shown)
        hint = _not_found_hint(path)
        raise URDFError(
            f"URDF file not found (expected an existing .urdf file or XML text starting with '<', cwd {Path.cwd()}){hint}",
            shown,
        )
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise URDFError(f"cannot read the URDF file ({exc.strerror or exc})", shown) from None
    try:
        return data.decode("utf-8"), str(path)
    except UnicodeDecodeError as exc:
        raise URDFError(
            f"is not UTF-8 text (byte {data[exc.start]:#04x} at offset {exc.start}): expected a URDF XML file", shown
        ) from None


def _not_found_hint(path: Path) -> str:
    """What the user may have meant by a missing ``path``: a missing folder, a close .urdf name, or an example-robot-data model."""
    text = str(path)
    if len(text) > 1000 or not text.isprintable():
        return ""
    try:
        folder = path.parent
        if str(folder) not in ("", ".") and not folder.is_dir():
            return f"; its directory {_shorten(str(folder))} does not exist"
        if path.suffix == "" and "/" not in text and os.sep not in text:
            from example_robot_data.robots_loader import ROBOTS

            if text in ROBOTS:
                return f"; {text!r} is an example-robot-data model: load it with --robot {text} or PlanarRobot.from_example_robot_data({text!r})"
        import difflib

        # Compare stems: the shared ".urdf" would make every name look close.
        stems = {p.stem: p.name for p in folder.glob("*.urdf")}
        close = difflib.get_close_matches(path.stem, list(stems), n=3, cutoff=0.75)
        if close:
            return f"; did you mean {', '.join(stems[c] for c in close)}?"
    except (ImportError, OSError, ValueError):
        pass
    return ""


def _urdf_files_in(directory: Path, limit: int = 8) -> list[str]:
    """``*.urdf`` files in ``directory``, else in its sub-directories (a ROS package's ``urdf/``), as relative names."""
    try:
        found = sorted(p.name for p in directory.glob("*.urdf") if p.is_file())
        if not found:
            found = sorted(str(p.relative_to(directory)) for p in directory.glob("*/*.urdf") if p.is_file())
    except OSError:
        return []
    return found[:limit] + (["..."] if len(found) > limit else [])


def _shorten(text: str, limit: int = 120) -> str:
    """``text`` for a message: as is when short and printable, else the repr of its start."""
    return (
        text if len(text) <= limit and text.isprintable() else repr(text[:limit]) + ("..." if len(text) > limit else "")
    )


def _floats(element: ET.Element, attribute: str, count: int, where: str, default: str | None) -> np.ndarray:
    text = element.get(attribute, default)
    if text is None:
        raise URDFError(f"{where}: missing attribute {attribute!r}")
    try:
        values = np.array([float(v) for v in text.split()], dtype=float)
    except ValueError:
        raise URDFError(f"{where}: {attribute}={text!r} is not {count} number{'s' if count > 1 else ''}") from None
    if values.size != count:
        raise URDFError(f"{where}: {attribute}={text!r} has {values.size} numbers, expected {count}")
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) > 1e6):
        raise URDFError(f"{where}: {attribute}={text!r} must be finite numbers of magnitude <= 1e6")
    return values


def validate_urdf(xml: str, source: str | None = None, *, second_opinion: bool = True) -> ET.Element:
    """Check that ``xml`` is a well-formed URDF describing a kinematic tree.

    Checks, in order: XML syntax; a ``<robot>`` root; unique, named links and
    joints; known joint types; parent and child links that exist; finite
    origins, axes and limits of sane magnitude; non-zero axes for moving joints;
    ``lower <= upper``; exactly one root link and no cycles (every link has at
    most one parent joint).

    Args:
        xml: The URDF document.
        source: Where it came from, used to prefix messages.
        second_opinion: Also parse it with yourdfpy (default).

    Returns:
        The parsed ``<robot>`` element.

    Raises:
        URDFError: The first defect found, naming the element and the value.
    """
    if not isinstance(xml, str):
        raise URDFError(
            f"xml={type(xml).__name__}: expected the URDF document as a string (read a file with read_urdf)", source
        )
    start = xml.lstrip("\ufeff \t\r\n")
    if start and not start.startswith("<"):
        raise URDFError(
            f"not XML: it starts with {_shorten(start[:40].splitlines()[0], 40)!r}; expected a URDF document <robot name=...>",
            source,
        )
    try:
        root = ET.fromstring(xml)
    except (ET.ParseError, ValueError) as exc:  # ValueError: e.g. an encoding declaration expat cannot use
        raise URDFError(f"malformed XML ({exc})", source) from None
    if root.tag != "robot":
        hint = {"sdf": " (an SDF model: convert it to URDF)", "html": " (an HTML page, not a URDF)"}.get(root.tag, "")
        raise URDFError(f"root element is <{root.tag}>, expected <robot>{hint}", source)
    if any(isinstance(e.tag, str) and e.tag.startswith("{") and "xacro" in e.tag for e in root.iter()):
        raise URDFError(
            "a xacro file (it has xacro: elements): expand it to plain URDF first, e.g. 'xacro arm.urdf.xacro > arm.urdf'",
            source,
        )
    try:
        _check_tree(root)
    except URDFError as exc:
        raise URDFError(str(exc), source) from None
    # yourdfpy parses the same document into its data model; anything it
    # refuses that we did not catch above is reported in its words. Importing it
    # (with trimesh and scipy.spatial) costs about 0.5 s, so the shipped arm, whose
    # file the tests parse with yourdfpy, skips it (``second_opinion=False``).
    if not second_opinion:
        return root
    try:
        import yourdfpy

        yourdfpy.URDF.load(io.BytesIO(xml.encode("utf-8")), build_scene_graph=False, load_meshes=False)
    except Exception as exc:
        raise URDFError(f"yourdfpy cannot parse it: {type(exc).__name__}: {exc}", source) from None
    return root


def _check_tree(root: ET.Element) -> None:
    links = [link.get("name") for link in root.findall("link")]
    if not links:
        raise URDFError("no <link> element: a URDF needs at least one link")
    for name in links:
        if not name:
            raise URDFError("a <link> has no name attribute")
    duplicated = sorted({n for n in links if links.count(n) > 1})
    if duplicated:
        raise URDFError(f"duplicate link names {duplicated}: each link name must be unique")
    link_set = set(links)
    parent_of: dict[str, str] = {}
    joint_names: list[str] = []
    for joint in root.findall("joint"):
        name = joint.get("name")
        if not name:
            raise URDFError("a <joint> has no name attribute")
        where = f"joint {name!r}"
        if name in joint_names:
            raise URDFError(f"duplicate joint name {name!r}: each joint name must be unique")
        joint_names.append(name)
        jtype = joint.get("type")
        if jtype not in URDF_JOINT_TYPES:
            raise URDFError(f"{where}: type={jtype!r}, expected one of {list(URDF_JOINT_TYPES)}")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise URDFError(f"{where}: needs both <parent link=...> and <child link=...>")
        p, c = parent.get("link"), child.get("link")
        for role, link in (("parent", p), ("child", c)):
            if link not in link_set:
                raise URDFError(f"{where}: {role} link {link!r} is not a <link> of this robot")
        if p == c:
            raise URDFError(f"{where}: parent and child are the same link {p!r}")
        if c in parent_of:
            raise URDFError(f"{where}: link {c!r} already has a parent joint; a URDF must be a tree")
        parent_of[c] = p
        origin = joint.find("origin")
        if origin is not None:
            _floats(origin, "xyz", 3, f"{where} <origin>", "0 0 0")
            _floats(origin, "rpy", 3, f"{where} <origin>", "0 0 0")
        axis_el = joint.find("axis")
        if jtype in ("revolute", "continuous", "prismatic") and axis_el is not None:
            # No <axis> means (1, 0, 0), but urdfdom reads an <axis> without xyz as (0, 0, 0).
            axis = _floats(axis_el, "xyz", 3, f"{where} <axis>", None)
            if np.linalg.norm(axis) < 1e-9:
                raise URDFError(f"{where}: axis xyz={axis_el.get('xyz')!r} has zero length, expected a direction")
        limit = joint.find("limit")
        if jtype in ("revolute", "prismatic"):
            if limit is None:
                raise URDFError(f"{where}: a {jtype} joint needs <limit lower=... upper=...>")
        if limit is not None:
            lo = _floats(limit, "lower", 1, f"{where} <limit>", "0")[0]
            hi = _floats(limit, "upper", 1, f"{where} <limit>", "0")[0]
            for attribute in ("effort", "velocity"):
                if limit.get(attribute) is not None:
                    _floats(limit, attribute, 1, f"{where} <limit>", None)
            if jtype in ("revolute", "prismatic") and lo > hi:
                raise URDFError(f"{where}: limit lower={lo} > upper={hi}, expected lower <= upper")
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            if origin is not None:
                _floats(origin, "xyz", 3, f"link {link.get('name')!r} <visual><origin>", "0 0 0")
                _floats(origin, "rpy", 3, f"link {link.get('name')!r} <visual><origin>", "0 0 0")
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        # With one parent per link, n links and no single root means a cycle
        # (or a forest): either way Pinocchio cannot build one tree from it.
        kind = "a cycle" if not roots else "several trees"
        raise URDFError(f"links form {kind} (root links {roots}); a URDF needs exactly one root link")
    # Every link must reach the root: a cycle detached from the root would not.
    for name in links:
        seen = set()
        while name in parent_of:
            if name in seen:
                raise URDFError(f"joints form a cycle through link {name!r}; a URDF must be a tree")
            seen.add(name)
            name = parent_of[name]


def leaf_links(root: ET.Element) -> list[str]:
    """Links that are no joint's parent, in document order.

    :class:`~planar_redundant.model.robot.PlanarRobot` takes as tip candidates those of
    them that some joint moves (a leaf fixed to the root link is no arm's tip).
    """
    if not isinstance(root, ET.Element):
        raise URDFError(f"root={type(root).__name__}: expected the <robot> element returned by validate_urdf")
    parents = {j.find("parent").get("link") for j in root.findall("joint") if j.find("parent") is not None}  # type: ignore[union-attr]
    return [link.get("name", "") for link in root.findall("link") if link.get("name") not in parents]


#: Scheme of ROS resource URIs: ``package://PKG/rest`` is ``DIR/PKG/rest`` for the first package directory DIR holding it.
PACKAGE_SCHEME = "package://"


def mesh_files(xml: str, kind: str = "visual") -> list[str]:
    """Mesh file names of the ``<visual>`` (or ``<collision>``) elements of a URDF, in document order, without repeats."""
    if kind not in ("visual", "collision"):
        raise OptionsError("kind", kind, "'visual' or 'collision'")
    try:
        root = ET.fromstring(xml)
    except (ET.ParseError, ValueError, TypeError) as exc:
        raise URDFError(f"malformed XML ({exc})") from None
    names = [
        m.get("filename", "") for link in root.findall("link") for el in link.findall(kind) for m in el.iter("mesh")
    ]
    return list(dict.fromkeys(n for n in names if n))


def _packages(xml: str) -> list[str]:
    """Names of the ROS packages that ``package://`` URIs of ``xml`` refer to."""
    found = []
    start = xml.find(PACKAGE_SCHEME)
    while start >= 0:
        rest = xml[start + len(PACKAGE_SCHEME) :]
        name = rest.split("/", 1)[0].split('"', 1)[0].split("'", 1)[0]
        if name and name not in found:
            found.append(name)
        start = xml.find(PACKAGE_SCHEME, start + 1)
    return found


@functools.lru_cache(maxsize=1)
def _example_robot_data_share() -> str | None:
    """The ``share/`` directory holding the installed ``example-robot-data/robots/`` (None when not installed).

    example-robot-data's own ``getModelPath`` finds the ``robots/`` directory (the
    ``EXAMPLE_ROBOT_DATA_MODEL_DIR`` baked in at build time may point at the build
    machine, so it is not trusted); its meshes are ``package://example-robot-data/robots/...``,
    i.e. the package directory Pinocchio needs is two levels up.
    """
    try:
        from example_robot_data.robots_loader import ROBOTS, getModelPath
    except ImportError:
        return None
    for loader in ROBOTS.values():
        sub = getattr(loader, "path", "")
        if not sub:
            continue
        try:
            robots = Path(getModelPath(sub)).resolve()
        except OSError:
            continue
        return str(robots.parent.parent)
    return None


def package_search_dirs(
    xml: str, urdf_path: str | os.PathLike[str] | None = None, package_dirs: Sequence[str] = ()
) -> list[str]:
    """Directories in which ``package://PKG/...`` meshes of ``xml`` are looked up, in order, as Pinocchio users expect.

    1. ``package_dirs``, as given (highest priority);
    2. for a URDF read from a file: its directory and three parents (a mesh path relative
       to the package root), and the parent of every ancestor directory named ``PKG``
       (the URDF lives inside the package it names, as in a ROS workspace);
    3. only when ``xml`` uses ``package://``: each entry of ``ROS_PACKAGE_PATH`` (and its
       parent when the entry is itself a package ``PKG``), ``share/`` of each entry of
       ``AMENT_PREFIX_PATH``, and the installed example-robot-data's ``share/`` directory.

    Pinocchio resolves ``package://PKG/rest`` to ``DIR/PKG/rest`` for the first ``DIR`` of
    this list where that file exists. Repeats are dropped.
    """
    dirs = [os.fspath(d) for d in package_dirs]
    packages = _packages(xml) if isinstance(xml, str) else []
    if urdf_path is not None:
        here = Path(urdf_path).resolve().parent
        dirs += [str(here), *[str(p) for p in list(here.parents)[:3]]]
        dirs += [str(p.parent) for p in (here, *here.parents) if p.name in packages]
    if packages:
        for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
            if entry:
                dirs.append(entry)
                if Path(entry).name in packages:
                    dirs.append(str(Path(entry).parent))
        dirs += [str(Path(e) / "share") for e in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if e]
        share = _example_robot_data_share()
        if share is not None:
            dirs.append(share)
    return list(dict.fromkeys(dirs))


def missing_meshes(xml: str, package_dirs: Sequence[str], urdf_path: str | os.PathLike[str] | None = None) -> list[str]:
    """The ``<visual>`` meshes of ``xml`` that cannot be found, as written in the URDF.

    ``package://PKG/rest`` is found when some ``DIR/PKG/rest`` exists for ``DIR`` in
    ``package_dirs`` (Pinocchio's rule); ``file://`` and absolute paths must exist; a
    relative path is looked up beside the URDF file and in ``package_dirs``.
    """
    missing = []
    base = None if urdf_path is None else Path(urdf_path).resolve().parent
    for name in mesh_files(xml):
        if name.startswith(PACKAGE_SCHEME):
            rest = name[len(PACKAGE_SCHEME) :]
            candidates = [Path(d) / rest for d in package_dirs]
        elif name.startswith("file://"):
            candidates = [Path(name[len("file://") :])]
        elif os.path.isabs(name):
            candidates = [Path(name)]
        else:
            candidates = [Path(d) / name for d in ([str(base)] if base else []) + list(package_dirs)]
        if not any(c.is_file() for c in candidates):
            missing.append(name)
    return missing


def describe_urdf(source: str | Path) -> dict[str, object]:
    """Inspect a URDF with yourdfpy: joints (type, axis, limits), links and leaves.

    Returns:
        A dict with ``name``, ``joints`` (list of dicts), ``links`` and ``leaves``.
    """
    import yourdfpy

    xml, path = read_urdf(source)
    root = validate_urdf(xml, path)
    urdf = yourdfpy.URDF.load(io.BytesIO(xml.encode("utf-8")), build_scene_graph=False, load_meshes=False)
    joints = []
    for joint in urdf.robot.joints:
        limit = joint.limit
        joints.append(
            {
                "name": joint.name,
                "type": joint.type,
                "parent": joint.parent,
                "child": joint.child,
                # yourdfpy fills in (1, 0, 0) for every joint; a fixed joint has no axis.
                "axis": None if joint.axis is None or joint.type == "fixed" else [float(v) for v in joint.axis],
                "lower": None if limit is None or limit.lower is None else float(limit.lower),
                "upper": None if limit is None or limit.upper is None else float(limit.upper),
            }
        )
    return {
        "name": urdf.robot.name,
        "joints": joints,
        "links": [link.name for link in urdf.robot.links],
        "leaves": leaf_links(root),
    }


def _origin(xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from URDF xyz / rpy (extrinsic X-Y-Z)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    T = np.eye(4)
    T[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    T[:3, 3] = xyz
    return T


def _reals(value: object, shape: tuple[int, ...] | None) -> np.ndarray | None:
    """``value`` as a float array (of ``shape`` if given), or None when it is not numbers of that shape."""
    if isinstance(value, (str, bytes, dict)) or (isinstance(value, (bool, np.bool_))):
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return arr if shape is None or arr.shape == shape else None


_COLOURS = ((0.85, 0.33, 0.10), (0.00, 0.45, 0.74), (0.47, 0.67, 0.19), (0.49, 0.18, 0.56), (0.93, 0.69, 0.13))


@dataclass(frozen=True)
class _ChainSpec:
    """A checked :func:`planar_chain_urdf` request: lengths [m], joint types, unit axis (3,), limits (n, 2) or None."""

    lengths: list[float]
    types: list[str]
    axis: np.ndarray
    bounds: np.ndarray | None
    base_xyz: tuple[float, float, float]
    base_rpy: tuple[float, float, float]
    name: str
    tip: str
    visuals: bool
    collisions: bool
    link_radius: object  # as given (written into the cylinders unchanged)


def planar_chain_urdf(
    lengths: Sequence[float],
    *,
    joint_types: Sequence[str] | None = None,
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    limits: Sequence[tuple[float, float]] | None = None,
    base_xyz: Sequence[float] = (0.0, 0.0, 0.0),
    base_rpy: Sequence[float] = (0.0, 0.0, 0.0),
    name: str = "planar_arm",
    tip: str = "tool0",
    visuals: bool = True,
    link_radius: float = 0.02,
    collisions: bool | None = None,
    tube_wall: float | None = None,
    density: float = 2700.0,
) -> str:
    """Write the URDF of a serial planar arm with yourdfpy.

    Link ``i`` extends ``lengths[i]`` [m] along the link frame's in-plane
    direction ``u`` (world X projected off ``axis``, or Y when ``axis`` is X);
    joint ``i`` sits at the start of link ``i``. Revolute and continuous joints
    turn about ``axis``; prismatic joints slide along ``u``. A fixed joint puts
    the ``tip`` frame at the end of the last link.

    Args:
        lengths: Link lengths [m], one per joint, each > 0.
        joint_types: ``"revolute"``, ``"continuous"`` or ``"prismatic"`` per
            joint; all revolute when omitted.
        axis: Common joint axis in the base frame (any non-zero 3-vector).
        limits: ``(lower, upper)`` per joint [rad or m]; ``(-pi, pi)`` for
            revolute and ``(0, length)`` for prismatic joints when omitted.
        base_xyz, base_rpy: Placement of the first joint in the world [m, rad].
        name: Robot name.
        tip: Name of the end-effector link.
        visuals: Give every link a cylinder of a distinct colour.
        link_radius: Cylinder radius [m].
        collisions: Give every link a ``<collision>`` cylinder equal to its visual one
            (same origin, radius and length), which
            :func:`planar_redundant.obstacles.urdf_link_capsules` reads as the link's
            capsule; None (default): when ``visuals`` is true.
        tube_wall: Give every link an ``<inertial>``: a tube of the link's length, outer radius
            ``link_radius`` and this wall [m], of ``density`` [kg/m^3] (aluminium's 2700 by default),
            centre of mass at mid-link (:func:`tube_inertial`); None: no
            ``<inertial>`` (massless links: kinematics only).

    Returns:
        The URDF document as a string.
    """
    import yourdfpy as y

    spec = _chain_spec(
        lengths, joint_types, axis, limits, base_xyz, base_rpy, name, tip, visuals, link_radius, collisions
    )
    u, visual_rpy = _link_direction(spec.axis)
    links = [y.Link(name="base_link")]
    joints = []
    materials = []
    for i in range(len(spec.lengths)):
        link, material = _chain_link(spec, i, u, visual_rpy)
        if tube_wall is not None:
            link.inertial = _tube_inertial(spec.lengths[i], spec.link_radius, tube_wall, density, u)
        links.append(link)
        if material is not None:
            materials.append(material)
        joints.append(_chain_joint(spec, i, u))
    n = len(spec.lengths)
    links.append(y.Link(name=spec.tip))
    tip_origin = _origin(u * spec.lengths[-1])
    joints.append(
        y.Joint(name=f"{spec.tip}_joint", type="fixed", parent=f"link_{n}", child=spec.tip, origin=tip_origin)
    )
    robot = y.Robot(name=spec.name, links=links, joints=joints, materials=materials)
    text = y.URDF(robot=robot, build_scene_graph=False, load_meshes=False).write_xml_string().decode()
    element = ET.fromstring(text.split("?>", 1)[-1])
    ET.indent(element)
    return ET.tostring(element, encoding="unicode") + "\n"


def _chain_spec(
    lengths: object,
    joint_types: object,
    axis: object,
    limits: object,
    base_xyz: object,
    base_rpy: object,
    name: object,
    tip: object,
    visuals: object,
    link_radius: object,
    collisions: object = None,
) -> _ChainSpec:
    """Check :func:`planar_chain_urdf`'s arguments (OptionsError naming the first bad one), in its order."""
    checked = _check_lengths(lengths)
    n = len(checked)
    types = _check_joint_types(joint_types, n)
    a = _reals(axis, (3,))
    if a is None or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
        raise OptionsError("axis", axis, "a finite non-zero 3-vector")
    bounds = None if limits is None else _reals(limits, (n, 2))
    if limits is not None and (
        bounds is None or not np.all(np.isfinite(bounds)) or np.any(bounds[:, 0] > bounds[:, 1])
    ):
        raise OptionsError("limits", limits, f"{n} finite (lower, upper) pairs with lower <= upper [rad or m]")
    for label, value in (("base_xyz", base_xyz), ("base_rpy", base_rpy)):
        v = _reals(value, (3,))
        if v is None or not np.all(np.isfinite(v)):
            raise OptionsError(label, value, "three finite numbers [m or rad]")
    for label, text in (("name", name), ("tip", tip)):
        if not isinstance(text, str) or not text.strip():
            raise OptionsError(label, text, "a non-empty string")
    show = boolean("visuals", visuals)
    collide = show if collisions is None else boolean("collisions", collisions)
    radius = _reals(link_radius, ())
    if radius is None or not (np.isfinite(radius) and radius > 0):
        raise OptionsError("link_radius", link_radius, "a finite radius > 0 [m]")
    xyz = tuple(float(v) for v in np.asarray(base_xyz, dtype=float))
    rpy = tuple(float(v) for v in np.asarray(base_rpy, dtype=float))
    unit = a / np.linalg.norm(a)
    return _ChainSpec(checked, types, unit, bounds, xyz, rpy, name, tip, show, collide, link_radius)  # type: ignore[arg-type]


def _check_lengths(lengths: object) -> list[float]:
    """One or more finite link lengths in (0, 1e6] [m], as floats."""
    given = _reals(lengths, None)
    fits = given is not None and given.ndim == 1 and given.size >= 1
    if not fits or not np.all(np.isfinite(given) & (given > 0) & (given <= 1e6)):
        raise OptionsError("lengths", lengths, "one or more finite link lengths > 0 [m] (at most 1e6)")
    return [float(v) for v in given]


def _check_joint_types(joint_types: object, n: int) -> list[str]:
    """``n`` joint types ("revolute" for all when None; one name stands for a one-joint arm's list)."""
    if isinstance(joint_types, str):
        joint_types = [joint_types]  # one type name, not its letters
    types = (
        list(joint_types)
        if isinstance(joint_types, (list, tuple))
        else ["revolute"] * n
        if joint_types is None
        else None
    )
    known = ("revolute", "continuous", "prismatic")
    if types is None or len(types) != n or any(not isinstance(t, str) or t not in known for t in types):
        raise OptionsError("joint_types", joint_types, f"{n} of 'revolute', 'continuous', 'prismatic'")
    return types


def _link_direction(a: np.ndarray) -> tuple[np.ndarray, tuple[float, float, float]]:
    """The links' in-plane direction ``u`` (3,) for the unit axis ``a``, and the rpy [rad] turning a cylinder's z onto it."""
    ref = np.array([0.0, 1.0, 0.0]) if abs(a[0]) > 0.9 else np.array([1.0, 0.0, 0.0])
    u = ref - ref.dot(a) * a
    u /= np.linalg.norm(u)
    # The cylinder of a link lies along its visual frame's z: rotate z onto u.
    w = np.cross([0.0, 0.0, 1.0], u)
    pitch = math.atan2(math.hypot(u[0], u[1]), u[2])
    yaw = math.atan2(u[1], u[0])
    return u, (0.0, pitch, yaw) if np.linalg.norm(w) > 1e-12 else (0.0, 0.0, 0.0)


#: Density of aluminium [kg/m^3] (6061 alloy: 2700).
ALUMINIUM_DENSITY = 2700.0


def tube_inertial(
    length: float, outer_radius: float, wall: float, density: float = ALUMINIUM_DENSITY
) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the centre of mass [kg m^2] of a thin-walled tube along x.

    A tube of ``length`` [m] along its x axis, outer radius ``outer_radius`` and inner
    radius ``ri = outer_radius - wall`` [m]::

        m = density pi (ro^2 - ri^2) L
        I_xx = m (ro^2 + ri^2) / 2                 (about the tube's axis)
        I_yy = I_zz = m (3 (ro^2 + ri^2) + L^2) / 12

    Returns:
        ``(mass, inertia)``: inertia (3, 3), diagonal, in the tube's frame at its centre.
    """
    ro = float(outer_radius)
    ri = ro - float(wall)
    if not (length > 0 and ro > 0 and 0 <= ri < ro and density > 0):
        raise OptionsError(
            "tube", (length, outer_radius, wall, density), "length > 0, 0 < wall <= outer radius, density > 0"
        )
    mass = density * np.pi * (ro**2 - ri**2) * length
    axial = 0.5 * mass * (ro**2 + ri**2)
    transverse = mass * (3.0 * (ro**2 + ri**2) + length**2) / 12.0
    return float(mass), np.diag([axial, transverse, transverse])


def _tube_inertial(length: float, radius: object, wall: object, density: object, u: np.ndarray) -> Any:
    """A yourdfpy ``Inertial``: the tube along ``u`` of :func:`tube_inertial`.

    The tube's inertia ``diag(axial, transverse, transverse)`` about its own axis, turned
    to ``u`` in the link frame: ``transverse I + (axial - transverse) u u^T``.
    """
    import yourdfpy as y

    try:
        mass, inertia = tube_inertial(length, float(radius), float(wall), float(density))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise OptionsError(
            "tube_wall", wall, f"a wall [m] in (0, link_radius = {radius}] and a density > 0 [kg/m^3]"
        ) from None
    axial, transverse = inertia[0, 0], inertia[1, 1]
    tensor = transverse * np.eye(3) + (axial - transverse) * np.outer(u, u)
    tensor[np.abs(tensor) < 1e-18] = 0.0
    return y.Inertial(origin=_origin(u * length / 2), mass=mass, inertia=tensor)


def _chain_link(spec: _ChainSpec, i: int, u: np.ndarray, visual_rpy: tuple[float, float, float]) -> tuple[Any, Any]:
    """Link ``i + 1`` (a yourdfpy ``Link``) with its cylinder along ``u`` (visual and / or collision), and its
    material (None without visuals)."""
    import yourdfpy as y

    length = spec.lengths[i]
    origin = _origin(u * length / 2, visual_rpy)
    # The collision cylinder is the visual one: what is drawn is what is checked.
    collisions = (
        [
            y.Collision(
                name=f"link_{i + 1}_collision",
                origin=origin.copy(),
                geometry=y.Geometry(cylinder=y.Cylinder(radius=spec.link_radius, length=length)),
            )
        ]
        if spec.collisions
        else []
    )
    if not spec.visuals:
        return y.Link(name=f"link_{i + 1}", visuals=[], collisions=collisions), None
    material = y.Material(name=f"colour_{i + 1}", color=y.Color(rgba=np.array([*_COLOURS[i % 5], 1.0])))
    visual = y.Visual(
        name=f"link_{i + 1}_visual",
        origin=origin,
        geometry=y.Geometry(cylinder=y.Cylinder(radius=spec.link_radius, length=length)),
        material=y.Material(name=material.name),
    )
    return y.Link(name=f"link_{i + 1}", visuals=[visual], collisions=collisions), material


def _chain_joint(spec: _ChainSpec, i: int, u: np.ndarray) -> Any:
    """Joint ``i + 1`` (a yourdfpy ``Joint``) at the start of link ``i + 1``: about the axis, or sliding along ``u``."""
    import yourdfpy as y

    jtype = spec.types[i]
    length = spec.lengths[i]
    default = (-math.pi, math.pi) if jtype != "prismatic" else (0.0, length)
    lo, hi = spec.bounds[i] if spec.bounds is not None else default
    origin = _origin(spec.base_xyz, spec.base_rpy) if i == 0 else _origin(u * spec.lengths[i - 1])
    return y.Joint(
        name=f"joint_{i + 1}",
        type=jtype,
        parent="base_link" if i == 0 else f"link_{i}",
        child=f"link_{i + 1}",
        origin=origin,
        axis=u.copy() if jtype == "prismatic" else spec.axis.copy(),
        limit=None if jtype == "continuous" else y.Limit(effort=10.0, velocity=10.0, lower=lo, upper=hi),
    )
