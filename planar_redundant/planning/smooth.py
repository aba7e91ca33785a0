"""Least joint motion with exact tracking: refinement on the self-motion manifold.

Given a plan that tracks every via point (GA + GPS), find the joints ``Q``
(n x n_joints) that minimise the joint displacement of eq. (10) while keeping
every via point exactly on its target::

    minimise   D_j(Q) = sum_i |q_i - q_{i-1}|^2        (q_0 = q_init fixed)
    subject to c_i(Q) = fk(q_i) - t_i = 0,  i = 1..n   (2n equalities)
               lower <= q_i <= upper

D_j is a convex quadratic ``Q^T H Q / 2 + g^T Q + const`` with ``H`` twice the
block-tridiagonal path Laplacian; the constraints separate by via point, with
Jacobians ``J_i = J(q_i)`` (2 x n_joints) from the batched kinematics (tested
against Pinocchio's). Each SQP iteration solves the sparse KKT system::

    [ H   C^T ] [ dQ     ]   [ -(H Q + g) ]
    [ C    0  ] [ lambda ] = [ -c(Q)      ]      C = blockdiag(J_1 .. J_n)

then takes the step with a backtracking line search on the l1 merit
``D_j + mu * sum |c_i|``. After convergence a few Gauss-Newton projections put
every via point back on its target to machine precision. Joint limits: when
the equality-constrained optimum leaves them, SciPy's SLSQP solves the same
problem with the bounds (exact gradients), from the same start.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

# scipy.sparse and scipy.optimize (0.35 s to import) are imported where used, so that
# importing the package (and every CLI command) does not pay for them.
if TYPE_CHECKING:
    import scipy.sparse as sp

from planar_redundant import _validate as check
from planar_redundant._threads import single_blas_thread
from planar_redundant.errors import OptionsError
from planar_redundant.model.robot import PlanarRobot

__all__ = [
    "loop_ties",
    "minimise_displacement",
    "minimise_displacement_clear",
    "minimise_displacement_within_limits",
    "project_onto_targets",
]


def project_onto_targets(
    robot: PlanarRobot, q: np.ndarray, targets: np.ndarray, iterations: int = 20, tol: float = 1e-15
) -> np.ndarray:
    """Minimum-norm Gauss-Newton corrections ``dq = J^+ (t - fk(q))`` per via point, all at once.

    A via point keeps its configuration when the correction would not bring it
    closer to its target (at a singularity, e.g. a point on the outer reach where
    the arm is stretched, ``J J^T`` is singular: the pseudo-inverse is used there).

    Args:
        q: (n, n_joints); targets: (n, 2).

    Returns:
        (n, n_joints) with every via point on target to about 1e-16 m (where reachable),
        and no via point farther from its target than in ``q``.

    Raises:
        OptionsError: ``q`` or ``targets`` of the wrong shape, or not finite.
    """
    q, targets = _check_q_targets(robot, q, targets)
    iterations, tol = _check_count("iterations", iterations), _check_tol(tol)
    q = q.copy()
    e = targets - robot.fk_unchecked(q)
    err = np.hypot(e[:, 0], e[:, 1])
    for _ in range(iterations):
        if np.max(err) <= tol:
            break
        J = robot.jacobian_unchecked(q)  # (n, 2, nj)
        try:
            JJt = J @ np.swapaxes(J, 1, 2)
            step = np.einsum("nji,nj->ni", J, np.linalg.solve(JJt, e[..., None])[..., 0])
        except np.linalg.LinAlgError:
            step = np.einsum("nij,nj->ni", np.linalg.pinv(J), e)
        trial = q + step
        e_trial = targets - robot.fk_unchecked(trial)
        err_trial = np.hypot(e_trial[:, 0], e_trial[:, 1])
        better = err_trial < err  # False for NaN too
        if not better.any():
            break
        q = np.where(better[:, None], trial, q)
        e = np.where(better[:, None], e_trial, e)
        err = np.where(better, err_trial, err)
    return q


def _check_q_targets(robot: PlanarRobot, q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``q`` (n, n_joints) and ``targets`` (n, 2), finite floats, or OptionsError naming the shapes."""
    if not isinstance(robot, PlanarRobot):
        raise OptionsError("robot", type(robot).__name__, "a PlanarRobot")
    try:
        q_arr, t_arr = np.asarray(q, dtype=float), np.asarray(targets, dtype=float)
    except (TypeError, ValueError):
        raise OptionsError("q, targets", (q, targets), "real arrays of shapes (n, n_joints) and (n, 2)") from None
    if q_arr.ndim != 2 or q_arr.shape[1] != robot.n_joints or not np.all(np.isfinite(q_arr)):
        raise OptionsError("q", f"array of shape {q_arr.shape}", f"a finite (n, {robot.n_joints}) array [rad or m]")
    if t_arr.shape != (q_arr.shape[0], 2) or not np.all(np.isfinite(t_arr)):
        raise OptionsError(
            "targets",
            f"array of shape {t_arr.shape}",
            f"a finite ({q_arr.shape[0]}, 2) array, one via point per row of q [m]",
        )
    return q_arr, t_arr


