"""The barrier PD at fair gains: its linear part made equal to a tuned PD's (§4, eqs 15, 21).

Linearized at ``e1 = 0`` with ``v̂ = 0`` and ``A = 0``, eq (21) is a PD on the joint errors,
``τ = −K_f k2 ė1 − K_f k2 (k1 + s) e1``: damping ``K_f k2`` and stiffness
``K_f k2 (k1 + s)``. A comparison of the law with a PD whose gains were tuned for the arm
(:func:`dualarm_cli.control.pd.tune_pd`) measures the gains unless the linear parts match.
:func:`fair_gains` maps the PD onto the law, per joint:

* ``K_f = M̄`` — the PD's design inertia (the largest diagonal of the mass matrix along the
  motion), the estimate eq (21) asks ``K_f`` to be;
* ``k2 = K_d / M̄`` (= 2 ζ ω for pole placement: 20 1/s at ω = 10 rad/s, ζ = 1);
* ``k1 = K_p / K_d − s̄`` with ``s̄`` the time mean of ``s`` over the run, so that
  ``K_f k2 (k1 + s̄) = K_p`` (``k1 + s̄ = ω / (2 ζ)`` = 5 1/s for pole placement).

The rest of the law — the barrier term ``A``, the adaptive term ``v̂`` (``k3``, ``k4``),
``β`` and ``p`` — is kept as configured, so what the fair-gains run adds over the tuned PD
is exactly what the barrier and the adaptive term add.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from dualarm_cli.control.blf_pd import BLFGains, barrier_rate
from dualarm_cli.control.pd import PDGains
from dualarm_cli.control.reference import ErrorBounds
from dualarm_cli.errors import ModelError


def fair_gains(base: BLFGains, pd: PDGains, bounds: ErrorBounds) -> BLFGains:
    """``base`` with ``K_f``, ``k2``, ``k1`` replaced so its linear part is ``pd``.

    Args:
        base: The configured gains (β, k3, k4, p, adaptive law and c_b are kept), (dof,).
        pd: The tuned PD: ``kp`` [N·m/rad], ``kd`` [N·m·s/rad], ``inertia`` [kg·m²], (dof,).
        bounds: Error bounds of the run, arrays (n, dof), for the time mean of ``s``.

    Returns:
        Gains with ``kf = M̄``, ``k2 = K_d / M̄``, ``k1 = K_p / K_d − s̄``, each (dof,).

    Raises:
        ModelError: The PD has no design inertia (explicit gains) or ``k1`` comes out ≤ 0
            (the PD's ``K_p / K_d`` is below the barrier's own rate ``s̄``).
    """
    inertia = np.asarray(pd.inertia, float)
    kp, kd = np.asarray(pd.kp, float), np.asarray(pd.kd, float)
    if not np.all(np.isfinite(inertia) & (inertia > 0)):
        raise ModelError(
            "fair gains need the PD's design inertia (controllers.pd.tuning: pole_placement)"
        )
    s_mean = barrier_rate(bounds.ka, bounds.kb, bounds.dka, bounds.dkb, base.beta).mean(axis=0)
    k1 = kp / kd - s_mean
    if np.any(k1 <= 0):
        j = int(np.argmin(k1))
        raise ModelError(
            f"fair gains: k1 = K_p/K_d − s̄ = {k1[j]:.4g} 1/s ≤ 0 at joint {j + 1}; the PD's "
            f"K_p/K_d = {kp[j] / kd[j]:.4g} 1/s is below the barrier rate s̄ = {s_mean[j]:.4g} 1/s"
        )
    return replace(base, k1=k1, k2=kd / inertia, kf=inertia)


def linear_part(gains: BLFGains, bounds: ErrorBounds) -> PDGains:
    """The law's linear part as a PD: ``K_p = K_f k2 (k1 + s̄)``, ``K_d = K_f k2``, (dof,)."""
    s_mean = barrier_rate(bounds.ka, bounds.kb, bounds.dka, bounds.dkb, gains.beta).mean(axis=0)
    kf = np.asarray(gains.kf, float)
    return PDGains(kf * gains.k2 * (gains.k1 + s_mean), kf * gains.k2, kf.copy())
