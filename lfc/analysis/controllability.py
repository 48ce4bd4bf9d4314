"""Controllability of a linear model: the Kalman rank test and the PBH test.

:func:`controllability_rank` is the Kalman rank of [B, AB, ..., A^(n-1)B] (computed on the
orthonormalised Krylov sequence, which is numerically robust), and
:func:`uncontrollable_modes` the PBH test: eigenvalues λ of A with rank [A − λI, B] < n.
Note that rank(A) says nothing about controllability.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .._validation import state_space_matrices

__all__ = ["controllability_rank", "uncontrollable_modes"]


def controllability_rank(A, B, rtol: float = 1e-9) -> int:
    """Rank of the controllability matrix [B, AB, …, A^(n−1)B] (Kalman test, eq. 3.12).

    The Krylov sequence is built block by block, each block orthogonalised against the
    previous ones and normalised, so badly scaled A (time constants 0.06 s next to
    2π·T_ij) does not swamp the rank decision. The rank is the dimension of the final
    subspace: a new direction is kept when its norm after projection exceeds ``rtol``
    times its norm before.

    Parameters
    ----------
    A : array_like (n, n)
    B : array_like (n, m) or (n,)
    rtol : float
        Relative threshold for a new direction.

    Returns
    -------
    int
        Dimension of the controllable subspace, n when (A, B) is controllable.
    """
    A, B = state_space_matrices("controllability_rank", A, B)
    n = A.shape[0]
    basis = np.zeros((n, 0))
    block = B
    for _ in range(n):
        new = []
        for v in block.T:
            norm0 = np.linalg.norm(v)
            if norm0 == 0:
                continue
            w = v - basis @ (basis.T @ v)
            w = w - basis @ (basis.T @ w)              # re-orthogonalise (Gram-Schmidt twice)
            if np.linalg.norm(w) > rtol * norm0:
                w = w / np.linalg.norm(w)
                basis = np.column_stack([basis, w])
                new.append(w)
        if not new or basis.shape[1] == n:
            break
        block = A @ np.column_stack(new)               # next Krylov block A^k B
    return int(basis.shape[1])


def uncontrollable_modes(A, B, rtol: float = 1e-9) -> np.ndarray:
    """Eigenvalues λ of A failing the PBH test, rank [A − λI, B] < n.

    Parameters
    ----------
    A : array_like (n, n)
    B : array_like (n, m) or (n,)
    rtol : float
        A singular value of [A − λI, B] below ``rtol`` times the largest counts as zero.

    Returns
    -------
    ndarray
        The uncontrollable eigenvalues (complex), empty when (A, B) is controllable.
    """
    A, B = state_space_matrices("uncontrollable_modes", A, B)
    n = A.shape[0]
    out = []
    for lam in np.linalg.eigvals(A):
        M = np.hstack([A - lam * np.eye(n), B.astype(complex)])
        s = scipy.linalg.svdvals(M)
        if s[n - 1] < rtol * max(s[0], 1.0):                # PBH: rank < n
            out.append(lam)
    return np.array(out, dtype=complex)
