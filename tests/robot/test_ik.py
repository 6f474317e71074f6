"""Inverse kinematics: convergence to 1e-10 from nearby starts, honest failure when unreachable."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm_cli.config import IKConfig
from dualarm_cli.robot.ik import pose_error, solve_ik


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_reaches_poses_of_random_configurations(arm, seed):
    rng = np.random.default_rng(seed)
    lo, hi = arm.limits.q_lower * 0.9, arm.limits.q_upper * 0.9
    q_true = rng.uniform(lo, hi)
    q0 = np.clip(q_true + rng.normal(scale=0.15, size=7), lo, hi)
    res = solve_ik(arm, arm.fk(q_true), q0, IKConfig())
    assert res.converged and res.residual <= 1e-10
    # Independent check of the reported residual through the full pose error.
    assert np.linalg.norm(pose_error(arm, res.q, arm.fk(q_true))) <= 1e-10
    np.testing.assert_allclose(arm.fk(res.q), arm.fk(q_true), atol=1e-9)


def test_target_out_of_reach_is_not_converged(arm):
    T = arm.fk(np.zeros(7))
    T[2, 3] += 1.0  # 1 m above the fully stretched arm
    res = solve_ik(arm, T, np.zeros(7), IKConfig(max_iterations=50))
    assert not res.converged and res.residual > 0.5 and res.iterations == 50


def test_solution_respects_joint_limits(arm, rng):
    T = arm.fk(np.array([0.0, 1.0, 0.0, 1.5, 0.0, 1.0, 0.0]))
    res = solve_ik(arm, T, np.zeros(7), IKConfig())
    assert arm.within_limits(res.q)


def test_respects_base_offset(dual):
    T = dual.right.fk(dual.q_right_start)
    res = solve_ik(dual.right, T, dual.q_right_start + 0.05, IKConfig())
    assert res.converged
    np.testing.assert_allclose(dual.right.fk(res.q), T, atol=1e-9)
