"""Computed-torque control: the model-based reference the paper avoids (§4.2, eq 20 with W known).

``τ = M(q) (θ̈d − K_d ė1 − K_p e1) + C(q, θ̇) θ̇ + g(q) + D θ̇``, evaluated as one recursive
Newton–Euler pass of Pinocchio, ``RNEA(q, θ̇, a_ref)``, plus the joints' viscous damping
``D`` read from the same MJCF. With a perfect model the error obeys
``ë1 + K_d ė1 + K_p e1 = 0``; ``K_p = ω²``, ``K_d = 2ζω`` place both poles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from dualarm_cli.control import pd_kernel
from dualarm_cli.control.base import check_reference
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.robot.model import Arm
from dualarm_cli.runtime.kernel_switch import use_numba


@dataclass(frozen=True)
class ComputedTorqueGains:
    """The outer loop of computed torque.

    Attributes:
        bandwidth_rad_s: ω of the error dynamics [rad/s], > 0.
        damping_ratio: ζ of the error dynamics, > 0.
        include_damping: Add the MJCF's joint damping ``D θ̇`` (the model knows it).
    """

    bandwidth_rad_s: float = 10.0
    damping_ratio: float = 1.0
    include_damping: bool = True


class ComputedTorqueController:
    """Inverse dynamics from Pinocchio with a linear outer loop.

    Args:
        arm: The Pinocchio model of the arm (armature included in RNEA).
        bandwidth_rad_s: ω of the error dynamics [rad/s].
        damping_ratio: ζ of the error dynamics.
        include_damping: Add the MJCF's joint damping ``D θ̇`` (the model knows it).
        name: Identifier used in logs and tables.
    """

    uses_barrier = False

    def __init__(
        self,
        arm: Arm,
        bandwidth_rad_s: float = 10.0,
        damping_ratio: float = 1.0,
        include_damping: bool = True,
        name: str = "computed_torque",
    ) -> None:
        self.arm, self.name = arm, name
        self.dof = arm.model.nv
        self.kp = float(bandwidth_rad_s) ** 2
        self.kd = 2.0 * float(damping_ratio) * float(bandwidth_rad_s)
        self.damping = np.asarray(arm.model.damping, float).copy() if include_damping else None

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        check_reference(reference, self.dof)
        self._q_d, self._dq_d, self._ddq_d = reference.q, reference.dq, reference.ddq
        self._a, self._e = np.empty(self.dof), np.empty(self.dof)
        self._tau = np.empty(self.dof)
        self._kernels = pd_kernel.compiled() if use_numba() else None

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        a, e = self._a, self._e
        if self._kernels is not None:  # compiled: the same bits as the NumPy lines below
            _, acceleration, add_product = self._kernels
            acceleration(k, q, dq, self._q_d, self._dq_d, self._ddq_d, -self.kp, -self.kd, a)
            tau = pin.rnea(self.arm.model, self.arm.data, q, dq, a)
            if self.damping is None:
                return tau
            add_product(tau, self.damping, dq, self._tau)
            return self._tau
        np.subtract(q, self._q_d[k], out=e)
        np.multiply(-self.kp, e, out=a)
        np.subtract(dq, self._dq_d[k], out=e)
        e *= -self.kd
        a += e
        a += self._ddq_d[k]  # a_ref = θ̈d − K_d ė1 − K_p e1
        tau = pin.rnea(self.arm.model, self.arm.data, q, dq, a)
        if self.damping is not None:
            tau = tau + self.damping * dq
        return tau
