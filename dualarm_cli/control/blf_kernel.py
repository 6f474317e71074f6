"""Compiled per-step arithmetic of the barrier-Lyapunov PD law, eq (21) (paper §4).

:class:`~dualarm_cli.control.blf_pd.BLFController` evaluates eq (21) at every control step:
``e1 = θ − θd``, ``e2 = ė1 + (k1 + s) e1`` (eqs 15), ``ξ = e1 / k`` with ``k = k_b if e1 > 0
else k_a`` clipped to ``±ξ_max`` (eq 16), ``A = ξ^(2p−1) / (k (1 − ξ^2p))`` (eq 18/20), the
adaptive term, ``τ = −K_f [K2 e2 + c_b A + v̂] + ĝ(q)``. In NumPy that is about 25 ufunc
calls on 14-element arrays, each costing more than its arithmetic; :func:`blf_step` does
them in one compiled pass, in the same order and without fastmath, so the torques differ
from the NumPy path by rounding only (tested to 1e-12 relative).

Numba is imported here and nowhere else in :mod:`dualarm_cli.control`, by :func:`compiled`
on the first run that uses the kernel; the machine code is cached on disk beside this file
(``cache=True``), or compiled in memory where that folder is not writable.
``DUALARM_KERNEL=numpy`` (:mod:`dualarm_cli.runtime.kernel_switch`) selects the NumPy
reference instead (as for the eq (9) fitness).
"""

from __future__ import annotations

from functools import cache

import numpy as np

#: Codes of the adaptive laws in :data:`CONSTANT_ROWS` order (``BLFGains.adaptive_law``).
LAW_CODES = {"sigma": 0, "integral": 1, "pd_terms": 2, "none": 3}

#: Rows of the per-joint constants table, (len, dof).
CONSTANT_ROWS = ("k2", "neg_kf", "k3", "k4", "k3_dt", "k4_dt", "decay", "barrier_gain")
#: Rows of the time table, (n, len, dof): θd, θ̇d, k1 + s, k_a, k_b.
TIME_ROWS = ("q_d", "dq_d", "c", "ka", "kb")

# Row indices and law codes by name; module-level ints, which numba compiles as constants.
K2, NEG_KF, K3, K4, K3_DT, K4_DT, DECAY, BARRIER_GAIN = (
    CONSTANT_ROWS.index(r) for r in CONSTANT_ROWS
)
Q_D, DQ_D, C, KA, KB = (TIME_ROWS.index(r) for r in TIME_ROWS)
SIGMA, INTEGRAL, PD_TERMS, NO_LAW = (
    LAW_CODES[n] for n in ("sigma", "integral", "pd_terms", "none")
)


def blf_step(k, q, dq, table, consts, state, gravity, p, law, xi_max):  # pragma: no cover
    """Eq (21) at step ``k``; writes τ into ``state[0]`` and steps v̂ in ``state[1]``.

    Plain Python, compiled by :func:`compiled`; run as it is on the reference path.

    Args:
        k: Control step. q, dq: Measured joints [rad], [rad/s] (dof,).
        table: :data:`TIME_ROWS` on the control grid, (n, 5, dof).
        consts: :data:`CONSTANT_ROWS`, (8, dof).
        state: ``[τ, v̂]`` (2, dof); τ [N·m] is overwritten, v̂ [rad/s²] updated in place.
        gravity: ĝ(q) [N·m] (dof,) added to τ (zeros for the law as printed).
        p: Barrier exponent (≥ 1). law: A value of :data:`LAW_CODES`. xi_max: ξ clip (< 1).
    """
    row = table[k]
    for j in range(q.shape[0]):
        e1 = q[j] - row[Q_D, j]
        de1 = dq[j] - row[DQ_D, j]
        e2 = row[C, j] * e1
        e2 += de1  # e2 = θ̇ − α = ė1 + (k1 + s) e1
        kk = row[KB, j] if e1 > 0.0 else row[KA, j]  # h of eq (16)
        xi = e1 / kk
        if xi > xi_max:  # NaN passes through, as np.minimum/np.maximum let it
            xi = xi_max
        if xi < -xi_max:
            xi = -xi_max
        if p == 1:
            A = xi / ((1.0 - xi * xi) * kk)
        else:
            A = xi ** (2 * p - 1) / ((1.0 - xi ** (2 * p)) * kk)
        if consts[BARRIER_GAIN, j] != 1.0:
            A *= consts[BARRIER_GAIN, j]
        bracket = consts[K2, j] * e2
        bracket += A  # K2 e2 + c_b A
        v = state[1, j]
        if law == PD_TERMS:  # pd_terms: + k3 e1 + k4 ė1, no state
            bracket += consts[K3, j] * e1
            bracket += consts[K4, j] * de1
        elif law != NO_LAW:
            bracket += v
            if law == SIGMA:  # sigma: v̂ ← v̂ (1 − k4 dt) + k3 dt e2
                v *= consts[DECAY, j]
                v += consts[K3_DT, j] * e2
            else:  # integral: v̂ ← v̂ + k3 dt e1 + k4 dt ė1
                v += consts[K3_DT, j] * e1
                v += consts[K4_DT, j] * de1
            state[1, j] = v
        state[0, j] = bracket * consts[NEG_KF, j] + gravity[j]


@cache
def compiled():
    """The compiled :func:`blf_step`, once per process (numba is imported here, lazily).

    Read from the on-disk cache when present, else compiled (a few seconds) and written
    there when the folder is writable (:func:`dualarm_cli.runtime.jit.kernel`).
    """
    from dualarm_cli.runtime.jit import kernel

    return kernel(blf_step)


def time_table(q_d, dq_d, c, ka, kb) -> np.ndarray:
    """:data:`TIME_ROWS` stacked into one C-contiguous (n, 5, dof) table (one kernel argument)."""
    return np.ascontiguousarray(np.stack([q_d, dq_d, c, ka, kb], axis=1), dtype=float)


def constants(gains, dt: float) -> np.ndarray:
    """:data:`CONSTANT_ROWS` of ``gains`` (a :class:`~dualarm_cli.control.blf_pd.BLFGains`)
    for control period ``dt`` [s], (8, dof)."""
    n = len(gains.kf)
    rows = (
        np.broadcast_to(gains.k2, n),
        -np.asarray(gains.kf, float),
        np.full(n, gains.k3),
        np.full(n, gains.k4),
        np.full(n, gains.k3 * dt),
        np.full(n, gains.k4 * dt),
        np.full(n, 1.0 - gains.k4 * dt),
        np.full(n, gains.barrier_gain),
    )
    return np.ascontiguousarray(np.stack(rows), dtype=float)
