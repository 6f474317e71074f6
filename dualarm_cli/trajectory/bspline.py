"""Clamped quintic interpolating B-spline through the master waypoints, batched (paper §3.1).

Given the ``n`` time intervals ``h`` between ``n + 1`` waypoints ``q`` (one column per
joint), the trajectory is the quintic spline with simple knots at the waypoint times that
interpolates every waypoint and has zero velocity and acceleration at both ends. This is
the function ``scipy.interpolate.make_interp_spline(t, q, k=5, bc_type=clamped)`` builds
in the B-spline basis (the C⁴ quintic interpolant is unique); here it is held piecewise in
quintic-Hermite form: on piece ``i`` of length ``h_i``, with ``s = (t − t_i)/h_i``,

    q(t) = Σ_m ũ_m H_m(s),   ũ = (q_i, q_{i+1}, h v_i, h v_{i+1}, h² a_i, h² a_{i+1}),

where ``v``, ``a`` are the knot velocities and accelerations. The quintic spline minimizes
the jerk energy ``∫ q'''² dt`` among interpolants (de Boor), so the knot unknowns solve the
SPD block-tridiagonal system ``K(h) y = −K_yq(h) q`` assembled from per-piece jerk
stiffness matrices ``K_piece(h)_mn = K1_mn h^(p_m + p_n − 5)``; its stationarity is exactly
jerk and snap continuity at the interior knots. A whole population of interval vectors is
solved at once (:mod:`.banded`). Jerk is quadratic in ``s`` on each piece, so 3-point
Gauss–Legendre integrates ``jerk²`` exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from dualarm_cli.errors import DualarmError
from dualarm_cli.numerics import matmul
from dualarm_cli.trajectory import banded

#: Power of h in each scaled Hermite coordinate ũ_m (q, q, v, v, a, a).
POWERS = np.array([0, 0, 1, 1, 2, 2])
#: Positions of the left knot's (v, a) and the right knot's (v, a) in the piece vector ũ.
LEFT, RIGHT, VALUES = [2, 4], [3, 5], [0, 1]
GAUSS_NODES = 0.5 + 0.5 * np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
GAUSS_WEIGHTS = 0.5 * np.array([5 / 9, 8 / 9, 5 / 9])


def _falling(k: int, order: int) -> int:
    """k (k − 1) … (k − order + 1): the factor of s^(k − order) in d^order/ds^order s^k."""
    return math.prod(range(k - order + 1, k + 1)) if k >= order else 0


def _hermite_rational() -> list[list[Fraction]]:
    """Monomial coefficients C[k][m] (power k, basis m) of the quintic Hermite functions.

    The functions are fixed by their value, slope and curvature at s = 0 and s = 1 (six
    conditions, the rows of ``A``); ``C = A⁻¹`` is solved here in exact rational arithmetic,
    so the table is the correctly rounded exact one on any machine (a BLAS inverse differs
    in its last bits between CPU kernels, and a GA trial forks on any last bit).
    """
    A = [
        [Fraction(_falling(k, order) if (s == 1 or k == order) else 0) for k in range(6)]
        for order in range(3)
        for s in (0, 1)
    ]
    n = len(A)
    M = [row + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(A)]
    for col in range(n):  # Gauss–Jordan; exact, so any non-zero pivot will do
        piv = next(r for r in range(col, n) if M[r][col] != 0)
        M[col], M[piv] = M[piv], M[col]
        M[col] = [x / M[col][col] for x in M[col]]
        for r in range(n):
            if r != col and M[r][col] != 0:
                M[r] = [x - M[r][col] * y for x, y in zip(M[r], M[col], strict=True)]
    return [row[n:] for row in M]


_HERMITE_Q = _hermite_rational()
#: Monomial coefficients (power k, basis m) of the six quintic Hermite functions on [0, 1].
HERMITE = np.array([[float(x) for x in row] for row in _HERMITE_Q])


def _powers(x: np.ndarray, top: int) -> list[np.ndarray]:
    """x⁰ … x^top by repeated multiplication (``np.power`` rounds differently per SIMD path)."""
    out = [np.ones_like(x)]
    for _ in range(top):
        out.append(out[-1] * x)
    return out


def hermite_basis(s: np.ndarray, order: int) -> np.ndarray:
    """Derivative ``order`` (0–5) of the Hermite functions at fractions ``s``, shape (6, len(s)).

    Summed term by term in a fixed order with elementwise products only (no BLAS, no
    ``np.power``), so the values are the same bits on every CPU.
    """
    s = np.asarray(s, float).ravel()
    pw = _powers(s, 5)
    out = np.zeros((6, s.size))
    for k in range(order, 6):
        term = float(_falling(k, order)) * pw[k - order]
        for m in range(6):
            out[m] += HERMITE[k, m] * term
    return out


def _jerk_gram() -> np.ndarray:
    """K1_mn = ∫₀¹ H_m‴ H_n‴ ds, integrated exactly in rationals, then rounded once."""
    d3 = [[_HERMITE_Q[k][m] * _falling(k, 3) for k in range(3, 6)] for m in range(6)]
    # ∫₀¹ s^i s^j ds = 1 / (i + j + 1), i and j the powers of s in the third derivatives
    gram = [
        [sum(a * b / (i + j + 1) for i, a in enumerate(dm) for j, b in enumerate(dn)) for dn in d3]
        for dm in d3
    ]
    return np.array([[float(x) for x in row] for row in gram])


#: Jerk stiffness of a unit-length piece: K1_mn = ∫₀¹ H_m‴ H_n‴ ds (exact, then rounded).
K1 = _jerk_gram()
_EXP = POWERS[:, None] + POWERS[None, :] - 5


def _inverse_powers(h: np.ndarray, top: int) -> np.ndarray:
    """h⁰, h⁻¹, …, h^−top by repeated multiplication of 1/h, stacked last: (…, top + 1)."""
    return np.stack(_powers(1.0 / np.asarray(h, float), top), axis=-1)


def piece_stiffness(h: np.ndarray) -> np.ndarray:
    """Jerk stiffness ``K_mn = ∫ d³B_m d³B_n dt`` of pieces of length ``h`` (…,) → (…, 6, 6)."""
    return K1 * _inverse_powers(h, 5)[..., -_EXP]


def piece_stiffness_dh(h: np.ndarray) -> np.ndarray:
    """Derivative of :func:`piece_stiffness` with respect to ``h``, shape (…, 6, 6)."""
    return K1 * _EXP * _inverse_powers(h, 6)[..., 1 - _EXP]


@dataclass(frozen=True)
class QuinticSplines:
    """A batch of clamped quintic splines through the same waypoints.

    Attributes:
        h: Intervals [s], shape (B, n).
        q: Waypoints [rad], shape (n + 1, J).
        v, a: Knot velocities [rad/s] and accelerations [rad/s²], shape (B, n + 1, J),
            zero at both ends.
        factor: Block factors of the knot system (reused by the adjoint gradient).
    """

    h: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    factor: banded.BandFactor

    @property
    def knots(self) -> np.ndarray:
        """Knot times [s], shape (B, n + 1), starting at 0."""
        return np.concatenate([np.zeros((len(self.h), 1)), np.cumsum(self.h, axis=1)], axis=1)

    @property
    def duration(self) -> np.ndarray:
        """t_f [s], shape (B,)."""
        return self.h.sum(axis=1)

    def scaled_pieces(self) -> np.ndarray:
        """ũ of every piece and joint, shape (B, n, J, 6)."""
        return piece_vectors(self.q, self.v, self.a, self.h)

    def at_fractions(self, s: np.ndarray, order: int) -> np.ndarray:
        """Derivative ``order`` at fractions ``s`` of every piece, shape (B, n, J, len(s)).

        Args:
            s: Fractions of each piece in [0, 1], shape (S,).
            order: 0 position [rad], 1 velocity [rad/s], 2 acceleration, 3 jerk.
        """
        u = self.scaled_pieces()
        scale = _inverse_powers(self.h, order)[..., order]  # h^-order
        return matmul(u, hermite_basis(s, order)) * scale[:, :, None, None]

    def __call__(self, t: np.ndarray, order: int = 0, member: int = 0) -> np.ndarray:
        """Evaluates one member at times ``t`` [s], shape (T,) → (T, J) (clamped to [0, t_f])."""
        knots = self.knots[member]
        t = np.clip(np.asarray(t, float), 0.0, knots[-1])
        i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
        h = self.h[member, i]
        s = (t - knots[i]) / h
        u = self.scaled_pieces()[member, i]  # (T, J, 6)
        basis = hermite_basis(s, order).T  # (T, 6)
        return np.einsum("tjm,tm->tj", u, basis) * _inverse_powers(h, order)[:, order, None]


def piece_vectors(q: np.ndarray, v: np.ndarray, a: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Scaled Hermite vectors ũ (B, n, J, 6) from knots q (n+1, J), v, a (B, n+1, J), h (B, n)."""
    B, n = h.shape
    hh = h[:, :, None]
    u = np.empty((B, n, q.shape[1], 6))
    u[..., 0] = q[:-1]
    u[..., 1] = q[1:]
    u[..., 2] = hh * v[:, :-1]
    u[..., 3] = hh * v[:, 1:]
    hh = hh * hh
    u[..., 4] = hh * a[:, :-1]
    u[..., 5] = hh * a[:, 1:]
    return u


