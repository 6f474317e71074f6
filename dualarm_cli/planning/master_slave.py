"""Master–slave motion of the two arms, paper §2 eqs (1)–(7).

The right (slave) flange is tied to the left (master) flange by the fixed relative pose
``T_left_right`` of eq (3): ``T_world_right = T_world_left · T_left_right``. Given the
master joint motion, the slave joints follow by inverse kinematics, and the slave joint
velocities and accelerations by one of two methods:

* **differential** (the paper's eqs 4–7): push the master joints forward by
  ``dq Δt`` (eq 5) or ``dq Δt_a + ½ ddq Δt_a²`` (eq 7), map the new master pose through
  ``T_left_right`` (eq 6), solve the slave IK there, and difference. It is a finite
  difference, with an error of order Δt (velocity) and Δt_a (acceleration).
* **exact**: with the grasp rigid, the slave flange's body twist is the master's moved by
  the constant ``T_right_left``: ``V_R = Ad(T_right_left) V_L`` and likewise its
  derivative ``A_R = Ad(T_right_left) A_L``. Then ``dq_R = J_R⁺ V_R`` and
  ``ddq_R = J_R⁺ (A_R − J̇_R dq_R)``, the minimum-norm solutions (the slave's one redundant
  degree of freedom is not driven).

Both are judged by the grasp's twist residual ``‖J_R dq_R − V_R‖`` (and its acceleration
counterpart), which does not depend on how the redundancy is resolved.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from dualarm_cli.errors import IKError
from dualarm_cli.numerics import inv_se3, matmul, matvec, min_norm_solve, norm
from dualarm_cli.robot.dual import DualArm
from dualarm_cli.robot.ik import IKSettings, solve_ik
from dualarm_cli.robot.model import Arm, se3


class Waypoints(NamedTuple):
    """Joint waypoints of both arms.

    Attributes:
        q_left, q_right: Joints [rad], (n, 7) each.
        residual_left, residual_right: IK residuals ‖log6‖, (n,) each.
        relative_pose_error: ‖log6((T_L⁻¹ T_R)⁻¹ … T_left_right)‖ of the solved joints, (n,).
    """

    q_left: np.ndarray
    q_right: np.ndarray
    residual_left: np.ndarray
    residual_right: np.ndarray
    relative_pose_error: np.ndarray


class SlaveMotion(NamedTuple):
    """Slave joint velocities and accelerations, with the grasp residuals they leave.

    Attributes:
        dq, ddq: [rad/s], [rad/s²], (n, 7) each.
        twist_residual: ‖J_R dq_R − V_R‖ per sample, (n,).
        accel_residual: ‖J_R ddq_R + J̇_R dq_R − A_R‖ per sample, (n,).
    """

    dq: np.ndarray
    ddq: np.ndarray
    twist_residual: np.ndarray
    accel_residual: np.ndarray


def _ik_or_raise(arm: Arm, T: np.ndarray, q0: np.ndarray, cfg: IKSettings, what: str) -> tuple:
    res = solve_ik(arm, T, q0, cfg)
    if not res.converged:
        p = T[:3, 3]
        raise IKError(
            f"inverse kinematics failed at {what}: residual {res.residual:.3g} > tolerance "
            f"{cfg.tolerance:g} after {res.iterations} iterations (target at "
            f"x={p[0]:.4f}, y={p[1]:.4f}, z={p[2]:.4f} m; is it within reach and the joint limits?)"
        )
    return res.q, res.residual


def relative_pose_error(
    dual: DualArm, q_left: np.ndarray, q_right: np.ndarray, T_left_right: np.ndarray
) -> float:
    """‖log6(T_left_right⁻¹ · T_world_left⁻¹ T_world_right)‖ of one joint pair."""
    T_lr = matmul(inv_se3(dual.left.fk(q_left)), dual.right.fk(q_right))
    return norm(pin.log6(se3(matmul(inv_se3(T_left_right), T_lr))).vector)


def solve_waypoints(
    dual: DualArm, poses_left: np.ndarray, cfg: IKSettings, progress=None
) -> Waypoints:
    """IK of both arms along master poses (n, 4, 4), each warm-started from the previous."""
    T_lr = dual.T_left_right
    n = len(poses_left)
    q_l, q_r = np.zeros((n, 7)), np.zeros((n, 7))
    r_l, r_r, rel = np.zeros(n), np.zeros(n), np.zeros(n)
    warm_l, warm_r = dual.q_left_start, dual.q_right_start
    for i, T_wl in enumerate(poses_left):
        q_l[i], r_l[i] = _ik_or_raise(dual.left, T_wl, warm_l, cfg, f"waypoint {i} (left arm)")
        q_r[i], r_r[i] = _ik_or_raise(
            dual.right, matmul(T_wl, T_lr), warm_r, cfg, f"waypoint {i} (right arm)"
        )
        rel[i] = relative_pose_error(dual, q_l[i], q_r[i], T_lr)
        warm_l, warm_r = q_l[i], q_r[i]
        if progress is not None:
            progress()
    return Waypoints(q_l, q_r, r_l, r_r, rel)


def _master_twists(dual: DualArm, q, dq, ddq, T_right_left: pin.SE3):
    """Slave target twist and its derivative from the master's (each (6,))."""
    V_L, A_L = dual.left.flange_twist_accel(q, dq, ddq)
    Ad = T_right_left.action
    return matvec(Ad, V_L), matvec(Ad, A_L)


