"""The paper's weighted fitness, eq. (8), vectorised over populations.

For joint configurations ``q_1 .. q_n`` at the via points, a start
configuration ``q_0 = q_init``, reached tip positions ``p_i = fk(q_i)`` and
targets ``t_i``::

    E_e = sum_{i=1..n} |p_i - t_i|                                       eq. (9)   [m]
    D_j = sum_{i=1..n} sum_k (q_i,k - q_{i-1},k)^2                       eq. (10)  [rad^2]
    V_e = sum_{i=1..n-1} (|p_{i+1} - p_i| - |t_{i+1} - t_i|)^2            eq. (11)  [m^2]
    V_j = sum_{i=2..n} (a_i - a_{i-1})^2,   a_i = sum_k |q_i,k - q_{i-1},k|  eq. (12)  [rad^2]
    F   = C1 E_e + C2 D_j + C3 V_e + C4 V_j                              eq. (8)

Eqs. (11)-(12) only ask that the tip and joint steps be "-> const". We make
that precise as above: the tip's step lengths should equal the path's (equal
lengths, so constant speed) and each via point's total joint step should equal
the previous one (constant joint speed). Both are sums of squares, zero exactly
when the motion is uniform.

With obstacles (a :class:`~planar_redundant.obstacles.Scene`), F gains the
penalty ``P_o = OBSTACLE_WEIGHT * sum_i I(q_i)``, ``I`` the summed intrusion
``sum max(0, c - d)`` [m] of every link into the clearance ``c`` of every obstacle
and of its non-adjacent links: zero when the via points are clear, and steep
enough (100 per metre against C1 <= 1 per metre of tracking error) that the GA
prefers any clear configuration to a colliding one near the target.

Every term is a sum over via points of a part that involves only ``q_i`` and
``q_{i-1}``; :meth:`Fitness.point` evaluates via point ``i``'s share for the
"sequential" formulation, and the shares add up to the "trajectory" ``F``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from planar_redundant._validate import array, integer, is_real, real
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot

__all__ = ["OBSTACLE_WEIGHT", "TERMS", "Fitness", "Weights", "check_weights"]

#: Weight of the obstacle intrusion in F [1/m] (see the module docstring).
OBSTACLE_WEIGHT = 100.0

#: Names of the terms, in the order of eq. (8).
TERMS = ("E_e", "D_j", "V_e", "V_j")


@dataclass(frozen=True)
class Weights:
    """The weighting factors C1..C4 of eq. (8): non-negative, summing to 1."""

    C1: float
    C2: float
    C3: float
    C4: float

    def __post_init__(self) -> None:
        given = self.as_tuple()
        if not all(is_real(v) for v in given):
            raise OptionsError("weights", given, "four real numbers (C1, C2, C3, C4)")
        values = np.array(given, dtype=float)
        for name, value in zip(("C1", "C2", "C3", "C4"), values, strict=True):
            object.__setattr__(self, name, float(value))  # plain floats, whatever was given
        if not np.all(np.isfinite(values)) or np.any(values < 0):
            raise OptionsError("weights", self.as_tuple(), "four finite non-negative numbers (C1, C2, C3, C4)")
        if abs(values.sum() - 1.0) > 1e-9:
            raise OptionsError(
                "weights",
                self.as_tuple(),
                f"C1 + C2 + C3 + C4 = 1 as the paper requires (they sum to {values.sum():.6g})",
            )

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.C1, self.C2, self.C3, self.C4)


def check_weights(weights: Weights | Sequence[float]) -> Weights:
    """Accept a :class:`Weights` or a sequence of 4 numbers."""
    if isinstance(weights, Weights):
        return weights
    if isinstance(weights, (str, bytes, dict)):
        raise OptionsError("weights", weights, "four numbers (C1, C2, C3, C4), e.g. (0.4, 0.1, 0.3, 0.2)")
    try:
        values = list(weights)
    except TypeError:
        raise OptionsError("weights", weights, "four numbers (C1, C2, C3, C4)") from None
    # Numbers only, as Weights itself requires: no booleans, no numeric strings.
    if len(values) != 4 or not all(is_real(w) for w in values):
        raise OptionsError("weights", weights, "four numbers (C1, C2, C3, C4)")
    return Weights(*values)


class Fitness:
    """Eq. (8) for one robot, one path and one start configuration.

    Args:
        robot: The arm.
        targets: (n, 2) via points [m].
        q_init: (n_joints,) configuration before the first via point [rad or m].
        weights: C1..C4 (a :class:`Weights` or four numbers).
        scene: Obstacles and clearance for the penalty ``P_o``; None for none.

    Raises:
        OptionsError: A bad robot, ``targets`` not a finite (n, 2) array with
            n >= 1, ``q_init`` not finite (n_joints,) values, or bad weights.
    """

    def __init__(
        self,
        robot: PlanarRobot,
        targets: np.ndarray,
        q_init: np.ndarray,
        weights: Weights | Sequence[float],
        scene: Any = None,
    ) -> None:
        if not isinstance(robot, PlanarRobot):
            raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
        self.robot = robot
        self.targets = array("targets", targets, (None, 2), expected="a finite (n, 2) array of via points [m], n >= 1")
        self.q_init = array(
            "q_init", q_init, (robot.n_joints,), expected=f"finite ({robot.n_joints},) joint values [rad or m]"
        )
        self.weights = weights = check_weights(weights)
        self.n_points, self.n_joints = self.targets.shape[0], robot.n_joints
        self.desired_steps = np.linalg.norm(np.diff(self.targets, axis=0), axis=1)
        self._c = np.array(weights.as_tuple())
        self._tx, self._ty = self.targets[:, :1].copy(), self.targets[:, 1:].copy()  # (n, 1) columns
        #: The obstacles' scene, or None; a scene with nothing to check counts as None.
        self.scene = scene if scene is not None and not scene.empty else None

    # -- whole trajectory ---------------------------------------------------------------
    def terms(self, Q: np.ndarray) -> dict[str, np.ndarray]:
        """The four terms and F for a batch of trajectories.

        Args:
            Q: (..., n, n_joints) joints at the via points.

        Returns:
            Dict of (...,) arrays: ``E_e``, ``D_j``, ``V_e``, ``V_j``, ``F``; with a scene also
            ``I_o`` (summed intrusion [m]) and ``P_o`` (its penalty in F).
        """
        Q = _as_floats("Q", Q, f"shape (..., {self.n_points}, {self.n_joints}): joints at every via point")
        if Q.ndim < 2 or Q.shape[-2:] != (self.n_points, self.n_joints):
            raise OptionsError(
                "Q",
                f"array of shape {Q.shape}",
                f"shape (..., {self.n_points}, {self.n_joints}): joints at every via point",
            )
        return self._terms(Q)

    def _terms(self, Q: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`terms` without input checks: the trajectory GA's hot loop."""
        P = self.robot.fk_unchecked(Q)
        x, y = P[..., 0], P[..., 1]
        E_e = np.hypot(x - self._tx[:, 0], y - self._ty[:, 0]).sum(axis=-1)
        steps = np.empty_like(Q)
        np.subtract(Q[..., :1, :], self.q_init, out=steps[..., :1, :])
        np.subtract(Q[..., 1:, :], Q[..., :-1, :], out=steps[..., 1:, :])
        D_j = np.einsum("...ij,...ij->...", steps, steps)
        tip_steps = np.hypot(np.diff(x, axis=-1), np.diff(y, axis=-1))
        V_e = np.square(tip_steps - self.desired_steps).sum(axis=-1)
        a = np.abs(steps).sum(axis=-1)
        V_j = np.square(np.diff(a, axis=-1)).sum(axis=-1)
        F = self._c[0] * E_e + self._c[1] * D_j + self._c[2] * V_e + self._c[3] * V_j
        if self.scene is None:
            return {"E_e": E_e, "D_j": D_j, "V_e": V_e, "V_j": V_j, "F": F}
        I_o = self.scene.intrusion(Q).sum(axis=-1)
        P_o = OBSTACLE_WEIGHT * I_o
        return {"E_e": E_e, "D_j": D_j, "V_e": V_e, "V_j": V_j, "I_o": I_o, "P_o": P_o, "F": F + P_o}

    def trajectory(self, X: np.ndarray) -> np.ndarray:
        """F for flat decision vectors X (m, n * n_joints) -> (m,): the "trajectory" formulation."""
        X = _as_floats("X", X, f"shape (m, {self.n_points * self.n_joints}): one trajectory per row")
        if X.ndim != 2 or X.shape[1] != self.n_points * self.n_joints:
            raise OptionsError(
                "X", f"array of shape {X.shape}", f"shape (m, {self.n_points * self.n_joints}): one trajectory per row"
            )
        return self._terms(X.reshape(X.shape[0], self.n_points, self.n_joints))["F"]

    # -- one via point ------------------------------------------------------------------
    def point(
        self, i: int, q_prev: np.ndarray, p_prev: np.ndarray | None, a_prev: float | None
    ) -> Callable[[np.ndarray], np.ndarray]:
        """Via point ``i``'s share of F as a function of its joints, for the "sequential" formulation.

        Args:
            i: Via point index (0-based).
            q_prev: (n_joints,) the previous via point's solution (``q_init`` for i = 0).
            p_prev: (2,) the previous solution's tip, None for i = 0 (no tip step yet).
            a_prev: Previous total joint step ``a_{i-1}``, None for i = 0.

        Returns:
            ``f(X: (m, n_joints)) -> (m,)``.
        """
        i = integer("i", i, 0, maximum=self.n_points - 1, expected=f"a via point index in [0, {self.n_points - 1}]")
        q_prev = array("q_prev", q_prev, (self.n_joints,), expected=f"finite ({self.n_joints},) joint values")
        if (p_prev is None) != (i == 0) or (a_prev is None) != (i == 0):
            raise OptionsError(
                "p_prev, a_prev", (p_prev, a_prev), "None for the first via point (i = 0), given for the others"
            )
        if p_prev is not None:
            p_prev = array("p_prev", p_prev, (2,), expected="the previous tip (2,) [m]")
        if a_prev is not None:
            a_prev = real(
                "a_prev", a_prev, finite=True, expected="the previous total joint step, a finite number [rad or m]"
            )
        target = self.targets[i]
        c1, c2, c3, c4 = self._c
        desired = self.desired_steps[i - 1] if i > 0 else 0.0

        tx, ty = float(target[0]), float(target[1])
        fk = self.robot.fk_unchecked
        scene = self.scene
        if p_prev is not None:
            px, py = float(p_prev[0]), float(p_prev[1])

        def share(X: np.ndarray) -> np.ndarray:
            # Hot loop of the sequential GA: scalar coordinates, no (m, 2) temporaries.
            P = fk(X)
            x, y = P[:, 0], P[:, 1]
            f = c1 * np.hypot(x - tx, y - ty)
            step = X - q_prev
            f += c2 * np.einsum("ij,ij->i", step, step)
            if p_prev is not None:
                f += c3 * (np.hypot(x - px, y - py) - desired) ** 2
            if a_prev is not None:
                f += c4 * (np.abs(step).sum(axis=1) - a_prev) ** 2
            if scene is not None:
                f += OBSTACLE_WEIGHT * scene.intrusion(X)
            return f

        return share

    # -- position error only (pattern search stage, eq. 13) ----------------------------
    def point_errors(self, X: np.ndarray) -> np.ndarray:
        """Per-via-point position error for batched trial points X (n, k, n_joints) -> (n, k) [m].

        With a scene, the exact penalty ``OBSTACLE_WEIGHT * I(x)`` [m] is added: zero where the
        arm is clear, so that a clear configuration on target still scores 0.
        """
        X = _as_floats("X", X, f"shape ({self.n_points}, k, {self.n_joints}): k trial points per via point")
        if X.ndim != 3 or X.shape[0] != self.n_points or X.shape[2] != self.n_joints:
            raise OptionsError(
                "X",
                f"array of shape {X.shape}",
                f"shape ({self.n_points}, k, {self.n_joints}): k trial points per via point",
            )
        P = self.robot.fk_unchecked(X)
        err = np.hypot(P[..., 0] - self._tx, P[..., 1] - self._ty)
        if self.scene is not None:
            err = err + OBSTACLE_WEIGHT * self.scene.intrusion(X)
        return err


def _as_floats(name: str, value: Any, expected: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError(name, value, expected) from None
