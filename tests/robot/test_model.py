"""The MJCF model against the DH table, MuJoCo against Pinocchio, and the paper's start poses."""

from __future__ import annotations

import math
from fractions import Fraction

import mujoco
import numpy as np
import pytest

from dualarm_cli.errors import ModelError
from dualarm_cli.robot import iiwa14_data as data
from dualarm_cli.robot.dh import dh_fk
from dualarm_cli.robot.mjcf_builder import ARM_XML, build_arm_xml
from dualarm_cli.robot.model import Arm, read_limits, resolve_model_file, translation, vector_norm


def random_configs(arm, rng, n):
    return rng.uniform(arm.limits.q_lower, arm.limits.q_upper, size=(n, 7))


def test_committed_model_equals_builder_output():
    assert ARM_XML.read_text() == build_arm_xml()


def test_fk_matches_dh_at_random_configurations(arm, rng):
    Q = random_configs(arm, rng, 200)
    T_dh = dh_fk(Q)
    for q, T_ref in zip(Q, T_dh, strict=True):
        T = arm.fk(q)
        np.testing.assert_allclose(T[:3, 3], T_ref[:3, 3], atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], T_ref[:3, :3], atol=1e-9)


def test_dh_reference_depends_on_its_table():
    # The check above would pass vacuously if dh_fk ignored its table: perturb d3 by 1 cm.
    q = np.array([0.3, -0.5, 0.2, 1.0, -0.4, 0.8, 0.1])
    table = list(data.DH_TABLE)
    table[2] = (0.43, 0.0, np.pi / 2)
    assert np.abs(dh_fk(q, table=tuple(table))[:3, 3] - dh_fk(q)[:3, 3]).max() > 1e-3


def test_paper_start_poses_put_both_flanges_down_0_3_m_apart(dual):
    T_left = dual.left.fk(dual.q_left_start)
    T_right = dual.right.fk(dual.q_right_start)
    np.testing.assert_allclose(T_left[:3, 3], [0.0999, 0.4999, 0.4998], atol=1e-4)
    np.testing.assert_allclose(T_right[:3, 3], [0.4001, 0.4999, 0.4998], atol=1e-4)
    down = np.array([0.0, 0.0, -1.0])
    assert T_left[:3, 2] @ down > 0.9999 and T_right[:3, 2] @ down > 0.9999
    assert abs(np.linalg.norm(T_right[:3, 3] - T_left[:3, 3]) - 0.3) < 1e-3


def test_joint_ranges_are_radians():
    m = mujoco.MjModel.from_xml_path(str(ARM_XML))
    np.testing.assert_allclose(m.jnt_range[:, 1], np.deg2rad(data.Q_LIMIT_DEG), rtol=1e-9)
    assert np.all(m.jnt_range[:, 1] < np.pi + 0.1)


def test_limits_armature_damping_and_actuators_read_back():
    lim = read_limits(ARM_XML)
    np.testing.assert_allclose(lim.tau_max, data.TAU_LIMIT_NM)
    np.testing.assert_allclose(lim.dq_max, np.deg2rad(data.DQ_LIMIT_DEG_S))
    m = mujoco.MjModel.from_xml_path(str(ARM_XML))
    np.testing.assert_allclose(m.dof_armature, data.ARMATURE_KGM2)
    np.testing.assert_allclose(m.dof_damping, data.DAMPING_NMS_RAD)
    assert all(m.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT)
    assert np.all(m.actuator_gear[:, 0] == 1.0)
    assert abs(m.body_mass[2:].sum() - sum(x[0] for x in data.URDF_INERTIALS)) < 1e-9


def _mujoco_state(m, d, q):
    d.qpos[:] = q
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)