def _residuals(arm: Arm, q_r, dq_r, ddq_r, V_R, A_R) -> tuple[float, float]:
    J = arm.jacobian_local(q_r)
    _, drift = arm.flange_twist_accel(q_r, dq_r, np.zeros(7))
    return norm(matvec(J, dq_r) - V_R), norm(matvec(J, ddq_r) + drift - A_R)


def _repeats_previous(*samples) -> np.ndarray:
    """``out[i]``: sample ``i`` has bit for bit the inputs of sample ``i − 1`` (n,) bool.

    Each argument is (n, 7) [rad, rad/s or rad/s²]. Bits are compared, not values
    (``−0.0`` and ``0.0`` differ), so a repeat is exactly a sample whose computation would
    repeat the previous one's.
    """
    rows = [np.ascontiguousarray(s, dtype=float).view(np.int64) for s in samples]
    out = np.zeros(len(rows[0]), bool)
    out[1:] = True
    for r in rows:
        out[1:] &= (r[1:] == r[:-1]).all(axis=1)
    return out


def slave_motion_exact(
    dual: DualArm,
    T_left_right: np.ndarray,
    q_left,
    dq_left,
    ddq_left,
    q_right,
    residuals: bool = True,
) -> SlaveMotion:
    """Exact slave velocities/accelerations by the rigid-grasp twist map (arrays (n, 7)).

    A sample whose inputs equal the previous sample's (the master standing still in the
    holds of the §6 timeline) gets that sample's outputs copied: the map is a function of
    the sample alone, so the copy is what computing it again would give, bit for bit.

    Args:
        dual: The two arms. T_left_right: The fixed grasp (4, 4).
        q_left, dq_left, ddq_left: Master joints [rad], [rad/s], [rad/s²], (n, 7).
        q_right: Slave joints [rad] (n, 7), e.g. from :func:`slave_joint_path`.
        residuals: Also compute the grasp residuals; ``False`` leaves them NaN (the
            transport reference uses only ``dq`` and ``ddq``).
    """
    T_rl = se3(inv_se3(T_left_right))
    n = len(q_left)
    dq, ddq, tw, ac = np.zeros((n, 7)), np.zeros((n, 7)), np.zeros(n), np.zeros(n)
    if not residuals:
        tw[:], ac[:] = np.nan, np.nan
    repeat = _repeats_previous(q_left, dq_left, ddq_left, q_right)
    new = np.flatnonzero(~repeat)
    for i in new:
        J = dual.right.jacobian_local(q_right[i])
        V_R, A_R = _master_twists(dual, q_left[i], dq_left[i], ddq_left[i], T_rl)
        dq[i] = min_norm_solve(J, V_R)
        _, drift = dual.right.flange_twist_accel(q_right[i], dq[i], np.zeros(7))
        ddq[i] = min_norm_solve(J, A_R - drift)
        if residuals:
            tw[i], ac[i] = _residuals(dual.right, q_right[i], dq[i], ddq[i], V_R, A_R)
    src = _last_computed(repeat)
    return SlaveMotion(dq[src], ddq[src], tw[src], ac[src])


