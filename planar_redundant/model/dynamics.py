"""Rigid-body dynamics of a planar arm with Pinocchio: inverse dynamics along a motion, path coefficients, inertias.

Inverse dynamics
----------------
The joint torques (forces for prismatic joints) that produce a motion are
Pinocchio's recursive Newton-Euler algorithm, ``tau = rnea(q, qd, qdd)``, with
the model's gravity (Pinocchio's default, ``(0, 0, -9.81)`` m/s^2 in the URDF's
world frame, z up). An arm moving in a horizontal plane (joint axes along z,
as the shipped arm) has its weight carried by the bearings and none by the
joints; an arm in a vertical plane (axes horizontal, ``tests/data``'s XZ arm)
carries it in its joint torques.

Along a joint path ``q(s)`` timed by ``s(t)`` (``qd = q' sd``,
``qdd = q'' sd^2 + q' sdd``) the torque is affine in ``sdd`` and in ``sd^2``::

    tau = M(q) q' sdd + (M(q) q'' + C(q, q') q') sd^2 + g(q)
        = a(s) sdd + b(s) sd^2 + c(s)

(the Coriolis term is quadratic in ``qd``, hence ``C(q, q' sd) q' sd = C(q, q') q' sd^2``).
The three coefficients come from three RNEA calls::

    c = rnea(q, 0, 0),   a = rnea(q, 0, q') - c,   b = rnea(q, q', q'') - c

so a torque limit ``|tau| <= tau_max`` is a linear constraint on
``(u, x) = (sdd, sd^2)``, which is what TOPP-RA handles
(:mod:`planar_redundant.motion.timing`).

Inertias
--------
A URDF without ``<inertial>`` elements gives Pinocchio massless links: every
kinematic feature works, torques are all zero, and asking for torque limits
raises :class:`MissingInertiaError`. The shipped arm's inertias are those of
aluminium tubes (:func:`tube_inertial`; see ``urdf/planar_3r.urdf``).
"""

from __future__ import annotations

import warnings
import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from planar_redundant.errors import OptionsError, PlanarRedundantError, PlanarRedundantWarning
from planar_redundant.model.urdf import ALUMINIUM_DENSITY, tube_inertial  # the inertia of a generated link

if TYPE_CHECKING:
    from planar_redundant.model.robot import PlanarRobot
    from planar_redundant.motion.motion import Motion

__all__ = [
    "ALUMINIUM_DENSITY",
    "MissingInertiaError",
    "MissingInertiaWarning",
    "inverse_dynamics",
    "motion_torques",
    "path_coefficients",
    "require_inertias",
    "tube_inertial",
    "urdf_effort_limits",
]

class MissingInertiaError(PlanarRedundantError, ValueError):
    """Torques asked of an arm whose URDF gives its moving links no mass (no ``<inertial>``).

    Attributes:
        links: The moving links without mass.
    """

    def __init__(self, message: str, links: Sequence[str] = ()) -> None:
        self.links = list(links)
        super().__init__(message)


def require_inertias(robot: PlanarRobot) -> None:
    """MissingInertiaError when no moving link of ``robot`` has mass (a URDF without ``<inertial>``).

    When some moving links have mass and others none, those are taken as massless (Pinocchio's reading of a
    link without ``<inertial>``), which is rarely what a URDF meant: a :class:`MissingInertiaWarning` names
    them, once per robot object.
    """
    model = robot.model
    massless = [model.names[j] for j in range(1, model.njoints) if model.inertias[j].mass <= 0.0]
    total = sum(model.inertias[j].mass for j in range(1, model.njoints))
    if total <= 0.0:
        raise MissingInertiaError(
            f"robot {robot.name!r} has no mass (its URDF gives no <inertial> for the links moved by "
            f"{', '.join(massless)}): torque limits and torques need <inertial> elements with mass and inertia",
            massless,
        )
    if massless and robot not in _WARNED_MASSLESS:
        _WARNED_MASSLESS.add(robot)
        links = [
            f.name
            for j in range(1, model.njoints)
            if model.inertias[j].mass <= 0.0
            for f in model.frames
            if f.type == pin.FrameType.BODY and f.parentJoint == j
        ]
        warnings.warn(
            MissingInertiaWarning(
                f"robot {robot.name!r}: the links {', '.join(links)} (moved by {', '.join(massless)}) have no "
                "<inertial> while other links have mass: they are taken as massless in the torques",
                links,
            ),
            stacklevel=3,
        )


class MissingInertiaWarning(PlanarRedundantWarning):
    """Torques of an arm some of whose moving links have no ``<inertial>`` (taken as massless).

    Attributes:
        links: The links without mass.
    """

    def __init__(self, message: str, links: Sequence[str] = ()) -> None:
        self.links = list(links)
        super().__init__(message)


#: The robots whose massless links were named already (:func:`require_inertias`): a warning once per robot.
_WARNED_MASSLESS: weakref.WeakSet[PlanarRobot] = weakref.WeakSet()


