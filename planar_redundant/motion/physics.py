"""Execute an exported trajectory in MuJoCo with computed-torque control: the check that a plan is physically executable.

MuJoCo (the ``mujoco`` package, a ``dev`` extra) loads the arm's URDF itself,
with its ``<inertial>`` elements and joint limits; gravity is MuJoCo's
``(0, 0, -9.81)`` m/s^2 in the URDF's world, as in
:mod:`planar_redundant.model.dynamics`. Contacts are switched off (the planner keeps
links apart where asked; MuJoCo's collision cylinders of adjacent links touch at
the joints).

The controller runs at the trajectory's rate (1 kHz: ``export_trajectory(...,
rate=1000, robot=robot)``), one MuJoCo step per sample, and applies::

    tau = (effort_k + effort_k+1) / 2 + M(q) (Kp (q_k - q) + Kd (qd_k - qd))

``effort_k`` is the exported feed-forward torque (Pinocchio's RNEA of the
reference; the mean over the step, since the torque is held over it), ``M(q)`` MuJoCo's mass matrix at the measured state: computed-torque
control, whose tracking error obeys ``e'' + Kd e' + Kp e = 0`` when the two
models agree. The torque sent is clipped to the torque limits (a motor
saturates); the unclipped command is recorded too.
"""

from __future__ import annotations

import json
import os
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from planar_redundant.errors import OptionsError, PlanarRedundantError

if TYPE_CHECKING:
    from planar_redundant.model.robot import PlanarRobot

__all__ = ["Tracking", "mujoco_model", "track"]


@dataclass(frozen=True)
class Tracking:
    """What MuJoCo did with a trajectory.

    Attributes:
        t: (m,) times [s].
        q, q_ref: (m, n_joints) measured and reference joints [rad or m].
        tau: (m, n_joints) torques applied (clipped to the limits) [N m or N].
        tau_command: (m, n_joints) torques the controller asked for, before clipping.
        tip: (m, 2) the tip in plane coordinates [m], from MuJoCo's body pose.
        tip_ref: (m, 2) the tip of the reference joints (the robot's forward kinematics) [m].
    """

    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    tau: np.ndarray
    tau_command: np.ndarray
    tip: np.ndarray
    tip_ref: np.ndarray

    @property
    def tip_error(self) -> np.ndarray:
        """(m,) distance between the simulated and the reference tip [m]."""
        return np.linalg.norm(self.tip - self.tip_ref, axis=1)


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - dev dependency
        raise PlanarRedundantError("MuJoCo is not installed: pip install mujoco (or the package's dev extra)") from None
    return mujoco


def mujoco_model(robot: PlanarRobot, timestep: float = 1e-3) -> Any:
    """MuJoCo's model of ``robot``'s URDF (``mujoco.MjModel``), contacts off, RK4 at ``timestep`` [s].

    Raises:
        OptionsError: A robot built from a Pinocchio model (no URDF text).
    """
    mujoco = _mujoco()
    if robot.urdf_xml is None:
        raise OptionsError("robot", robot.name, "a PlanarRobot loaded from a URDF (MuJoCo reads the URDF)")
    xml = robot.urdf_xml
    start = xml.index("<robot")
    end = xml.index(">", start) + 1
    # Keep fixed links (the tip frame's body) and the visual-free collision geometry's inertias as given.
    options = '<mujoco><compiler fusestatic="false" discardvisual="true" balanceinertia="false"/></mujoco>'
    model = mujoco.MjModel.from_xml_string(xml[:end] + options + xml[end:])
    model.opt.timestep = float(timestep)
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return model


def _read_json(filename: str | os.PathLike[str]) -> tuple[list[str], np.ndarray, dict[str, np.ndarray]]:
    message = json.loads(pathlib.Path(filename).read_text(encoding="utf-8"))
    points = message["points"]
    t = np.array(
        [
            p["time_from_start"].get("sec", p["time_from_start"].get("secs", 0))
            + 1e-9 * p["time_from_start"].get("nanosec", p["time_from_start"].get("nsecs", 0))
            for p in points
        ]
    )
    fields = {k: np.array([p[k] for p in points], dtype=float) for k in ("positions", "velocities", "effort")}
    return list(message["joint_names"]), t, fields


