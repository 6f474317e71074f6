"""Batched banded solver for the spline system of paper §3.1.

The knot unknowns of one clamped quintic spline (velocity and acceleration at each
interior knot, ordered ``v_1, a_1, v_2, a_2, …``) satisfy a symmetric positive definite
block-tridiagonal system with 2×2 blocks, i.e. a band of half-width 3 (see
:mod:`dualarm_cli.trajectory.bspline`). A population of B such systems, one per interval
vector, is one block-diagonal matrix that is itself banded with the same half-width, so
the whole population is factored by one banded Cholesky whose loop runs over the rows,
each step vectorized over the individuals (LAPACK ``pbtf2``'s order of operations, written
out so that no BLAS kernel chooses the rounding). The factor is kept so the adjoint solve
of the gradient (same symmetric matrix) costs one more pair of substitutions.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from dualarm_cli.errors import DualarmError

HALF_BANDWIDTH = 3


class BandFactor(NamedTuple):
    """Upper banded Cholesky factor of B stacked systems of m 2×2 block rows.

    Attributes:
        cb: LAPACK upper band storage of the factor, shape (4, B · 2m).
        batch: B.
        blocks: m.
    """

    cb: np.ndarray
    batch: int
    blocks: int


def band_from_blocks(D: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Upper band storage (4, B · 2m) of the stacked block-tridiagonal matrices.

    Args:
        D: Diagonal blocks, shape (B, m, 2, 2), each symmetric.
        U: Super-diagonal blocks ``A[i, i+1]``, shape (B, m − 1, 2, 2).
    """
    B, m = D.shape[:2]
    ab = np.zeros((HALF_BANDWIDTH + 1, B, m, 2))
    ab[3, :, :, 0], ab[3, :, :, 1] = D[:, :, 0, 0], D[:, :, 1, 1]
    ab[2, :, :, 1] = D[:, :, 0, 1]
    ab[2, :, 1:, 0] = U[:, :, 1, 0]
    ab[1, :, 1:, 0], ab[1, :, 1:, 1] = U[:, :, 0, 0], U[:, :, 1, 1]
    ab[0, :, 1:, 1] = U[:, :, 0, 1]
    return ab.reshape(HALF_BANDWIDTH + 1, B * m * 2)


def factor(D: np.ndarray, U: np.ndarray) -> BandFactor:
    """Factors the batch of SPD block-tridiagonal matrices by a banded Cholesky ``A = UᵀU``.

    The column loop of LAPACK's unblocked ``pbtf2`` in NumPy, vectorized over the batch:
    each entry's sum is taken in increasing row order, so the factor has the same bits on
    every CPU (LAPACK's version goes through BLAS kernels that round per CPU type).

    Args:
        D: Diagonal blocks, shape (B, m, 2, 2).
        U: Super-diagonal blocks, shape (B, m − 1, 2, 2).

    Raises:
        DualarmError: if a matrix is not positive definite (cannot happen for intervals > 0).
    """
    B, m = D.shape[:2]
    n, kd = 2 * m, HALF_BANDWIDTH
    ab = band_from_blocks(D, U).reshape(kd + 1, B, n)
    cb = np.zeros_like(ab)  # cb[kd + i − j, :, j] = U[i, j] for j − kd ≤ i ≤ j
    for j in range(n):
        s = ab[kd, :, j].copy()
        for k in range(max(0, j - kd), j):
            s -= cb[kd + k - j, :, j] * cb[kd + k - j, :, j]
        if not np.all(s > 0):
            raise DualarmError(
                f"spline system is not positive definite (pivot {j + 1} of {n} is not > 0)"
            )
        cb[kd, :, j] = np.sqrt(s)
        for i in range(j + 1, min(j + kd + 1, n)):
            t = ab[kd + j - i, :, i].copy()
            for k in range(max(0, i - kd), j):
                t -= cb[kd + k - j, :, j] * cb[kd + k - i, :, i]
            cb[kd + j - i, :, i] = t / cb[kd, :, j]
    return BandFactor(cb.reshape(kd + 1, B * n), B, m)


def solve(f: BandFactor, rhs: np.ndarray) -> np.ndarray:
    """Solves ``A y = rhs`` for every member with the factor of :func:`factor`.

    Forward substitution with Uᵀ, then back substitution with U, each sum in a fixed
    order (the same bits on every CPU).

    Args:
        f: Factor of the B stacked matrices.
        rhs: Right-hand sides, shape (B, m, 2, J); the J columns share the matrix.

    Returns:
        y, shape (B, m, 2, J).
    """
    shape = rhs.shape
    B, n, kd = f.batch, 2 * f.blocks, HALF_BANDWIDTH
    cb = f.cb.reshape(kd + 1, B, n)[..., None]  # (kd + 1, B, n, 1): broadcasts over J
    y = np.array(rhs, float).reshape(B, n, -1)
    for i in range(n):
        for k in range(max(0, i - kd), i):
            y[:, i] -= cb[kd + k - i, :, i] * y[:, k]
        y[:, i] /= cb[kd, :, i]
    for i in reversed(range(n)):
        for k in range(i + 1, min(i + kd + 1, n)):
            y[:, i] -= cb[kd + i - k, :, k] * y[:, k]
        y[:, i] /= cb[kd, :, i]
    return y.reshape(shape)
