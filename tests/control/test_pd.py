"""PD baseline (§6): pole-placement tuning on the arm's inertia, and the law itself."""

from __future__ import annotations

import numpy as np

from dualarm_cli.control import PDController, PDGains, sinusoid_reference, tune_pd
from dualarm_cli.control.pd import design_inertia
from dualarm_cli.sim import SimSettings, SlotTask, arm_slot, build_model, simulate


def test_design_inertia_is_the_largest_diagonal(arm, rng):
    qs = rng.uniform(-1, 1, (30, 7))
    m = design_inertia(arm, qs)
    diag = np.array([np.diag(arm.mass_matrix(q)) for q in qs])
    np.testing.assert_allclose(m, diag.max(axis=0))
    assert np.all(m >= arm.model.armature)  # armature is part of the joint inertia


def test_pole_placement_puts_both_poles_where_asked(arm, rng):
    w, zeta = 12.0, 0.8
    g = tune_pd(arm, rng.uniform(-1, 1, (10, 7)), w, zeta)
    for j in range(7):
        poles = np.roots([g.inertia[j], g.kd[j], g.kp[j]])
        np.testing.assert_allclose(np.abs(poles), w, rtol=1e-9)  # |s| = ω
        np.testing.assert_allclose(-poles.real, zeta * w, rtol=1e-9)  # Re s = −ζω


def test_law_is_minus_kp_e_minus_kd_edot_plus_gravity(arm, rng):
    ref = sinusoid_reference(np.linspace(0, 1, 11), 7)
    gains = PDGains(rng.uniform(10, 100, 7), rng.uniform(1, 10, 7), np.full(7, np.nan))
    for gravity in (None, arm):
        ctrl = PDController(gains, gravity)
        ctrl.start(ref, None, 0.1)
        for k in range(11):
            q, dq = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
            want = -gains.kp * (q - ref.q[k]) - gains.kd * (dq - ref.dq[k])
            if gravity is not None:
                want = want + arm.gravity(q)
            np.testing.assert_allclose(ctrl.torque(k, q, dq), want, rtol=1e-12, atol=1e-12)


def test_pd_with_gravity_holds_a_pose_in_mujoco(arm):
    """Regulation to a fixed pose: with g(q) the steady-state error vanishes."""
    n, dt = 1500, 1e-3
    q_goal = np.array([0.3, 0.6, -0.2, -1.0, 0.4, 0.8, 0.1])
    z = np.zeros((n, 7))
    ref = sinusoid_reference(dt * np.arange(n), 7)._replace(q=np.tile(q_goal, (n, 1)), dq=z, ddq=z)
    gains = tune_pd(arm, q_goal[None], 10.0)
    model = build_model("iiwa14.xml")
    task = SlotTask(
        arm_slot(model), PDController(gains, arm), ref, q0=q_goal + 0.1, dq0=np.zeros(7)
    )
    log = simulate(model, [task], SimSettings(n, dt)).logs[0]
    assert np.abs(log.q[-1] - q_goal).max() < 2e-3
