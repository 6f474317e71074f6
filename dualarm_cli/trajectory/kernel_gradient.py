"""Compiled exact gradient of the eq (9) fitness, one loop per interval vector.

The adjoint computation of :mod:`.adjoint` (the NumPy reference; the derivation is there)
fused into one pass per individual with the knot system and its factor of :mod:`.kernel`:
solve for the knot unknowns, then per piece and joint the penalties' partials with
respect to the piece vector ``u = (q_i, q_i+1, v_i, v_i+1, a_i, a_i+1)`` and to ``h_i``,
the envelope term ``uᵀ K′(h_i) u`` of the jerk integral, one more solve with the same
factor for the adjoint ``λ = K⁻¹ ∂P/∂y``, and ``df/dh_i``. Compiled by
:func:`dualarm_cli.runtime.jit.kernel`; :mod:`.kernel_api` imports this module on the first
gradient.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import kernel
from dualarm_cli.trajectory import kernel as _k
from dualarm_cli.trajectory.kernel_api import (
    AMAX,
    VMAX,
    W_ACCELERATION,
    W_JERK,
    W_TIME,
    W_VELOCITY,
)

#: Power of h in each Hermite coordinate (q, q, v, v, a, a), as bspline.POWERS.
_POWERS = (0, 0, 1, 1, 2, 2)
#: Coordinates of dKu's columns: left knot (v, a), right knot (v, a).
_DKU_COORDS = (2, 4, 3, 5)


@kernel
def _penalty_partials(u, hp, dhp, basis, limit, weight, gb, dP_du):  # pragma: no cover
    """Adds ``weight ·`` ∂P/∂u (6,) of one piece and joint to ``dP_du`` and returns
    ``weight ·`` ∂P/∂h (explicit part), for P = Σ_k max(|x_k| − limit, 0)² with
    ``x_k = Σ_m u_m hp_m basis[m, k]``; ``hp``, ``dhp`` (6,) are h^e and e h^(e − 1) of the
    derivative's exponents e, ``gb`` (6,) scratch."""
    gb[:] = 0.0
    for k in range(basis.shape[1]):
        x = 0.0
        for m in range(6):
            x += u[m] * hp[m] * basis[m, k]
        excess = abs(x) - limit
        if excess > 0.0:
            g = 2.0 * excess * (1.0 if x > 0 else -1.0)
            for m in range(6):
                gb[m] += g * basis[m, k]
    dh = 0.0
    for m in range(6):
        dP_du[m] += weight * gb[m] * hp[m]
        dh += gb[m] * u[m] * dhp[m]
    return weight * dh


@kernel
def _powers(hi, order, hp, dhp):  # pragma: no cover
    """h^e and e h^(e − 1) for e = POWERS − order, by multiplication (no pow calls)."""
    inv = 1.0 / hi
    for m in range(6):
        e = _POWERS[m] - order
        p = 1.0
        for _ in range(abs(e)):
            p = p * (hi if e > 0 else inv)
        hp[m] = p
        dhp[m] = e * p * inv


@kernel
def _value_gradient_rows(h, q, tables, scalars, program, grad):  # pragma: no cover
    """df/dh (B, n) [1/s] of every row of ``h`` (B, n) into ``grad``; arguments as
    :func:`.kernel._fitness_rows` (the rows' intervals must be finite and > 0)."""
    B, n = h.shape
    J = q.shape[1]
    K = (tables.shape[1] - 9) // 2
    K1 = tables[:, :6]
    bv, ba = tables[:, 6 : 6 + K], tables[:, 6 + K : 6 + 2 * K]
    vmax, amax = scalars[VMAX], scalars[AMAX]
    w_t, w_j = scalars[W_TIME], scalars[W_JERK]
    w_v, w_a = scalars[W_VELOCITY], scalars[W_ACCELERATION]
    N = 2 * (n - 1)
    inv_h = np.empty((4, n))
    ab = np.empty((4, N))
    dinv = np.empty(N)
    y = np.empty((N, J))
    lam = np.empty((N, J))
    dKu = np.empty((n, J, 4))  # K′u at the left (v, a) and right (v, a) coordinates
    dK = np.empty((6, 6))
    ip = np.empty(7)
    u = np.empty(6)
    dP_du = np.empty(6)
    hv, dhv, hacc, dhacc, gb = np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    stack = np.empty(program.shape[0] + 1)
    for b in range(B):
        hb = h[b]
        _k._assemble(hb, q, K1, inv_h, ab, y)
        if not _k._cholesky(ab, dinv):
            grad[b, :] = np.nan
            continue
        _k._solve(ab, dinv, y)
        t_f = _k._pairwise_sum(hb, program, stack)
        lam[:, :] = 0.0
        for i in range(n):
            hi = hb[i]
            _powers(hi, 1, hv, dhv)
            _powers(hi, 2, hacc, dhacc)
            inv = inv_h[0, i]
            ip[0] = 1.0
            for t in range(1, 7):
                ip[t] = ip[t - 1] * inv  # h^−t
            for m in range(6):
                for c in range(6):
                    e = _POWERS[m] + _POWERS[c] - 5  # −5 … −1
                    dK[m, c] = K1[m, c] * e * ip[1 - e]  # K1 e h^(e − 1)
            dS2 = 0.0
            dP_dh = 0.0
            for j in range(J):
                u[0], u[1] = q[i, j], q[i + 1, j]
                u[2] = y[2 * i - 2, j] if i > 0 else 0.0
                u[4] = y[2 * i - 1, j] if i > 0 else 0.0
                u[3] = y[2 * i, j] if i < n - 1 else 0.0
                u[5] = y[2 * i + 1, j] if i < n - 1 else 0.0
                dP_du[:] = 0.0
                dP_dh += _penalty_partials(u, hv, dhv, bv, vmax, w_v, gb, dP_du)
                dP_dh += _penalty_partials(u, hacc, dhacc, ba, amax, w_a, gb, dP_du)
                for t in range(4):
                    m = _DKU_COORDS[t]
                    acc = 0.0
                    for c in range(6):
                        acc += dK[m, c] * u[c]
                    dKu[i, j, t] = acc
                for m in range(6):
                    acc = 0.0
                    for c in range(6):
                        acc += dK[m, c] * u[c]
                    dS2 += u[m] * acc
                # ∂P/∂y: the right knot's (v, a) of piece i − 1 plus the left knot's of piece i.
                if i > 0:
                    lam[2 * i - 2, j] += dP_du[2]
                    lam[2 * i - 1, j] += dP_du[4]
                if i < n - 1:
                    lam[2 * i, j] += dP_du[3]
                    lam[2 * i + 1, j] += dP_du[5]
            grad[b, i] = 2.0 * w_t * t_f + w_j * dS2 + dP_dh
        _k._solve(ab, dinv, lam)  # the matrix is symmetric: the adjoint uses the same factor
        for i in range(n):
            adj = 0.0
            for j in range(J):
                if i > 0:
                    adj += lam[2 * i - 2, j] * dKu[i, j, 0] + lam[2 * i - 1, j] * dKu[i, j, 1]
                if i < n - 1:
                    adj += lam[2 * i, j] * dKu[i, j, 2] + lam[2 * i + 1, j] * dKu[i, j, 3]
            grad[b, i] -= adj
