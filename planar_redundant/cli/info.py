"""``planar-redundant info``: what a URDF offers the planner (joints, limits, meshes, tips, plane, reach, collisions)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import planar_redundant as pr
from planar_redundant.cli.arguments import _add_robot_flags, _obstacle_flags
from planar_redundant.cli.common import CommandLineError, _idle_warning, _obstacles, _one_line, _vec
from planar_redundant.errors import PlanarRedundantError


def add_parser(sub: Any) -> None:
    """``info``: what a URDF offers the planner."""
    inf = sub.add_parser(
        "info",
        help="joints, limits, plane, tip candidates and reach of a URDF",
        description="Describe a URDF (a file, or an example-robot-data model with --robot NAME): its joints and "
        "limits, whether its meshes are found, its leaf links (tip candidates), and for each usable tip the plane of "
        "motion (plane coordinates of a world point p are (p.e1, p.e2) [m]), the reach, and joints that cannot move the tip.",
    )
    source = inf.add_mutually_exclusive_group()
    source.add_argument("urdf", type=Path, nargs="?", metavar="FILE.urdf", help="the URDF file (or use --robot NAME)")
    _add_robot_flags(inf, source, tip_help="analyse this tip only (default: every leaf link)")
    _obstacle_flags(inf.add_argument_group("collision geometry and obstacles (reported, as plan would use them)"))


def run(args: argparse.Namespace) -> int:
    if (args.urdf is None) == (args.robot is None):
        raise CommandLineError(
            "expected a URDF file (info FILE.urdf) or an example-robot-data name (info --robot NAME)"
        )
    if args.robot is not None:
        from planar_redundant.model.robot import example_robot_data_urdf

        try:
            source = example_robot_data_urdf(args.robot)
        except pr.OptionsError as exc:
            raise CommandLineError(f"--robot {args.robot!r}: expected {exc.expected}") from None
    else:
        source = args.urdf
    given = []
    for d in args.package_dir or ():
        if not Path(d).is_dir():
            raise CommandLineError(
                f"--package-dir {str(d)!r}: expected an existing directory (one that holds the package of package://PKG/...)"
            )
        given.append(str(Path(d).resolve()))
    obstacles = None
    left_out: list[str] = []
    description = pr.urdf.describe_urdf(source)
    print(f"URDF    {source}" + (f" (example-robot-data's {args.robot})" if args.robot else ""))
    print(f"robot   {description['name']}")
    joints = description["joints"]
    moving = [j for j in joints if j["type"] != "fixed"]
    print(f"joints  {len(moving)} moving, {len(joints) - len(moving)} fixed")
    for j in joints:
        print("  " + _joint_line(j))
    xml, path = pr.urdf.read_urdf(source)
    meshes = pr.urdf.mesh_files(xml)
    if meshes:
        missing = pr.urdf.missing_meshes(xml, pr.urdf.package_search_dirs(xml, path, given), path)
        found = (
            "all found"
            if not missing
            else (
                f"{len(missing)} not found ({', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''}): the viewer draws cylinders; "
                "give the directory that holds the package with --package-dir DIR, or set ROS_PACKAGE_PATH"
            )
        )
        print(f"meshes  {len(meshes)} visual mesh files, {found}")
    leaves = list(description["leaves"])
    print(f"leaves  {', '.join(leaves) or '-'} (tip candidates)")
    tips = [args.tip] if args.tip else leaves
    usable = 0
    failures: list[str] = []
    for tip in tips:
        try:
            robot = pr.PlanarRobot.from_urdf(source, tip=tip, tip_offset=args.tip_offset, package_dirs=given)
        except PlanarRedundantError as exc:
            failures.append(f"tip {tip!r}: {_one_line(exc)}")
            if len(tips) > 1:
                print(f"tip {tip}: not usable: {_one_line(exc)}")
            continue
        usable += 1
        left_out = []  # the last usable tip's, as its obstacles
        obstacles = _print_tip(args, robot, left_out)
    if obstacles or left_out:
        print(f"obstacles {len(obstacles or ())} (plane coordinates), clearance {args.clearance or 0:g} m")
        for o in obstacles or ():
            print(f"  {o.name}: {o.describe()}")
        if left_out:
            print(
                f"  left out: {', '.join(left_out)} (collision geometry of --obstacles that the arm's plane, "
                "within the links' reach off it, does not cut)"
            )
    if not usable:
        raise CommandLineError(failures[0] if failures else f"{source}: no leaf link to use as a tip")
    return 0


def _print_tip(
    args: argparse.Namespace, robot: pr.PlanarRobot, left_out: list[str] | None = None
) -> tuple[pr.obstacles.Obstacle, ...] | None:
    """info on one usable tip: its chain, plane, base, reach and collision geometry; returns the obstacles in its
    plane (``left_out`` receives the obstacle geometry it does not cut)."""
    inner, outer = robot.reach()
    print(f"tip {robot.tip}: planar chain of {robot.n_joints} joints ({', '.join(robot.joint_names)})")
    if np.any(robot.tip_offset != 0):
        print(f"  point   {_vec(robot.tip_offset)} m in {robot.tip}'s frame is the tracked tip")
    print(
        f"  plane   normal {_vec(robot.normal)}, e1 {_vec(robot.e1)}, e2 {_vec(robot.e2)} (world), offset {robot.offset:.4g} m along the normal"
    )
    print(
        "          a world point p has plane coordinates (p.e1, p.e2) [m], those of paths and --start/--end/--center;"
    )
    print(
        f"          their origin is the world origin projected onto the tip's plane ({robot.offset:.4g} m along the normal)"
    )
    print(f"  base    {_vec(robot.base)} m (plane coordinates)")
    print(f"  reach   {inner:.4g} m <= r <= {outer:.4g} m around the base (joint limits ignored)")
    if robot.idle_joints:
        print(f"  warning {_idle_warning(robot)}")
    # Obstacles of a URDF are sliced by this tip's plane: read for each tip (the last one is listed).
    obstacles = _obstacles(args, robot, left_out)
    for line in _collision_lines(robot, obstacles, args.clearance, args.link_radius):
        print("  " + line)
    return obstacles


def _collision_lines(
    robot: pr.PlanarRobot, obstacles: Sequence[Any] | None, clearance: float | None, link_radius: float | None
) -> list[str]:
    """info: the arm's collision geometry as plan uses it (pr.obstacles.arm_geometry), and obstacles over its base."""
    try:
        arm = pr.obstacles.arm_geometry(robot, link_radius)
    except PlanarRedundantError as exc:  # info reports what it can: the rest of the arm is still described
        return [f"geometry cannot be read for collisions: {_one_line(exc)}"]
    if arm.source == "links":
        given = "--link-radius" if link_radius is not None else "default 0; --link-radius R to change it"
        source = (
            f"one capsule per link around its joint-to-joint segment, radius {arm.capsules[0].radius:g} m ({given})"
        )
    else:
        source = "the URDF's <collision> elements, each as the capsule around its outline in the plane"
    pairs = arm.self_pairs.shape[0]
    lines = [f"geometry {len(arm.capsules)} capsules for collisions: {source}"]
    lines += [" " * 9 + d for d in arm.describe()]
    lines.append(
        f"         self-collision: {pairs} pair{'s' if pairs != 1 else ''} of non-adjacent links checked"
        + (f" ({', '.join(f'{arm.names[i]}-{arm.names[j]}' for i, j in arm.self_pairs)})" if pairs else "")
    )
    if obstacles:
        scene = pr.obstacles.Scene(robot, obstacles, clearance or 0.0, link_radius, arm=arm)
        for link, name, d in scene.fixed_contacts():
            lines.append(
                f"warning {name} is {'over' if d < 0 else 'within the clearance of'} {link} ({d:.4g} m), "
                "which no joint moves: plan will refuse it"
            )
    return lines


def _joint_line(j: dict[str, Any]) -> str:
    text = f"{j['name']:<16} {j['type']:<10} {j['parent']} -> {j['child']}"
    if j["type"] == "fixed":
        return text
    text += f"  axis {_vec(j['axis'])}"
    if j["type"] == "continuous":
        return text + "  no limits"
    lo, hi = j["lower"], j["upper"]
    if lo is None or hi is None:
        return text + "  limits not given"
    if lo == hi:  # URDF's default 0, 0 (example-robot-data's double pendulum): no limits, not a locked joint
        return (
            text + f"  limits [{lo:.4g}, {hi:.4g}] {'m' if j['type'] == 'prismatic' else 'rad'}: empty, treated as none"
        )
    if j["type"] == "prismatic":
        return text + f"  [{lo:.4g}, {hi:.4g}] m"
    return text + f"  [{lo:.4g}, {hi:.4g}] rad = [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg"
