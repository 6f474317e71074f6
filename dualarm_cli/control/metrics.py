"""Tracking metrics of one closed-loop run (paper §6, Figure 8) and the barrier check.

All of them are computed after the run from the logged true state, the reference and the
error bounds, vectorized over time: the runner's loop stays free of bookkeeping.
``e2`` here is the *velocity* error ``θ̇ − θ̇d`` that Figure 8 plots, the same for every
controller (the backstepping error ``θ̇ − α`` of eq (15) differs from it by ``(k1 + s) e1``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from dualarm_cli.control.reference import ErrorBounds, JointReference, barrier_margin


class TrackingMetrics(NamedTuple):
    """Per-joint metrics, each shape (dof,), and the fraction of saturated steps.

    Attributes:
        max_abs_e1: max_t |θ − θd| [rad]. rms_e1: RMS of θ − θd [rad].
        max_abs_e2: max_t |θ̇ − θ̇d| [rad/s]. mean_abs_e2: mean of |θ̇ − θ̇d| [rad/s].
        min_margin: min_t min(k_b − e1, e1 + k_a) [rad]; negative: the barrier was left.
        peak_torque: max_t |τ| of the applied (clipped) torque [N·m].
        saturated_fraction: Fraction of control steps with any joint at its torque limit.
        saturated_fraction_per_joint: The same per joint, (dof,).
    """

    max_abs_e1: np.ndarray
    rms_e1: np.ndarray
    max_abs_e2: np.ndarray
    mean_abs_e2: np.ndarray
    min_margin: np.ndarray
    peak_torque: np.ndarray
    saturated_fraction: float
    saturated_fraction_per_joint: np.ndarray


def errors(
    q: np.ndarray, dq: np.ndarray, reference: JointReference
) -> tuple[np.ndarray, np.ndarray]:
    """``(e1, e2) = (θ − θd, θ̇ − θ̇d)`` on the first ``len(q)`` samples, each (n, dof)."""
    n = len(q)
    return q - reference.q[:n], dq - reference.dq[:n]


def tracking_metrics(
    q: np.ndarray,
    dq: np.ndarray,
    tau_cmd: np.ndarray,
    tau_max: np.ndarray,
    reference: JointReference,
    bounds: ErrorBounds,
) -> TrackingMetrics:
    """Metrics of one run.

    Args:
        q, dq: True joint positions [rad] and velocities [rad/s] at the control steps, (n, dof).
        tau_cmd: Commanded torques [N·m] before clipping, (n, dof).
        tau_max: Torque limits [N·m], (dof,).
        reference: The desired motion (at least n samples).
        bounds: The error bounds on the same grid.
    """
    n = len(q)
    e1, e2 = errors(q, dq, reference)
    margin = barrier_margin(e1, bounds.ka[:n], bounds.kb[:n])
    sat = np.abs(tau_cmd) >= tau_max
    tau = np.clip(tau_cmd, -tau_max, tau_max)
    return TrackingMetrics(
        max_abs_e1=np.abs(e1).max(axis=0),
        rms_e1=np.sqrt((e1**2).mean(axis=0)),
        max_abs_e2=np.abs(e2).max(axis=0),
        mean_abs_e2=np.abs(e2).mean(axis=0),
        min_margin=margin.min(axis=0),
        peak_torque=np.abs(tau).max(axis=0),
        saturated_fraction=float(sat.any(axis=1).mean()),
        saturated_fraction_per_joint=sat.mean(axis=0),
    )


def headline(m: TrackingMetrics) -> dict[str, float | int]:
    """Worst joint of each metric, as the one-row figures of the tracking table."""
    return {
        "max_abs_e1_rad": float(m.max_abs_e1.max()),
        "worst_joint_e1": int(m.max_abs_e1.argmax()) + 1,
        "rms_e1_rad": float(m.rms_e1.max()),
        "max_abs_e2_rad_s": float(m.max_abs_e2.max()),
        "mean_abs_e2_rad_s": float(m.mean_abs_e2.max()),
        "min_barrier_margin_rad": float(m.min_margin.min()),
        "joint_min_margin": int(m.min_margin.argmin()) + 1,
        "peak_torque_nm": float(m.peak_torque.max()),
        "saturated_fraction": m.saturated_fraction,
    }