def _last_computed(repeat: np.ndarray) -> np.ndarray:
    """Per sample, the index of the latest sample at or before it that is not a repeat."""
    return np.maximum.accumulate(np.where(repeat, 0, np.arange(len(repeat))))


def slave_motion_differential(
    dual: DualArm,
    T_left_right: np.ndarray,
    q_left,
    dq_left,
    ddq_left,
    q_right,
    dt: float,
    dt_a: float,
    cfg: IKSettings,
    residuals: bool = True,
) -> SlaveMotion:
    """The paper's differential-motion slave velocities (eqs 4–6) and accelerations (eq 7).

    As for :func:`slave_motion_exact`, a sample repeating the previous one's inputs gets
    its outputs copied, and ``residuals=False`` leaves the residuals NaN.
    """
    T_rl = se3(inv_se3(T_left_right))
    n = len(q_left)
    dq, ddq, tw, ac = np.zeros((n, 7)), np.zeros((n, 7)), np.zeros(n), np.zeros(n)
    if not residuals:
        tw[:], ac[:] = np.nan, np.nan
    repeat = _repeats_previous(q_left, dq_left, ddq_left, q_right)
    for i in np.flatnonzero(~repeat):
        q_l, q_r = q_left[i], q_right[i]
        T_next = matmul(dual.left.fk(q_l + dq_left[i] * dt), T_left_right)  # eqs (4)–(6)
        q_next, _ = _ik_or_raise(dual.right, T_next, q_r, cfg, f"sample {i} (eq 5)")
        dq[i] = (q_next - q_r) / dt
        dq_l_a = dq_left[i] * dt_a + 0.5 * ddq_left[i] * dt_a**2  # eq (7)
        T_next_a = matmul(dual.left.fk(q_l + dq_l_a), T_left_right)
        q_next_a, _ = _ik_or_raise(dual.right, T_next_a, q_r, cfg, f"sample {i} (eq 7)")
        ddq[i] = 2.0 * (q_next_a - q_r - dq[i] * dt_a) / dt_a**2
        if residuals:
            V_R, A_R = _master_twists(dual, q_l, dq_left[i], ddq_left[i], T_rl)
            tw[i], ac[i] = _residuals(dual.right, q_r, dq[i], ddq[i], V_R, A_R)
    src = _last_computed(repeat)
    return SlaveMotion(dq[src], ddq[src], tw[src], ac[src])


def slave_joint_path(
    dual: DualArm,
    T_left_right: np.ndarray,
    q_left: np.ndarray,
    q_right0: np.ndarray,
    cfg: IKSettings,
) -> np.ndarray:
    """Slave joints (n, 7) along master joints (n, 7), IK warm-started sample to sample.

    Where the master stands still (the holds of the §6 timeline) the target repeats; IK
    warm-started at its own converged solution stops at its first residual, already
    within tolerance, and returns that start unchanged, so the previous row is copied.
    """
    q_left = np.asarray(q_left, float)
    out = np.zeros_like(q_left)
    warm = np.asarray(q_right0, float)
    repeat = _repeats_previous(q_left)
    for i, q_l in enumerate(q_left):
        if repeat[i]:
            out[i] = out[i - 1]
            continue
        out[i], _ = _ik_or_raise(
            dual.right,
            matmul(dual.left.fk(q_l), T_left_right),
            warm,
            cfg,
            f"sample {i} (right arm)",
        )
        warm = out[i]
    return out
