"""Exact gradient of the eq (9) fitness with respect to the 50 intervals (beyond the paper).

The knot unknowns ``y`` minimize the jerk energy for given intervals ``h``, i.e. solve
``R(y, h) = K_yy(h) y + K_yq(h) q = 0`` (see :mod:`.bspline`). Then:

* ``S2 = Σ_pieces uᵀ K_piece(h) u`` is that minimum, so by the envelope theorem
  ``dS2/dh_i = Σ_joints u_iᵀ K_piece′(h_i) u_i`` (no solve needed);
* the penalties depend on ``y``: with the adjoint ``λ = K_yy⁻¹ ∂P/∂y`` (one more banded
  solve with the stored factor, the matrix being symmetric),
  ``dP/dh_i = ∂P/∂h_i − λᵀ ∂R/∂h_i``, and ``∂R/∂h_i = K_piece′(h_i) u_i`` touches only
  the two knots of piece i;
* ``d(t_f²)/dh_i = 2 t_f``.

The cost is about two fitness evaluations, against 51 for finite differences.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from dualarm_cli.trajectory import banded, kernel_api
from dualarm_cli.trajectory.bspline import LEFT, POWERS, RIGHT, hermite_basis, piece_stiffness_dh
from dualarm_cli.trajectory.fitness import TrajectoryFitness, sample_fractions


class ValueAndGradient(NamedTuple):
    """Fitness f (B,) and its gradient df/dh (B, n) [1/s]."""

    value: np.ndarray
    gradient: np.ndarray


def _penalty_terms(u: np.ndarray, h: np.ndarray, order: int, limit: float, s: np.ndarray):
    """Penalty Σ max(|x| − limit, 0)² of derivative ``order`` and its partials.

    Args:
        u: Unscaled piece vectors (q0, q1, v0, v1, a0, a1), shape (B, n, J, 6).
        h: Intervals, (B, n).
        order: 1 velocity, 2 acceleration.
        limit: Vmax or Amax.
        s: Sample fractions (K,).

    Returns:
        ``(P (B,), ∂P/∂u (B, n, J, 6), ∂P/∂h explicit (B, n))``.
    """
    basis = hermite_basis(s, order)  # (6, K)
    expo = POWERS - order
    hp = h[:, :, None, None] ** expo  # (B, n, 1, 6)
    x = (u * hp) @ basis  # (B, n, J, K)
    excess = np.maximum(np.abs(x) - limit, 0.0)
    P = np.einsum("bnjk,bnjk->b", excess, excess)
    g = 2.0 * excess * np.sign(x)  # dP/dx
    gb = g @ basis.T  # (B, n, J, 6): Σ_k g H_m(s_k)
    dP_du = gb * hp
    dhp = expo * h[:, :, None, None] ** (expo - 1)
    dP_dh = np.einsum("bnjm,bnjm->bn", gb, u * dhp)
    return P, dP_du, dP_dh


def value_and_gradient(fit: TrajectoryFitness, intervals: np.ndarray) -> ValueAndGradient:
    """f of eq (9) and its exact gradient for a batch (B, n) or one vector (n,) of intervals.

    By the compiled kernel of :mod:`.kernel_gradient`, else (``DUALARM_KERNEL=numpy``)
    by :func:`value_and_gradient_reference`.
    """
    out = kernel_api.value_and_gradient(fit, intervals)
    if out is None:
        return value_and_gradient_reference(fit, intervals)
    return ValueAndGradient(*out)


def value_and_gradient_reference(fit: TrajectoryFitness, intervals: np.ndarray) -> ValueAndGradient:
    """:func:`value_and_gradient` in NumPy (the reference; values from ``fit.parts_reference``)."""
    x = np.atleast_2d(np.asarray(intervals, float))
    c = fit.cfg
    sp = fit.splines(x)
    h = sp.h
    B, n = h.shape
    u = np.empty((B, n, len(fit.moving), 6))
    u[..., 0], u[..., 1] = sp.q[:-1], sp.q[1:]
    u[..., 2], u[..., 3] = sp.v[:, :-1], sp.v[:, 1:]
    u[..., 4], u[..., 5] = sp.a[:, :-1], sp.a[:, 1:]
    s = sample_fractions(c.samples_per_interval)
    _, dv_du, dv_dh = _penalty_terms(u, h, 1, c.max_velocity_rad_s, s)
    _, da_du, da_dh = _penalty_terms(u, h, 2, c.max_acceleration_rad_s2, s)
    dP_du = c.weight_velocity * dv_du + c.weight_acceleration * da_du
    dP_dh = c.weight_velocity * dv_dh + c.weight_acceleration * da_dh
    dK = piece_stiffness_dh(h)  # (B, n, 6, 6)
    dK_u = np.einsum("bnmk,bnjk->bnjm", dK, u)  # K′ u per piece and joint
    parts = fit.parts_reference(x)
    dS2_dh = np.einsum("bnjm,bnjm->bn", u, dK_u)
    # Adjoint: ∂P/∂y at interior knot i = right part of piece i−1 + left part of piece i.
    dP_dy = dP_du[:, :-1][..., RIGHT] + dP_du[:, 1:][..., LEFT]  # (B, n−1, J, 2)
    lam = banded.solve(sp.factor, np.ascontiguousarray(np.swapaxes(dP_dy, 2, 3)))
    lam = np.swapaxes(lam, 2, 3)  # (B, n−1, J, 2)
    lam_full = np.zeros((B, n + 1, len(fit.moving), 2))
    lam_full[:, 1:-1] = lam
    adj = np.einsum("bnjc,bnjc->bn", lam_full[:, :-1], dK_u[..., LEFT]) + np.einsum(
        "bnjc,bnjc->bn", lam_full[:, 1:], dK_u[..., RIGHT]
    )
    grad = 2.0 * c.weight_time * parts.t_f[:, None] + c.weight_jerk * dS2_dh + dP_dh - adj
    return ValueAndGradient(np.asarray(parts.total), grad)
