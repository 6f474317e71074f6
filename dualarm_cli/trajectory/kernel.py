"""Compiled evaluation of the eq (9) fitness, one loop per individual (paper §3.1).

The arithmetic of :mod:`.bspline` and :mod:`.fitness` (the NumPy reference), fused into one
compiled pass per interval vector: assemble, factor and solve the knot system of the
moving joints (:mod:`.kernel_band`; for a batch many systems side by side,
:mod:`.kernel_lanes`), then sample v and a at the K fixed fractions of every
piece and jerk at the 3 Gauss–Legendre nodes, and form ``f = w1 t_f² + w2 S2 + n Pv + m Pa``
of eq (9), with no NumPy temporaries. A piece whose velocity (acceleration) cannot reach
its limit by the convex hull of its Bernstein coefficients has a penalty of exactly 0 and
is not sampled (:func:`_hull_bounds`): on a GA trial's populations, nearly every piece.
No fastmath; the results differ from the reference by rounding only
(BLAS/LAPACK sum in their own order): ≈ 1e-14 relative, tested to 1e-12. Loops may be
rearranged, but each value keeps its operations and their order: the GA trials behind the
committed tables follow the fitness to the last bit
(``tests/trajectory/test_kernel_recorded.py``).

The functions are plain Python compiled by :func:`dualarm_cli.runtime.jit.kernel` (cached
on disk beside this file); they call one another, and the knot systems of
:mod:`.kernel_band` and :mod:`.kernel_lanes`, by name. :mod:`.kernel_api` imports this
module on the first evaluation, so importing the package does not import numba.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import kernel
from dualarm_cli.trajectory.kernel_api import (
    AMAX,
    GAUSS0,
    VMAX,
    W_ACCELERATION,
    W_JERK,
    W_TIME,
    W_VELOCITY,
)
from dualarm_cli.trajectory.kernel_band import _assemble, _cholesky, _solve
from dualarm_cli.trajectory.kernel_lanes import (
    LANES,
    PAD,
    _assemble_lanes,
    _cholesky_lanes,
    _solve_lanes,
)


@kernel
def _block_sum(a, lo, n):  # pragma: no cover
    """Σ a[lo : lo + n] for n ≤ 128 in NumPy's order (8 running sums, then the rest)."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        j = lo + i
        r0, r1, r2, r3 = r0 + a[j], r1 + a[j + 1], r2 + a[j + 2], r3 + a[j + 3]
        r4, r5, r6, r7 = r4 + a[j + 4], r5 + a[j + 5], r6 + a[j + 6], r7 + a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@kernel
def _pairwise_sum(a, program, stack):  # pragma: no cover
    """Σ a in NumPy's pairwise order, so t_f equals ``h.sum(axis=1)`` bit for bit.

    ``program`` (from :func:`.kernel_api.sum_program`) is the postfix form of NumPy's split tree:
    rows ``(lo, n)`` push the block sum of ``a[lo : lo + n]``, rows ``(−1, 0)`` replace the
    two top values by their sum (numba caches no recursive function, hence no recursion).
    """
    top = 0
    for p in range(program.shape[0]):
        if program[p, 0] >= 0:
            stack[top] = _block_sum(a, program[p, 0], program[p, 1])
            top += 1
        else:
            top -= 1
            stack[top - 1] = stack[top - 1] + stack[top]
    return stack[0]


@kernel
def _sample_penalty(C, basis, limit, acc):  # pragma: no cover
    """``acc[r] = Σ_k max(|x_rk| − limit, 0)²`` with ``x_rk = Σ_m C[m, r] basis[m, k]``.

    One accumulator per column r: no reduction order to keep. C (6, R), basis (6, K),
    acc (R,).
    """
    acc[:] = 0.0
    for k in range(basis.shape[1]):
        b0, b1, b2 = basis[0, k], basis[1, k], basis[2, k]
        b3, b4, b5 = basis[3, k], basis[4, k], basis[5, k]
        for r in range(C.shape[1]):
            # Left to right, as the reference's product with the basis.
            x = C[0, r] * b0 + C[1, r] * b1 + C[2, r] * b2
            x = x + C[3, r] * b3 + C[4, r] * b4 + C[5, r] * b5
            e = max(abs(x) - limit, 0.0)
            acc[r] += e * e


