"""The smoothing stage's KKT matrix (planar_redundant.planning.smooth._KKT) is scipy's bmat of the same blocks, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from planar_redundant.planning import smooth


def bmat_kkt(H: sp.csr_matrix, T: sp.csr_matrix, free: np.ndarray, J: np.ndarray, n: int) -> sp.csc_matrix:
    """The construction the stage used before (block_diag, kron selection, vstack, bmat)."""
    S = sp.kron(sp.identity(n, format="csr")[free], sp.identity(2), format="csr")
    C = sp.vstack([S @ sp.block_diag(list(J), format="csr"), T], format="csr")
    return sp.bmat([[H, C.T], [C, None]], format="csc")


@pytest.mark.parametrize(("n", "nj", "ties"), [(20, 3, []), (5, 10, []), (19, 3, [(0, 6), (6, 12), (12, 18)]), (1, 2, [])])
def test_the_kkt_matrix_is_bmats_bit_for_bit(n: int, nj: int, ties: list[tuple[int, int]]) -> None:
    rng = np.random.default_rng(n * nj)
    H = smooth._laplacian(n, nj)
    ties3 = smooth._check_ties(ties, n)
    T = smooth._tie_matrix(ties3, n, nj)
    free = np.setdiff1d(np.arange(n), [b for _, b in ties3])
    kkt = smooth._KKT(H, T, free, n, nj)
    for trial in range(5):
        J = rng.standard_normal((n, 2, nj))
        if trial >= 2:  # exact zeros (a prismatic joint's row, an axis through the tip): not stored by block_diag
            J[rng.random(J.shape) < 0.3] = 0.0
        ours, theirs = kkt.matrix(J), bmat_kkt(H, T, free, J, n)
        assert ours.shape == theirs.shape
        assert np.array_equal(ours.indptr, theirs.indptr) and np.array_equal(ours.indices, theirs.indices)
        assert np.array_equal(ours.data, theirs.data)
        if trial < 2:  # (with zeros the matrix may be singular: spsolve's NaN either way)
            rhs = rng.standard_normal(ours.shape[0])
            assert np.array_equal(spla.spsolve(ours, rhs), spla.spsolve(theirs, rhs))
