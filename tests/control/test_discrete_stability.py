"""The sampled-loop map of the stability check, against independent derivations.

The map claims to be MuJoCo's ``implicitfast`` step of a joint PD with the torque held over
the step. It is checked against (a) the 2×2 map worked out by hand for one joint, (b) known
spectral radii (deadbeat gains: 0; the velocity-loop bound ``h K_d = 2m + h D``), and (c) the
Jacobian of one real ``mujoco.mj_step`` of a two-link arm with damping and armature.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.control.discrete_stability import sampled_pd_map, scan, spectral_radius
from dualarm_cli.runtime.mujoco_import import mujoco


def one_joint_by_hand(m, kp, kd, h, damping):
    """(M + hD) v⁺ = M v − h (kp e + kd v), e⁺ = e + h v⁺, written out for a scalar joint."""
    mu = m + h * damping
    return np.array(
        [
            [1 - h * h * kp / mu, h * (m - h * kd) / mu],
            [-h * kp / mu, (m - h * kd) / mu],
        ]
    )


@pytest.mark.parametrize(
    ("m", "kp", "kd", "h", "damping"),
    [(1.0, 100.0, 20.0, 0.01, 0.0), (0.05, 900.0, 35.0, 0.002, 0.7), (3.0, 1e4, 1e3, 0.001, 5.0)],
)
def test_one_joint_map_is_the_hand_derived_matrix(m, kp, kd, h, damping):
    """One joint: every entry of the map equals the hand derivation (a changed map fails)."""
    T = sampled_pd_map(np.array([[m]]), np.array([kp]), np.array([kd]), h, np.array([damping]))
    np.testing.assert_allclose(T, one_joint_by_hand(m, kp, kd, h, damping), rtol=1e-13, atol=0)


@pytest.mark.parametrize("damping", [0.0, 2.0])
def test_deadbeat_gains_have_spectral_radius_zero(damping):
    """kd = m/h and kp = (m + hD)/h² make the map nilpotent: both eigenvalues are 0."""
    m, h = 0.4, 0.002
    kd, kp = m / h, (m + h * damping) / h**2
    T = sampled_pd_map(np.array([[m]]), np.array([kp]), np.array([kd]), h, np.array([damping]))
    np.testing.assert_allclose(T @ T, 0.0, atol=1e-9)
    assert spectral_radius(T) < 1e-6


@pytest.mark.parametrize("damping", [0.0, 10.0])
def test_velocity_loop_goes_unstable_at_h_kd_equal_2m_plus_hd(damping):
    """With little stiffness, the eigenvalue (m − h kd)/(m + h D) crosses −1 at h kd = 2m + hD."""
    m, h, kp = 1.0, 0.01, 1e-3
    bound = (2 * m + h * damping) / h
    radius = {
        s: spectral_radius(
            sampled_pd_map(np.array([[m]]), np.array([kp]), np.array([s * bound]), h, [damping])
        )
        for s in (0.97, 1.03)
    }
    assert radius[0.97] < 1 < radius[1.03]
    assert radius[1.03] == pytest.approx((1.03 * h * bound - m) / (m + h * damping), rel=1e-6)


TWO_LINKS = """
<mujoco>
  <option timestep="{h}" integrator="implicitfast" gravity="0 0 0"/>
  <worldbody>
    <body>
      <joint name="j1" type="hinge" axis="0 1 0" damping="{d1}" armature="0.02"/>
      <inertial pos="0.2 0 0" mass="2.0" diaginertia="0.01 0.03 0.03"/>
      <body pos="0.4 0 0">
        <joint name="j2" type="hinge" axis="0 1 0" damping="{d2}" armature="0.005"/>
        <inertial pos="0.15 0 0.02" mass="0.8" diaginertia="0.002 0.006 0.005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def mujoco_step_jacobian(model, q0, kp, kd, eps=1e-7):
    """d(e⁺, v⁺)/d(e, v) of one mj_step with τ = −kp e − kd v held, by central differences."""
    d = mujoco.MjData(model)

    def step(x):
        n = len(q0)
        d.qpos[:], d.qvel[:] = q0 + x[:n], x[n:]
        d.qfrc_applied[:] = -kp * x[:n] - kd * x[n:]
        mujoco.mj_step(model, d)
        return np.concatenate([d.qpos - q0, d.qvel])

    basis = np.eye(2 * len(q0)) * eps
    return np.column_stack([(step(b) - step(-b)) / (2 * eps) for b in basis])


@pytest.mark.parametrize(
    ("h", "kp", "kd"), [(0.002, [300.0, 80.0], [30.0, 6.0]), (0.01, [50.0, 20.0], [8.0, 3.0])]
)
def test_two_link_map_is_the_jacobian_of_a_mujoco_step(h, kp, kd):
    """Two coupled joints with damping and armature: the map equals MuJoCo's own step."""
    damping = np.array([1.5, 0.3])
    model = mujoco.MjModel.from_xml_string(TWO_LINKS.format(h=h, d1=damping[0], d2=damping[1]))
    q0 = np.array([0.3, -0.9])
    d = mujoco.MjData(model)
    d.qpos[:] = q0
    mujoco.mj_forward(model, d)
    M = np.zeros((2, 2))
    mujoco.mj_fullM(model, d, M)
    kp, kd = np.array(kp), np.array(kd)
    T = sampled_pd_map(M, kp, kd, h, damping)
    np.testing.assert_allclose(T, mujoco_step_jacobian(model, q0, kp, kd), rtol=1e-6, atol=1e-7)
    radius = scan(M[None], kp, kd, h, damping).radius[0]
    assert radius == pytest.approx(
        spectral_radius(mujoco_step_jacobian(model, q0, kp, kd)), rel=1e-6
    )
