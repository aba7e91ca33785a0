"""The studio's JSON API and its server process: a real ``planar-redundant studio`` on a free port.

What is checked against an oracle of its own: plans equal ``pr.plan`` run here with the same
arguments (bit for bit), the robot description equals the ``PlanarRobot``'s, the trajectory
download equals ``Plan.export_trajectory``'s file. Safety: foreign Host and Origin headers,
bodies over the limit (declared or streamed), oversized scenes, paths outside the assets, a
slow plan that neither blocks the server nor outlives its timeout. Signals: SIGINT, SIGTERM and
SIGHUP end the server and its worker, and release the port.
"""

from __future__ import annotations

import json
import signal
import socket
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import pytest
from _studio import alive, children, running_studio, start_studio, wait_ready

import planar_redundant as pr
from planar_redundant.studio.app import MAX_BODY

pytestmark = pytest.mark.slow

FAST = {"population_size": 20, "max_generations": 5}
#: A plan far slower than any timeout below and interruptible at every generation: one GA (the trajectory
#: formulation, a Python loop over generations) on 400 via points, 1,200 variables, within the studio's limits
#: (about 65 ms a generation on this machine, so over a minute in all).
SLOW_GA = {"population_size": 160, "max_generations": 1200, "max_stall_generations": 1200, "function_tolerance": 1e-300}


def slow_scene() -> dict:
    path = pr.paths.line((0.8, 0.4), (0.1, 0.9), n=400)
    return {
        "path": {"points": path.points.tolist(), "times": path.times.tolist()},
        "options": {"method": "ga", "formulation": "trajectory", "seed": 1, "deviation": None, "ga_options": SLOW_GA},
    }


def line_scene(**options: object) -> dict:
    path = pr.paper.line_path()
    return {
        "path": {"points": path.points.tolist(), "times": path.times.tolist()},
        "obstacles": [],
        "options": {"method": "gps", "seed": 1, "ga_options": FAST, **options},
    }


@pytest.fixture(scope="module")
def studio():
    with running_studio() as (proc, url):
        yield proc, url


@pytest.fixture
def client(studio) -> httpx.Client:
    with httpx.Client(base_url=studio[1], timeout=120) as c:
        yield c


def test_robot_describes_the_arm(client: httpx.Client, paper_robot: pr.PlanarRobot) -> None:
    d = client.get("/api/robot").json()
    assert [j["name"] for j in d["joints"]] == paper_robot.joint_names
    assert [j["type"] for j in d["joints"]] == paper_robot.joint_types
    np.testing.assert_allclose([j["lower"] for j in d["joints"]], paper_robot.lower)
    np.testing.assert_allclose([j["upper"] for j in d["joints"]], paper_robot.upper)
    inner, outer = paper_robot.reach()
    assert d["reach"] == {"inner": inner, "outer": outer, "base": paper_robot.base.tolist()}
    assert d["plane"]["normal"] == paper_robot.normal.tolist()
    assert sum(d["link_lengths"]) == pytest.approx(1.0)  # 0.4 + 0.3 + 0.3 m
    assert d["methods"] == list(pr.METHODS)


def test_plan_returns_plan_json_equal_to_pr_plan(client: httpx.Client, paper_robot: pr.PlanarRobot) -> None:
    scene = line_scene(clearance=0.01)
    scene["obstacles"] = [{"type": "circle", "center": [-0.042, 0.603], "radius": 0.04}]
    r = client.post("/api/plan", json=scene)
    assert r.status_code == 200, r.text
    got = pr.Plan.from_dict(r.json())
    ga = pr.optim.GAOptions(**{**pr.DEFAULT_GA_OPTIONS.__dict__, **FAST})
    want = pr.plan(
        paper_robot, pr.paper.line_path(), "gps", seed=1, ga_options=ga, q_init=pr.paper.Q_INIT,
        obstacles=[pr.obstacles.Circle((-0.042, 0.603), 0.04)], clearance=0.01,
    )  # fmt: skip
    np.testing.assert_array_equal(got.q, want.q)
    assert got.min_clearance.distance == want.min_clearance.distance >= 0.01
    # ?view=1: the same plan and the page's drawing data, the arm at the frames from the plan's own motion.
    v = client.post("/api/plan?view=1", json=scene).json()
    assert v["plan"]["q"] == r.json()["q"]
    t = np.array(v["view"]["t"])
    q = got.sample(t)[0]
    np.testing.assert_allclose(v["view"]["arm"], paper_robot.joint_positions(q), atol=1e-6)
    np.testing.assert_allclose(np.array(v["view"]["arm"])[:, -1], paper_robot.fk_pinocchio(q), atol=1e-6)
    assert min(v["view"]["clearance"]) >= 0.01 - 1e-6
    three = client.post("/api/view3d", json={"plan_id": v["plan_id"]}).json()
    assert len(three["frames"]) == len(three["t"]) and three["commands"]
    assert client.post("/api/view3d", json={"plan_id": 10**6}).status_code == 404