def _check_q_init(robot: PlanarRobot, q_init: np.ndarray) -> np.ndarray:
    return check.array(
        "q_init", q_init, (robot.n_joints,), expected=f"finite ({robot.n_joints},) joint values [rad or m]"
    )


def _check_count(name: str, value: object) -> int:
    return int(check.integer(name, value, 0))


def _check_tol(tol: object) -> float:
    return check.real("tol", tol, low=0, finite=True)


def _check_ties(ties: object, n: int) -> list[tuple[int, int]]:
    try:
        pairs = [(a, b) for a, b in ties]  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise OptionsError("ties", ties, "pairs (a, b) of via point indices") from None
    for a, b in pairs:
        for index in (a, b):
            if not check.is_integer(index) or not 0 <= int(index) < n:
                raise OptionsError("ties", ties, f"pairs (a, b) of via point indices in [0, {n - 1}]")
    return [(int(a), int(b)) for a, b in pairs]


def _laplacian(n: int, nj: int) -> sp.csr_matrix:
    """H of D_j = sum |q_i - q_{i-1}|^2 (q_0 fixed): 2 * (L kron I), L tridiagonal (2 .. 2 1; -1 off)."""
    import scipy.sparse as sp

    main = np.full(n, 2.0)
    main[-1] = 1.0
    L = sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="csr")
    return 2.0 * sp.kron(L, sp.identity(nj), format="csr")


def _tie_matrix(ties: list[tuple[int, int]], n: int, nj: int) -> sp.csr_matrix:
    """T with ``T x = 0`` for ``q_a - q_b = 0``: one row per joint and tie, x the (n * nj,) stacked joints."""
    import scipy.sparse as sp

    rows = [(k, a * nj + j, b * nj + j) for k, (a, b, j) in enumerate((a, b, j) for a, b in ties for j in range(nj))]
    return sp.csr_matrix(
        (np.tile([1.0, -1.0], len(rows)), ([r[0] for r in rows for _ in (0, 1)], [c for r in rows for c in r[1:]])),
        shape=(len(rows), n * nj),
    )


class _KKT:
    """The KKT matrix ``[[H, C^T], [C, 0]]`` (CSC) of :func:`minimise_displacement` for each iteration's Jacobians.

    ``C = [S blockdiag(J_1 .. J_n); T]``, ``S`` selecting the rows of the untied via points.
    Built as ``scipy.sparse.bmat`` would build it, from the same (row, column, value) entries
    (the Jacobians' nonzeros, ``H``'s and ``T``'s) in one conversion to CSC, whose canonical
    form (sorted, no duplicates) is the same arrays whatever order the entries come in: the
    same matrix bit for bit, so SuperLU gives the same steps. ``bmat`` and ``block_diag`` cost
    about 4 ms per iteration in their checks on a 20-point path; this costs about 0.2 ms.
    """

    def __init__(self, H: sp.csr_matrix, T: sp.csr_matrix, free: np.ndarray, n: int, nj: int) -> None:
        h, t = H.tocoo(), T.tocoo()
        self.size = n * nj
        self.rows = 2 * free.size + T.shape[0]
        # Jacobian entry (i, r, j) of the untied via point number k sits in C's row 2k + r, column i nj + j.
        self.free = free
        k = np.arange(free.size)
        self.j_rows = np.broadcast_to((2 * k[:, None, None] + np.arange(2)[None, :, None]), (free.size, 2, nj)).reshape(-1)
        self.j_cols = np.broadcast_to(free[:, None, None] * nj + np.arange(nj)[None, None, :], (free.size, 2, nj)).reshape(-1)
        self.h = (h.row, h.col, h.data)
        self.t = (t.row + 2 * free.size, t.col, t.data)

    def matrix(self, J: np.ndarray) -> sp.csc_matrix:
        import scipy.sparse as sp

        values = J[self.free].reshape(-1)
        keep = values != 0.0  # block_diag stores only the nonzeros
        c_rows = np.concatenate([self.j_rows[keep], self.t[0]])
        c_cols = np.concatenate([self.j_cols[keep], self.t[1]])
        c_data = np.concatenate([values[keep], self.t[2]])
        hr, hc, hd = self.h
        N = self.size
        rows = np.concatenate([hr, c_cols, c_rows + N])  # H, C^T (top right), C (bottom left)
        cols = np.concatenate([hc, c_rows + N, c_cols])
        data = np.concatenate([hd, c_data, c_data])
        return sp.coo_matrix((data, (rows, cols)), shape=(N + self.rows, N + self.rows)).tocsc()