def assemble(h: np.ndarray, q: np.ndarray):
    """Blocks and right-hand side of the knot system ``K y = r``.

    Stationarity of the jerk energy in the interior-knot unknowns ``y_i = (v_i, a_i)``:
    piece ``i − 1`` contributes its right-knot entries ``K_piece[RIGHT, RIGHT]`` and piece
    ``i`` its left-knot entries ``K_piece[LEFT, LEFT]``; piece ``i`` couples knots i, i+1.

    Args:
        h: Intervals [s], shape (B, n), n ≥ 2.
        q: Waypoints, shape (n + 1, J).

    Returns:
        ``(D, U, rhs)``: diagonal blocks (B, n−1, 2, 2), super-diagonal blocks
        (B, n−2, 2, 2) and right-hand sides (B, n−1, 2, J) for knots i = 1 … n−1.
    """
    B, n = h.shape
    inv = {1: 1.0 / h}
    for k in (2, 3, 4):
        inv[k] = inv[k - 1] * inv[1]
    (lv, la), (rv, ra) = LEFT, RIGHT

    def term(r: int, c: int, side: slice) -> np.ndarray:
        return K1[r, c] * inv[5 - POWERS[r] - POWERS[c]][:, side]

    before, after, middle = slice(0, n - 1), slice(1, n), slice(1, n - 1)
    D = np.empty((B, n - 1, 2, 2))
    D[..., 0, 0] = term(rv, rv, before) + term(lv, lv, after)
    D[..., 0, 1] = D[..., 1, 0] = term(rv, ra, before) + term(lv, la, after)
    D[..., 1, 1] = term(ra, ra, before) + term(la, la, after)
    U = np.empty((B, n - 2, 2, 2))
    U[..., 0, 0], U[..., 0, 1] = term(lv, rv, middle), term(lv, ra, middle)
    U[..., 1, 0], U[..., 1, 1] = term(la, rv, middle), term(la, ra, middle)
    dq = q[:-1] - q[1:]  # K1[:, 1] = −K1[:, 0]: constants carry no jerk
    rhs = np.empty((B, n - 1, 2, q.shape[1]))
    for row, (r_before, r_after) in enumerate(((rv, lv), (ra, la))):
        rhs[:, :, row] = -(
            term(r_before, 0, before)[..., None] * dq[:-1]
            + term(r_after, 0, after)[..., None] * dq[1:]
        )
    return D, U, rhs


