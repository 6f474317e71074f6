"""The knot systems of several interval vectors assembled and factored side by side (§3.1).

One vector's banded Cholesky (:mod:`.kernel_band`) is a chain: each pivot waits for the
square root and the reciprocal of the one before, so a single vector leaves the
floating-point units mostly idle. The GA evaluates whole populations, whose systems are
independent: here ``LANES`` of them are stored interleaved (the lane is the last axis)
and every loop runs over the lanes innermost, so that the processor overlaps their
chains. The triangular solves stay per vector (:func:`.kernel_band._solve` on one
lane's view): with three right-hand sides side by side they overlap well enough already.

Each element gets exactly the operations of :mod:`.kernel_band` (LAPACK ``pbtf2``) in
their order; only independent lanes are computed together, so the fitness is the same to
the last bit whichever path computed it. Band storage per lane is LAPACK's upper:
``ab[3 + i − j, j, lane] = A[i, j]``.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import kernel
from dualarm_cli.trajectory.kernel_band import _stiffness

#: Interval vectors per group.
LANES = 8


@kernel
def _assemble_lanes(hl, q, K1, inv_h, ab, y):  # pragma: no cover
    """Band (4, N, L) and right-hand sides (N, J, L) of L knot systems.

    ``hl`` (n, L) holds one interval vector per lane; ``inv_h[k − 1, i, lane]`` = h^−k.
    The arithmetic of :func:`.kernel_band._assemble`, lane by lane.
    """
    n, L = hl.shape
    J = q.shape[1]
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
                y[r, j, s] = -(k30 * inv_h[3, i, s] * d0 + k20 * inv_h[3, i + 1, s] * d1)
                y[c, j, s] = -(k50 * inv_h[2, i, s] * d0 + k40 * inv_h[2, i + 1, s] * d1)


@kernel
def _cholesky_lanes(ab, dinv, bad):  # pragma: no cover
    """In-place upper banded Cholesky of every lane, as :func:`.kernel_band._cholesky`.

    ``bad[lane]`` is set to 1.0 for a system that is not positive definite (a pivot not
    > 0); that lane's factors are then meaningless, the others are unaffected. A pivot
    that is not > 0 is replaced by 1 before its root, so no lane divides by zero.
    """
    _, N, L = ab.shape
    bad[:] = 0.0
    for jj in range(N):
        for s in range(L):
            ajj = ab[3, jj, s]
            if not ajj > 0.0:
                bad[s] = 1.0
                ajj = 1.0
            ajj = np.sqrt(ajj)
            ab[3, jj, s] = ajj
            dinv[jj, s] = 1.0 / ajj
        if jj + 3 < N:
            for s in range(L):
                rinv = dinv[jj, s]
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
        else:
            kn = N - 1 - jj
            for t in range(1, kn + 1):
                for s in range(L):
                    ab[3 - t, jj + t, s] *= dinv[jj, s]
            for t in range(1, kn + 1):
                for u in range(t, kn + 1):
                    for s in range(L):
                        ab[3 + t - u, jj + u, s] -= ab[3 - u, jj + u, s] * ab[3 - t, jj + t, s]
