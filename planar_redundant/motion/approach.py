"""The approach move: from the arm's current pose ``q_init`` to the plan's first via point, rest to rest.

A plan's motion starts at its first via point, at rest. A robot standing at ``q_init`` would jump
there; the approach is the move a controller runs first. Each joint follows the quintic
smoothstep ``q(tau) = q0 + D (10 tau^3 - 15 tau^4 + 6 tau^5)``, ``tau = t / T``, zero velocity and
acceleration at both ends (so it joins the plan's motion, which starts at rest, continuously up to
the acceleration), with peaks ``|qd| <= 15/8 |D| / T`` (at tau = 1/2) and ``|qdd| <= (10 / sqrt 3)
|D| / T^2`` (at tau = 1/2 -+ sqrt 3 / 6). ``T`` is the least duration that keeps every joint within
its velocity, acceleration (and jerk) limits:
``T = max_j max(15/8 |D_j| / v_j, sqrt(10 / sqrt 3 |D_j| / a_j), cbrt(60 |D_j| / j_j))`` (the jerk
``60 D (1 - 6 tau + 6 tau^2) / T^3`` peaks at both ends). Continuous joints take the
shorter way round.
"""

from __future__ import annotations

import numpy as np

from planar_redundant.errors import OptionsError

__all__ = ["approach_duration", "approach_sample"]

#: Peak |qd| T / |D|, |qdd| T^2 / |D| and |qddd| T^3 / |D| of the quintic smoothstep.
VELOCITY_PEAK = 15.0 / 8.0
ACCELERATION_PEAK = 10.0 / np.sqrt(3.0)
JERK_PEAK = 60.0


def _step(q_from: np.ndarray, q_to: np.ndarray, continuous: np.ndarray) -> np.ndarray:
    d = np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float)
    wrapped = np.mod(d + np.pi, 2.0 * np.pi) - np.pi
    return np.where(continuous, wrapped, d)


def approach_duration(
    q_from: np.ndarray,
    q_to: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    continuous: np.ndarray,
    jerk: np.ndarray | None = None,
) -> float:
    """The least duration [s] of the approach under ``velocity`` / ``acceleration`` / ``jerk`` (n_joints,) limits (inf: none).

    Raises:
        OptionsError: No finite limit bounds a joint that has to move.
    """
    d = np.abs(_step(q_from, q_to, continuous))
    v, a = np.asarray(velocity, dtype=float), np.asarray(acceleration, dtype=float)
    moving = d > 0
    if not moving.any():
        return 0.0
    unbounded = moving & ~np.isfinite(v) & ~np.isfinite(a)
    if unbounded.any():
        raise OptionsError(
            "approach",
            True,
            "velocity or acceleration limits for every joint that moves (the URDF's <limit velocity> or "
            "velocity= / acceleration=): nothing bounds the approach's duration",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.where(np.isfinite(v) & moving, VELOCITY_PEAK * d / v, 0.0)
        ta = np.where(np.isfinite(a) & moving, np.sqrt(ACCELERATION_PEAK * d / a), 0.0)
        j = np.full(d.shape, np.inf) if jerk is None else np.asarray(jerk, dtype=float)
        tj = np.where(np.isfinite(j) & moving, np.cbrt(JERK_PEAK * d / j), 0.0)
    return float(np.max(np.maximum(np.maximum(tv, ta), tj)))


def approach_sample(
    q_from: np.ndarray, q_to: np.ndarray, duration: float, t: np.ndarray, continuous: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q, qd, qdd)`` of the approach at times ``t`` (m,) in [0, duration] [s]: three (m, n_joints) arrays."""
    d = _step(q_from, q_to, continuous)
    q0 = np.asarray(q_to, dtype=float) - d  # the start, on the unwrapped side of q_to
    if duration <= 0:
        z = np.zeros((np.size(t), d.size))
        return np.tile(np.asarray(q_to, dtype=float), (np.size(t), 1)), z, z.copy()
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)[:, None]
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    sd = 30.0 * tau**2 * (1.0 - tau) ** 2 / duration
    sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / duration**2
    q = np.where(tau >= 1.0, np.asarray(q_to, dtype=float), q0 + d * s)
    return q, d * sd, d * sdd
