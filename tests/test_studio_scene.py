"""Studio scenes (planar_redundant.studio.scene) and ``planar-redundant plan --scene FILE``.

A scene is checked once, with messages naming the member; it plans exactly what ``pr.plan``
plans with the same arguments (bit for bit, same seed), and the command line plans the same
file to the same joints.
"""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.studio import Scene, SceneError, SceneLimits, read_scene, write_scene
from planar_redundant.studio.scene import OPTIONS, default_scene

ROOT = Path(__file__).resolve().parent.parent
FAST = {"population_size": 20, "max_generations": 5}


def line_scene(**options: object) -> dict:
    path = pr.paper.line_path()
    return {
        "path": {"points": path.points.tolist(), "times": path.times.tolist()},
        "obstacles": [],
        "options": {"method": "gps", "seed": 3, "ga_options": FAST, **options},
    }


def test_a_scene_plans_what_pr_plan_plans_with_the_same_arguments(paper_robot: pr.PlanarRobot) -> None:
    data = line_scene(clearance=0.01)
    data["obstacles"] = [{"type": "circle", "center": [-0.6, -0.5], "radius": 0.05}]
    scene = Scene.from_dict(data)
    got = scene.plan(paper_robot)
    ga = pr.DEFAULT_GA_OPTIONS.__class__(**{**pr.DEFAULT_GA_OPTIONS.__dict__, **FAST})
    want = pr.plan(
        paper_robot,
        pr.paper.line_path(),
        "gps",
        seed=3,
        ga_options=ga,
        q_init=pr.paper.Q_INIT,
        obstacles=[pr.obstacles.Circle((-0.6, -0.5), 0.05)],
        clearance=0.01,
    )
    np.testing.assert_array_equal(got.q, want.q)
    assert got.min_clearance is not None and got.min_clearance.distance >= 0.01 - 1e-12
    assert got.obstacles == want.obstacles


def test_a_scene_takes_every_keyword_of_pr_plan_that_json_can_say(paper_robot: pr.PlanarRobot) -> None:
    """Scene options are pr.plan's keywords (jerk included), and a jerk-limited scene plans what pr.plan plans."""
    own = {"robot", "path", "obstacles", "progress"}  # the scene's own members, or not options
    objects = {"roadmap"}  # a RoadmapOptions object: not a scene option yet
    assert set(inspect.signature(pr.plan).parameters) - own - objects == set(OPTIONS)
    scene = Scene.from_dict(line_scene(velocity=2.0, acceleration=10.0, jerk=[200, 200, 400]))
    got = scene.plan(paper_robot)
    ga = pr.DEFAULT_GA_OPTIONS.__class__(**{**pr.DEFAULT_GA_OPTIONS.__dict__, **FAST})
    want = pr.plan(paper_robot, pr.paper.line_path(), "gps", seed=3, ga_options=ga, q_init=pr.paper.Q_INIT,
                   velocity=2.0, acceleration=10.0, jerk=[200.0, 200.0, 400.0])
    np.testing.assert_array_equal(got.times, want.times)
    assert got.limits["retime_jerk"] == [200.0, 200.0, 400.0]
    with pytest.raises(pr.PlanarRedundantError, match=r"jerk limit of joint 'joint_1' is -1\.0: expected a number > 0"):
        Scene.from_dict(line_scene(jerk=-1.0)).plan(paper_robot)  # checked by pr.plan, as every option


def test_scene_round_trips_through_a_file(tmp_path: Path) -> None:
    data = line_scene(deviation=None, velocity=[1.0, 2.0, 3.0])
    data["path"]["shape"] = {"kind": "line", "start": [0.8, 0.4], "end": [0.1, 0.9], "n": 20, "duration": 5.0}
    data["obstacles"] = [{"type": "polygon", "vertices": [[0.3, -0.1], [0.4, -0.1], [0.35, -0.2]], "name": "wedge"}]
    written = write_scene(tmp_path / "scene.json", data)
    back = read_scene(written)
    assert back.to_dict() == Scene.from_dict(data).to_dict()
    assert back.shape == data["path"]["shape"]
    assert back.obstacles[0].name == "wedge"
    np.testing.assert_array_equal(back.path.points, pr.paper.line_path().points)
    assert back.options["deviation"] is None and back.options["velocity"] == [1.0, 2.0, 3.0]


