"""Inverse kinematics of one arm: damped least squares on the SE(3) error (paper §2.1).

Each iteration takes the body-frame error ``e = log6(T_flange⁻¹ T_target)`` and the task
Jacobian ``J = −Jlog6(T_target⁻¹ T_flange) J_local`` (the derivative of ``e`` with respect to
the joints), and steps ``Δq = −Jᵀ (J Jᵀ + λ I)⁻¹ e`` with ``λ = damping + 1e-4 ‖e‖²``, so the
damping fades as the error vanishes and the last iterations converge quadratically. Joints
are kept inside their limits.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from dualarm_cli.numerics import inv_se3, matmul, matvec, solve_spd
from dualarm_cli.robot.model import Arm, se3, vector_norm
from dualarm_cli.robot.spec import IKSettings


class IKResult(NamedTuple):
    """Outcome of one IK solve.

    Attributes:
        q: Joints [rad] (7,), the best found.
        residual: ‖log6 error‖ at ``q`` (m and rad mixed, as the norm of a twist).
        iterations: Iterations used.
        converged: Whether ``residual <= tolerance``.
    """

    q: np.ndarray
    residual: float
    iterations: int
    converged: bool


def pose_error(arm: Arm, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
    """Body-frame SE(3) error ``log6(T_world_flange⁻¹ T_world_target)`` (6,)."""
    iMd = se3(matmul(inv_se3(arm.fk(q)), T_world_target))
    return pin.log6(iMd).vector


#: The 6 × 6 identity of the damped normal equations (one array, not one per iteration).
_EYE6 = np.eye(6)


def solve_ik(
    arm: Arm, T_world_target: np.ndarray, q0: np.ndarray, cfg: IKSettings | None = None
) -> IKResult:
    """Joints that put the flange at ``T_world_target`` (4, 4), warm-started at ``q0`` (7,)."""
    cfg = cfg or IKSettings()
    lower, upper = arm.limits.q_lower, arm.limits.q_upper
    q = np.asarray(q0, float).clip(lower, upper)
    target = se3(matmul(arm.T_base_world, T_world_target))
    model, data, fid = arm.model, arm.data, arm.flange_id
    err_norm = np.inf
    for it in range(cfg.max_iterations + 1):
        pin.framesForwardKinematics(model, data, q)
        iMd = data.oMf[fid].actInv(target)
        err = pin.log6(iMd).vector
        err_norm = vector_norm(err)
        if err_norm <= cfg.tolerance or it == cfg.max_iterations:
            break
        J = -matmul(
            pin.Jlog6(iMd.inverse()), pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
        )
        lam = cfg.damping + 1e-4 * err_norm**2
        dq = -matvec(J.T, solve_spd(matmul(J, J.T) + lam * _EYE6, err))
        step = np.abs(dq).max()
        if step > cfg.max_step_rad:
            dq *= cfg.max_step_rad / step
        q = (q + dq).clip(lower, upper)
    return IKResult(q=q, residual=err_norm, iterations=it, converged=err_norm <= cfg.tolerance)
