"""The command line among obstacles: --obstacle, --obstacles, --clearance, --link-radius (plan and info).

Bad input: status 2, one line on stderr naming the flag or the file's line, --out untouched
(also for a via point inside an obstacle, refused before any search). No collision-free
motion found after the search: the best (colliding) plan is written as usual, one line on
stderr, status 3.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.cli import commands as cli
from planar_redundant.obstacles import Circle, Polygon
from planar_redundant.planning.contract import clearance_profile
from planar_redundant.planning.planner import DEFAULT_GA_OPTIONS
from planar_redundant.viz.static import scene_commands

ROOT = Path(__file__).resolve().parent.parent
#: A small GA (as tests/test_cli.py's FAST): the tests are about the flags, not the plans' quality.
FAST = ["--population", "20", "--generations", "5", "--quiet"]
#: An obstacle on the paper's line that the plan without obstacles runs through (see the first test).
HIT = ["--obstacle", "-0.042", "0.603", "0.04"]


def run(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``python -m planar_redundant ARGS`` with this checkout importable."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "planar_redundant", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def main(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """The command line in this process: (status, stdout, stderr); argparse's own errors exit with SystemExit."""
    try:
        code = cli.main(args)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def snapshot(directory: Path) -> dict[str, str]:
    return {str(p.relative_to(directory)): "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(directory.rglob("*"))}


def wall(points: int = 5) -> Polygon:
    """A thin wall 5 cm behind the middle via point of the paper's line (seen from the base), 0.6 m wide.

    The last link (0.3 m) must end at that via point, 0.79 m from the base, so the wrist is
    within 0.7 m of the base, behind the wall: every link reaching the via point crosses it.
    The via points themselves stay 4 cm clear of it (2 cm from the last link's 2 cm capsule around them).
    """
    meta = pr.paper.line_path().meta
    p = 0.5 * (np.asarray(meta["start"]) + np.asarray(meta["end"]))
    assert points % 2 == 1  # the middle via point is p
    u = p / np.linalg.norm(p)
    v = np.array([-u[1], u[0]])
    c = p - 0.05 * u
    return Polygon(np.array([c - 0.3 * v - 0.01 * u, c + 0.3 * v - 0.01 * u, c + 0.3 * v + 0.01 * u, c - 0.3 * v + 0.01 * u]), "wall")


@pytest.fixture
def existing_out(tmp_path: Path) -> Path:
    """An --out directory holding an earlier run's files."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text('{"earlier": "run"}\n')
    (out / "notes.txt").write_text("the user's own file\n")
    return out


# -- plan: success -------------------------------------------------------------------------------
def test_an_obstacle_the_plan_would_hit_is_avoided_with_the_clearance_along_the_motion(tmp_path: Path) -> None:
    """--obstacle X Y R --clearance C on the paper's line: status 0, every link >= C from it along the motion (the plan
    without it runs through it), the plan carries the obstacle, stdout gives the closest approach, the HTML draws it."""
    robot = pr.PlanarRobot.default()
    obstacle = Circle((-0.042, 0.603), 0.04)
    free = pr.plan(robot, pr.paper.line_path(), weights=pr.paper.LINE_WEIGHTS, q_init=pr.paper.Q_INIT, seed=0,
                   ga_options=replace(DEFAULT_GA_OPTIONS, population_size=20, max_generations=5))  # fmt: skip
    _, d, _ = clearance_profile(pr.obstacles.Scene(robot, [obstacle]), free.trajectory)
    assert d[:, : robot.n_joints].min() < 0, "the plan without the obstacle should run through it"

    out = tmp_path / "out"
    result = run("plan", "--path", "line", *HIT, "--clearance", "0.01", *FAST, "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    plan = pr.Plan.load(out / "plan.json")
    assert plan.success and [o.to_dict() for o in plan.obstacles] == [replace(obstacle, name="obstacle #0").to_dict()]
    assert plan.clearance == 0.01 and plan.link_radius is None
    assert plan.min_clearance.distance >= 0.01 - 1e-9
    # Measured again, independently of the planner, along the motion written.
    _, d, _ = clearance_profile(pr.obstacles.Scene(robot, plan.obstacles, 0.01), plan.trajectory)
    assert d.min() >= 0.01 - 1e-9
    contact = plan.min_clearance
    line = next(s for s in result.stdout.splitlines() if s.startswith("min clearance: "))
    assert f"{contact.link} to obstacle #0: {contact.distance:.4g} m at t = {contact.time:.4g} s" in line
    assert f"between via points {contact.segment} and {contact.segment + 1}" in line and "asked for 0.01 m" in line
    commands = scene_commands((out / "playback.html").read_text())
    drawn = [c for c in commands if c["type"] == "set_object" and c["path"] == "/meshcat/planar_redundant/obstacles/0"]
    assert len(drawn) == 1 and drawn[0]["object"]["geometries"][0]["type"] == "CylinderGeometry"
    assert drawn[0]["object"]["geometries"][0]["radiusTop"] == pytest.approx(0.04)
    assert {"line_gps_smooth_configuration.png", "line_gps_smooth_motion.png"} <= {p.name for p in (out / "figures").iterdir()}


def test_obstacle_files_and_flags_combine_in_order(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--obstacles FILE (JSON, CSV; repeatable) then --obstacle X Y R: all reach the plan, files first, in order."""
    pr.obstacles.write(tmp_path / "a.json", [Circle((0.6, 0.0), 0.03, "post")])
    (tmp_path / "b.csv").write_text("polygon,x,y\nbox,-0.5,-0.5\nbox,-0.4,-0.5\nbox,-0.4,-0.4\nbox,-0.5,-0.4\n")
    out = tmp_path / "out"
    code, stdout, err = main(["plan", "--path", "line", "--points", "5", "--method", "pinv", "--obstacles", str(tmp_path / "a.json"),
                              "--obstacles", str(tmp_path / "b.csv"), "--obstacle", "-0.6", "0.2", "0.05", "--clearance", "0.005",
                              "--no-figures", "--no-html", "--quiet", "--out", str(out)], capsys)  # fmt: skip
    assert code == 0, err
    plan = pr.Plan.load(out / "plan.json")
    assert [o.name for o in plan.obstacles] == ["post", "polygon box", "obstacle #2"]
    assert [o.kind for o in plan.obstacles] == ["circle", "polygon", "circle"]
    assert plan.obstacles[2].center == (-0.6, 0.2) and plan.clearance == 0.005
    assert "min clearance: " in stdout