@kernel
def _hull_bounds(C, inv_r, bound_v, bound_a):  # pragma: no cover
    """Per column r, bounds of the piece's |velocity| and |acceleration| over the whole piece.

    ``Σ_m C[m, r] basis_m(s)`` is the velocity (C = ũ / h); its Bernstein coefficients on
    [0, 1] follow from the Hermite data, ``d = (C2, C2 + C4/4, 5 (C1 − C0) − 2 (C2 + C3)
    + (C5 − C4)/4, C3 − C5/4, C3)``, those of the acceleration are ``4 Δd / h``, and by the
    convex hull property each |derivative| ≤ max |coefficient|. ``1e-9 Σ_m |C[m, r]|`` (/ h)
    is added, far above the rounding of both the bound and a sample (≈ 1e-15 Σ |C|).
    """
    for r in range(C.shape[1]):
        c0, c1, c2, c3, c4, c5 = C[0, r], C[1, r], C[2, r], C[3, r], C[4, r], C[5, r]
        d1, d3 = c2 + 0.25 * c4, c3 - 0.25 * c5
        d2 = 5.0 * (c1 - c0) - 2.0 * (c2 + c3) + 0.25 * (c5 - c4)
        slack = 1e-9 * (abs(c0) + abs(c1) + abs(c2) + abs(c3) + abs(c4) + abs(c5))
        top_v = max(max(abs(c2), abs(d1)), max(max(abs(d2), abs(d3)), abs(c3)))
        top_a = max(max(abs(d1 - c2), abs(d2 - d1)), max(abs(d3 - d2), abs(c3 - d3)))
        bound_v[r] = top_v + slack
        bound_a[r] = (4.0 * top_a + slack) * inv_r[r]


@kernel
def _penalty_where_needed(C, basis, limit, acc, bound, spare, index):  # pragma: no cover
    """:func:`_sample_penalty` of the columns whose piece may cross ``limit``; 0 elsewhere.

    A column whose hull bound (:func:`_hull_bounds`, ``bound`` (R,)) is below the limit has
    every sample within it, i.e. a penalty of exactly 0, the value the sampling would give.
    The others are copied side by side into ``spare`` (their C as a contiguous (6, m)
    block, then their penalties) and sampled as before, with the same operations in the
    same order: the same bits, at a small part of the cost (most pieces are far inside
    the limits).
    """
    R = C.shape[1]
    m = 0
    for r in range(R):
        acc[r] = 0.0
        if not bound[r] < limit:  # NaN and inf included: sampled
            index[m] = r
            m += 1
    if m == 0:
        return
    block = spare[: 6 * m].reshape((6, m))
    for k in range(6):
        for t in range(m):
            block[k, t] = C[k, index[t]]
    part = spare[6 * R : 6 * R + m]
    _sample_penalty(block, basis, limit, part)
    for t in range(m):
        acc[index[t]] = part[t]


@kernel
def _scale_columns(C, factor):  # pragma: no cover
    """``C[m, r] *= factor[r]``: one more 1/h, i.e. one derivative order up."""
    for m in range(6):
        for r in range(C.shape[1]):
            C[m, r] *= factor[r]


@kernel
def _row_parts(
    hb, inv_h0, knots, qt, tables, scalars, program, work, stack, spare, index, out, b
):  # pragma: no cover
    """Eq (9) and its parts of one interval vector from its solved knot values.

    ``knots`` (2J, n + 1): v (rows j) and a (rows J + j) of joint j at knots 0..n;
    ``inv_h0`` (n,) = 1/h; ``work`` (10, J·n), ``stack``, ``spare`` (9 J·n) and ``index``
    (J·n,) scratch; ``out[:, b]`` receives (f, t_f, S2, Pv, Pa).
    """
    n = hb.shape[0]
    J = qt.shape[0]
    K = (tables.shape[1] - 9) // 2
    bv, ba, bj = tables[:, 6 : 6 + K], tables[:, 6 + K : 6 + 2 * K], tables[:, 6 + 2 * K :]
    C = work[:6]
    inv_r, acc_v, acc_a, jr = work[6], work[7], work[8], work[9]
    # Hermite coordinates ũ / h of every column r = j·n + i (joint j, piece i), with
    # ũ = (q_i, q_i+1, h v_i, h v_i+1, h² a_i, h² a_i+1) as in bspline.piece_vectors,
    # laid out (6, J·n) so that the loops run along the pieces; the sums over columns
    # below keep the reference's piece-major order.
    for j in range(J):
        for i in range(n):
            r = j * n + i
            hi, inv = hb[i], inv_h0[i]
            hh = hi * hi
            C[0, r] = qt[j, i] * inv
            C[1, r] = qt[j, i + 1] * inv
            C[2, r] = hi * knots[j, i] * inv
            C[3, r] = hi * knots[j, i + 1] * inv
            C[4, r] = hh * knots[J + j, i] * inv
            C[5, r] = hh * knots[J + j, i + 1] * inv
            inv_r[r] = inv
    R = n * J
    bound_v, bound_a = spare[7 * R : 8 * R], spare[8 * R :]
    _hull_bounds(C, inv_r, bound_v, bound_a)
    _penalty_where_needed(C, bv, scalars[VMAX], acc_v, bound_v, spare, index)
    _scale_columns(C, inv_r)
    _penalty_where_needed(C, ba, scalars[AMAX], acc_a, bound_a, spare, index)
    _scale_columns(C, inv_r)
    jr[:] = 0.0
    for g in range(3):
        b0, b1, b2 = bj[0, g], bj[1, g], bj[2, g]
        b3, b4, b5 = bj[3, g], bj[4, g], bj[5, g]
        wg = scalars[GAUSS0 + g]
        for r in range(C.shape[1]):
            x = C[0, r] * b0 + C[1, r] * b1 + C[2, r] * b2
            x = x + C[3, r] * b3 + C[4, r] * b4 + C[5, r] * b5
            jr[r] += x * x * wg
    s2 = pv = pa = 0.0
    for i in range(n):
        piece = 0.0
        for j in range(J):
            r = j * n + i
            piece += jr[r]
            pv += acc_v[r]
            pa += acc_a[r]
        s2 += piece * hb[i]
    t_f = _pairwise_sum(hb, program, stack)
    total = scalars[W_TIME] * (t_f * t_f) + scalars[W_JERK] * s2
    total = total + scalars[W_VELOCITY] * pv + scalars[W_ACCELERATION] * pa
    out[0, b], out[1, b], out[2, b], out[3, b], out[4, b] = total, t_f, s2, pv, pa


