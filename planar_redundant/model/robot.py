"""A planar serial arm loaded from URDF through Pinocchio, with batched kinematics.

Plane convention
----------------
All revolute axes of a planar arm are parallel to one world direction ``a``.
The arm's plane is spanned by two unit vectors ``e1, e2`` taken from the world
axes: drop the world axis along which ``a`` has its largest component (the first
of x, y, z on ties) and keep
the other two in the order x, y, z, Gram-Schmidt-projected onto the plane::

    a ~ Z  ->  (e1, e2) = (X, Y)      world (x, y), normal +Z
    a ~ Y  ->  (e1, e2) = (X, Z)      world (x, z), normal -Y
    a ~ X  ->  (e1, e2) = (Y, Z)      world (y, z), normal +X

Only the direction of ``a`` matters, not its sign. Without revolute joints, ``a``
is the cross product of the first two non-parallel slide directions, or for
parallel sliders the world axis most perpendicular to them (Z, then Y, then X on
ties), Gram-Schmidt-projected off the slide direction. The plane normal is
``normal = e1 x e2`` (right-handed in-plane frame); a joint whose axis points
along ``-normal`` turns clockwise in plane coordinates for a positive angle
(``axis_signs``). A world point ``X`` has plane coordinates
``(X.e1, X.e2)``: its components along ``e1`` and ``e2``, so the origin of the
plane coordinates is the world origin projected along the normal onto the tip's
plane (the world point ``offset * normal``). :meth:`PlanarRobot.to_plane` drops the
normal component; :meth:`PlanarRobot.to_world` adds back the tip's constant
coordinate ``offset`` along the normal. The ``info`` command prints ``e1``, ``e2``,
the normal and ``offset`` in world coordinates.

Tip point
---------
The tracked point is the origin of the tip frame, or with ``tip_offset = (x, y, z)``
the point fixed at ``(x, y, z)`` [m] in the tip frame. It is added to the Pinocchio
model as an operational frame ``<tip>_offset`` placed at ``oMtip * translation(offset)``,
so Pinocchio's frame placement and frame Jacobian are those of the point itself.
An offset with a component along the normal (the joint axes) is accepted, not
projected away: every point of the last link moves in a plane parallel to the
arm's, so the point keeps one normal coordinate, which becomes ``offset``, and its
plane coordinates are still ``(p.e1, p.e2)``. That is where the tool really is,
and what Pinocchio reports for it.

Kinematics (product of exponentials in the plane)
-------------------------------------------------
With joint ``k`` at plane point ``c_k`` (revolute) or sliding along ``d_k``
(prismatic) when ``q = 0``, and tip ``p0`` at ``q = 0``, each joint is a planar
rigid motion ``g_k``; the tip is ``p(q) = g_1(g_2(...g_n(p0)))``. Writing points
as complex numbers and ``Phi_k = sum_{j<=k} s_j q_j`` (revolute joints only,
``s_j`` the axis sign), ``E_k = exp(i Phi_k)``, ``E_0 = 1``::

    p(q) = E_n p0 + sum_rev (E_{k-1} - E_k) c_k + sum_pri E_{k-1} q_k d_k

which numpy evaluates for any batch of configurations at once.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator, Sequence
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from planar_redundant.errors import InvalidPathError, OptionsError, UnreachableError, URDFError
from planar_redundant.model.chain import (
    add_offset_frame,
    check_screws,
    choose_tip,
    classify,
    joint_limits,
    joint_screws,
    reduce_to_chain,
)
from planar_redundant.model.plane import check_planar, plane_axis, plane_basis, poe_coefficients
from planar_redundant.model.urdf import leaf_links, package_search_dirs, read_urdf, validate_urdf

__all__ = ["PLANAR_EXAMPLE_ROBOTS", "PlanarRobot", "default_urdf_path", "example_robot_data_urdf", "urdf_joint_limits"]

#: example-robot-data's robots that are planar arms (each loads as a PlanarRobot: checked by the tests).
PLANAR_EXAMPLE_ROBOTS = ("asr_twodof", "double_pendulum", "double_pendulum_continuous", "double_pendulum_simple")
#: A joint whose planar Jacobian column stays below this [m/rad or m/m], relative to the
#: arm's size, at every test configuration does not move the tip (see ``idle_joints``).
_IDLE_TOL = 1e-9


def _is_shipped(xml: str) -> bool:
    """True for the text of the shipped ``planar_3r.urdf`` (validated by yourdfpy in the tests, not at every load)."""
    try:
        return xml == default_urdf_path().read_text(encoding="utf-8")
    except OSError:
        return False


def default_urdf_path() -> Path:
    """Path of the shipped ``planar_3r.urdf`` (package data, or the checkout's ``urdf/``).

    The wheel maps the checkout's ``urdf/`` to the data directory
    ``planar_redundant/robots/`` (see ``pyproject.toml``); an editable install or a
    checkout on ``sys.path`` finds the file in ``urdf/`` beside the package.
    """
    with contextlib.suppress(ModuleNotFoundError, TypeError, OSError):
        data = resources.files("planar_redundant").joinpath("robots").joinpath("planar_3r.urdf")
        if data.is_file():
            return Path(str(data))
    return Path(__file__).resolve().parents[2] / "urdf" / "planar_3r.urdf"


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence urdfdom's C++ messages on file descriptor 2 while Pinocchio parses."""
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        yield
        return
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as devnull:
            sys.stderr.flush()
            os.dup2(devnull.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


class PlanarRobot:
    """A serial planar arm: the Pinocchio model, its plane, tip and joint limits.

    Use :meth:`default`, :meth:`from_urdf` or :meth:`from_model` to build one.

    Attributes:
        model: The Pinocchio model (reduced to the chain to the tip).
        name: Robot name.
        tip: Name of the tip frame.
        joint_names: Joint names, in Pinocchio's order (the order of ``q``).
        joint_types: ``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint.
        lower, upper: Joint limits, shape (n_joints,) [rad or m]; continuous
            joints, and joints whose URDF limits are ``lower == upper`` (URDF's
            default when they are omitted), have ``-inf`` / ``inf``.
        tip_offset: The tracked point in the tip frame, (3,) [m]; zeros for the
            tip frame's origin.
        tip_point_frame: Name of the model frame whose origin is the tracked point:
            ``tip``, or the operational frame ``<tip>_offset`` added for ``tip_offset``.
        idle_joints: Names of the joints whose motion never moves the tracked point
            (a revolute joint whose axis passes through it), in joint order.
        e1, e2, normal: The plane's in-plane unit vectors and normal, (3,) world.
            A world point ``p`` has plane coordinates ``(p . e1, p . e2)``.
        offset: Constant coordinate of the tip along ``normal`` [m].
        axis_signs: +1 / -1 per joint: revolute axis along +/- ``normal``
            (0 for prismatic joints).
        urdf_xml: The URDF text, or None when built from a model.
    """

    def __init__(
        self,
        model: pin.Model,
        tip: str | None = None,
        *,
        urdf_xml: str | None = None,
        package_dirs: Sequence[str] = (),
        source: str | None = None,
        leaves: Sequence[str] | None = None,
        tip_offset: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        self.source = source
        self.urdf_xml = urdf_xml
        if not isinstance(model, pin.Model):
            raise OptionsError("model", type(model).__name__, "a pinocchio.Model")
        self.tip_offset = _check_tip_offset(tip_offset)
        self.package_dirs = _as_dirs(package_dirs)
        if model.njoints <= 1:
            raise URDFError(
                "no movable joint: a planar arm needs at least one revolute, continuous or prismatic joint", source
            )
        tip = choose_tip(model, tip, leaves, source, lambda name: type(self)(model, name, source=source))
        self.tip = tip
        model = reduce_to_chain(model, tip)
        self.tip_point_frame = tip
        if np.any(self.tip_offset != 0.0):
            model, self.tip_point_frame = add_offset_frame(model, tip, self.tip_offset)
        self.model = model
        self.data = model.createData()
        self.name = model.name
        self._tip_id = model.getFrameId(self.tip_point_frame)
        self._joints = [classify(model, j, source) for j in range(1, model.njoints)]
        self.joint_names = [j.name for j in self._joints]
        self.joint_types = [j.kind for j in self._joints]
        self.n_joints = len(self._joints)
        self.lower, self.upper = joint_limits(model, self._joints, source)
        self._setup_plane()

    # -- construction -------------------------------------------------------------------
    @classmethod
    def default(cls) -> PlanarRobot:
        """The paper's arm: ``urdf/planar_3r.urdf``, links 0.4 / 0.3 / 0.3 m about world +Z."""
        return cls.from_urdf(default_urdf_path(), tip="tool0")

    @classmethod
    def from_urdf(
        cls,
        urdf: str | os.PathLike[str],
        tip: str | None = None,
        package_dirs: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
        *,
        tip_offset: Sequence[float] | np.ndarray | None = None,
    ) -> PlanarRobot:
        """Load a planar serial arm from a URDF file (or a URDF string).

        Args:
            urdf: Path to a URDF file, or the URDF XML itself.
            tip: Name of the tip frame (link or fixed-joint frame). When omitted,
                the unique leaf link of the tree; a tree with several leaves is
                refused with the candidates named.
            package_dirs: Directories where ``package://PKG/...`` meshes are looked
                up first (viewer and HTML export only; one directory or several).
                They are followed by the URDF's directory and its parents, the
                parent of any enclosing directory named ``PKG``, ``ROS_PACKAGE_PATH``,
                ``AMENT_PREFIX_PATH``'s ``share/`` and the installed example-robot-data
                (see :func:`planar_redundant.model.urdf.package_search_dirs`); the result is
                :attr:`package_dirs`.
            tip_offset: The tracked point ``(x, y, z)`` [m] in the tip frame
                (default: the tip frame's origin). Forward kinematics, Jacobians,
                joint positions and reach all use this point.

        Raises:
            URDFError: Missing file, a directory, unreadable file, not XML, not a URDF,
                malformed XML, not a tree, no movable joint, unsupported joint type,
                unknown tip.
            NotPlanarError: The joints do not keep the tip in one plane.
            OptionsError: ``tip_offset`` is not three finite numbers, or
                ``package_dirs`` is not a directory or a sequence of them.
        """
        tip_offset = _check_tip_offset(tip_offset)
        given = _as_dirs(package_dirs)
        xml, path = read_urdf(urdf)
        root = validate_urdf(xml, path, second_opinion=not _is_shipped(xml))
        package_dirs = package_search_dirs(xml, path, given)
        unsupported = [
            (j.get("name"), j.get("type")) for j in root.findall("joint") if j.get("type") in ("floating", "planar")
        ]
        if unsupported:
            name, jtype = unsupported[0]
            raise URDFError(
                f"joint {name!r} has type {jtype!r}; a planar arm supports revolute, continuous, prismatic and fixed joints",
                path,
            )
        try:
            with _quiet_stderr():
                model = pin.buildModelFromXML(xml)
        except Exception as exc:  # urdfdom / Pinocchio report defects as assorted C++ exceptions
            raise URDFError(f"Pinocchio cannot build a model from it: {type(exc).__name__}: {exc}", path) from None
        robot = cls(
            model,
            tip,
            urdf_xml=xml,
            package_dirs=package_dirs,
            source=path or "<urdf string>",
            leaves=leaf_links(root),
            tip_offset=tip_offset,
        )
        for joint in root.findall("joint"):
            mimic = joint.find("mimic")
            if mimic is not None and joint.get("name") in robot.joint_names:
                # A mimic joint moves with another (q = multiplier q_other + offset): planned as a free joint it
                # would give motions the arm cannot execute; the planner's joints are all independent.
                raise URDFError(
                    f"joint {joint.get('name')!r} mimics joint {mimic.get('joint')!r} (<mimic>): coupled joints are "
                    "not supported; expected independent joints (make it fixed, or remove the <mimic> if it is "
                    "driven on its own)",
                    path,
                )
        return robot

    @classmethod
    def from_model(
        cls, model: pin.Model, tip: str | None = None, *, tip_offset: Sequence[float] | np.ndarray | None = None
    ) -> PlanarRobot:
        """Wrap an existing Pinocchio model (no URDF visuals; the viewer draws links as cylinders).

        ``tip_offset`` (x, y, z) [m] is the tracked point in the tip frame, as in :meth:`from_urdf`;
        the caller's model is copied, never changed.
        """
        if not isinstance(model, pin.Model):
            raise OptionsError("model", type(model).__name__, "a pinocchio.Model")
        return cls(model.copy(), tip, source=f"<model {model.name}>", tip_offset=tip_offset)

    @classmethod
    def from_example_robot_data(
        cls,
        name: str,
        tip: str | None = None,
        *,
        tip_offset: Sequence[float] | np.ndarray | None = None,
        package_dirs: str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None = None,
    ) -> PlanarRobot:
        """Load a robot of the ``example-robot-data`` package by its loader name (e.g. ``"double_pendulum"``).

        The URDF is the one example-robot-data's loader reads (:func:`example_robot_data_urdf`);
        its ``package://example-robot-data/...`` meshes resolve in the installed data.
        ``tip``, ``tip_offset`` and ``package_dirs`` are as in :meth:`from_urdf`.
        example-robot-data's ``double_pendulum`` ends in ``link2``, whose frame sits on
        ``joint2``'s axis (``idle_joints == ["joint2"]``): track a point along the link
        instead, e.g. ``tip_offset=(0, 0, 0.2)`` [m] in ``link2``'s frame.

        Raises:
            OptionsError: ``name`` is not one of example-robot-data's robots.
            URDFError: example-robot-data is not installed, or the robot has no URDF.
        """
        return cls.from_urdf(example_robot_data_urdf(name), tip=tip, package_dirs=package_dirs, tip_offset=tip_offset)

    def _setup_plane(self) -> None:
        """Find the common axis, the plane basis and the planar POE parameters at q = 0."""
        q0 = self.pin_configuration(np.zeros(self.n_joints))
        axes, centers, tip_world = joint_screws(self.model, self.data, self._joints, q0, self._tip_id)
        unit_axes = check_screws(self._joints, axes, centers, tip_world, self.tip, self.source)
        revolute = np.array([k != "prismatic" for k in self.joint_types])
        a = plane_axis(unit_axes, revolute)
        check_planar(self.joint_names, unit_axes, revolute, a)
        self.e1, self.e2, self.normal = plane_basis(a)
        self._basis = np.stack([self.e1, self.e2])  # (2, 3): world -> plane
        self.axis_signs = np.where(revolute, np.sign(unit_axes @ self.normal), 0.0)
        self.offset = float(tip_world @ self.normal)
        self._centers_world0 = np.array(centers)
        poe = poe_coefficients(self._basis, self._centers_world0, unit_axes, tip_world, revolute, self.axis_signs)
        self._revolute = revolute
        self._has_prismatic = bool((~revolute).any())
        self._c, self._d, self._p0 = poe.c, poe.d, poe.p0
        self._w0, self._A_cos, self._A_sin, self._cumulate = poe.w0, poe.a_cos, poe.a_sin, poe.cumulate
        self.idle_joints = self._find_idle_joints()

    def _find_idle_joints(self) -> list[str]:
        """Joints whose Jacobian column vanishes identically: their motion never moves the tip.

        A prismatic column ``E_{k-1} d_k`` has unit length. A revolute column is
        ``s_k i (p - o_k)``: zero exactly when the tip is on joint k's axis. Its length
        is a trigonometric polynomial in the later joints, so it vanishes identically
        iff it vanishes at a few generic configurations; these are fixed (seeded), so
        the answer does not depend on any random state.
        """
        rng = np.random.default_rng(20240611)
        q = rng.uniform(-np.pi, np.pi, (4, self.n_joints))
        q[0] = 0.0
        q[:, ~self._revolute] = rng.uniform(-0.5, 0.5, (4, int((~self._revolute).sum())))
        norms = np.linalg.norm(self._jacobian_unchecked(q), axis=-2)  # (4, n_joints)
        size = max(1.0, float(np.abs(self._A_cos).sum() + np.abs(self._d).sum()))
        return [name for k, name in enumerate(self.joint_names) if np.all(norms[:, k] <= _IDLE_TOL * size)]

    # -- configuration helpers ----------------------------------------------------------
    def _check_q(self, q: np.ndarray | Sequence[float], name: str = "q") -> np.ndarray:
        try:
            arr = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise OptionsError(name, q, f"real joint values of shape (..., {self.n_joints}) [rad or m]") from None
        if arr.ndim == 0 or arr.shape[-1] != self.n_joints:
            raise OptionsError(
                name, f"array of shape {arr.shape}", f"shape (..., {self.n_joints}) for {self.joint_names}"
            )
        if not np.all(np.isfinite(arr)):
            first = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
            raise OptionsError(name, f"array with {arr[first]} at index {first}", "finite joint values [rad or m]")
        return arr

    def pin_configuration(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Pinocchio configuration vector (nq,) for one ``q`` (n_joints,): continuous joints become (cos, sin)."""
        q = self._check_one(q)
        qp = pin.neutral(self.model)
        for k, j in enumerate(self._joints):
            if j.kind == "continuous":
                qp[j.idx_q : j.idx_q + 2] = np.cos(q[k]), np.sin(q[k])
            else:
                qp[j.idx_q] = q[k]
        return qp

    def _check_one(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """One configuration, shape (n_joints,), finite."""
        q = self._check_q(q)
        if q.ndim != 1:
            raise OptionsError(
                "q", f"array of shape {q.shape}", f"one configuration of shape ({self.n_joints},) [rad or m]"
            )
        return q

    def neutral(self) -> np.ndarray:
        """Zero configuration, moved to the middle of the limits where 0 is outside them, (n_joints,)."""
        q = np.zeros(self.n_joints)
        # Only joints with 0 outside [lower, upper] move, so at least one bound is finite.
        for k in np.flatnonzero((q < self.lower) | (q > self.upper)):
            lo, hi = self.lower[k], self.upper[k]
            q[k] = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else (lo if np.isfinite(lo) else hi)
        return q

    @property
    def continuous(self) -> np.ndarray:
        """(n_joints,) True at the continuous joints (no limits; angles a whole turn apart are the same pose)."""
        return np.array([t == "continuous" for t in self.joint_types], dtype=bool)

    def unwrap(self, q: np.ndarray) -> np.ndarray:
        """(m, n_joints) joints along a path with every continuous joint unwrapped [rad]: each step between rows
        taken the short way (|step| <= pi), from the first row's value; other joints as given (a copy).

        A continuous joint's values that differ by whole turns are the same pose; the motion between via points
        (:meth:`planar_redundant.Motion.through`) turns the short way, and these are the values it passes.
        """
        q = np.array(q, dtype=float)
        continuous = self.continuous
        if q.ndim == 2 and q.shape[0] > 1 and continuous.any():
            q[:, continuous] = np.unwrap(q[:, continuous], axis=0)
        return q

    def within_limits(self, q: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Boolean (...,) mask: every joint of ``q`` (..., n_joints) inside its limits (``tol`` >= 0 [rad or m])."""
        q = self._check_q(q)
        tol = _check_tolerance(tol)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    # -- kinematics ---------------------------------------------------------------------
    def kernel_constants(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
        """The compiled kinematics' constants ``(signs (n,), a_cos (n, 2), a_sin (n, 2), w0 (2,), d (n, 2),
        prismatic)`` (:mod:`planar_redundant.kernels.fk`'s module docstring), C-contiguous float arrays."""
        from planar_redundant.optim.ga_compiled import c_array

        d = np.stack([self._d.real, self._d.imag], axis=1)
        return (c_array(self.axis_signs), c_array(self._A_cos), c_array(self._A_sin), c_array(self._w0), c_array(d),
                bool(self._has_prismatic))

    def _poe(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """E_{k-1}, E_k (..., n) and tip (...,) as complex numbers (see module docstring)."""
        theta = q * self.axis_signs  # prismatic joints contribute no rotation
        E = np.exp(1j * np.cumsum(theta, axis=-1))
        E_prev = np.empty_like(E)
        E_prev[..., 0] = 1.0
        E_prev[..., 1:] = E[..., :-1]
        tip = E[..., -1] * self._p0 + ((E_prev - E) @ self._c) + ((E_prev * q) @ self._d)
        return E_prev, E, tip

    def fk(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Tip position in plane coordinates.

        Args:
            q: Joint values, shape (..., n_joints) [rad or m].

        Returns:
            Tip positions, shape (..., 2) [m].
        """
        return self.fk_unchecked(self._check_q(q))

    def fk_unchecked(self, q: np.ndarray) -> np.ndarray:
        """:meth:`fk` without input checks, for optimizer hot loops; q (..., n_joints) float.

        Real arithmetic on ``cos Phi_k`` and ``sin Phi_k`` with the coefficients
        ``w_k`` precomputed in the constructor: two small matrix products.
        """
        if self._has_prismatic:
            tip = self._poe(q)[2]
            return np.stack([tip.real, tip.imag], axis=-1)
        # Flatten the batch: numpy's stacked matmul is slow for tiny inner dimensions.
        flat = q.reshape(-1, self.n_joints)
        phi = flat @ self._cumulate  # Phi_k = sum_{j<=k} s_j q_j as one small matrix product
        out = np.cos(phi) @ self._A_cos
        out += np.sin(phi) @ self._A_sin
        out += self._w0
        return out.reshape((*q.shape[:-1], 2))

    def joint_positions(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Plane positions of every joint origin and of the tip, shape (..., n_joints + 1, 2) [m].

        A prismatic joint's entry is where its slider starts (its origin).
        """
        q = self._check_q(q)
        E_prev, E, tip = self._poe(q)
        # G_{k-1} applied to joint k's q=0 origin: centres c_k for revolute joints,
        # the slider origin (the point itself) for prismatic ones.
        origins0 = self._centers_world0 @ self._basis.T
        o = origins0[:, 0] + 1j * origins0[:, 1]
        contrib = np.where(self._revolute, (E_prev - E) * self._c, E_prev * q * self._d)
        t = np.cumsum(contrib, axis=-1)
        t_prev = np.concatenate([np.zeros((*t.shape[:-1], 1)), t[..., :-1]], axis=-1)
        pts = np.concatenate([E_prev * o + t_prev, tip[..., None]], axis=-1)
        return np.stack([pts.real, pts.imag], axis=-1)

    def orientation(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Angle of the end effector in the plane, ``sum_k s_k q_k`` over revolute joints, shape (...,) [rad].

        For the paper's arm this is ``phi = theta1 + theta2 + theta3`` (eq. 3).
        """
        q = self._check_q(q)
        return q @ self.axis_signs

    def jacobian(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Planar position Jacobian of the tip from Pinocchio, shape (2, n_joints) [m/rad or m/m].

        Pinocchio's frame Jacobian in LOCAL_WORLD_ALIGNED, linear rows, projected on (e1, e2).
        """
        q = self._check_q(q)
        if q.ndim != 1:
            raise OptionsError(
                "q", f"array of shape {q.shape}", f"one configuration of shape ({self.n_joints},); use jacobian_batch"
            )
        qp = self.pin_configuration(q)
        J6 = np.asarray(
            pin.computeFrameJacobian(self.model, self.data, qp, self._tip_id, pin.LOCAL_WORLD_ALIGNED)
        ).reshape(6, -1)
        return self._basis @ J6[:3, :]

    def jacobian_batch(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Vectorised planar Jacobian, shape (..., 2, n_joints); tested against :meth:`jacobian`.

        Revolute joint k: ``dp/dq_k = s_k * i * (p - o_k(q))`` with ``o_k`` its current
        centre; prismatic joint k: ``dp/dq_k = E_{k-1} d_k``.
        """
        q = self._check_q(q)
        return self._jacobian_unchecked(q)

    def fk_pinocchio(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Reference FK: Pinocchio's frame placement, one configuration at a time, (..., 2) [m]."""
        q = self._check_q(q)
        flat = q.reshape(-1, self.n_joints)
        out = np.empty((flat.shape[0], 2))
        for i, qi in enumerate(flat):
            pin.framesForwardKinematics(self.model, self.data, self.pin_configuration(qi))
            out[i] = self._basis @ self.data.oMf[self._tip_id].translation
        return out.reshape((*q.shape[:-1], 2))

    def fk_world_pinocchio(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Pinocchio's world position of the tip for one configuration ``q`` (n_joints,), (3,) [m]."""
        q = self._check_one(q)
        pin.framesForwardKinematics(self.model, self.data, self.pin_configuration(q))
        return self.data.oMf[self._tip_id].translation.copy()

    # -- plane <-> world ----------------------------------------------------------------
    def to_world(self, p: np.ndarray | Sequence[float]) -> np.ndarray:
        """Plane coordinates (..., 2) [m] -> world coordinates (..., 3) [m] on the tip's plane."""
        p = _coordinates(p, "p", 2, "plane coordinates [m]")
        return p[..., :1] * self.e1 + p[..., 1:] * self.e2 + self.offset * self.normal

    def to_plane(self, x: np.ndarray | Sequence[float]) -> np.ndarray:
        """World coordinates (..., 3) [m] -> plane coordinates (..., 2) [m]."""
        x = _coordinates(x, "x", 3, "world coordinates [m]")
        return x @ self._basis.T

    # -- workspace ----------------------------------------------------------------------
    @property
    def base(self) -> np.ndarray:
        """Plane position of the first joint's origin, (2,) [m]: the centre of :meth:`reach`."""
        return self._centers_world0[0] @ self._basis.T

    def link_lengths(self) -> np.ndarray:
        """Distances between successive joint origins and from the last to the tip at q = 0, (n_joints,) [m]."""
        return np.linalg.norm(np.diff(self.joint_positions(np.zeros(self.n_joints)), axis=0), axis=-1)

    def reach(self) -> tuple[float, float]:
        """Inner and outer radius [m] of the workspace annulus around :attr:`base`, limits ignored.

        For revolute chains with link vectors ``v_k`` (between successive joint
        centres, then to the tip) the reachable set is the annulus
        ``max(0, 2 max|v_k| - sum|v_k|) <= r <= sum|v_k|``. With prismatic joints
        the outer radius adds each slider's largest travel (a bound by the
        triangle inequality; infinite for an unlimited slider) and the inner
        radius is 0.
        """
        pts = self.joint_positions(np.zeros(self.n_joints))
        lengths = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
        if self._revolute.all():
            # Vectors between revolute centres: joint origins lie on their axes.
            total = float(lengths.sum())
            return max(0.0, 2 * float(lengths.max()) - total), total
        travel = np.maximum(np.abs(self.lower), np.abs(self.upper))[~self._revolute]
        return 0.0, float(lengths.sum() + travel.sum())

    def check_reachable(self, points: np.ndarray, tol: float = 1e-9) -> None:
        """Raise :class:`UnreachableError` naming every via point outside :meth:`reach`.

        Args:
            points: (n, 2) plane coordinates [m].
            tol: Slack [m] so that points exactly on the boundary pass.

        Raises:
            InvalidPathError: ``points`` is not a finite (n, 2) array.
            UnreachableError: Some points lie outside the annulus.
        """
        try:
            pts = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            pts = None
        if pts is None or pts.ndim != 2 or pts.shape[1] != 2:
            raise InvalidPathError(
                f"points of shape {None if pts is None else pts.shape}: expected an (n, 2) array of plane coordinates [m]"
            )
        if not np.all(np.isfinite(pts)):
            bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
            raise InvalidPathError(f"via points {bad[:10].tolist()} contain NaN or inf: expected finite coordinates")
        tol = _check_tolerance(tol)
        inner, outer = self.reach()
        r = np.linalg.norm(pts - self.base, axis=-1)
        bad = np.flatnonzero((r > outer + tol) | (r < inner - tol))
        if bad.size:
            shown = ", ".join(f"#{i} at r={r[i]:.4f} m" for i in bad[:8]) + (" ..." if bad.size > 8 else "")
            raise UnreachableError(
                f"{bad.size} via point(s) outside the workspace {inner:.4f} m <= r <= {outer:.4f} m around the base "
                f"{np.round(self.base, 4).tolist()}: {shown}",
                bad,
            )

    def __repr__(self) -> str:
        inner, outer = self.reach()
        joints = ", ".join(
            f"{n} ({t}, [{lo:.4g}, {hi:.4g}])"
            for n, t, lo, hi in zip(self.joint_names, self.joint_types, self.lower, self.upper, strict=True)
        )
        at = f" at {np.round(self.tip_offset, 6).tolist()} m" if np.any(self.tip_offset != 0.0) else ""
        return (
            f"PlanarRobot({self.name!r}, {self.n_joints} joints: {joints}; tip {self.tip!r}{at}; "
            f"plane normal {np.round(self.normal, 6).tolist()}, reach {inner:.4g}..{outer:.4g} m)"
        )

    def jacobian_unchecked(self, q: np.ndarray) -> np.ndarray:
        """:meth:`jacobian_batch` without input checks, for optimizer hot loops; q (..., n_joints) float -> (..., 2, n_joints)."""
        E_prev, E, tip = self._poe(q)
        contrib = (E_prev - E) * self._c + E_prev * q * self._d
        t = np.cumsum(contrib, axis=-1)
        t_prev = np.concatenate([np.zeros((*t.shape[:-1], 1)), t[..., :-1]], axis=-1)
        centre = E_prev * self._c + t_prev  # current position of revolute centres
        col = np.where(self._revolute, 1j * self.axis_signs * (tip[..., None] - centre), E_prev * self._d)
        return np.stack([col.real, col.imag], axis=-2)

    _jacobian_unchecked = jacobian_unchecked  # the former private name, still used inside this class


def urdf_joint_limits(robot: PlanarRobot, attribute: str) -> np.ndarray:
    """(n_joints,) one of Pinocchio's per-joint limit arrays (``"velocityLimit"``, ``"effortLimit"``) for the
    robot's joints, in its joint order; inf where the URDF gives none.

    URDF makes ``velocity`` and ``effort`` required attributes of ``<limit>``, so files without a real
    limit write 0 (example-robot-data's double pendulum): 0 is read as "not given".
    """
    model = robot.model
    limits = getattr(model, attribute)
    values = np.full(robot.n_joints, np.inf)
    for k, name in enumerate(robot.joint_names):
        jid = model.getJointId(name)
        if jid < model.njoints:
            v = float(limits[model.joints[jid].idx_v])
            values[k] = v if 0 < v < 1e300 else np.inf
    return values


def _as_dirs(package_dirs: object) -> list[str]:
    """``package_dirs`` as a list of strings; one path (str or PathLike) is one directory, not its characters."""
    if package_dirs is None:
        return []
    if isinstance(package_dirs, (str, os.PathLike)):
        return [os.fspath(package_dirs)]
    try:
        dirs = [os.fspath(d) for d in package_dirs]  # type: ignore[attr-defined]
    except TypeError:
        raise OptionsError(
            "package_dirs", package_dirs, "a directory or a sequence of directories (str or os.PathLike)"
        ) from None
    return [str(d) for d in dirs]


def example_robot_data_urdf(name: str) -> Path:
    """Path of the URDF that example-robot-data's loader ``name`` reads (e.g. ``"double_pendulum"``).

    Found from the loader's class attributes and example-robot-data's ``getModelPath``,
    without building the loader's model (which loads every mesh).

    Raises:
        OptionsError: ``name`` is not one of example-robot-data's robots (close names suggested).
        URDFError: example-robot-data is not installed, or the robot has no URDF (SDF only) or it is missing.
    """
    try:
        from example_robot_data.robots_loader import ROBOTS, getModelPath
    except ImportError as exc:  # a runtime dependency, but a broken install can still lack it
        raise URDFError(
            f"example-robot-data is not installed ({exc}): pip install example-robot-data-loaders"
        ) from None
    if not isinstance(name, str) or name not in ROBOTS:
        import difflib

        close = difflib.get_close_matches(name, list(ROBOTS), n=3) if isinstance(name, str) else []
        hint = f"did you mean {close}? " if close else ""
        raise OptionsError(
            "name",
            name,
            f"one of example-robot-data's robots ({len(ROBOTS)} names; {hint}the planar arms are {list(PLANAR_EXAMPLE_ROBOTS)})",
        )
    loader = ROBOTS[name]
    filename = getattr(loader, "urdf_filename", "")
    if not filename:
        raise URDFError(
            f"example-robot-data's {name!r} has no URDF (an SDF model); expected a robot described by a URDF"
        )
    sub = os.path.join(loader.path, loader.urdf_subpath, filename)
    try:
        model_path = loader.model_path or getModelPath(sub)
    except OSError as exc:
        raise URDFError(f"example-robot-data's {name!r}: its URDF {sub} is not installed ({exc})") from None
    return Path(model_path, sub).resolve()


def _check_tip_offset(value: object) -> np.ndarray:
    """``tip_offset`` as a finite (3,) float array [m]; None means the tip frame's origin."""
    if value is None:
        return np.zeros(3)
    arr = None
    if not isinstance(value, (str, bytes, dict, bool, np.bool_)):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            arr = None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.any(np.abs(arr) > 1e6):
        raise OptionsError(
            "tip_offset", value, "three finite numbers (x, y, z) [m] in the tip frame, of magnitude <= 1e6"
        )
    return arr + 0.0  # a fresh array; -0.0 -> 0.0


def _check_tolerance(tol: object) -> float:
    if (
        isinstance(tol, (bool, np.bool_))
        or not isinstance(tol, (int, float, np.integer, np.floating))
        or not np.isfinite(tol)
        or tol < 0
    ):
        raise OptionsError("tol", tol, "a finite number >= 0 [m or rad]")
    return float(tol)


def _coordinates(value: object, name: str, width: int, what: str) -> np.ndarray:
    """``value`` as a finite float array of shape (..., width), or OptionsError naming that shape."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError(name, value, f"real numbers of shape (..., {width}), {what}") from None
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise OptionsError(name, f"array of shape {arr.shape}", f"shape (..., {width}) {what}")
    if not np.all(np.isfinite(arr)):
        raise OptionsError(
            name, f"array with non-finite entries {arr[~np.isfinite(arr)][:3].tolist()}", f"finite {what}"
        )
    return arr