def _backtrack(merit: Callable[[np.ndarray], float], x: np.ndarray, dx: np.ndarray, slope: float) -> float:
    """Armijo backtracking on the l1 merit: the first of 1, 1/2, 1/4 ... (down to 1e-6) with sufficient decrease."""
    current = merit(x)
    step = 1.0
    while step > 1e-6:
        if merit(x + step * dx) <= current - 1e-4 * step * slope:
            break
        step *= 0.5
    return step


def loop_ties(points: np.ndarray, tol: float = 1e-12) -> list[tuple[int, int]]:
    """Pairs of via points that close a loop of a cyclic path, e.g. [(0, 19), (19, 38), (38, 57)].

    A path is cyclic when its first point recurs at regular indices and the
    points in between repeat with that period (the paper's circle run ``k``
    times). Empty for other paths.
    """
    n = points.shape[0]
    again = np.flatnonzero(np.linalg.norm(points - points[0], axis=1) <= tol)
    if again.size < 2 or again[1] < 2:
        return []
    period = int(again[1])
    if not np.array_equal(again, np.arange(0, n, period)[: again.size]) or (n - 1) % period:
        return []
    if np.max(np.abs(points[period:] - points[:-period])) > tol:
        return []
    return [(int(a), int(a + period)) for a in range(0, n - 1, period)]


