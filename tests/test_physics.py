"""MuJoCo executes exported trajectories: computed-torque control at 1 kHz, the tip on the desired path within 1 mm,
torques within the limits; MuJoCo's own inverse dynamics agrees with the exported effort (Pinocchio's RNEA)."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant.optim import GAOptions

mujoco = pytest.importorskip("mujoco")
physics = pytest.importorskip("planar_redundant.motion.physics")

HERE = pathlib.Path(__file__).parent
QUICK_GA = GAOptions(population_size=40, max_generations=60, elite_count=2)
#: The motors' torque limits [N m]; the trajectories are retimed at MARGIN of them, the rest is the feedback's.
MOTORS = np.array([0.35, 0.12, 0.03])
MARGIN = 0.95


def _distance_to_paper_path(kind: str, tip: np.ndarray) -> np.ndarray:
    """Distance [m] of plane points (m, 2) from the paper's segment (0.8, 0.4)-(0.1, 0.9) or circle ((-0.05, 0.76), 0.15)."""
    if kind == "circle":
        return np.abs(np.linalg.norm(tip - np.array([-0.05, 0.76]), axis=1) - 0.15)
    a, b = np.array([0.8, 0.4]), np.array([0.1, 0.9])
    u = np.clip((tip - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return np.linalg.norm(tip - (a + u[:, None] * (b - a)), axis=1)


@pytest.mark.parametrize("kind", ["line", "circle"])
def test_mujoco_tracks_the_paper_paths_within_1mm_under_torque_limits(kind: str, tmp_path: pathlib.Path) -> None:
    arm = pr.PlanarRobot.default()
    path = pr.paper.line_path() if kind == "line" else pr.paper.circle_path()
    plan = pr.plan(
        arm,
        path,
        seed=0,
        weights=pr.paper.weights_for(path),
        q_init=pr.paper.Q_INIT,
        ga_options=QUICK_GA,
        velocity=1.5,
        acceleration=8.0,
        torque=(MARGIN * MOTORS).tolist(),
    )
    plan.export_trajectory(tmp_path / "trajectory.json", rate=1000.0, robot=arm)
    run = physics.track(arm, tmp_path / "trajectory.json", torque=MOTORS)
    assert run.t.size == pytest.approx(plan.duration * 1000.0, abs=2)
    # The tip, from MuJoCo's body pose, stays on the desired path within 1 mm throughout.
    assert _distance_to_paper_path(kind, run.tip).max() <= 1e-3
    assert run.tip_error.max() <= 1e-3
    # The controller never asked for more than the motors give (no saturation), the feed-forward for the margin.
    assert np.all(np.abs(run.tau_command) <= MOTORS)
    assert np.abs(run.tau_command).max(axis=0).max() / MOTORS.max() > 0  # torques were applied
    effort = np.array([p["effort"] for p in json.loads((tmp_path / "trajectory.json").read_text())["points"]])
    assert np.max(np.abs(effort) / MOTORS) == pytest.approx(MARGIN, abs=1e-3)


def test_mujoco_inverse_dynamics_agrees_with_the_exported_effort(tmp_path: pathlib.Path) -> None:
    """MuJoCo's mj_inverse of the exported states equals the exported effort: both engines, one model, from the URDF."""
    arm = pr.PlanarRobot.from_urdf(HERE / "data" / "planar_xz_inertial.urdf")
    plan = pr.plan(arm, pr.paths.line((0.75, 0.95), (0.3, 1.35), n=8, duration=2.0), seed=0, ga_options=QUICK_GA)
    plan = pr.retime(plan, velocity=2.0, acceleration=10.0)
    plan.export_trajectory(tmp_path / "t.json", rate=200.0, robot=arm)
    model = physics.mujoco_model(arm)
    data = mujoco.MjData(model)
    points = json.loads((tmp_path / "t.json").read_text())["points"]
    for p in points:
        data.qpos[:], data.qvel[:], data.qacc[:] = p["positions"], p["velocities"], p["accelerations"]
        mujoco.mj_inverse(model, data)
        np.testing.assert_allclose(data.qfrc_inverse, p["effort"], atol=1e-10)
    assert max(abs(p["effort"][0]) for p in points) > 1.0  # the weight is in it


def test_mujoco_tracks_a_vertical_arm_carrying_its_weight(tmp_path: pathlib.Path) -> None:
    """The 4-link XZ arm (gravity in its plane), retimed under 95 % of its <limit effort>: within 1 mm, no saturation."""
    arm = pr.PlanarRobot.from_urdf(HERE / "data" / "planar_xz_inertial.urdf")
    a, b = np.array([0.75, 0.95]), np.array([0.3, 1.35])
    plan = pr.plan(arm, pr.paths.line(a, b, n=12, duration=3.0), seed=0, ga_options=QUICK_GA)
    motors = np.array([8.0, 4.0, 2.0, np.inf])
    plan = pr.retime(plan, velocity=3.0, acceleration=20.0, torque=(MARGIN * motors).tolist(), robot=arm)
    plan.export_trajectory(tmp_path / "trajectory.json", rate=1000.0, robot=arm)
    run = physics.track(arm, tmp_path / "trajectory.json", torque=motors)
    u = np.clip((run.tip - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    assert np.linalg.norm(run.tip - (a + u[:, None] * (b - a)), axis=1).max() <= 1e-3
    assert np.all(np.abs(run.tau_command[:, :3]) <= motors[:3])
    assert np.abs(run.tau[:, 0]).max() > 5.0  # joint 1 carries the weight (3.8 N m held level)


def test_track_refuses_a_trajectory_without_effort(tmp_path: pathlib.Path) -> None:
    arm = pr.PlanarRobot.default()
    plan = pr.plan(arm, pr.paper.line_path(n=5), "pinv", q_init=pr.paper.Q_INIT, deviation=None)
    plan.export_trajectory(tmp_path / "t.json", rate=100.0)
    with pytest.raises(pr.OptionsError, match="exported with robot="):
        physics.track(arm, tmp_path / "t.json")
