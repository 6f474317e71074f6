"""Compiled per-step checks and logging of the closed-loop runner (paper §6).

Each control step the runner (:mod:`dualarm_cli.sim.runner`) logs a slot's true state,
checks it against the allowed band (finite, inside the joint limits and — for barrier
controllers — inside ``(θd − k_a, θd + k_b)``), and after the controller logs the commanded
torque and clips it to the motors' range. In NumPy that is about ten ufunc calls on
7- or 14-element arrays; the two functions here do each half in one compiled pass. They
only copy, compare and clip, so the logs are bit-identical to the NumPy path's.

The kernels are compiled by :func:`compiled` on the first run (machine code cached on disk
beside this file). ``DUALARM_KERNEL=numpy``
(:func:`dualarm_cli.runtime.kernel_switch.use_numba`) selects the NumPy path instead.
"""

from __future__ import annotations

import math
from functools import cache
from typing import NamedTuple

#: What :func:`log_and_clip` returns when its arrays' sizes disagree.
SIZE_MISMATCH = -2


def log_and_check(k, q, dq, band, log):  # pragma: no cover
    """Logs ``q, dq`` into ``log[k, 0:2]``; whether the state is inside ``band[k]``.

    Plain Python written for numba.

    Args:
        k: Control step. q, dq: True joint state [rad], [rad/s] (w,).
        band: Allowed positions, ``band[k, 0]`` lower and ``band[k, 1]`` upper [rad] (n, 2, w).
        log: ``[q, dq, τ_cmd]`` per step (n, 3, w).

    Returns:
        ``True`` when every joint is strictly inside its band and ``Σ dq² < 1e30`` (both
        fail on NaN, as the NumPy check does); ``False`` without touching ``log`` when the
        arrays' sizes disagree (``k`` past ``log`` or ``band``, or q, dq, band and log not
        all w wide): compiled code does not check its indices.
    """
    w = q.shape[0]
    if not (
        dq.shape[0] == w
        and band.shape[2] == w
        and log.shape[2] == w
        and band.shape[1] == 2
        and log.shape[1] == 3
        and 0 <= k < band.shape[0]
        and k < log.shape[0]
    ):
        return False
    ok = True
    ss = 0.0
    for j in range(q.shape[0]):
        x, v = q[j], dq[j]
        log[k, 0, j] = x
        log[k, 1, j] = v
        if not (band[k, 1, j] - x > 0.0 and x - band[k, 0, j] > 0.0):
            ok = False
        ss += v * v
    return ok and ss < 1e30


def log_and_clip(k, tau, log, limits, ctrl):  # pragma: no cover
    """Logs ``tau`` into ``log[k, 2]`` and writes it clipped to ``limits`` into ``ctrl``.

    Args:
        k: Control step. tau: Commanded torques [N·m] (w,). log: As in :func:`log_and_check`.
        limits: ``[−τ_max, τ_max]`` [N·m] (2, w). ctrl: MuJoCo's ``ctrl`` of the slot (w,).

    Returns:
        The first joint whose clipped torque is not finite, or −1; :data:`SIZE_MISMATCH`,
        with nothing written, when ``tau`` is not as wide as ``ctrl``, ``limits`` and
        ``log``, or ``k`` is past ``log`` (compiled code does not check its indices).
    """
    w = ctrl.shape[0]
    if not (
        tau.shape[0] == w
        and limits.shape[1] == w
        and log.shape[2] == w
        and limits.shape[0] == 2
        and log.shape[1] == 3
        and 0 <= k < log.shape[0]
    ):
        return SIZE_MISMATCH
    bad = -1
    for j in range(tau.shape[0]):
        x = tau[j]
        log[k, 2, j] = x
        if x > limits[1, j]:  # NaN stays NaN, as through np.minimum/np.maximum
            x = limits[1, j]
        if x < limits[0, j]:
            x = limits[0, j]
        ctrl[j] = x
        if bad < 0 and not math.isfinite(x):
            bad = j
    return bad


class StepKernels(NamedTuple):
    """:func:`log_and_check` and :func:`log_and_clip`, compiled or as plain Python."""

    log_and_check: object
    log_and_clip: object


@cache
def compiled() -> StepKernels:
    """Both kernels compiled once per process (numba is imported here, lazily; machine code
    cached on disk by :func:`dualarm_cli.runtime.jit.kernel`)."""
    from dualarm_cli.runtime.jit import kernel

    return StepKernels(kernel(log_and_check), kernel(log_and_clip))


def reference() -> StepKernels:
    """Both functions as plain Python: the reference path (``DUALARM_KERNEL=numpy``)."""
    return StepKernels(log_and_check, log_and_clip)