def minimise_displacement(
    robot: PlanarRobot,
    q: np.ndarray,
    targets: np.ndarray,
    q_init: np.ndarray,
    max_iterations: int = 100,
    tol: float = 1e-13,
    ties: list[tuple[int, int]] | tuple = (),
    turns: np.ndarray | None = None,
) -> tuple[np.ndarray, dict[str, float]]:
    """SQP on the self-motion manifold (see module docstring), ignoring joint limits.

    Args:
        ties: Via point pairs ``(a, b)`` whose joints must be equal (``q_a = q_b``):
            the ends of each loop of a cyclic path, so that the arm comes back to
            the same configuration after every loop (no drift).
        turns: (n_joints,) what each tie adds to the joints [rad]: ``q_b = q_a + turns``, whole turns
            (multiples of 2 pi) on continuous joints (a base joint that turns once per loop around the
            base comes back to the same pose one turn further), zeros elsewhere; None: zeros.

    Returns:
        ``(q, info)`` with ``nit`` and the final constraint violation.

    Raises:
        OptionsError: ``q``, ``targets`` or ``q_init`` of the wrong shape, or not finite,
            or ties that are not pairs of via point indices.
    """
    import scipy.sparse.linalg as spla

    q, targets = _check_q_targets(robot, q, targets)
    q_init = _check_q_init(robot, q_init)
    n, nj = q.shape
    ties = _check_ties(ties, n)
    max_iterations, tol = _check_count("max_iterations", max_iterations), _check_tol(tol)
    H = _laplacian(n, nj)
    T = _tie_matrix(ties, n, nj)
    shift = np.zeros(nj) if turns is None else np.asarray(turns, dtype=float).reshape(nj)
    # T x = q_a - q_b per tie and joint: held at -turns (no arithmetic at all without turns: the same bits).
    turned = bool(np.any(shift))
    tied = np.tile(shift, len(ties))
    g = np.zeros(n * nj)
    g[:nj] = -2.0 * q_init  # the first step is measured from q_init

    def displacement(x: np.ndarray) -> float:
        Q = x.reshape(n, nj)
        steps = np.diff(Q, axis=0, prepend=q_init[None])
        return float(np.sum(steps**2))

    def violation(x: np.ndarray) -> np.ndarray:
        return robot.fk_unchecked(x.reshape(n, nj)) - targets

    # A tied point b is on target when q_b = q_a is: its position rows would make
    # the KKT matrix singular, so only untied points carry position constraints.
    free = np.setdiff1d(np.arange(n), [b for _, b in ties])

    def all_violations(x: np.ndarray) -> np.ndarray:
        return np.concatenate([violation(x)[free].reshape(-1), T @ x + tied if turned else T @ x])

    x = q.reshape(-1).copy()
    mu = 10.0
    nit = 0
    kkt = _KKT(H, T, free, n, nj)
    for nit in range(1, max_iterations + 1):  # noqa: B007 - nit is reported after the loop
        c = all_violations(x)
        J = robot.jacobian_unchecked(x.reshape(n, nj))
        grad = H @ x + g
        K = kkt.matrix(J)
        rhs = -np.concatenate([grad, c])
        with warnings.catch_warnings():
            # Singular KKT (a via point where the arm is stretched): spsolve warns and returns NaN.
            warnings.simplefilter("ignore", spla.MatrixRankWarning)
            sol = spla.spsolve(K, rhs)
        if not np.all(np.isfinite(sol)):
            break
        dx, lam = sol[: n * nj], sol[n * nj :]
        mu = max(mu, 2.0 * float(np.max(np.abs(lam))) if lam.size else mu)
        step = _backtrack(
            lambda y, mu=mu: displacement(y) + mu * np.abs(all_violations(y)).sum(), x, dx, abs(dx @ grad)
        )
        x = x + step * dx
        if np.max(np.abs(step * dx)) < tol and np.max(np.abs(c)) < 1e-14:
            break
    Q = project_onto_targets(robot, x.reshape(n, nj), targets)
    for a, b in ties:  # the projection moves tied points identically (a whole turn is the same pose); remove rounding
        Q[b] = Q[a] + shift if turned else Q[a]
    return Q, {"nit": nit, "violation": float(np.max(np.abs(violation(Q.reshape(-1)))))}


def _displacement(q_init: np.ndarray, n: int, nj: int) -> Callable[[np.ndarray], tuple[float, np.ndarray]]:
    """SLSQP's objective: D_j of the flat joints ``x`` (n * nj,) and its exact gradient."""

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        Q = x.reshape(n, nj)
        steps = np.diff(Q, axis=0, prepend=q_init[None])
        grad = 2 * steps
        grad[:-1] -= 2 * steps[1:]
        return float(np.sum(steps**2)), grad.reshape(-1)

    return fun


def _on_target(
    robot: PlanarRobot, targets: np.ndarray, n: int, nj: int
) -> tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray], np.ndarray]]:
    """SLSQP's equalities ``fk(q_i) - t_i = 0`` (2n,) and their block-diagonal Jacobian (2n, n * nj)."""
    import scipy.sparse as sp

    def eq(x: np.ndarray) -> np.ndarray:
        return (robot.fk_unchecked(x.reshape(n, nj)) - targets).reshape(-1)

    def eq_jac(x: np.ndarray) -> np.ndarray:
        return sp.block_diag(list(robot.jacobian_unchecked(x.reshape(n, nj)))).toarray()

    return eq, eq_jac


