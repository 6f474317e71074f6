"""The hold–motion–hold reference of both arms."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.config import IKConfig, PlanStageConfig
from dualarm_cli.planning.master_slave import relative_pose_error
from dualarm_cli.planning.timeline import dual_reference, master_reference
from dualarm_cli.stages.plan import compute_plan


@pytest.fixture(scope="module")
def q_waypoints(dual):
    return compute_plan(PlanStageConfig(), dual).waypoints.q_left


def test_master_passes_waypoints_and_rests_outside_the_motion(q_waypoints, rng):
    intervals = rng.uniform(0.05, 1.0, 50)
    knots = 1.0 + np.concatenate([[0.0], np.cumsum(intervals)])
    t = np.concatenate([[0.0, 0.5], knots, [knots[-1] + 0.5]])
    q, dq, ddq = master_reference(q_waypoints, intervals, t, start_s=1.0)
    np.testing.assert_allclose(q[2:-1], q_waypoints, atol=1e-10)
    np.testing.assert_allclose(q[:2], q_waypoints[[0, 0]], atol=1e-12)
    np.testing.assert_allclose(q[-1], q_waypoints[-1], atol=1e-12)
    assert np.abs(dq[[0, 1, -1]]).max() == 0.0 and np.abs(ddq[[0, 1, -1]]).max() == 0.0


def test_master_velocity_is_the_derivative_of_position(q_waypoints):
    intervals = np.full(50, 0.2)
    t = np.linspace(0.3, 10.7, 10401)
    q, dq, ddq = master_reference(q_waypoints, intervals, t, start_s=0.5)
    h = t[1] - t[0]
    # The clamped quintic starts and stops with a jerk step: skip the samples astride it.
    smooth = (np.abs(t - 0.5) > 3 * h) & (np.abs(t - 10.5) > 3 * h)
    np.testing.assert_allclose(np.gradient(q, h, axis=0)[smooth], dq[smooth], atol=1e-4)
    np.testing.assert_allclose(np.gradient(dq, h, axis=0)[smooth], ddq[smooth], atol=1e-3)


def test_slave_keeps_the_grasp_and_moves_consistently(dual, q_waypoints):
    ref = dual_reference(dual, q_waypoints, np.full(50, 0.1), 0.2, 0.2, 5e-3, IKConfig())
    assert ref.t[-1] == pytest.approx(5.4) and ref.motion_start_s == 0.2
    for i in range(0, len(ref.t), 97):
        assert relative_pose_error(dual, ref.q_left[i], ref.q_right[i], dual.T_left_right) < 1e-9
    # Slave velocity integrates to the slave joint path (in the flange's task space).
    h = ref.t[1] - ref.t[0]
    fd = np.gradient(ref.q_right, h, axis=0)
    for i in range(60, len(ref.t) - 60, 113):
        J = dual.right.jacobian_local(ref.q_right[i])
        np.testing.assert_allclose(J @ fd[i], J @ ref.dq_right[i], atol=2e-3)