def fit(intervals: np.ndarray, q: np.ndarray) -> QuinticSplines:
    """Clamped quintic interpolating splines for a batch of interval vectors.

    Args:
        intervals: Time intervals [s], shape (B, n) or (n,), all > 0.
        q: Waypoints [rad], shape (n + 1, J), n ≥ 2.

    Returns:
        The splines, batch B (1 for a single vector).

    Raises:
        DualarmError: if shapes disagree or an interval is not positive.
    """
    h = np.atleast_2d(np.asarray(intervals, float))
    q = np.asarray(q, float)
    if q.ndim != 2 or h.shape[1] != len(q) - 1 or len(q) < 3:
        raise DualarmError(
            f"need intervals (B, n) and waypoints (n + 1, J) with n ≥ 2; got "
            f"intervals {h.shape} and waypoints {q.shape}"
        )
    if not np.all(h > 0) or not np.all(np.isfinite(h)):
        raise DualarmError("every time interval must be a finite number > 0 s")
    D, U, rhs = assemble(h, q)
    f = banded.factor(D, U)
    y = banded.solve(f, rhs)  # (B, n−1, 2, J)
    B, J = len(h), q.shape[1]
    v = np.zeros((B, len(q), J))
    a = np.zeros((B, len(q), J))
    v[:, 1:-1], a[:, 1:-1] = y[:, :, 0], y[:, :, 1]
    return QuinticSplines(h, q, v, a, f)