def _full_inertia(mujoco: Any, model: Any, data: Any, out: np.ndarray) -> None:
    """The dense mass matrix into ``out`` (mj_fullM's signature changed in MuJoCo 3.3: (m, d, dst), was (m, dst, qM))."""
    try:
        mujoco.mj_fullM(model, data, out)
    except TypeError:
        mujoco.mj_fullM(model, out, data.qM)


def track(
    robot: PlanarRobot,
    trajectory: str | os.PathLike[str],
    *,
    torque: Sequence[float] | np.ndarray | None = None,
    kp: float = 400.0,
    kd: float = 40.0,
) -> Tracking:
    """Run a ``trajectory.json`` (with ``effort``: exported with ``robot=``) in MuJoCo under computed-torque control.

    Args:
        robot: The arm (its URDF is loaded into MuJoCo).
        trajectory: A JSON written by :meth:`planar_redundant.Plan.export_trajectory` at a
            constant rate; the controller and MuJoCo run at that rate.
        torque: Torque limits [N m or N] the applied torque is clipped to; None: none.
        kp, kd: Feedback gains [1/s^2, 1/s] (the error dynamics' natural frequency sqrt(kp), damping kd).

    Returns:
        The :class:`Tracking`, one row per trajectory sample (the state before that sample's torque).
    """
    mujoco = _mujoco()
    names, t, ref = _read_json(trajectory)
    if names != list(robot.joint_names):
        raise OptionsError("trajectory", names, f"a trajectory of the joints {robot.joint_names}")
    if ref["effort"].shape != ref["positions"].shape:
        raise OptionsError(
            "trajectory", "a file without effort", "a trajectory exported with robot= (feed-forward torques)"
        )
    steps = np.diff(t)
    dt = float(np.median(steps))
    if not np.allclose(steps[:-1], dt, rtol=1e-6, atol=2e-9):
        raise OptionsError("trajectory", "samples at uneven times", "a trajectory at a constant rate")
    model = mujoco_model(robot, dt)
    data = mujoco.MjData(model)
    joints = [model.joint(name) for name in names]
    qadr = np.array([int(j.qposadr[0]) for j in joints])
    vadr = np.array([int(j.dofadr[0]) for j in joints])
    tip_body = model.body(robot.tip).id
    data.qpos[qadr] = ref["positions"][0]
    data.qvel[vadr] = ref["velocities"][0]
    limit = np.full(len(names), np.inf) if torque is None else np.broadcast_to(np.asarray(torque, float), (len(names),))
    m = t.size
    q = np.empty((m, len(names)))
    tau = np.empty_like(q)
    command = np.empty_like(q)
    tip = np.empty((m, 3))
    full = np.zeros((model.nv, model.nv))
    # The torque is held over each step (zero-order hold): the feed-forward is the mean of the
    # reference torques at the step's two ends, which makes the hold's error second order in dt.
    feed = ref["effort"].copy()
    feed[:-1] = 0.5 * (ref["effort"][:-1] + ref["effort"][1:])
    offset = robot.tip_offset
    for k in range(m):
        mujoco.mj_forward(model, data)  # body poses and the mass matrix of the state now (mj_step leaves them stale)
        q[k] = data.qpos[qadr]
        rot = data.xmat[tip_body].reshape(3, 3)
        tip[k] = data.xpos[tip_body] + rot @ offset
        e = ref["positions"][k] - q[k]
        ed = ref["velocities"][k] - data.qvel[vadr]
        _full_inertia(mujoco, model, data, full)
        command[k] = feed[k] + full[np.ix_(vadr, vadr)] @ (kp * e + kd * ed)
        tau[k] = np.clip(command[k], -limit, limit)
        data.qfrc_applied[:] = 0.0
        data.qfrc_applied[vadr] = tau[k]
        mujoco.mj_step(model, data)
    tip_plane = robot.to_plane(tip)
    tip_ref = robot.fk(ref["positions"])
    return Tracking(t, q, ref["positions"], tau, command, tip_plane, tip_ref)
