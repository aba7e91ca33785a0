"""Loading a serial chain out of a Pinocchio model: tip choice, reduction, joint kinds, limits, joint screws.

These are the steps :class:`~planar_redundant.model.robot.PlanarRobot` runs on the model it is
given, before any planar maths (:mod:`planar_redundant.model.plane`):

1. :func:`choose_tip` - the frame whose point the arm tracks;
2. :func:`reduce_to_chain` - lock every joint off the base-to-tip path;
3. :func:`add_offset_frame` - an operational frame at the tracked point (``tip_offset``);
4. :func:`classify` and :func:`joint_limits` - each joint's kind and range;
5. :func:`joint_screws` - each joint's axis and position, and the tip, in world at a configuration.

All of them raise :class:`~planar_redundant.errors.URDFError` (naming the model's
``source``) for a model that is not a usable arm.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planar_redundant.errors import PlanarRedundantError, URDFError

__all__ = [
    "Joint",
    "add_offset_frame",
    "check_screws",
    "choose_tip",
    "classify",
    "joint_limits",
    "joint_screws",
    "reduce_to_chain",
]

#: Axes shorter than this (before normalising) are refused as zero-length.
AXIS_TOL = 1e-9
#: Limits beyond this magnitude are treated as absent.
NO_LIMIT = 1e10


@dataclass(frozen=True)
class Joint:
    """One movable joint of the chain: its name, kind, Pinocchio joint id and index in ``q``."""

    name: str
    kind: str  # "revolute" | "continuous" | "prismatic"
    pin_id: int
    idx_q: int


def choose_tip(
    model: pin.Model, tip: str | None, leaves: Sequence[str] | None, source: str | None, build: Callable[[str], object]
) -> str:
    """The tip frame: ``tip`` itself, else the unique leaf link that a joint moves.

    Leaves fixed to the base (a UR5's ``base`` frame) cannot be an arm's tip and are
    not candidates. With several candidates and no ``tip`` the model is refused with
    the candidates named; when no candidate ends a planar chain, the error is the
    :class:`NotPlanarError` of the first one, since no choice of tip would help.

    Args:
        leaves: The URDF's leaf links, or None to take the leaves of the model's frame tree.
        build: Builds the arm that ends at a candidate tip (raising
            :class:`PlanarRedundantError` when it is not one): which candidates are usable.
    """
    if tip is not None:
        return _given_tip(model, tip, source)
    if leaves is None:
        # Leaves of the frame tree: body frames that are no other frame's parent.
        parents = {f.parentFrame for f in model.frames}
        leaves = [f.name for i, f in enumerate(model.frames) if i not in parents and f.type == pin.FrameType.BODY]
    candidates = [
        name for name in leaves if model.existFrame(name) and model.frames[model.getFrameId(name)].parentJoint > 0
    ]
    if len(candidates) == 1:
        return candidates[0]
    if not candidates:
        raise URDFError(
            f"no leaf link {list(leaves)} is moved by a joint; expected an arm whose last link is a leaf", source
        )
    usable, refusals = [], []
    for name in candidates:
        try:
            build(name)
        except PlanarRedundantError as exc:
            refusals.append(exc)
        else:
            usable.append(name)
    if not usable:
        raise refusals[0]
    raise URDFError(
        f"the model has {len(candidates)} leaf links {candidates} (planar chains end at {usable}); "
        "choose the tip with tip=<one of them>",
        source,
    )


def _given_tip(model: pin.Model, tip: object, source: str | None) -> str:
    """``tip`` if it names a frame of ``model`` that a joint moves."""
    if not isinstance(tip, str) or not model.existFrame(tip):
        names = [f.name for f in model.frames if f.name != "universe"]
        raise URDFError(f"tip frame {tip!r} is not in the model; frames are {names}", source)
    if model.frames[model.getFrameId(tip)].parentJoint == 0:
        raise URDFError(
            f"tip frame {tip!r} is fixed to the base (no joint moves it); expected a frame at the end of the arm",
            source,
        )
    return tip


def add_offset_frame(model: pin.Model, tip: str, offset: np.ndarray) -> tuple[pin.Model, str]:
    """A copy of ``model`` with an operational frame at ``offset`` (3,) [m] in the ``tip`` frame; and its name.

    Its placement in the parent joint is ``jMtip * translation(offset)``, so
    ``oMf = oMtip * translation(offset)`` and ``oMf.translation = oMtip.act(offset)``:
    Pinocchio's frame kinematics and Jacobians then describe the point itself.
    """
    model = model.copy()  # never add frames to a model the caller holds
    tip_id = model.getFrameId(tip)
    parent = model.frames[tip_id]
    name, k = f"{tip}_offset", 1
    while model.existFrame(name):
        k += 1
        name = f"{tip}_offset_{k}"
    placement = parent.placement * pin.SE3(np.eye(3), np.asarray(offset, dtype=float))
    model.addFrame(pin.Frame(name, parent.parentJoint, tip_id, placement, pin.FrameType.OP_FRAME))
    return model, name


def reduce_to_chain(model: pin.Model, tip: str) -> pin.Model:
    """Lock (at neutral) every joint that is not between the base and the tip."""
    chain = set()
    joint = model.frames[model.getFrameId(tip)].parentJoint
    while joint > 0:
        chain.add(joint)
        joint = model.parents[joint]
    locked = [j for j in range(1, model.njoints) if j not in chain]
    if not locked:
        return model
    return pin.buildReducedModel(model, locked, pin.neutral(model))


def classify(model: pin.Model, j: int, source: str | None) -> Joint:
    """Joint ``j`` of ``model`` as a :class:`Joint`: revolute, continuous or prismatic, else refused."""
    joint = model.joints[j]
    short = joint.shortname()
    name = model.names[j]
    if short.startswith("JointModelRUB") or short == "JointModelRevoluteUnboundedUnaligned":
        kind = "continuous"
    elif short.startswith("JointModelR") and joint.nq == 1:
        kind = "revolute"
    elif short.startswith("JointModelP") and joint.nq == 1 and "Planar" not in short:
        kind = "prismatic"
    else:
        raise URDFError(
            f"joint {name!r} is a {short}; supported: revolute, continuous, prismatic (fixed as frames)", source
        )
    return Joint(name, kind, j, joint.idx_q)


def joint_limits(model: pin.Model, joints: Sequence[Joint], source: str | None) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits per joint, (n,) each [rad or m]; +-inf where there is none."""
    lower = np.full(len(joints), -np.inf)
    upper = np.full(len(joints), np.inf)
    for k, j in enumerate(joints):
        if j.kind == "continuous":
            continue
        lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
        if lo == hi:
            # URDF's lower and upper both default to 0: a moving joint with an empty range
            # (example-robot-data's double pendulum) has no limits given, not a locked joint.
            continue
        lower[k] = lo if abs(lo) < NO_LIMIT else -np.inf
        upper[k] = hi if abs(hi) < NO_LIMIT else np.inf
        if lower[k] > upper[k]:
            unit = "m" if j.kind == "prismatic" else "rad"
            raise URDFError(f"joint {j.name!r} has lower limit {lo} {unit} > upper limit {hi} {unit}", source)
    return lower, upper


def joint_screws(
    model: pin.Model, data: pin.Data, joints: Sequence[Joint], q: np.ndarray, tip_frame: int
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Each joint's axis and origin, and the tip frame's origin, in world at Pinocchio configuration ``q``.

    Returns:
        ``(axes, centres, tip)``: per joint the rotation axis (revolute) or slide
        direction (prismatic), (3,), not normalised; per joint its origin (3,) [m];
        the tip frame's origin (3,) [m]. ``data`` is left at ``q``.
    """
    pin.forwardKinematics(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    centers, axes = [], []
    for j in joints:
        # Spatial Jacobian column in WORLD: (v at the world origin, omega).
        # (eigenpy hands a 6 x 1 matrix back as a vector: reshape for one-joint arms)
        J = np.asarray(pin.getJointJacobian(model, data, j.pin_id, pin.WORLD)).reshape(6, -1)
        col = J[:, model.joints[j.pin_id].idx_v]
        omega, v = col[3:], col[:3]
        axes.append(omega if j.kind != "prismatic" else v)
        centers.append(data.oMi[j.pin_id].translation.copy())
    return axes, centers, data.oMf[tip_frame].translation.copy()


def check_screws(
    joints: Sequence[Joint],
    axes: Sequence[np.ndarray],
    centers: Sequence[np.ndarray],
    tip_point: np.ndarray,
    tip: str,
    source: str | None,
) -> np.ndarray:
    """Refuse non-finite or zero-length axes and a non-finite tip; return the unit axes, (n, 3)."""
    for j, axis, centre in zip(joints, axes, centers, strict=True):
        if not (np.all(np.isfinite(axis)) and np.all(np.isfinite(centre))):
            raise URDFError(
                f"joint {j.name!r} has a non-finite placement or axis in the model ({axis}, {centre})", source
            )
        if np.linalg.norm(axis) < AXIS_TOL:
            raise URDFError(f"joint {j.name!r} has a zero-length axis in the model; expected a direction", source)
    if not np.all(np.isfinite(tip_point)):
        raise URDFError(f"tip frame {tip!r} has a non-finite placement in the model", source)
    return np.array([a / np.linalg.norm(a) for a in axes])
