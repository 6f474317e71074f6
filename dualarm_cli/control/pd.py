"""Joint PD control, the paper's baseline (§6), with gains tuned for this arm.

``τ = −K_p e1 − K_d ė1 (+ ĝ(q))`` with ``e1 = θ − θd``, ``ė1 = θ̇ − θ̇d``.

Tuning (:func:`tune_pd`): independent-joint pole placement. Each joint is treated as a
double integrator with the largest diagonal inertia ``M̄_ii`` it shows along the desired
motion (Pinocchio, armature included); the closed loop ``M̄ s² + K_d s + K_p`` gets two
poles at ``−ζω ± ω sqrt(ζ² − 1)``: ``K_p = M̄ ω²``, ``K_d = 2 ζ M̄ ω``. Using the largest
inertia keeps every joint at least as well damped as designed. ``ω`` is a config value
(10 rad/s by default: ten times the reference's 1 rad/s, the usual rule for tracking).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from dualarm_cli.control import pd_kernel
from dualarm_cli.control.base import check_reference
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.robot.model import Arm
from dualarm_cli.runtime.kernel_switch import use_numba

#: The gravity argument of the compiled law when the controller adds none.
_NO_GRAVITY = np.empty(0)


class PDGains(NamedTuple):
    """Diagonal PD gains, each shape (dof,).

    Attributes:
        kp: Stiffness [N·m/rad]. kd: Damping [N·m·s/rad].
        inertia: The inertia the gains were designed for [kg·m²] (NaN when given directly).
    """

    kp: np.ndarray
    kd: np.ndarray
    inertia: np.ndarray


def design_inertia(arm: Arm, q_samples: np.ndarray) -> np.ndarray:
    """Largest diagonal of the joint-space inertia over configurations, (dof,) [kg·m²].

    Args:
        arm: The Pinocchio arm (armature included in its mass matrix).
        q_samples: Configurations [rad], shape (m, dof).
    """
    diag = np.array([np.diag(arm.mass_matrix(q)) for q in np.atleast_2d(q_samples)])
    return diag.max(axis=0)


def tune_pd(
    arm: Arm, q_samples: np.ndarray, bandwidth_rad_s: float, damping_ratio: float = 1.0
) -> PDGains:
    """Pole placement ``K_p = M̄ ω²``, ``K_d = 2 ζ M̄ ω`` on :func:`design_inertia`."""
    m = design_inertia(arm, q_samples)
    w = float(bandwidth_rad_s)
    return PDGains(m * w * w, 2.0 * damping_ratio * m * w, m)


class PDController:
    """PD (+ optional Pinocchio gravity) on the joint errors.

    Args:
        gains: Stiffness and damping.
        gravity: An :class:`Arm` whose ``ĝ(q)`` is added, or ``None``.
        name: Identifier used in logs and tables.
    """

    uses_barrier = False

    def __init__(self, gains: PDGains, gravity: Arm | None = None, name: str = "pd") -> None:
        self.gains, self.gravity, self.name = gains, gravity, name
        self.dof = len(gains.kp)
        self._neg_kp, self._neg_kd = -np.asarray(gains.kp, float), -np.asarray(gains.kd, float)

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        check_reference(reference, self.dof)
        self._q_d, self._dq_d = reference.q, reference.dq
        self._e, self._tau = np.empty(self.dof), np.empty(self.dof)
        self._step = pd_kernel.compiled()[0] if use_numba() else None

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        step, tau = self._step, self._tau
        if step is not None:  # the compiled law: the same bits as the NumPy lines below
            g = (
                _NO_GRAVITY
                if self.gravity is None
                else pin.computeGeneralizedGravity(self.gravity.model, self.gravity.data, q)
            )
            step(k, q, dq, self._q_d, self._dq_d, self._neg_kp, self._neg_kd, g, tau)
            return tau
        e = self._e
        np.subtract(q, self._q_d[k], out=e)
        np.multiply(self._neg_kp, e, out=tau)
        np.subtract(dq, self._dq_d[k], out=e)
        e *= self._neg_kd
        tau += e
        if self.gravity is not None:
            tau += pin.computeGeneralizedGravity(self.gravity.model, self.gravity.data, q)
        return tau
