"""The knot system of the compiled fitness: assembly, banded Cholesky and solve (§3.1).

Plain Python compiled by :func:`dualarm_cli.runtime.jit.kernel` (the plain functions stay
at ``.py_func``). One interval vector's clamped quintic spline has the knot velocities and
accelerations as unknowns (``v_1, a_1, v_2, a_2, …``): a symmetric positive definite
block-tridiagonal system with 2×2 blocks, i.e. a band of half-width 3, assembled from the
unit-piece jerk stiffness as :func:`.bspline.assemble` does, factored ``A = Uᵀ U`` with the
arithmetic of LAPACK ``pbtf2`` and solved with that of ``tbsv``. Each element gets the
operations of those routines in their order, so the fitness is the same to the last bit
whichever way the loops below are arranged. Band storage is LAPACK's upper:
``ab[3 + i − j, j] = A[i, j]``.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import kernel


@kernel
def _stiffness(K1):  # pragma: no cover
    """The unit-piece stiffness entries the knot system uses, by Hermite coordinate
    (2, 4: left knot v, a; 3, 5: right knot v, a; 0: value)."""
    return (
        K1[3, 3], K1[3, 5], K1[5, 5], K1[2, 2], K1[2, 4], K1[4, 4],
        K1[2, 3], K1[2, 5], K1[4, 3], K1[4, 5], K1[3, 0], K1[2, 0], K1[5, 0], K1[4, 0],
    )  # fmt: skip


@kernel
def _assemble(hb, q, K1, inv_h, ab, y):  # pragma: no cover
    """Band (4, N) and right-hand sides (N, J) of the knot system, as :func:`.bspline.assemble`.

    Knot i + 1 (unknowns 2i, 2i + 1: v, a) gets piece i's right-knot entries and piece
    i + 1's left-knot ones; piece i couples knots i and i + 1. ``inv_h[k − 1]`` = h^−k.
    """
    n = hb.shape[0]
    J = q.shape[1]
    k33, k35, k55, k22, k24, k44, k23, k25, k43, k45, k30, k20, k50, k40 = _stiffness(K1)
    for i in range(n):
        inv_h[0, i] = 1.0 / hb[i]
        inv_h[1, i] = inv_h[0, i] * inv_h[0, i]
        inv_h[2, i] = inv_h[1, i] * inv_h[0, i]
        inv_h[3, i] = inv_h[2, i] * inv_h[0, i]
    for i in range(n - 1):
        r, c = 2 * i, 2 * i + 1
        ab[3, r] = k33 * inv_h[2, i] + k22 * inv_h[2, i + 1]
        ab[2, c] = k35 * inv_h[1, i] + k24 * inv_h[1, i + 1]
        ab[3, c] = k55 * inv_h[0, i] + k44 * inv_h[0, i + 1]
        if i > 0:
            ab[1, r] = k23 * inv_h[2, i]
            ab[0, c] = k25 * inv_h[1, i]
            ab[2, r] = k43 * inv_h[1, i]
            ab[1, c] = k45 * inv_h[0, i]
        else:
            ab[1, r] = ab[2, r] = ab[0, c] = ab[1, c] = 0.0
        ab[0, r] = 0.0  # knots i − 1 and i + 1 share no piece
        for j in range(J):
            d0 = q[i, j] - q[i + 1, j]
            d1 = q[i + 1, j] - q[i + 2, j]
            y[r, j] = -(k30 * inv_h[3, i] * d0 + k20 * inv_h[3, i + 1] * d1)
            y[c, j] = -(k50 * inv_h[2, i] * d0 + k40 * inv_h[2, i + 1] * d1)


@kernel
def _cholesky(ab, dinv):  # pragma: no cover
    """In-place upper banded Cholesky; False if not positive definite.

    The arithmetic of LAPACK ``pbtf2`` (take the pivot's root, scale the row by 1/u_jj,
    rank-1 update of the trailing band), written out for the half-bandwidth 3 of this
    system so that the row stays in registers: every element gets the same operations
    in the same order as in the general loop kept for the last three columns.
    ``dinv`` (N,) receives 1/u_jj, so the solves multiply instead of divide (a division
    is the slowest link of their dependency chains).
    """
    N = ab.shape[1]
    for jj in range(N):
        ajj = ab[3, jj]
        if not ajj > 0.0:
            return False
        ajj = np.sqrt(ajj)
        ab[3, jj] = ajj
        rinv = 1.0 / ajj
        dinv[jj] = rinv
        if jj + 3 < N:
            u1 = ab[2, jj + 1] * rinv
            u2 = ab[1, jj + 2] * rinv
            u3 = ab[0, jj + 3] * rinv
            ab[2, jj + 1] = u1
            ab[1, jj + 2] = u2
            ab[0, jj + 3] = u3
            ab[3, jj + 1] -= u1 * u1
            ab[2, jj + 2] -= u2 * u1
            ab[1, jj + 3] -= u3 * u1
            ab[3, jj + 2] -= u2 * u2
            ab[2, jj + 3] -= u3 * u2
            ab[3, jj + 3] -= u3 * u3
        else:
            kn = N - 1 - jj
            for t in range(1, kn + 1):
                ab[3 - t, jj + t] *= rinv
            for t in range(1, kn + 1):
                ut = ab[3 - t, jj + t]
                for s in range(t, kn + 1):
                    ab[3 + t - s, jj + s] -= ab[3 - s, jj + s] * ut
    return True


@kernel
def _solve(ab, dinv, y):  # pragma: no cover
    """``Uᵀ U x = y`` in place for every column of y (N, J).

    The operations of LAPACK ``tbsv`` per element in its order, arranged so that each
    new unknown is computed from the last three, which stay in registers: forward,
    ``x_k = (y_k − u_{k−3,k} x_{k−3} − u_{k−2,k} x_{k−2} − u_{k−1,k} x_{k−1}) / u_kk``;
    backward, ``x_k = (z_k − x_{k+3} u_{k,k+3} − x_{k+2} u_{k,k+2} − x_{k+1} u_{k,k+1})
    / u_kk`` (tbsv subtracts the same products from x_k in this order as it sweeps
    back). The chain from one unknown to the next is a multiply, a subtract and a
    multiply; three columns go side by side so that their chains overlap.
    """
    N, J = y.shape
    for j in range(J):  # the first three unknowns
        for jj in range(min(3, N)):
            acc = y[jj, j]
            for ii in range(0, jj):
                acc -= ab[3 + ii - jj, jj] * y[ii, j]
            y[jj, j] = acc * dinv[jj]
    if N > 3:
        for j0 in range(0, J, 3):
            _forward3(ab, dinv, y, j0, min(j0 + 1, J - 1), min(j0 + 2, J - 1))
    for j in range(J):  # the last three unknowns
        for ii in range(N - 1, max(N - 4, -1), -1):
            acc = y[ii, j]
            for jj in range(N - 1, ii, -1):
                acc -= y[jj, j] * ab[3 + ii - jj, jj]
            y[ii, j] = acc * dinv[ii]
    if N > 3:
        for j0 in range(0, J, 3):
            _backward3(ab, dinv, y, j0, min(j0 + 1, J - 1), min(j0 + 2, J - 1))


@kernel
def _forward3(ab, dinv, y, ja, jb, jc):  # pragma: no cover
    """Forward sweep from unknown 3 on for columns ja, jb, jc (repeated when J is not a
    multiple of 3: each column reads its inputs before any is written, so a repeat
    writes the same values)."""
    N = y.shape[0]
    a3, a2, a1 = y[0, ja], y[1, ja], y[2, ja]
    b3, b2, b1 = y[0, jb], y[1, jb], y[2, jb]
    c3, c2, c1 = y[0, jc], y[1, jc], y[2, jc]
    for jj in range(3, N):
        u0, u1, u2, d = ab[0, jj], ab[1, jj], ab[2, jj], dinv[jj]
        ya, yb, yc = y[jj, ja], y[jj, jb], y[jj, jc]
        ya -= u0 * a3
        yb -= u0 * b3
        yc -= u0 * c3
        ya -= u1 * a2
        yb -= u1 * b2
        yc -= u1 * c2
        ya -= u2 * a1
        yb -= u2 * b1
        yc -= u2 * c1
        a3, a2, a1 = a2, a1, ya * d
        b3, b2, b1 = b2, b1, yb * d
        c3, c2, c1 = c2, c1, yc * d
        y[jj, ja], y[jj, jb], y[jj, jc] = a1, b1, c1


@kernel
def _backward3(ab, dinv, y, ja, jb, jc):  # pragma: no cover
    """Backward sweep below the last three unknowns for columns ja, jb, jc."""
    N = y.shape[0]
    a1, a2, a3 = y[N - 3, ja], y[N - 2, ja], y[N - 1, ja]
    b1, b2, b3 = y[N - 3, jb], y[N - 2, jb], y[N - 1, jb]
    c1, c2, c3 = y[N - 3, jc], y[N - 2, jc], y[N - 1, jc]
    for ii in range(N - 4, -1, -1):
        u0, u1, u2, d = ab[0, ii + 3], ab[1, ii + 2], ab[2, ii + 1], dinv[ii]
        ya, yb, yc = y[ii, ja], y[ii, jb], y[ii, jc]
        ya -= a3 * u0
        yb -= b3 * u0
        yc -= c3 * u0
        ya -= a2 * u1
        yb -= b2 * u1
        yc -= c2 * u1
        ya -= a1 * u2
        yb -= b1 * u2
        yc -= c1 * u2
        a3, a2, a1 = a2, a1, ya * d
        b3, b2, b1 = b2, b1, yb * d
        c3, c2, c1 = c2, c1, yc * d
        y[ii, ja], y[ii, jb], y[ii, jc] = a1, b1, c1
