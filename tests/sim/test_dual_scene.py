"""The dual-arm scene: start state, weld engagement, and grasp forces that balance the box."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from dualarm_cli.sim.dual_scene import (
    box_pose,
    engage_grasp,
    grasp_forces,
    load_scene,
    set_start_state,
    squeeze_force,
)

Q_LEFT = np.array([-1.768, -0.321, 0.0, 1.588, 0.0, -1.233, -1.768])


@pytest.fixture
def scene():
    m, idx = load_scene()
    d = mujoco.MjData(m)
    set_start_state(m, d, idx, Q_LEFT, -Q_LEFT)
    return m, d, idx


def test_box_starts_under_flanges_on_support(scene):
    m, d, idx = scene
    top = d.xpos[idx.box_body][2] + idx.box_half_height_m
    for side in ("left", "right"):
        assert abs(d.site_xpos[idx.arms[side].flange_site][2] - top) < 1e-9
    support_top = m.geom_pos[idx.support_geom][2] + m.geom_size[idx.support_geom][2]
    assert support_top == pytest.approx(top - 2 * idx.box_half_height_m, abs=1e-12)
    assert not d.eq_active.any()


def test_engaged_welds_start_without_violation(scene):
    m, d, idx = scene
    engage_grasp(m, d, idx)
    assert d.eq_active.all()
    eq_rows = d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq_rows.sum() == 12
    assert np.abs(d.efc_pos[: d.nefc][eq_rows]).max() < 1e-12


def _hold_arms(m, d, idx, q_left, q_right, steps):
    """Stiff joint PD plus MuJoCo's own bias (the arms' gravity): holds the arms in place."""
    for _ in range(steps):
        for side, q_ref in (("left", q_left), ("right", q_right)):
            a = idx.arms[side]
            tau = 3000.0 * (q_ref - d.qpos[a.qpos]) - 150.0 * d.qvel[a.dof] + d.qfrc_bias[a.dof]
            d.ctrl[a.actuators] = tau
        mujoco.mj_step(m, d)


def test_grasp_carries_the_box_when_the_support_goes(scene):
    m, d, idx = scene
    engage_grasp(m, d, idx)
    m.geom_pos[idx.support_geom] = (5.0, 5.0, -5.0)  # take the support away
    _hold_arms(m, d, idx, Q_LEFT, -Q_LEFT, 1000)
    _, tilt = box_pose(d, idx)
    for side in ("left", "right"):  # the grasp holds: each box site stays on its flange
        gap = d.site_xpos[idx.box_grasp_sites[side]] - d.site_xpos[idx.arms[side].flange_site]
        assert np.linalg.norm(gap) < 1e-3
    assert tilt < 1.0
    f = grasp_forces(m, d, idx)
    weight = m.body_mass[idx.box_body] * -m.opt.gravity[2]
    # At rest the two welds together carry the box's weight, nothing else.
    np.testing.assert_allclose(f["left"] + f["right"], [0.0, 0.0, weight], atol=0.5)
    assert abs(squeeze_force(m, d, idx)) < weight


def test_without_welds_the_box_stays_on_its_support(scene):
    m, d, idx = scene
    p0, _ = box_pose(d, idx)
    _hold_arms(m, d, idx, Q_LEFT, -Q_LEFT, 300)
    p1, tilt = box_pose(d, idx)
    assert abs(p1[2] - p0[2]) < 2e-3 and tilt < 0.5
