"""Compiled per-step arithmetic of the PD and computed-torque baselines (paper §4, §6).

The PD law ``τ = −K_p e1 − K_d ė1 + ĝ(θ)`` (:class:`~dualarm_cli.control.pd.PDController`)
and the computed-torque reference acceleration ``a = θ̈d − K_d ė1 − K_p e1``
(:class:`~dualarm_cli.control.computed_torque.ComputedTorqueController`) are four or five
NumPy ufunc calls on 7- or 14-element arrays per control step, each costing more than its
arithmetic; the functions here do them in one compiled pass, with each element's
operations in the NumPy path's order and without fastmath, so the torques are the same
to the last bit (tested). The controllers keep their NumPy code as the reference path
(``DUALARM_KERNEL=numpy``, :mod:`dualarm_cli.runtime.kernel_switch`).
"""

from __future__ import annotations

from functools import cache


def pd_step(k, q, dq, q_d, dq_d, neg_kp, neg_kd, g, tau):  # pragma: no cover
    """``tau = neg_kp (q − q_d[k]) + (dq − dq_d[k]) neg_kd [+ g]`` in place.

    Args:
        k: Control step. q, dq: Measured state [rad], [rad/s] (w,).
        q_d, dq_d: Reference (n, w). neg_kp, neg_kd: −K_p, −K_d (w,).
        g: Gravity torque [N·m] (w,), or an empty array for none. tau: Output (w,).
    """
    add_g = g.shape[0] > 0
    for j in range(tau.shape[0]):
        t = neg_kp[j] * (q[j] - q_d[k, j])
        t = t + (dq[j] - dq_d[k, j]) * neg_kd[j]
        if add_g:
            t = t + g[j]
        tau[j] = t


def ct_acceleration(k, q, dq, q_d, dq_d, ddq_d, neg_kp, neg_kd, a):  # pragma: no cover
    """``a = (neg_kp (q − q_d[k]) + (dq − dq_d[k]) neg_kd) + ddq_d[k]`` in place.

    ``neg_kp``, ``neg_kd`` are the scalars −K_p, −K_d; the rest as in :func:`pd_step`.
    """
    for j in range(a.shape[0]):
        x = neg_kp * (q[j] - q_d[k, j])
        x = x + (dq[j] - dq_d[k, j]) * neg_kd
        a[j] = x + ddq_d[k, j]


def add_product(x, u, v, out):  # pragma: no cover
    """``out = x + u v`` elementwise (the joint damping ``τ + D θ̇``)."""
    for j in range(out.shape[0]):
        out[j] = x[j] + u[j] * v[j]


@cache
def compiled():
    """``(pd_step, ct_acceleration, add_product)`` compiled once per process (numba is
    imported here; machine code cached on disk by :func:`dualarm_cli.runtime.jit.kernel`)."""
    from dualarm_cli.runtime.jit import kernel

    return kernel(pd_step), kernel(ct_acceleration), kernel(add_product)