def test_trajectory_download_is_the_plans_own_export(client: httpx.Client, tmp_path: Path) -> None:
    body = client.post("/api/plan", json=line_scene()).json()
    for kind in ("csv", "json"):
        r = client.post(f"/api/trajectory?format={kind}", json=body)
        assert r.status_code == 200
        pr.Plan.from_dict(body).export_trajectory(tmp_path / f"t.{kind}")
        assert r.text == (tmp_path / f"t.{kind}").read_text()
    r = client.post("/api/trajectory?format=xml", json=body)
    assert r.status_code == 400 and "expected 'csv' or 'json'" in r.json()["error"]
    r = client.post("/api/trajectory", json={"format": "nope"})
    assert r.status_code == 400 and "not a plan file" in r.json()["error"]


@pytest.mark.parametrize(
    ("scene", "member", "match"),
    [
        ({"path": {"points": [[0.8, 0.4], [1.5, 0.9]], "times": [0, 5]}}, "path.points", "outside the workspace"),
        ({"path": {"points": [[0.8, 0.4]], "times": [0]}}, "path.points", "at least 2"),
        (
            {**line_scene(), "obstacles": [{"type": "circle", "center": [0.8, 0.4], "radius": 0.05}]},
            "obstacles",
            "obstacle",
        ),
        ({**line_scene(method="warp")}, "options.method", "method"),
        ({**line_scene(seed=-1)}, "options.seed", "seed"),
        ("not a scene", "", "expected a JSON object"),
    ],
    ids=["unreachable", "one-point", "via-point-inside-obstacle", "bad-method", "bad-seed", "not-an-object"],
)
def test_bad_scenes_are_400_with_one_line_naming_what_is_wrong(
    client: httpx.Client, scene, member: str, match: str
) -> None:
    r = client.post("/api/plan", json=scene)
    assert r.status_code == 400, r.text
    body = r.json()
    assert match in body["error"] and "\n" not in body["error"]
    assert body.get("member", "") == member
    if member == "path.points" and match == "outside the workspace":
        assert body["via_points"] == [1]
    if member == "obstacles":
        assert body["obstacle"] == 0 and 0 in body["via_points"]


def test_requests_are_refused_unless_addressed_to_the_studio(client: httpx.Client, studio) -> None:
    port = studio[1].rsplit(":", 1)[1].strip("/")
    for host in ("evil.example", f"evil.example:{port}", "127.0.0.1", f"127.0.0.2:{port}"):
        r = client.get("/api/robot", headers={"Host": host})
        assert r.status_code == 403 and "is not the studio's address" in r.json()["error"]
    r = client.post("/api/plan", json=line_scene(), headers={"Origin": "http://evil.example"})
    assert r.status_code == 403 and "Origin" in r.json()["error"]
    assert client.get("/api/robot", headers={"Host": f"localhost:{port}"}).status_code == 200
    assert (
        client.post("/api/plan", json=line_scene(), headers={"Origin": f"http://127.0.0.1:{port}"}).status_code == 200
    )
    r = client.post("/api/plan", content=json.dumps(line_scene()), headers={"Content-Type": "text/plain"})
    assert r.status_code == 415


def test_oversized_bodies_and_scenes_are_refused(client: httpx.Client) -> None:
    big = json.dumps({**line_scene(), "pad": "x" * MAX_BODY}).encode()
    r = client.post("/api/plan", content=big, headers={"Content-Type": "application/json"})
    assert r.status_code == 413 and "limit" in r.json()["error"]

    def chunks():  # no Content-Length: the limit is counted while reading
        for k in range(0, len(big), 65536):
            yield big[k : k + 65536]

    r = client.post("/api/plan", content=chunks(), headers={"Content-Type": "application/json"})
    assert r.status_code == 413
    many = {"path": {"points": [[0.5, 0.1 + 1e-3 * k] for k in range(401)], "duration": 5}, "options": {}}
    r = client.post("/api/plan", json=many)
    assert r.status_code == 400 and "expected at most 400" in r.json()["error"]
    obstacles = [{"type": "circle", "center": [-0.9, 0.0], "radius": 0.01}] * 33
    r = client.post("/api/plan", json={**line_scene(), "obstacles": obstacles})
    assert r.status_code == 400 and "expected at most 32" in r.json()["error"]


@pytest.mark.parametrize(
    "path", ["/assets/../app.py", "/assets/..%2fapp.py", "/assets/%2e%2e/scene.py", "/assets/index.html", "/static/studio.js",
             "/assets/meshcat.js/../../etc/passwd", "/api/../assets/studio.js/..", "//etc/passwd"],
)  # fmt: skip
def test_no_file_outside_the_assets_is_served(client: httpx.Client, path: str) -> None:
    r = client.get(path)
    assert r.status_code in (404, 403), (path, r.status_code)
    assert "import " not in r.text and "root:" not in r.text


