"""Computed torque (the model-based reference): Pinocchio RNEA equals MuJoCo's inverse dynamics."""

from __future__ import annotations

import mujoco
import numpy as np

from dualarm_cli.control import ComputedTorqueController, sinusoid_reference
from dualarm_cli.sim import SimSettings, SlotTask, arm_slot, build_model, simulate


def test_torque_is_mujoco_inverse_dynamics_of_the_reference_acceleration(arm, rng):
    """τ = M a_ref + C θ̇ + g + D θ̇ with a_ref = θ̈d − K_d ė − K_p e, checked by mj_inverse."""
    model = build_model("iiwa14.xml")
    data = mujoco.MjData(model)
    ref = sinusoid_reference(np.linspace(0, 3, 31), 7)
    ctrl = ComputedTorqueController(arm, bandwidth_rad_s=8.0, damping_ratio=0.9)
    ctrl.start(ref, None, 0.1)
    for k in range(0, 31, 3):
        q, dq = rng.uniform(-1.5, 1.5, 7), rng.uniform(-1, 1, 7)
        a_ref = ref.ddq[k] - 2 * 0.9 * 8.0 * (dq - ref.dq[k]) - 64.0 * (q - ref.q[k])
        data.qpos[:], data.qvel[:], data.qacc[:] = q, dq, a_ref
        mujoco.mj_inverse(model, data)
        np.testing.assert_allclose(ctrl.torque(k, q, dq), data.qfrc_inverse, atol=1e-8)


def test_error_follows_the_designed_second_order_response(arm):
    """With the model exact, e(t) = e0 (1 + ωt) e^(−ωt) for ζ = 1 from e(0) = e0, ė(0) = 0."""
    n, dt, w = 1000, 1e-3, 10.0
    ref = sinusoid_reference(dt * np.arange(n), 7)
    model = build_model("iiwa14.xml")
    e0 = np.full(7, 0.02)
    task = SlotTask(
        arm_slot(model), ComputedTorqueController(arm, w, 1.0), ref, q0=ref.q[0] + e0, dq0=ref.dq[0]
    )
    log = simulate(model, [task], SimSettings(n, dt)).logs[0]
    e = log.q - ref.q
    t = log.t[:, None]
    want = e0 * (1 + w * t) * np.exp(-w * t)
    assert np.abs(e - want).max() < 2e-4  # first-order hold of the 1 kHz loop