def test_default_scene_is_the_papers_line_on_the_shipped_arm_and_inside_the_reach_elsewhere(
    paper_robot: pr.PlanarRobot,
) -> None:
    scene = Scene.from_dict(default_scene(paper_robot))
    np.testing.assert_allclose(scene.path.points, pr.paper.line_path().points, atol=1e-15)
    for name in ("planar_xz.urdf", "prismatic.urdf", "tilted_base.urdf"):
        robot = pr.PlanarRobot.from_urdf(ROOT / "tests" / "data" / name)
        points = Scene.from_dict(default_scene(robot)).path.points
        robot.check_reachable(points)  # UnreachableError otherwise


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d.pop("path"), r"path: expected an object"),
        (lambda d: d["path"]["points"].__setitem__(3, [0.1, "x"]), r"path\.points\[3\]=\[0\.1, \"x\"\]: expected \[x, y\]"),
        (lambda d: d["path"]["times"].pop(), r"path\.times: expected 20 finite times"),
        (lambda d: d["path"].__setitem__("times", list(range(20))[::-1]), r"path: "),
        (lambda d: d["options"].__setitem__("speed", 3), r"options\.speed: unknown option"),
        (lambda d: d["options"].__setitem__("ga_options", {"population": 3}), r"options\.ga_options\.population: unknown field"),
        (lambda d: d["options"].__setitem__("ga_options", {"population_size": 0}), r"options\.ga_options: population_size=0"),
        (lambda d: d.__setitem__("obstacles", [{"type": "circle", "center": [0, 0.5], "radius": -1}]), r"obstacles\[0\]: radius=-1"),
        (lambda d: d.__setitem__("obstacles", [{"type": "blob"}]), r"obstacles\[0\]: "),
        (lambda d: d.__setitem__("colour", "red"), r"scene: unknown member 'colour'"),
        (lambda d: d.__setitem__("format", "other/1"), r"scene\.format='other/1'"),
    ],
    ids=["no-path", "bad-point", "times-count", "times-decreasing", "unknown-option", "unknown-ga-field", "bad-ga-value",
         "bad-radius", "bad-obstacle-type", "unknown-member", "bad-format"],
)  # fmt: skip
def test_bad_scenes_name_the_member_and_what_was_expected(mutate, match: str) -> None:
    data = line_scene()
    mutate(data)
    with pytest.raises(SceneError, match=match) as info:
        Scene.from_dict(data)
    assert "\n" not in str(info.value)


def test_limits_bound_via_points_obstacles_vertices_and_ga_size() -> None:
    limits = SceneLimits(via_points=10, obstacles=2, vertices=4, evaluations=1000)
    with pytest.raises(SceneError, match=r"20 via points; expected at most 10"):
        Scene.from_dict(line_scene(), limits)
    few = line_scene()
    few["path"] = {"points": few["path"]["points"][:5], "times": few["path"]["times"][:5]}
    circle = {"type": "circle", "center": [-0.6, -0.5], "radius": 0.05}
    with pytest.raises(SceneError, match=r"3 obstacles; expected at most 2") as info:
        Scene.from_dict({**few, "obstacles": [circle] * 3}, limits)
    assert info.value.member == "obstacles"
    square = {"type": "polygon", "vertices": [[0, -1], [0.1, -1], [0.15, -1.05], [0.1, -1.1], [0, -1.1]]}
    with pytest.raises(SceneError, match=r"a polygon of 5 vertices; expected at most 4") as info:
        Scene.from_dict({**few, "obstacles": [square]}, limits)
    assert info.value.obstacle == 0
    big = {**few, "options": {"ga_options": {"population_size": 100, "max_generations": 11}}}
    with pytest.raises(SceneError, match=r"population_size x max_generations = 1100; expected at most 1000"):
        Scene.from_dict(big, limits)
    Scene.from_dict({**few, "obstacles": [circle] * 2}, limits)  # at the limits: fine


def test_read_scene_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match=r"no such scene file"):
        read_scene(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(SceneError, match=r"bad\.json: not valid JSON"):
        read_scene(tmp_path / "bad.json")
    (tmp_path / "list.json").write_text("[]")
    with pytest.raises(SceneError, match=r"list\.json: scene: expected a JSON object"):
        read_scene(tmp_path / "list.json")


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run(
        [sys.executable, "-m", "planar_redundant", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )


def test_plan_scene_plans_the_scene_file_as_the_studio_would(tmp_path: Path, paper_robot: pr.PlanarRobot) -> None:
    data = line_scene(clearance=0.01)
    data["obstacles"] = [{"type": "circle", "center": [-0.042, 0.603], "radius": 0.04}]
    write_scene(tmp_path / "scene.json", data)
    proc = run_cli(
        "plan", "--scene", "scene.json", "--out", "out", "--no-figures", "--no-html", "--quiet", cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    plan = pr.Plan.load(tmp_path / "out" / "plan.json")
    want = read_scene(tmp_path / "scene.json").plan(paper_robot)
    np.testing.assert_array_equal(plan.q, want.q)
    assert plan.method == "gps" and plan.seed == 3 and plan.clearance == 0.01
    assert [o.to_dict() for o in plan.obstacles] == [o.to_dict() for o in want.obstacles]
    assert (tmp_path / "out" / "trajectory.csv").is_file()


def test_plan_scene_flags_given_replace_the_scenes_options(tmp_path: Path) -> None:
    write_scene(tmp_path / "scene.json", line_scene())
    proc = run_cli(
        "plan", "--scene", "scene.json", "--method", "pinv", "--out", "out", "--no-figures", "--no-html", cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["method"] == "pinv"


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--scene", "scene.json", "--path", "line"], "expected exactly one of them"),
        ([], "expected exactly one of them"),
        (["--scene", "missing.json"], "missing.json: no such scene file"),
        (["--scene", "scene.json", "--start", "0.1", "0.2"], "--start does not apply to --scene"),
    ],
    ids=["both", "neither", "missing-file", "path-flag"],
)
def test_plan_scene_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], match: str) -> None:
    write_scene(tmp_path / "scene.json", line_scene())
    proc = run_cli("plan", *args, "--out", "out", "--quiet", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], proc.stderr
    assert not (tmp_path / "out").exists()