@kernel
def _valid(hb):  # pragma: no cover
    """Every interval a finite number > 0."""
    ok = True
    for i in range(hb.shape[0]):
        ok = ok and 0.0 < hb[i] < np.inf
    return ok


@kernel
def _fitness_rows(h, q, tables, scalars, program, out):  # pragma: no cover
    """Eq (9) and its parts for every row of ``h``.

    A lone row takes the one-vector path of :mod:`.kernel_band`; a batch has its knot
    systems assembled, factored and solved up to ``LANES`` rows at a time
    (:mod:`.kernel_lanes`), then each row is sampled alone. Both give the same bits.

    Args:
        h: Intervals [s], (B, n), n ≥ 2.
        q: Waypoints of the moving joints [rad], (n + 1, J).
        tables: ``[K1 | bv | ba | bj]``, (6, 6 + 2K + 3): unit-piece jerk stiffness, first
            and second derivative of the Hermite basis at the K fractions, third at the
            Gauss nodes.
        scalars: ``(Vmax, Amax, w1, w2, n, m, g0, g1, g2)``: limits, weights of eq (9) and
            the Gauss weights on [0, 1].
        program: :func:`.kernel_api.sum_program` of n, for t_f.
        out: Result (5, B): f, t_f, S2, Pv, Pa; NaN for a row with an interval that is
            not a finite number > 0 or whose system is not positive definite.

    Returns:
        The number of such rows.
    """
    B, n = h.shape
    J = q.shape[1]
    Kmat = tables[:, :6]
    N = 2 * (n - 1)
    knots = np.zeros((2 * J, n + 1))  # v, a of joint j at knots 0..n (rows j, J + j)
    qt = np.ascontiguousarray(q.T)
    work = np.empty((10, n * J))
    spare = np.empty(9 * n * J)
    index = np.empty(n * J, np.int64)
    stack = np.empty(program.shape[0] + 1)
    if B == 1:
        inv_h = np.empty((4, n))
        ab = np.empty((4, N))
        dinv = np.empty(N)
        y = np.empty((N, J))
        hb = h[0]
        ok = _valid(hb)
        if ok:
            _assemble(hb, q, Kmat, inv_h, ab, y)
            ok = _cholesky(ab, dinv)
        if not ok:
            out[:, 0] = np.nan
            return 1
        _solve(ab, dinv, y)
        for j in range(J):
            for i in range(n - 1):
                knots[j, i + 1] = y[2 * i, j]
                knots[J + j, i + 1] = y[2 * i + 1, j]
        # B − 1 (= 0) rather than a literal 0, which numba would compile as a second signature
        _row_parts(
            hb, inv_h[0], knots, qt, tables, scalars, program, work, stack, spare, index, out, B - 1
        )
        return 0
    inv0 = np.empty(n)
    failed = 0
    for b0 in range(0, B, LANES):
        L = min(LANES, B - b0)  # the lanes' arrays sized to the group: contiguous loops
        if b0 == 0 or L != LANES:
            hl = np.empty((n, L))
            inv_hl = np.empty((4, n, L))
            abl = np.empty((4, N + PAD, L))
            dinvl = np.empty((N, L))
            yl = np.empty((N + 2 * PAD, J, L))
            bad = np.empty(L)
        for s in range(L):
            b = b0 + s
            ok = _valid(h[b])
            bad[s] = 0.0 if ok else 1.0
            for i in range(n):  # an invalid row becomes a harmless stand-in
                hl[i, s] = h[b, i] if ok else 1.0
        _assemble_lanes(hl, q, Kmat, inv_hl, abl, yl)
        _cholesky_lanes(abl, dinvl, bad)
        _solve_lanes(abl, dinvl, yl)
        for s in range(L):
            b = b0 + s
            if bad[s] != 0.0:
                out[:, b] = np.nan
                failed += 1
                continue
            for j in range(J):
                for i in range(n - 1):
                    knots[j, i + 1] = yl[2 * i + PAD, j, s]
                    knots[J + j, i + 1] = yl[2 * i + 1 + PAD, j, s]
            for i in range(n):  # contiguous, as on the one-row path: one compiled _row_parts
                inv0[i] = inv_hl[0, i, s]
            _row_parts(
                h[b], inv0, knots, qt, tables, scalars, program, work, stack, spare, index, out, b
            )
    return failed
