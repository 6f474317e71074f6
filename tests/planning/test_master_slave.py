"""Master–slave relations of §2: the grasp stays fixed, exact vs differential slave motion."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from dualarm_cli.config import IKConfig, PlannerConfig
from dualarm_cli.errors import IKError
from dualarm_cli.numerics import inv_se3, matmul, matvec, norm, solve_spd
from dualarm_cli.planning.master_slave import (
    _repeats_previous,
    relative_pose_error,
    slave_joint_path,
    slave_motion_differential,
    slave_motion_exact,
    solve_waypoints,
)
from dualarm_cli.planning.path import master_path
from dualarm_cli.robot.ik import solve_ik


@pytest.fixture(scope="module")
def waypoints(dual):
    p = PlannerConfig()
    poses = master_path(dual.left.fk(dual.q_left_start), p.displacement_m, p.n_steps)
    return poses, solve_waypoints(dual, poses, p.ik)


def test_waypoints_meet_tolerances(dual, waypoints):
    poses, wp = waypoints
    assert wp.q_left.shape == wp.q_right.shape == (51, 7)
    assert max(wp.residual_left.max(), wp.residual_right.max()) <= 1e-10
    assert wp.relative_pose_error.max() <= 1e-9
    np.testing.assert_allclose(wp.q_left[0], dual.q_left_start, atol=1e-12)
    np.testing.assert_allclose(wp.q_right[0], dual.q_right_start, atol=1e-9)
    for T, q in zip(poses, wp.q_left, strict=True):
        np.testing.assert_allclose(dual.left.fk(q), T, atol=1e-9)


def test_relative_pose_error_detects_a_broken_grasp(dual, waypoints):
    _, wp = waypoints
    bent = wp.q_right[10] + np.array([0, 0, 0, 0.01, 0, 0, 0])
    assert relative_pose_error(dual, wp.q_left[10], bent, dual.T_left_right) > 1e-3


def _master_motion(rng, n=6):
    dq = rng.normal(scale=0.2, size=(n, 7))
    ddq = rng.normal(scale=0.5, size=(n, 7))
    return dq, ddq


def test_exact_slave_velocity_matches_finite_difference_of_ik_path(dual, waypoints, rng):
    # Independent check: move the master along dq for ±h, solve the slave IK, central difference.
    _, wp = waypoints
    idx = [0, 17, 33, 50]
    dq_l, ddq_l = _master_motion(rng, len(idx))
    q_l, q_r = wp.q_left[idx], wp.q_right[idx]
    exact = slave_motion_exact(dual, dual.T_left_right, q_l, dq_l, ddq_l, q_r)
    assert exact.twist_residual.max() < 1e-10 and exact.accel_residual.max() < 1e-9
    h = 1e-5
    for k in range(len(idx)):
        J = dual.right.jacobian_local(q_r[k])
        fwd = slave_joint_path(dual, dual.T_left_right, [q_l[k] + h * dq_l[k]], q_r[k], IKConfig())
        bwd = slave_joint_path(dual, dual.T_left_right, [q_l[k] - h * dq_l[k]], q_r[k], IKConfig())
        fd = (fwd[0] - bwd[0]) / (2 * h)
        # Compare in the flange's task space (independent of the redundancy).
        np.testing.assert_allclose(J @ exact.dq[k], J @ fd, atol=1e-6)


def test_differential_method_error_shrinks_with_dt(dual, waypoints, rng):
    # Eq (7) reuses eq (5)'s velocity, whose O(Δt) error enters the acceleration as
    # 2·err/Δt_a: the acceleration error falls only when Δt/Δt_a and Δt_a both fall
    # (hence the paper's "Δt_a many times larger than Δt").
    _, wp = waypoints
    dq_l, ddq_l = _master_motion(rng, 3)
    q_l, q_r = wp.q_left[[5, 25, 45]], wp.q_right[[5, 25, 45]]

    def run(dt, dt_a):
        return slave_motion_differential(
            dual, dual.T_left_right, q_l, dq_l, ddq_l, q_r, dt, dt_a, IKConfig()
        )

    coarse, fine, finer = run(1e-2, 1e-1), run(1e-3, 1e-2), run(1e-5, 1e-3)
    assert fine.twist_residual.max() < coarse.twist_residual.max() / 5
    same_ratio = fine.accel_residual.max() / coarse.accel_residual.max()
    assert 0.1 < same_ratio < 1.0
    assert finer.accel_residual.max() < fine.accel_residual.max() / 3


def test_unreachable_waypoint_names_index_and_residual(dual):
    T0 = dual.left.fk(dual.q_left_start)
    poses = master_path(T0, (0.0, 0.0, 1.5), 50)
    with pytest.raises(IKError, match=r"waypoint \d+ \(left arm\): residual [0-9.e-]+ > tolerance"):
        solve_waypoints(dual, poses, IKConfig(max_iterations=60))


# --- repeated samples (the holds of the §6 timeline) are copied, not recomputed ----------


def _held_master(waypoints, rng):
    """Master samples with repeats: a hold at the first waypoint, a moving sample repeated
    (non-zero velocity), a sample that repeats only the previous one's joints, a hold at
    the last waypoint."""
    _, wp = waypoints
    q = wp.q_left[[0, 0, 0, 1, 1, 2, 2, 2, 3, 6, 6, 6]]
    dq, ddq = np.zeros_like(q), np.zeros_like(q)
    dq[3:9], ddq[3:9] = _master_motion(rng, 6)
    dq[6:8], ddq[6:8] = dq[5], ddq[5]  # samples 6 and 7 repeat sample 5 exactly
    return q, dq, ddq


def _slave_path_every_sample(dual, q_left, q_right0, cfg):
    """The slave path with IK solved at every sample (the computation the copies stand for)."""
    out, warm = [], np.asarray(q_right0, float)
    for q_l in q_left:
        res = solve_ik(dual.right, matmul(dual.left.fk(q_l), dual.T_left_right), warm, cfg)
        out.append(res.q)
        warm = res.q
    return np.array(out)


def _exact_every_sample(dual, q_l, dq_l, ddq_l, q_r):
    """The twist map evaluated at every sample, ``Jᵀ (J Jᵀ)⁻¹`` solved per sample."""
    T_rl = inv_se3(dual.T_left_right)
    Ad = pin.SE3(T_rl[:3, :3].copy(), T_rl[:3, 3].copy()).action
    dq, ddq, tw, ac = [], [], [], []
    for i in range(len(q_l)):
        V_L, A_L = dual.left.flange_twist_accel(q_l[i], dq_l[i], ddq_l[i])
        V_R, A_R = matvec(Ad, V_L), matvec(Ad, A_L)
        J = dual.right.jacobian_local(q_r[i])
        v = matvec(J.T, solve_spd(matmul(J, J.T), V_R))
        _, drift = dual.right.flange_twist_accel(q_r[i], v, np.zeros(7))
        a = matvec(J.T, solve_spd(matmul(J, J.T), A_R - drift))
        dq.append(v)
        ddq.append(a)
        tw.append(norm(matvec(J, v) - V_R))
        ac.append(norm(matvec(J, a) + drift - A_R))
    return np.array(dq), np.array(ddq), np.array(tw), np.array(ac)


def _same_bits(a, b) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_slave_path_copies_holds_bit_for_bit(dual, waypoints, rng):
    q_l, _, _ = _held_master(waypoints, rng)
    cfg = IKConfig().to_settings()
    got = slave_joint_path(dual, dual.T_left_right, q_l, dual.q_right_start, cfg)
    assert _same_bits(got, _slave_path_every_sample(dual, q_l, dual.q_right_start, cfg))


def test_exact_map_copies_holds_bit_for_bit(dual, waypoints, rng):
    q_l, dq_l, ddq_l = _held_master(waypoints, rng)
    q_r = slave_joint_path(dual, dual.T_left_right, q_l, dual.q_right_start, IKConfig())
    got = slave_motion_exact(dual, dual.T_left_right, q_l, dq_l, ddq_l, q_r)
    want = _exact_every_sample(dual, q_l, dq_l, ddq_l, q_r)
    for g, w in zip(got, want, strict=True):
        assert _same_bits(g, w)
    lean = slave_motion_exact(dual, dual.T_left_right, q_l, dq_l, ddq_l, q_r, residuals=False)
    assert _same_bits(lean.dq, got.dq) and _same_bits(lean.ddq, got.ddq)
    assert np.isnan(lean.twist_residual).all() and np.isnan(lean.accel_residual).all()


def test_differential_map_copies_holds_bit_for_bit(dual, waypoints, rng):
    q_l, dq_l, ddq_l = _held_master(waypoints, rng)
    q_r = slave_joint_path(dual, dual.T_left_right, q_l, dual.q_right_start, IKConfig())
    cfg = IKConfig().to_settings()
    got = slave_motion_differential(dual, dual.T_left_right, q_l, dq_l, ddq_l, q_r, 1e-3, 1e-2, cfg)
    for i in range(len(q_l)):  # each sample alone: nothing to copy from
        one = slave_motion_differential(
            dual, dual.T_left_right, *(a[[i]] for a in (q_l, dq_l, ddq_l, q_r)), 1e-3, 1e-2, cfg
        )
        for g, w in zip(got, one, strict=True):
            assert _same_bits(g[i], w[0])


def test_only_bit_identical_samples_count_as_repeats():
    a = np.array([[0.0, 1.0], [0.0, 1.0], [-0.0, 1.0], [-0.0, np.nextafter(1.0, 2.0)]])
    assert _repeats_previous(a).tolist() == [False, True, False, False]
    b = np.array([[1.0], [1.0], [2.0], [2.0]])
    assert _repeats_previous(a[:, :1], b).tolist() == [False, True, False, True]
