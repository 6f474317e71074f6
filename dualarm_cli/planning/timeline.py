"""The dual-arm reference in time: hold, the planned motion, hold (paper §4.3, §6).

The master's joint trajectory is the clamped quintic through its waypoints at the given
time intervals (zero velocity and acceleration at both ends, paper §5.2), evaluated by
the optimizer's own spline (:mod:`dualarm_cli.trajectory.bspline`, tested against scipy's
``make_interp_spline``), whose arithmetic has the same bits on every CPU. The slave
follows through the fixed grasp (§2): joints by warm-started IK at every sample,
velocities and accelerations by the exact twist map or by the paper's differential
method (:mod:`dualarm_cli.planning.master_slave`). Before and after the motion both arms
hold their first and last waypoints.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from dualarm_cli.planning.master_slave import (
    slave_joint_path,
    slave_motion_differential,
    slave_motion_exact,
)
from dualarm_cli.robot.dual import DualArm
from dualarm_cli.robot.ik import IKSettings
from dualarm_cli.trajectory.bspline import QuinticSplines, fit


class DualReference(NamedTuple):
    """Desired joints of both arms on a uniform time grid.

    Attributes:
        t: Times [s], (n,).
        q_left, dq_left, ddq_left: Master joints [rad], [rad/s], [rad/s²], (n, 7) each.
        q_right, dq_right, ddq_right: Slave joints, the same units and shapes.
        motion_start_s, motion_end_s: When the planned motion begins and ends [s].
    """

    t: np.ndarray
    q_left: np.ndarray
    dq_left: np.ndarray
    ddq_left: np.ndarray
    q_right: np.ndarray
    dq_right: np.ndarray
    ddq_right: np.ndarray
    motion_start_s: float
    motion_end_s: float


class ClampedQuintic(NamedTuple):
    """A clamped quintic through waypoints at given times; call it as ``spline(t, order)``.

    Attributes:
        start_s: Time of the first waypoint [s].
        spline: The spline, times measured from ``start_s``.
    """

    start_s: float
    spline: QuinticSplines

    def __call__(self, t: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0–3) at times ``t`` [s] (T,), clamped to the motion: (T, J)."""
        return self.spline(np.asarray(t, float) - self.start_s, order)


def clamped_quintic(t: np.ndarray, q: np.ndarray) -> ClampedQuintic:
    """Quintic interpolating spline of ``q`` (n, 7) at times ``t`` (n,), zero end vel/acc."""
    t = np.asarray(t, float)
    return ClampedQuintic(float(t[0]), fit(np.diff(t), np.asarray(q, float)))


def master_reference(
    q_waypoints: np.ndarray, intervals_s: np.ndarray, t: np.ndarray, start_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Master joints, velocities, accelerations (n, 7) at times ``t``, motion from ``start_s``.

    Outside the motion the master holds its first or last waypoint at rest.
    """
    knots = np.concatenate([[0.0], np.cumsum(intervals_s)])
    spline = clamped_quintic(knots, q_waypoints)
    tau = np.clip(np.asarray(t, float) - start_s, 0.0, knots[-1])
    moving = ((t - start_s) > 0.0) & ((t - start_s) < knots[-1])
    q = spline(tau)
    dq = np.where(moving[:, None], spline(tau, 1), 0.0)
    ddq = np.where(moving[:, None], spline(tau, 2), 0.0)
    return q, dq, ddq


def dual_reference(
    dual: DualArm,
    q_waypoints: np.ndarray,
    intervals_s: np.ndarray,
    hold_before_s: float,
    hold_after_s: float,
    dt_s: float,
    ik: IKSettings,
    slave_method: Literal["exact", "differential"] = "exact",
    dt_velocity_s: float = 1e-3,
    dt_acceleration_s: float = 1e-2,
) -> DualReference:
    """Both arms' reference: hold, master spline with its slave, hold, sampled every ``dt_s``.

    Args:
        dual: The two arms.
        q_waypoints: Master joint waypoints [rad], (N + 1, 7).
        intervals_s: The N time intervals [s], (N,).
        hold_before_s, hold_after_s: Rest before and after the motion [s].
        dt_s: Sampling period [s] (the control period).
        ik: IK settings for the slave joints.
        slave_method: ``exact`` twist map, or the paper's ``differential`` eqs (4)–(7).
        dt_velocity_s, dt_acceleration_s: Δt and Δt_a of eqs (5) and (7).
    """
    t_f = float(np.sum(intervals_s))
    n = round((hold_before_s + t_f + hold_after_s) / dt_s) + 1
    t = np.arange(n) * dt_s
    q_l, dq_l, ddq_l = master_reference(q_waypoints, intervals_s, t, hold_before_s)
    T_lr = dual.T_left_right
    q_r = slave_joint_path(dual, T_lr, q_l, dual.q_right_start, ik)
    if slave_method == "exact":
        slave = slave_motion_exact(dual, T_lr, q_l, dq_l, ddq_l, q_r, residuals=False)
    else:
        slave = slave_motion_differential(
            dual, T_lr, q_l, dq_l, ddq_l, q_r, dt_velocity_s, dt_acceleration_s, ik, False
        )
    return DualReference(
        t, q_l, dq_l, ddq_l, q_r, slave.dq, slave.ddq, hold_before_s, hold_before_s + t_f
    )