def test_the_page_and_its_assets_are_served(client: httpx.Client) -> None:
    page = client.get("/")
    assert page.status_code == 200 and "studio.js" in page.text
    assert page.headers["x-frame-options"] == "DENY"
    for name, kind in (("studio.js", "javascript"), ("studio.css", "css"), ("meshcat.js", "javascript")):
        r = client.get(f"/assets/{name}")
        assert r.status_code == 200 and kind in r.headers["content-type"]


def test_a_slow_plan_neither_blocks_the_server_nor_outlives_its_timeout() -> None:
    with running_studio("--plan-timeout", "1.5") as (_proc, url), httpx.Client(base_url=url, timeout=120) as c:
        slow = slow_scene()
        result: dict[str, httpx.Response] = {}
        thread = threading.Thread(target=lambda: result.setdefault("slow", c.post("/api/plan", json=slow)))
        thread.start()
        time.sleep(0.2)
        # While the worker plans, the server answers.
        assert c.get("/api/robot").status_code == 200
        thread.join(120)
        r = result["slow"]
        assert r.status_code == 504 and "longer than 1.5 s" in r.json()["error"], r.text[:300]
        # ... and plans again afterwards.
        assert c.post("/api/plan", json=line_scene()).status_code == 200


def test_a_newer_edit_cancels_the_plan_in_flight_of_the_same_page(studio) -> None:
    url = studio[1]
    headers = {"X-Studio-Client": "page-1"}
    result: dict[str, httpx.Response] = {}
    slow = slow_scene()

    def post_slow() -> None:
        result["slow"] = httpx.post(url + "api/plan", json=slow, headers=headers, timeout=120)

    thread = threading.Thread(target=post_slow)
    thread.start()
    time.sleep(0.5)
    newer = httpx.post(url + "api/plan", json=line_scene(), headers=headers, timeout=120)
    thread.join(120)
    assert newer.status_code == 200
    assert result["slow"].status_code == 499 and "cancelled" in result["slow"].json()["error"]
    # Another page's plan is not cancelled by this one.
    other = httpx.post(url + "api/plan", json=line_scene(), headers={"X-Studio-Client": "page-2"}, timeout=120)
    assert other.status_code == 200


def _port_free(port: int) -> bool:
    """Another server can listen on ``port`` (with SO_REUSEADDR, as servers do: a connection the
    stopped server closed may linger in TIME_WAIT, which does not hold the port; a listener does)."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
            s.listen(1)
        except OSError:
            return False
    return True


@pytest.mark.parametrize(
    ("signum", "status", "busy"),
    [(signal.SIGINT, 0, False), (signal.SIGTERM, 143, False), (signal.SIGHUP, 129, False), (signal.SIGTERM, 143, True)],
    ids=["SIGINT", "SIGTERM", "SIGHUP", "SIGTERM-while-planning"],
)
def test_signals_stop_the_server_end_its_worker_and_release_the_port(signum: int, status: int, busy: bool) -> None:
    proc, url = start_studio()
    try:
        wait_ready(url)
        port = int(url.rsplit(":", 1)[1].strip("/"))
        workers = children(proc.pid)
        assert workers, "the worker process should be running"
        if busy:
            slow = slow_scene()
            threading.Thread(target=lambda: httpx.post(url + "api/plan", json=slow, timeout=60), daemon=True).start()
            time.sleep(1.0)
        proc.send_signal(signum)
        proc.wait(30)
        assert proc.returncode == status, proc.stderr.read() if proc.stderr else ""
        deadline = time.monotonic() + 10
        while any(alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(alive(w) for w in workers), "the worker outlived the server"
        assert _port_free(port)
        err = proc.stderr.read() if proc.stderr else ""
        assert "Traceback" not in err, err
    finally:
        from planar_redundant.viz.server import terminate_process_group

        terminate_process_group(proc)


@pytest.mark.parametrize("case", ["port-in-use", "missing-urdf", "bad-port"])
def test_studio_bad_input_is_one_line_and_exit_2(case: str, tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    from _studio import ROOT

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        args = {
            "port-in-use": ["--port", str(port)],
            "missing-urdf": ["--urdf", str(tmp_path / "absent.urdf")],
            "bad-port": ["--port", "-3"],
        }[case]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
        proc = subprocess.run(
            [sys.executable, "-m", "planar_redundant", "studio", "--no-browser", *args],
            capture_output=True, text=True, env=env, timeout=120,
        )  # fmt: skip
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    expected = {"port-in-use": "cannot listen there", "missing-urdf": "absent.urdf", "bad-port": "--port"}[case]
    assert expected in lines[0]