SCENE_URDF = """<?xml version="1.0"?>
<robot name="table">
  <link name="world"/>
  <link name="box"><collision><geometry><box size="0.1 0.1 0.3"/></geometry></collision></link>
  <link name="ball"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="lamp"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="box_joint" type="fixed"><parent link="world"/><child link="box"/><origin xyz="0.5 -0.2 0"/></joint>
  <joint name="ball_joint" type="fixed"><parent link="world"/><child link="ball"/><origin xyz="-0.5 0.3 0.03"/></joint>
  <joint name="lamp_joint" type="fixed"><parent link="world"/><child link="lamp"/><origin xyz="0 0.5 0.5"/></joint>
</robot>
"""


def test_a_urdf_of_fixed_objects_gives_the_obstacles_its_collision_geometry_makes_in_the_plane(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--obstacles FILE.urdf: each collision shape's part within reach of the links (their half-thickness plus the
    clearance) projected on the arm's plane: a box standing on it its square, a ball 3 cm off it its whole disc (the
    shipped links reach 2 cm off the plane, plus 1 cm clearance), a lamp far above it nothing."""
    (tmp_path / "scene.urdf").write_text(SCENE_URDF)
    out = tmp_path / "out"
    code, _, err = main(["plan", "--path", "line", "--points", "5", "--method", "pinv", "--obstacles", str(tmp_path / "scene.urdf"),
                         "--clearance", "0.01", "--no-figures", "--no-html", "--quiet", "--out", str(out)], capsys)  # fmt: skip
    assert code == 0, err
    assert err.splitlines() == [
        f"planar-redundant plan: warning: {tmp_path / 'scene.urdf'}: the slab within 0.03 m of the arm's plane does "
        "not cut the collision geometry 'lamp_0': left out of the obstacles"]
    box, ball = pr.Plan.load(out / "plan.json").obstacles
    assert (box.name, ball.name) == ("box_0", "ball_0")
    np.testing.assert_allclose(box.bounds(), [[0.45, -0.25], [0.55, -0.15]], atol=1e-12)
    assert ball.center == pytest.approx((-0.5, 0.3)) and ball.radius == pytest.approx(0.05)
    code, stdout, err = main(["info", str(pr.model.robot.default_urdf_path()), "--obstacles", str(tmp_path / "scene.urdf")], capsys)
    assert code == 0, err
    assert "obstacles 2 (plane coordinates)" in stdout and "  box_0: convex polygon of 4 vertices" in stdout
    assert "  left out: lamp_0 (collision geometry of --obstacles that the arm's plane" in stdout
    assert len([line for line in err.splitlines() if "lamp_0" in line]) == 1, err


def test_link_radius_and_clearance_alone_reach_the_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--link-radius R makes each link a capsule of radius R [m]; --clearance without obstacles checks self-collision."""
    out = tmp_path / "out"
    code, stdout, err = main(["plan", "--path", "line", "--points", "5", "--method", "pinv", "--link-radius", "0.02",
                              "--clearance", "0.01", "--no-figures", "--no-html", "--quiet", "--out", str(out)], capsys)  # fmt: skip
    assert code == 0, err
    plan = pr.Plan.load(out / "plan.json")
    assert plan.link_radius == 0.02 and plan.clearance == 0.01 and plan.obstacles == ()
    contact = plan.min_clearance
    assert contact.self_collision and contact.distance >= 0.01 - 1e-9
    # The distance reported is between the capsules' surfaces: the axes' distance minus both radii.
    scene = pr.obstacles.Scene(pr.PlanarRobot.default(), (), 0.01, 0.0)
    _, d0, _ = clearance_profile(scene, plan.trajectory)
    assert contact.distance == pytest.approx(d0.min() - 0.04, abs=1e-9)
    assert f"min clearance: {contact.link} and {contact.other}: " in stdout


