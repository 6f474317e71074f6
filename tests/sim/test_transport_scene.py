"""The pieces of the transport stage: box models, both arms as one, the load ramp, the scene."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from dualarm_cli.control import JointReference, PDController, PDGains
from dualarm_cli.control.load_ramp import LoadRamp, load_share, smoothstep
from dualarm_cli.errors import ModelError
from dualarm_cli.robot.model import Arm
from dualarm_cli.robot.payload import StackedArms, arm_with_payload, box_share
from dualarm_cli.sim.box_trace import StateRecorder, replay, support_force, weld_violation
from dualarm_cli.sim.dual_scene import SIDES, box_pose, grasp_forces, squeeze_force
from dualarm_cli.sim.transport_scene import (
    GraspSettings,
    SolverSettings,
    both_arms_slot,
    build_transport_scene,
)

G = 9.81


@pytest.fixture(scope="module")
def scene(dual):
    return build_transport_scene(
        dual.q_left_start, dual.q_right_start, 10.0, SolverSettings(), GraspSettings()
    )


def _height_gradient(fn, q, h=1e-6):
    """Central differences of a scalar height function of the joints."""
    return np.array([(fn(q + h * e) - fn(q - h * e)) / (2 * h) for e in np.eye(7)])


def test_half_box_at_grasp_adds_half_the_weight_at_the_flange(dual, scene, rng):
    arm = dual.left
    loaded = arm_with_payload(
        arm, box_share("half_at_grasp", 10.0, scene.T_flange_box["left"], scene.box_inertia_kgm2)
    )
    for q in rng.uniform(-1.5, 1.5, (5, 7)):
        extra = loaded.gravity(q) - arm.gravity(q)
        # Virtual work of a 5 kg point at the flange: ∂(m g z_flange)/∂q.
        expected = 5.0 * G * _height_gradient(lambda x: arm.fk(x)[2, 3], q)
        np.testing.assert_allclose(extra, expected, atol=1e-6)


def test_half_box_at_centre_adds_half_the_weight_at_the_box_centre(dual, scene, rng):
    arm, T_fb = dual.right, scene.T_flange_box["right"]
    loaded = arm_with_payload(arm, box_share("half_at_centre", 10.0, T_fb, scene.box_inertia_kgm2))
    for q in rng.uniform(-1.5, 1.5, (5, 7)):
        extra = loaded.gravity(q) - arm.gravity(q)
        expected = 5.0 * G * _height_gradient(lambda x: (arm.fk(x) @ T_fb)[2, 3], q)
        np.testing.assert_allclose(extra, expected, atol=1e-6)


def test_the_two_half_boxes_at_the_centre_are_the_box(dual, scene):
    """Mass, centre and inertia of the two arms' shares, in the world, equal the box's."""
    shares, T_world_box = [], None
    for side, arm, q in (
        ("left", dual.left, dual.q_left_start),
        ("right", dual.right, dual.q_right_start),
    ):
        T_fb = scene.T_flange_box[side]
        s = box_share("half_at_centre", 10.0, T_fb, scene.box_inertia_kgm2)
        T_wf = arm.fk(q)
        T_world_box = T_wf @ T_fb
        R = T_wf[:3, :3]
        shares.append(
            (
                s.mass_kg,
                T_wf[:3, :3] @ s.com_in_flange_m + T_wf[:3, 3],
                R @ s.inertia_in_flange_kgm2 @ R.T,
            )
        )
    assert sum(m for m, _, _ in shares) == pytest.approx(10.0)
    for _, c, _ in shares:
        np.testing.assert_allclose(c, T_world_box[:3, 3], atol=1e-9)
    R_b = T_world_box[:3, :3]
    np.testing.assert_allclose(
        sum(i for _, _, i in shares), R_b @ scene.box_inertia_kgm2 @ R_b.T, atol=1e-12
    )
    assert box_share("none", 10.0, np.eye(4), np.eye(3)) is None
    with pytest.raises(ModelError, match="box models are: none, half_at_grasp, half_at_centre"):
        box_share("all", 10.0, np.eye(4), np.eye(3))


def test_stacked_arms_are_both_arms_side_by_side(dual, rng):
    stacked = StackedArms(dual.left, dual.right)
    assert stacked.model.nv == 14
    for q in rng.uniform(-2, 2, (5, 14)):
        g = stacked.gravity(q)
        np.testing.assert_allclose(
            g, np.concatenate([dual.left.gravity(q[:7]), dual.right.gravity(q[7:])]), atol=1e-12
        )
        v, a = rng.uniform(-1, 1, 14), rng.uniform(-1, 1, 14)
        tau = pin.rnea(stacked.model, stacked.data, q, v, a)
        np.testing.assert_allclose(
            tau,
            np.concatenate(
                [
                    dual.left.inverse_dynamics(q[:7], v[:7], a[:7]),
                    dual.right.inverse_dynamics(q[7:], v[7:], a[7:]),
                ]
            ),
            atol=1e-10,
        )


def test_smoothstep_rises_from_0_to_1_with_zero_slope_at_both_ends():
    x = np.linspace(-0.5, 1.5, 2001)
    y = smoothstep(x)
    assert y[x <= 0].max() == 0.0 and y[x >= 1].min() == 1.0
    assert np.all(np.diff(y) >= 0)
    slope = np.gradient(y, x)
    assert abs(slope[np.argmin(np.abs(x))]) < 1e-2 and abs(slope[np.argmin(np.abs(x - 1))]) < 1e-2
    np.testing.assert_array_equal(load_share(np.array([0.9, 1.0, 1.1]), 1.0, 0.0), [0, 1, 1])
    with pytest.raises(ModelError, match="≥ 0 s"):
        load_share(x, 0.0, -1.0)


def test_load_ramp_fades_the_modelled_load_in(dual, scene):
    arm = dual.left
    loaded = arm_with_payload(
        arm, box_share("half_at_grasp", 10.0, scene.T_flange_box["left"], scene.box_inertia_kgm2)
    )
    gains = PDGains(np.full(7, 100.0), np.full(7, 10.0), np.full(7, np.nan))
    n, dt = 400, 0.01
    z = np.zeros((n, 7))
    ref = JointReference(dt * np.arange(n), np.tile(dual.q_left_start, (n, 1)), z, z)
    ramp = LoadRamp(PDController(gains, loaded), loaded, arm, start_s=1.0, duration_s=2.0)
    ramp.start(ref, None, dt)
    bare, full = PDController(gains, arm), PDController(gains, loaded)
    for c in (bare, full):
        c.start(ref, None, dt)
    q, dq = dual.q_left_start + 0.01, np.zeros(7)
    for k, share in ((0, 0.0), (99, 0.0), (200, 0.5), (300, 1.0), (399, 1.0)):
        want = (1 - share) * bare.torque(k, q, dq).copy() + share * full.torque(k, q, dq).copy()
        np.testing.assert_allclose(ramp.torque(k, q, dq), want, atol=1e-9)
    assert ramp.k_end == 300 and ramp.uses_barrier is False


def test_scene_starts_with_the_box_resting_on_its_support_and_welds_without_violation(scene):
    m, d, idx = scene.model, scene.data, scene.index
    assert d.eq_active.all() and d.time == 0.0 and not d.qvel.any()
    resting = mujoco.MjData(m)  # the same state with the grasp open: the support alone
    resting.qpos[:] = d.qpos
    resting.eq_active[:] = 0
    mujoco.mj_forward(m, resting)
    assert support_force(m, resting, idx) == pytest.approx(10.0 * G, rel=1e-3)
    for side in ("left", "right"):
        gap, twist = weld_violation(m, d, idx.welds[side])
        assert gap < 1e-12 and twist < 1e-9
        # The weld acts at the grasp point under the flange.
        site = idx.box_grasp_sites[side]
        np.testing.assert_allclose(m.eq_data[idx.welds[side], 0:3], m.site_pos[site])
    assert scene.box_mass_kg == 10.0
    slot = both_arms_slot(m)
    assert (slot.qpos, slot.dof, slot.act) == (slice(0, 14), slice(0, 14), slice(0, 14))
    assert slot.tau_max.tolist() == [320, 320, 176, 176, 110, 40, 40] * 2


def test_scene_settings_are_checked(dual):
    q = (dual.q_left_start, dual.q_right_start)
    for solver, grasp, message in (
        (SolverSettings(integrator="verlet"), GraspSettings(), "integrators are: implicitfast"),
        (SolverSettings(solver="lcp"), GraspSettings(), "solvers are: newton, cg, pgs"),
        (SolverSettings(), GraspSettings(anchor="flange"), "anchors are: grasp_site"),
        (SolverSettings(), GraspSettings(timeconst_s=0.001), "below 2 × timestep"),
    ):
        with pytest.raises(ModelError, match=message):
            build_transport_scene(*q, 10.0, solver, grasp)
    with pytest.raises(ModelError, match="box mass must be > 0"):
        build_transport_scene(*q, 0.0, SolverSettings(), GraspSettings())


@pytest.mark.parametrize(
    ("anchor", "box_model", "consistent"),
    [
        ("grasp_site", "half_at_grasp", True),
        ("grasp_site", "half_at_centre", False),
        ("box_origin", "half_at_grasp", False),
        ("box_origin", "half_at_centre", True),
    ],
)
def test_the_weld_anchor_decides_which_box_model_is_consistent(dual, anchor, box_model, consistent):
    """Soft welds carry load about their anchor: a stiff joint PD with a box model that
    puts the half box's weight there holds the arms exactly; the other one does not."""
    sc = build_transport_scene(
        dual.q_left_start, dual.q_right_start, 10.0, SolverSettings(), GraspSettings(anchor=anchor)
    )
    m, d, idx = sc.model, sc.data, sc.index
    m.geom_pos[idx.support_geom] = (5.0, 5.0, -5.0)  # the arms carry the box alone
    models = {
        side: arm_with_payload(
            arm, box_share(box_model, 10.0, sc.T_flange_box[side], sc.box_inertia_kgm2)
        )
        for side, arm in (("left", dual.left), ("right", dual.right))
    }
    q0 = {"left": dual.q_left_start, "right": dual.q_right_start}
    for _ in range(1500):
        for side in ("left", "right"):
            a = idx.arms[side]
            q = d.qpos[a.qpos].copy()
            d.ctrl[a.actuators] = (
                3000.0 * (q0[side] - q) - 150.0 * d.qvel[a.dof] + models[side].gravity(q)
            )
        mujoco.mj_step(m, d)
    err = max(np.abs(d.qpos[idx.arms[s].qpos] - q0[s]).max() for s in ("left", "right"))
    assert (err < 1e-6) if consistent else (err > 3e-5)


