"""Tracking metrics (paper §6, Figure 8) on a crafted run whose every value is known by hand."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.control.metrics import headline, tracking_metrics
from dualarm_cli.control.reference import ErrorBounds, JointReference

#: Four control steps, two joints. The reference has two extra samples that must be ignored.
Q_D = np.array([[1.0, -1.0], [1.0, -1.0], [1.0, -1.0], [1.0, -1.0], [9.0, 9.0], [9.0, 9.0]])
DQ_D = np.array([[0.5, 0.0], [0.5, 0.0], [0.5, 0.0], [0.5, 0.0], [9.0, 9.0], [9.0, 9.0]])
E1 = np.array([[0.1, 0.0], [-0.2, 0.05], [0.0, 0.05], [0.05, -0.1]])
#: Joint 1: |e2| = 0, 1, 3, 0 (mean 1, max 3); joint 2: |e2| = 0.5 at every step.
E2 = np.array([[0.0, 0.5], [1.0, -0.5], [-3.0, 0.5], [0.0, -0.5]])


def crafted_metrics():
    ref = JointReference(np.arange(6) * 0.01, Q_D, DQ_D, np.zeros((6, 2)))
    ka = np.full((6, 2), 0.3)
    kb = np.full((6, 2), 0.15)
    bounds = ErrorBounds(ka, kb, np.zeros((6, 2)), np.zeros((6, 2)))
    tau_cmd = np.array([[10.0, 1.0], [-25.0, 1.0], [5.0, 4.0], [0.0, -3.0]])
    tau_max = np.array([20.0, 4.0])
    q, dq = Q_D[:4] + E1, DQ_D[:4] + E2
    return tracking_metrics(q, dq, tau_cmd, tau_max, ref, bounds)


def test_velocity_error_mean_and_max_differ_and_match_hand_values():
    """mean |e2| and max |e2| per joint, by hand; a mean computed as a max (or RMS) fails."""
    m = crafted_metrics()
    np.testing.assert_allclose(m.mean_abs_e2, [1.0, 0.5], rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.max_abs_e2, [3.0, 0.5], rtol=0, atol=1e-12)


def test_position_error_margin_torque_and_saturation_match_hand_values():
    """Every other metric of the crafted run, by hand (guards the axis and the sign of each)."""
    m = crafted_metrics()
    np.testing.assert_allclose(m.max_abs_e1, [0.2, 0.1], atol=1e-12)
    rms = [np.sqrt((0.01 + 0.04 + 0 + 0.0025) / 4), np.sqrt((0 + 0.0025 + 0.0025 + 0.01) / 4)]
    np.testing.assert_allclose(m.rms_e1, rms, atol=1e-12)
    # min over t of min(kb − e1, e1 + ka): joint 1 at e1 = 0.1 → 0.05; joint 2 at 0.05 → 0.1
    np.testing.assert_allclose(m.min_margin, [0.05, 0.1], atol=1e-12)
    np.testing.assert_allclose(m.peak_torque, [20.0, 4.0])  # the applied torque is clipped
    assert m.saturated_fraction == pytest.approx(0.5)  # steps 2 (joint 1) and 3 (joint 2)
    np.testing.assert_allclose(m.saturated_fraction_per_joint, [0.25, 0.25])


def test_headline_takes_the_worst_joint_of_each_metric():
    """The one-row table: worst joint of each metric, with 1-based joint numbers."""
    h = headline(crafted_metrics())
    assert h["mean_abs_e2_rad_s"] == pytest.approx(1.0)
    assert h["max_abs_e2_rad_s"] == pytest.approx(3.0)
    assert h["max_abs_e1_rad"] == pytest.approx(0.2) and h["worst_joint_e1"] == 1
    assert h["min_barrier_margin_rad"] == pytest.approx(0.05) and h["joint_min_margin"] == 1
    assert h["peak_torque_nm"] == pytest.approx(20.0)