def minimise_displacement_within_limits(
    robot: PlanarRobot,
    q: np.ndarray,
    targets: np.ndarray,
    q_init: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    ties: list[tuple[int, int]] | tuple = (),
    turns: np.ndarray | None = None,
) -> np.ndarray:
    """The same problem as :func:`minimise_displacement` with ``lower <= q_i <= upper``, by SciPy's SLSQP (exact gradients).

    Args:
        q: (n, n_joints) start [rad or m] (clipped into the limits); targets: (n, 2) [m];
        q_init: (n_joints,); lower, upper: (n_joints,) joint limits.
        ties, turns: As :func:`minimise_displacement`'s: ``q_b = q_a + turns`` for each tie ``(a, b)``
            (linear equalities; the tied point ``b`` carries no position equality of its own, which would
            repeat ``a``'s).

    Returns:
        (n, n_joints) inside the limits; the via points are on target to SLSQP's
        tolerance (:func:`project_onto_targets` finishes the job).
    """
    n, nj = q.shape
    fun = _displacement(q_init, n, nj)
    cons, cons_jac = _on_target(robot, targets, n, nj)
    constraints = [{"type": "eq", "fun": cons, "jac": cons_jac}]
    if ties:
        ties = _check_ties(ties, n)
        shift = np.zeros(nj) if turns is None else np.asarray(turns, dtype=float).reshape(nj)
        tied_rows = np.ones(2 * n, dtype=bool)
        for _, b in ties:
            tied_rows[2 * b : 2 * b + 2] = False
        T = _tie_matrix(ties, n, nj).toarray()
        offset = np.tile(shift, len(ties))
        constraints = [
            {"type": "eq", "fun": lambda x: cons(x)[tied_rows], "jac": lambda x: cons_jac(x)[tied_rows]},
            {"type": "eq", "fun": lambda x: T @ x + offset, "jac": lambda x: T},
        ]
    bounds = list(zip(np.tile(lower, n), np.tile(upper, n), strict=True))
    res = _slsqp(fun, np.clip(q, lower, upper), bounds, constraints, 300)
    out = np.clip(res.x.reshape(n, nj), lower, upper)
    for a, b in ties:  # exact (SLSQP holds linear equalities to rounding)
        out[b] = out[a] + shift
    return out


def _slsqp(fun: Any, q0: np.ndarray, bounds: list[Any], constraints: list[dict[str, Any]], maxiter: int) -> Any:
    """SciPy's SLSQP on D_j-like ``fun`` (value and gradient) from ``q0 (n, n_joints)`` flattened, with
    BLAS on one thread (see :mod:`planar_redundant._threads`); ``ftol`` near machine precision."""
    from scipy.optimize import minimize

    with single_blas_thread():
        return minimize(
            fun,
            q0.reshape(-1),
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=constraints,
            options={"maxiter": maxiter, "ftol": 1e-14},
        )


#: Slack [m] added to the clearance in the constrained smoothing, so that the final projection onto the targets keeps it.
CLEARANCE_SLACK = 1e-6
#: Largest problem (n * n_joints variables) solved with the clearance constraints by SLSQP (dense).
MAX_CONSTRAINED_VARIABLES = 1200


def minimise_displacement_clear(
    robot: PlanarRobot,
    q: np.ndarray,
    targets: np.ndarray,
    q_init: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    scene: object,
) -> tuple[np.ndarray, dict[str, object]]:
    """Least D_j with every via point on target, inside the limits and clear of the obstacles.

    The problem of :func:`minimise_displacement_within_limits` plus the inequalities
    ``d_p(q_i) >= c`` for every checked pair ``p`` of the scene (link-obstacle and
    self-collision) at every via point, by SciPy's SLSQP. The inequality Jacobian is
    block-diagonal by via point; its blocks come from forward differences of the
    batched distances. Larger problems (more than :data:`MAX_CONSTRAINED_VARIABLES`
    variables) take the unconstrained SQP instead, kept only if it stays clear.

    Args:
        q: (n, n_joints) clear start on target [rad or m]; targets: (n, 2) [m]; q_init: (n_joints,);
        lower, upper: (n_joints,) joint limits; scene: a :class:`~planar_redundant.obstacles.Scene`.

    Returns:
        ``(Q, info)``: (n, n_joints) and ``nit``, ``violation`` (largest position error [m]), ``solver``.
    """
    n, nj = q.shape
    c = scene.clearance + CLEARANCE_SLACK
    if n * nj > MAX_CONSTRAINED_VARIABLES:
        Q, info = minimise_displacement(robot, q, targets, q_init)
        return Q, {**info, "solver": "sqp (checked clear)"}
    # The clearance is constrained at every via point and at 1/4, 1/2 and 3/4 of the straight joint-space
    # move between consecutive ones (the motion between two via points stays in the box they span, since
    # its cubics are monotone): without the moves, least displacement can put consecutive via points on
    # either side of an obstacle. Only pairs near contact at the start are constraints (an active-set guess;
    # SLSQP's cost grows with their number); if the solution brings another inside the clearance, the
    # problem is solved again with every pair.
    a, b, w = _clearance_samples(n)
    start = (1 - w)[:, None] * q[a] + w[:, None] * q[b]
    near = scene.distances(start) < c + NEAR_PAIRS
    Q, nit, converged = _slsqp_clear(robot, scene, q, targets, q_init, lower, upper, c, near)
    after = (1 - w)[:, None] * Q[a] + w[:, None] * Q[b]
    if converged and scene.min_distance(after).min() < c - CLEARANCE_SLACK:
        Q, more, _ = _slsqp_clear(robot, scene, q, targets, q_init, lower, upper, c, np.ones_like(near))
        nit += more
    violation = float(np.max(np.abs(robot.fk_unchecked(Q) - targets)))
    return Q, {"nit": nit, "violation": violation, "solver": "slsqp (clearance constraints)"}