def urdf_effort_limits(robot: PlanarRobot) -> np.ndarray:
    """(n_joints,) the URDF's ``<limit effort>`` per joint [N m or N]; inf where none is given (0 or absent)."""
    from planar_redundant.model.robot import urdf_joint_limits

    return urdf_joint_limits(robot, "effortLimit")


class _Dynamics:
    """RNEA on batches of planar-arm states: the robot's own ``q`` (n_joints,) mapped to Pinocchio's (nq,)."""

    def __init__(self, robot: PlanarRobot, gravity: Sequence[float] | np.ndarray | None = None) -> None:
        self.model = robot.model.copy()
        if gravity is not None:
            g = np.asarray(gravity, dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise OptionsError("gravity", gravity, "a finite 3-vector [m/s^2] in the world frame")
            self.model.gravity = pin.Motion(g, np.zeros(3))
        self.data = self.model.createData()
        self.n = robot.n_joints
        joints = [self.model.joints[self.model.getJointId(name)] for name in robot.joint_names]
        self.idx_q = np.array([j.idx_q for j in joints])
        self.idx_v = np.array([j.idx_v for j in joints])
        self.continuous = robot.continuous
        self.q0 = pin.neutral(self.model)

    def configurations(self, q: np.ndarray) -> np.ndarray:
        """(m, nq) Pinocchio configurations of (m, n_joints) joints (continuous joints as cos, sin)."""
        out = np.repeat(self.q0[None, :], q.shape[0], axis=0)
        plain = ~self.continuous
        out[:, self.idx_q[plain]] = q[:, plain]
        out[:, self.idx_q[self.continuous]] = np.cos(q[:, self.continuous])
        out[:, self.idx_q[self.continuous] + 1] = np.sin(q[:, self.continuous])
        return out

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(m, n_joints) ``rnea`` of (m, n_joints) joints, velocities, accelerations."""
        qp = self.configurations(q)
        nv = self.model.nv
        v = np.zeros((q.shape[0], nv))
        a = np.zeros((q.shape[0], nv))
        v[:, self.idx_v], a[:, self.idx_v] = qd, qdd
        tau = np.empty((q.shape[0], nv))
        model, data = self.model, self.data
        for k in range(q.shape[0]):
            tau[k] = pin.rnea(model, data, qp[k], v[k], a[k])
        return tau[:, self.idx_v]


def _states(robot: PlanarRobot, *arrays: np.ndarray) -> list[np.ndarray]:
    n = robot.n_joints
    out = []
    for name, arr in zip(("q", "qd", "qdd"), arrays, strict=True):
        a = np.atleast_2d(np.asarray(arr, dtype=float))
        if a.ndim != 2 or a.shape[1] != n or not np.all(np.isfinite(a)):
            raise OptionsError(
                name, f"array of shape {np.shape(arr)}", f"finite (m, {n}) values for {robot.joint_names}"
            )
        out.append(a)
    if len({a.shape[0] for a in out}) != 1:
        raise OptionsError("q", [a.shape for a in out], "q, qd and qdd of the same shape (m, n_joints)")
    return out


def inverse_dynamics(
    robot: PlanarRobot,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: Sequence[float] | np.ndarray | None = None,
) -> np.ndarray:
    """Joint torques [N m, N for prismatic joints] of states (m, n_joints): ``pin.rnea`` with the model's gravity.

    Args:
        robot: The arm (its Pinocchio model's inertias).
        q, qd, qdd: (m, n_joints) or (n_joints,) joints [rad, rad/s, rad/s^2 or m, m/s, m/s^2].
        gravity: World gravity [m/s^2]; None: the model's, ``(0, 0, -9.81)``.

    Returns:
        (m, n_joints) torques.

    Raises:
        MissingInertiaError: The arm has no mass.
    """
    require_inertias(robot)
    q, qd, qdd = _states(robot, q, qd, qdd)
    return _Dynamics(robot, gravity).rnea(q, qd, qdd)


def motion_torques(
    robot: PlanarRobot, motion: Motion, t: np.ndarray, gravity: Sequence[float] | np.ndarray | None = None
) -> np.ndarray:
    """(len(t), n_joints) feed-forward torques of ``motion`` at times ``t`` [s] (``pin.rnea`` of ``motion.sample``)."""
    q, qd, qdd = motion.sample(t)
    return inverse_dynamics(robot, q, qd, qdd, gravity)


def path_coefficients(
    dyn: _Dynamics, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a, b, c)``, each (m, n_joints): ``tau = a sdd + b sd^2 + c`` at path points (module docstring).

    ``q``, ``dq``, ``ddq`` are the joint path and its first two derivatives in ``s`` (m, n_joints).
    """
    zero = np.zeros_like(q)
    c = dyn.rnea(q, zero, zero)
    a = dyn.rnea(q, zero, dq) - c
    b = dyn.rnea(q, dq, ddq) - c
    return a, b, c