# -- plan: bad input -----------------------------------------------------------------------------
BAD = {
    "negative radius": (["--obstacle", "0.5", "0.5", "-1"], "--obstacle 0.5 0.5 -1: expected a finite radius >= 0 [m]"),
    "nan radius": (["--obstacle", "0.5", "0.5", "nan"], "argument --obstacle: expected a finite number, got 'nan'"),
    "two numbers": (["--obstacle", "0.5", "0.5"], "argument --obstacle: expected 3 arguments"),
    "negative clearance": (["--clearance", "-0.01"], "argument --clearance: expected a distance >= 0 [m], got '-0.01'"),
    "infinite clearance": (["--clearance", "inf"], "argument --clearance: expected a finite number, got 'inf'"),
    "negative link radius": (["--link-radius", "-1"], "argument --link-radius: expected a distance >= 0 [m], got '-1'"),
    "missing file": (["--obstacles", "{d}/missing.json"], "--obstacles '{d}/missing.json': expected an existing JSON, CSV or URDF file"),
    "bad csv line": (["--obstacles", "{d}/bad.csv"], "{d}/bad.csv line 3, field 3 (r): '-0.1': expected a finite radius >= 0 [m]"),
    "bad json entry": (["--obstacles", "{d}/bad.json"], "{d}/bad.json line 2, obstacle #0, field 'vertices'"),
    "same name twice": (["--obstacles", "{d}/named.json", "--obstacles", "{d}/named.json"], "two obstacles are named 'post'"),
    "via point inside": (["--points", "5", "--obstacle", "0.45", "0.65", "0.02"], "via point(s) #2 lie inside obstacle #0"),
    "via point within clearance": (["--points", "5", "--obstacle", "0.45", "0.68", "0.02", "--clearance", "0.02"],
                                   "via point(s) #2 lie within the clearance of obstacle #0"),
    "over the base": (["--obstacle", "0.01", "0", "0.05"], "obstacle #0 is over the base"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_obstacle_input_exits_2_with_one_line_and_writes_nothing(
    case: str, existing_out: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Every bad flag value, bad file and collision found before the search: status 2, one line naming it, --out as it was."""
    (tmp_path / "bad.csv").write_text("x,y,r\n0.5,0.5,0.1\n0.6,0.5,-0.1\n")
    (tmp_path / "bad.json").write_text('[\n {"type": "polygon", "vertices": [[0, 0], [1, 1]]}\n]\n')
    pr.obstacles.write(tmp_path / "named.json", [Circle((0.6, 0.0), 0.03, "post")])
    args, expected = BAD[case]
    before = snapshot(existing_out)
    code, _, err = main(["plan", "--path", "line", *[a.format(d=tmp_path) for a in args], *FAST, "--out", str(existing_out)], capsys)
    assert code == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("planar-redundant plan: error: ")
    assert expected.format(d=tmp_path) in lines[0]
    assert snapshot(existing_out) == before
    assert sorted(p.name for p in existing_out.parent.iterdir()) == sorted(["out", "bad.csv", "bad.json", "named.json"])


# -- plan: no collision-free motion after the search ---------------------------------------------
def test_no_collision_free_motion_writes_the_colliding_plan_and_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A wall every link reaching a via point must cross: the search runs, then the best plan (colliding) is written as
    usual (plan, run record, trajectory, figures, HTML with the wall), one line on stderr names the wall, status 3."""
    pr.obstacles.write(tmp_path / "wall.json", [wall()])
    out = tmp_path / "out"
    code, stdout, err = main(["plan", "--path", "line", "--points", "5", "--method", "pinv", "--deviation", "none",
                              "--obstacles", str(tmp_path / "wall.json"), "--clearance", "0.005", "--quiet", "--out", str(out)], capsys)  # fmt: skip
    assert code == 3, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("planar-redundant plan: error: ") and "wall" in lines[0], err
    assert "exit status 3" in lines[0] and "Traceback" not in err
    assert {"plan.json", "run.json", "trajectory.csv", "trajectory.json", "playback.html", "figures"} <= {p.name for p in out.iterdir()}
    plan = pr.Plan.load(out / "plan.json")
    assert not plan.success and [o.name for o in plan.obstacles] == ["wall"]
    assert plan.min_clearance.distance < 0.005 and plan.min_clearance.other == "wall"
    assert f"min clearance: {plan.min_clearance.link} to wall: " in stdout and "wrote " in stdout
    commands = scene_commands((out / "playback.html").read_text())
    (prism,) = [c for c in commands if c["type"] == "set_object" and c["path"] == "/meshcat/planar_redundant/obstacles/0"]
    assert prism["object"]["geometries"][0]["type"] == "BufferGeometry"


# -- info ----------------------------------------------------------------------------------------
def test_info_reports_the_collision_geometry_and_the_obstacles_given(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """info: the link capsules as plan uses them (radius, endpoints at q = 0), the self-collision pairs, the obstacles,
    and a warning for an obstacle over the base."""
    urdf = str(pr.model.robot.default_urdf_path())
    code, stdout, err = main(["info", urdf], capsys)
    assert code == 0, err
    # Without flags: the geometry plan uses by default (the URDF's <collision> elements if it has any, else bare links).
    arm = pr.obstacles.arm_geometry(pr.PlanarRobot.default())
    assert f"geometry {len(arm.capsules)} capsules for collisions: " in stdout
    assert all(f"  {line}\n" in stdout for line in arm.describe())
    assert "obstacles" not in stdout
    code, stdout, err = main(["info", urdf, "--link-radius", "0"], capsys)
    assert "geometry 3 capsules for collisions: one capsule per link around its joint-to-joint segment, radius 0 m" in stdout
    assert "link_2: capsule radius 0 m from [0.4, 0.0] to [0.7, 0.0] m at q = 0" in stdout
    assert "self-collision: 1 pair of non-adjacent links checked (link_1-link_3)" in stdout
    (tmp_path / "o.csv").write_text("polygon,x,y\nP,0.3,0.1\nP,0.4,0.1\nP,0.35,0.2\n")
    code, stdout, err = main(["info", urdf, "--obstacles", str(tmp_path / "o.csv"), "--obstacle", "0", "0", "0.01",
                              "--clearance", "0.01", "--link-radius", "0.02"], capsys)  # fmt: skip
    assert code == 0, err
    assert "radius 0.02 m (--link-radius)" in stdout and "link_3: capsule radius 0.02 m" in stdout
    assert "obstacles 2 (plane coordinates), clearance 0.01 m" in stdout
    assert "  polygon P: convex polygon of 3 vertices in [0.3, 0.4] x [0.1, 0.2] m" in stdout
    assert "  obstacle #1: circle at [0.0, 0.0] m, radius 0.01 m" in stdout
    assert "warning obstacle #1 is over the base (first joint)" in stdout
    code, _, err = main(["info", urdf, "--obstacle", "0", "0", "-0.5"], capsys)
    assert code == 2 and err.strip() == "planar-redundant info: error: --obstacle 0 0 -0.5: expected a finite radius >= 0 [m]"


def test_help_lists_the_obstacle_flags(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ("plan", "info"):
        code, stdout, _ = main([command, "--help"], capsys)
        assert code == 0
        for flag in ("--obstacle X Y R", "--obstacles FILE", "--clearance C", "--link-radius R"):
            assert flag in stdout, (command, flag)


def test_show_replays_the_obstacles_a_saved_plan_carries(tmp_path: Path) -> None:
    """plan.json keeps the obstacles, clearance and closest approach; a plan loaded back (what show plays) has them."""
    robot = pr.PlanarRobot.default()
    plan = pr.plan(robot, pr.paths.line((0.8, 0.4), (0.1, 0.9), n=3), "pinv", q_init=pr.paper.Q_INIT,
                   obstacles=[Circle((0.3, 0.2), 0.05, "post")], clearance=0.01)  # fmt: skip
    plan.save(tmp_path / "plan.json")
    data = json.loads((tmp_path / "plan.json").read_text())
    assert data["obstacles"][0]["name"] == "post" and data["clearance"] == 0.01
    back = pr.Plan.load(tmp_path / "plan.json")
    commands = scene_commands(pr.viz.export.static_html(robot, back))
    assert sum(c["type"] == "set_object" and c["path"].startswith("/meshcat/planar_redundant/obstacles/") for c in commands) == 1