#: Pairs closer than the clearance plus this [m] at the start are the constraints of the first solve.
NEAR_PAIRS = 0.05
#: Fractions of the straight joint-space move between consecutive via points where the clearance is constrained.
MOVE_FRACTIONS = (0.25, 0.5, 0.75)


def _clearance_samples(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Constrained configurations ``(1 - w) Q[a] + w Q[b]``: the n via points, then the moves between them."""
    i = np.arange(n - 1)
    a = np.concatenate([np.arange(n), np.tile(i, len(MOVE_FRACTIONS))])
    b = np.concatenate([np.arange(n), np.tile(i + 1, len(MOVE_FRACTIONS))])
    w = np.concatenate([np.zeros(n), np.repeat(MOVE_FRACTIONS, n - 1)])
    return a, b, w


def _slsqp_clear(
    robot: PlanarRobot,
    scene: object,
    q: np.ndarray,
    targets: np.ndarray,
    q_init: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    c: float,
    near: np.ndarray,
) -> tuple[np.ndarray, int, bool]:
    """SLSQP of :func:`minimise_displacement_clear` with the pairs ``near`` (samples, pairs) as inequalities:
    ``(Q, iterations, converged)``. At most 100 iterations: from a start that collides (when no clear
    configuration was found) SLSQP rarely recovers, and each iteration costs a dense subproblem."""
    n, nj = q.shape
    h = 1e-7
    a, b, w = _clearance_samples(n)
    rows = np.flatnonzero(near.reshape(-1))
    sample = rows // near.shape[1]  # the constrained configuration of each row

    fun = _displacement(q_init, n, nj)
    eq, eq_jac = _on_target(robot, targets, n, nj)

    def configs(x: np.ndarray) -> np.ndarray:
        Q = x.reshape(n, nj)
        return (1 - w)[:, None] * Q[a] + w[:, None] * Q[b]

    def ineq(x: np.ndarray) -> np.ndarray:
        return (scene.distances(configs(x)) - c).reshape(-1)[rows]

    def ineq_jac(x: np.ndarray) -> np.ndarray:
        X = configs(x)
        trial = np.repeat(X[:, None, :], nj + 1, axis=1)
        trial[:, 1:, :] += h * np.eye(nj)
        d = scene.distances(trial)  # (samples, nj + 1, pairs)
        grads = np.swapaxes((d[:, 1:, :] - d[:, :1, :]) / h, 1, 2).reshape(-1, nj)[rows]  # (k, nj)
        J = np.zeros((rows.size, n * nj))
        r = np.arange(rows.size)
        for j in range(nj):
            np.add.at(J, (r, a[sample] * nj + j), (1 - w[sample]) * grads[:, j])
            np.add.at(J, (r, b[sample] * nj + j), w[sample] * grads[:, j])
        return J

    constraints = [{"type": "eq", "fun": eq, "jac": eq_jac}]
    if rows.size:
        constraints.append({"type": "ineq", "fun": ineq, "jac": ineq_jac})

    lo = [None if not np.isfinite(v) else float(v) for v in np.tile(lower, n)]
    hi = [None if not np.isfinite(v) else float(v) for v in np.tile(upper, n)]
    res = _slsqp(fun, np.clip(q, lower, upper), list(zip(lo, hi, strict=True)), constraints, 100)
    Q = project_onto_targets(robot, np.clip(res.x.reshape(n, nj), lower, upper), targets)
    return np.clip(Q, lower, upper), int(res.nit), bool(res.success)
