"""The knot systems of many interval vectors solved side by side (paper §3.1).

One vector's knot system (:mod:`.kernel_band`) is a chain: each pivot of the banded
Cholesky waits for the square root and the reciprocal of the one before, each unknown of
the solves for the last three, so one vector leaves the floating-point units mostly idle.
The GA evaluates whole populations, whose systems are independent: here up to ``LANES``
of them are stored interleaved (the lane is the last, contiguous axis) and every loop
runs over the lanes innermost, so that the chains of different lanes overlap. The solves
compile to vector instructions; the factorization's loop, with its many accesses into one
band array that the compiler cannot prove disjoint, stays scalar code (numba's
``inspect_asm``), whose out-of-order execution still overlaps the independent lanes.

Each element gets exactly the operations of :mod:`.kernel_band` (LAPACK ``pbtf2`` and
``tbsv``) in their order; only independent lanes are computed together, so the fitness
is the same to the last bit whichever path computed it (tested). Band storage per lane is
LAPACK's upper: ``ab[3 + i − j, j, lane] = A[i, j]``, with :data:`PAD` zero columns
after the last; the right-hand sides have :data:`PAD` zero rows before the first unknown
and after the last (unknown k at row k + PAD). With the band's out-of-matrix entries zero
too, the first and last three unknowns and pivots take the general step's formula: the
missing terms are ``− 0 · 0``, which leaves every value as it is, and one loop serves all.
The kernels are compiled with NumPy's error model
(:func:`dualarm_cli.runtime.jit.lane_kernel`): a lane never divides by zero, since a
pivot that is not > 0 is replaced by 1 and its lane marked bad.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import lane_kernel
from dualarm_cli.trajectory.kernel_band import _stiffness

#: Interval vectors per group at most (a GA population of 30 is one group).
LANES = 32
#: Zero columns after the band, zero rows around the unknowns: the half-bandwidth.
PAD = 3


@lane_kernel
def _assemble_lanes(hl, q, K1, inv_h, ab, y):  # pragma: no cover
    """Band (4, N + PAD, L) and right-hand sides (N + 2 PAD, J, L) of L knot systems.

    ``hl`` (n, L) holds one interval vector per lane; ``inv_h[k − 1, i, lane]`` = h^−k;
    N = 2 (n − 1). The arithmetic of :func:`.kernel_band._assemble`, lane by lane; the
    padding is zeroed here, every time (a bad lane of the last group may have left NaN).
    """
    n, L = hl.shape
    J = q.shape[1]
    N = 2 * (n - 1)
    ab[:, N:, :] = 0.0
    y[:PAD] = 0.0
    y[N + PAD :] = 0.0
    k33, k35, k55, k22, k24, k44, k23, k25, k43, k45, k30, k20, k50, k40 = _stiffness(K1)
    for i in range(n):
        for s in range(L):
            x = 1.0 / hl[i, s]
            x2 = x * x
            x3 = x2 * x
            inv_h[0, i, s], inv_h[1, i, s], inv_h[2, i, s], inv_h[3, i, s] = x, x2, x3, x3 * x
    for i in range(n - 1):
        r, c = 2 * i, 2 * i + 1
        for s in range(L):
            ab[3, r, s] = k33 * inv_h[2, i, s] + k22 * inv_h[2, i + 1, s]
            ab[2, c, s] = k35 * inv_h[1, i, s] + k24 * inv_h[1, i + 1, s]
            ab[3, c, s] = k55 * inv_h[0, i, s] + k44 * inv_h[0, i + 1, s]
            ab[0, r, s] = 0.0  # knots i − 1 and i + 1 share no piece
        if i > 0:
            for s in range(L):
                ab[1, r, s] = k23 * inv_h[2, i, s]
                ab[0, c, s] = k25 * inv_h[1, i, s]
                ab[2, r, s] = k43 * inv_h[1, i, s]
                ab[1, c, s] = k45 * inv_h[0, i, s]
        else:
            for s in range(L):
                ab[1, r, s] = ab[2, r, s] = ab[0, c, s] = ab[1, c, s] = 0.0
        for j in range(J):
            d0 = q[i, j] - q[i + 1, j]
            d1 = q[i + 1, j] - q[i + 2, j]
            for s in range(L):
                y[r + PAD, j, s] = -(k30 * inv_h[3, i, s] * d0 + k20 * inv_h[3, i + 1, s] * d1)
                y[c + PAD, j, s] = -(k50 * inv_h[2, i, s] * d0 + k40 * inv_h[2, i + 1, s] * d1)


@lane_kernel
def _cholesky_lanes(ab, dinv, bad):  # pragma: no cover
    """In-place upper banded Cholesky of every lane, as :func:`.kernel_band._cholesky`.

    ``bad[lane]`` (set by the caller: 0.0, or 1.0 for a lane already known bad) becomes
    1.0 for a system that is not positive definite (a pivot not > 0), whose pivot is then
    replaced by 1: that lane's factors are meaningless, the others are unaffected. The
    updates of the last three pivots reach only the zero padding columns, which they leave
    zero.
    """
    N, L = dinv.shape
    for jj in range(N):
        for s in range(L):
            ajj = ab[3, jj, s]
            ok = ajj > 0.0  # selects, not branches
            bad[s] = bad[s] if ok else 1.0
            ajj = np.sqrt(ajj if ok else 1.0)
            rinv = 1.0 / ajj
            ab[3, jj, s] = ajj
            dinv[jj, s] = rinv
            u1 = ab[2, jj + 1, s] * rinv
            u2 = ab[1, jj + 2, s] * rinv
            u3 = ab[0, jj + 3, s] * rinv
            ab[2, jj + 1, s] = u1
            ab[1, jj + 2, s] = u2
            ab[0, jj + 3, s] = u3
            ab[3, jj + 1, s] -= u1 * u1
            ab[2, jj + 2, s] -= u2 * u1
            ab[1, jj + 3, s] -= u3 * u1
            ab[3, jj + 2, s] -= u2 * u2
            ab[2, jj + 3, s] -= u3 * u2
            ab[3, jj + 3, s] -= u3 * u3


@lane_kernel
def _solve_lanes(ab, dinv, y):  # pragma: no cover
    """``Uᵀ U x = y`` in place for every column and lane of y (N + 2 PAD, J, L).

    Per element the operations of :func:`.kernel_band._solve` in its order: forward,
    ``x_k = (((y_k − u_{k−3,k} x_{k−3}) − u_{k−2,k} x_{k−2}) − u_{k−1,k} x_{k−1}) / u_kk``,
    backward its mirror image; the terms outside the matrix are zero times zero.
    """
    N, L = dinv.shape
    J = y.shape[1]
    for k in range(N):  # unknown k at row k + PAD
        for j in range(J):
            for s in range(L):
                x = y[k + 3, j, s] - ab[0, k, s] * y[k, j, s]
                x = x - ab[1, k, s] * y[k + 1, j, s]
                y[k + 3, j, s] = (x - ab[2, k, s] * y[k + 2, j, s]) * dinv[k, s]
    for k in range(N - 1, -1, -1):
        for j in range(J):
            for s in range(L):
                x = y[k + 3, j, s] - y[k + 6, j, s] * ab[0, k + 3, s]
                x = x - y[k + 5, j, s] * ab[1, k + 2, s]
                y[k + 3, j, s] = (x - y[k + 4, j, s] * ab[2, k + 1, s]) * dinv[k, s]