def test_mujoco_and_pinocchio_agree_on_pose_mass_matrix_gravity(arm, rng):
    m = mujoco.MjModel.from_xml_path(str(ARM_XML))
    d = mujoco.MjData(m)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "flange")
    M_mj = np.zeros((7, 7))
    for q in random_configs(arm, rng, 30):
        _mujoco_state(m, d, q)
        T = arm.fk(q)
        np.testing.assert_allclose(d.site_xpos[site], T[:3, 3], atol=1e-10)
        np.testing.assert_allclose(d.site_xmat[site].reshape(3, 3), T[:3, :3], atol=1e-10)
        mujoco.mj_fullM(m, d, M_mj)
        np.testing.assert_allclose(M_mj, arm.mass_matrix(q), atol=1e-9)
        np.testing.assert_allclose(d.qfrc_bias, arm.gravity(q), atol=1e-8)


def test_mujoco_and_pinocchio_agree_on_bias_with_velocity(arm, rng):
    m = mujoco.MjModel.from_xml_path(str(ARM_XML))
    d = mujoco.MjData(m)
    for q in random_configs(arm, rng, 10):
        dq = rng.normal(size=7)
        d.qpos[:], d.qvel[:] = q, dq
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.qfrc_bias, arm.inverse_dynamics(q, dq, np.zeros(7)), atol=1e-8)


def test_jacobian_matches_finite_differences(arm, rng):
    import pinocchio as pin

    for q in random_configs(arm, rng, 5):
        J = arm.jacobian_local(q)
        T0 = arm.fk(q)
        eps = 1e-6
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = eps
            Tj = arm.fk(q + dq)
            twist = pin.log6(pin.SE3(np.linalg.inv(T0) @ Tj)).vector / eps
            np.testing.assert_allclose(J[:, j], twist, atol=1e-5)


def test_base_offset_moves_flange(arm):
    other = Arm(T_world_base=translation([0.5, 0.0, 0.0]))
    q = np.zeros(7)
    np.testing.assert_allclose(other.fk(q)[:3, 3] - arm.fk(q)[:3, 3], [0.5, 0, 0], atol=1e-12)


def test_unknown_model_file_lists_packaged_models():
    with pytest.raises(ModelError, match=r"packaged models are: .*iiwa14\.xml"):
        resolve_model_file("iiwa15.xml")


def test_dual_scene_loads_both_arms_box_and_inactive_welds(dual):
    from dualarm_cli.robot.model import MODEL_DIR

    m = mujoco.MjModel.from_xml_path(str(MODEL_DIR / "dual_arm_scene.xml"))
    d = mujoco.MjData(m)
    assert m.nu == 14 and m.neq == 2 and not m.eq_active0.any()
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "box")
    assert m.body_mass[box] == pytest.approx(10.0)
    left = [m.joint(f"left_joint{i}").qposadr[0] for i in range(1, 8)]
    right = [m.joint(f"right_joint{i}").qposadr[0] for i in range(1, 8)]
    d.qpos[left], d.qpos[right] = dual.q_left_start, dual.q_right_start
    mujoco.mj_forward(m, d)
    for side, arm, q in (
        ("left", dual.left, dual.q_left_start),
        ("right", dual.right, dual.q_right_start),
    ):
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_flange")
        np.testing.assert_allclose(d.site_xpos[sid], arm.fk(q)[:3, 3], atol=1e-10)
        grasp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"box_{side}_grasp")
        # The box's grasp sites sit on the flanges at the start pose (to 1 mm).
        assert np.linalg.norm(d.site_xpos[grasp] - d.site_xpos[sid]) < 1e-3


def test_vector_norm_is_the_index_order_sum_of_squares(rng):
    """``sqrt`` of the exactly summed squares (BLAS's dot rounds per CPU kernel)."""
    for size in (3, 4, 6, 7):
        for v in rng.normal(scale=10.0 ** rng.integers(-12, 6), size=(200, size)):
            exact = sum(Fraction(float(x * x)) for x in v)  # the squares as rounded
            assert vector_norm(v) == math.sqrt(float(exact))
            assert vector_norm(v) == pytest.approx(float(np.linalg.norm(v)), rel=1e-15)
    assert vector_norm(np.zeros(3)) == 0.0 and np.isnan(vector_norm(np.array([np.nan, 1.0])))