def _trace_state_by_state(m, idx, states, eq_active):
    """Each recorded state measured with the public functions at their defaults."""
    d = mujoco.MjData(m)
    d.eq_active[:] = eq_active
    rows = []
    for i in range(len(states.t)):
        d.time = states.t[i]
        d.qpos[:], d.qvel[:], d.ctrl[:] = states.qpos[i], states.qvel[i], states.ctrl[i]
        mujoco.mj_forward(m, d)
        centre, tilt = box_pose(d, idx)
        f = grasp_forces(m, d, idx)
        violation = {s: weld_violation(m, d, idx.welds[s]) for s in SIDES}
        rows.append(
            (centre, tilt, f, squeeze_force(m, d, idx), support_force(m, d, idx), violation)
        )
    return rows


def test_replay_equals_measuring_each_state_alone(scene, rng):
    """Replay reuses each state's weld forces and the box's geoms; the trace is unchanged."""
    m, d = scene.model, mujoco.MjData(scene.model)
    d.qpos[:], d.qvel[:], d.eq_active[:] = scene.data.qpos, scene.data.qvel, scene.data.eq_active
    recorder = StateRecorder(m, 40, 4)
    recorder.record(d)
    gravity = StackedArms(*(Arm() for _ in SIDES))  # a rough hold: the box starts to move
    for k in range(40):
        q = d.qpos[both_arms_slot(m).qpos]
        d.ctrl[:] = gravity.gravity(q) + rng.normal(scale=5.0, size=14)
        mujoco.mj_step(m, d)
        if k % recorder.every == 0:
            recorder.on_step(k, d)
    states = recorder.states()
    trace = replay(m, scene.index, states, d.eq_active.copy())
    want = _trace_state_by_state(m, scene.index, states, d.eq_active.copy())
    assert len(want) == len(trace.t) > 5
    for i, (centre, tilt, f, squeeze, support, violation) in enumerate(want):
        assert trace.centre_m[i].tobytes() == centre.tobytes() and trace.tilt_deg[i] == tilt
        assert trace.squeeze_n[i] == squeeze and trace.support_force_n[i] == support
        for s in SIDES:
            assert trace.weld_force_n[s][i].tobytes() == f[s].tobytes()
            assert (trace.weld_gap_m[s][i], trace.weld_twist_deg[s][i]) == violation[s]
    assert np.ptp(trace.squeeze_n) > 0 and trace.support_force_n.max() > 0
