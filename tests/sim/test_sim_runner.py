"""The closed-loop runner: stability at 1 kHz, blow-up detection, payloads, perturbations, slots."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from dualarm_cli.control import (
    AffineBounds,
    BLFController,
    PDController,
    paper_gains,
    sinusoid_reference,
    tune_pd,
)
from dualarm_cli.control.discrete_stability import scan
from dualarm_cli.errors import ModelError, SimulationError
from dualarm_cli.sim import (
    BlowUpError,
    Payload,
    SimSettings,
    SlotTask,
    arm_slot,
    build_model,
    joint_disturbance,
    sensor_noise,
    set_armature,
    simulate,
)

DT = 1e-3


class Constant:
    """A test controller returning a fixed torque."""

    uses_barrier = False

    def __init__(self, value: float, name: str = "constant") -> None:
        self.value, self.name = value, name

    def start(self, reference, bounds, dt):
        self.tau = np.full(7, self.value)

    def torque(self, k, q, dq):
        return self.tau


def paper_scene(n):
    ref = sinusoid_reference(DT * np.arange(n), 7)
    return ref, AffineBounds(0.2, -3.0, 1.2, 0.8).error_bounds(ref)


def blf_run(arm, n, armature=None):
    ref, bounds = paper_scene(n)
    model = build_model("iiwa14.xml")
    slot = arm_slot(model)
    if armature is not None:
        set_armature(model, slot, armature)
    task = SlotTask(
        slot, BLFController(paper_gains(), arm), ref, bounds, q0=ref.q[0], dq0=ref.dq[0]
    )
    return simulate(model, [task], SimSettings(n, DT)), ref


def test_closed_loop_is_stable_at_the_control_rate(arm):
    """Paper gains, K_f·k2 = 24–48 N·m·s/rad, 1 kHz: the distal joints settle, no chatter."""
    result, ref = blf_run(arm, 3000)
    log = result.logs[0]
    e2 = log.dq - ref.dq
    assert result.completed and np.abs(e2[-1000:, 4:]).max() < 0.05
    d_tau = np.abs(np.diff(log.tau_cmd[-1000:, 4:], axis=0)).max()
    assert d_tau < 0.2  # N·m per step: smooth, not a limit cycle at the Nyquist rate
    sat = np.abs(log.tau_cmd) >= log.tau_max
    assert not sat.any()


def test_without_armature_the_sampled_loop_is_unstable(arm):
    """The same loop on links with no reflected rotor inertia chatters at the torque limits."""
    try:
        result, ref = blf_run(arm, 1000, armature=np.zeros(7))
        log = result.logs[0]
    except BlowUpError as exc:  # also acceptable: it blows up within the second
        log, ref = exc.result.logs[0], paper_scene(1000)[0]
    sat = (np.abs(log.tau_cmd) >= log.tau_max).any(axis=1).mean()
    assert sat > 0.05
    assert np.abs(log.dq - ref.dq[: len(log.dq)])[:, 6].max() > 1.0


def test_stability_scan_agrees_with_the_simulation(arm):
    g = paper_gains()
    kd, kp = g.kf * g.k2, g.kf * g.k2 * 0.55
    q = np.random.default_rng(1).uniform(-1, 1, (20, 7))
    with_arm = scan(np.array([arm.mass_matrix(x) for x in q]), kp, kd, DT, arm.model.damping)
    saved = arm.model.armature.copy()
    try:
        arm.model.armature[:] = 0.0
        without = scan(np.array([arm.mass_matrix(x) for x in q]), kp, kd, DT, arm.model.damping)
    finally:
        arm.model.armature[:] = saved
    assert with_arm.worst < 1.0 < without.worst
    assert without.worst_joint == 7  # link 7: ~0.001 kg·m² about its axis


def test_joint_limit_stops_the_run_naming_time_and_joint_and_keeps_the_log():
    n = 3000
    ref, _ = paper_scene(n)
    model = build_model("iiwa14.xml")
    slot = arm_slot(model)
    task = SlotTask(slot, Constant(0.0, "limp"), ref, q0=ref.q[0], dq0=np.zeros(7))
    with pytest.raises(BlowUpError) as info:
        simulate(model, [task], SimSettings(n, DT))
    exc = info.value
    assert isinstance(exc, SimulationError) and exc.kind == "joint_limit"
    assert f"at t = {exc.time_s:.3f} s (joint {exc.joint})" in str(exc)
    assert str(exc).startswith("limp: joint beyond its limit")
    log = exc.result.logs[0]
    assert not exc.result.completed and len(log.t) < n
    assert log.t[-1] == pytest.approx(exc.time_s)
    j = exc.joint - 1
    assert abs(log.q[-1, j]) >= slot.q_upper[j] and abs(log.q[-2, j]) < slot.q_upper[j]


def test_barrier_exit_stops_the_run():
    n = 3000
    ref, bounds = paper_scene(n)
    model = build_model("iiwa14.xml")
    task = SlotTask(
        arm_slot(model),
        Constant(0.0),
        ref,
        bounds,
        q0=ref.q[0],
        dq0=ref.dq[0],
        stop_at_barrier=True,
    )
    with pytest.raises(
        BlowUpError, match=r"left the barrier .* at t = 0\.\d+ s \(joint 2\)"
    ) as info:
        simulate(model, [task], SimSettings(n, DT))
    log = info.value.result.logs[0]
    e1 = log.q[-1, 1] - ref.q[len(log.t) - 1, 1]
    assert not -bounds.ka[len(log.t) - 1, 1] < e1 < bounds.kb[len(log.t) - 1, 1]


def test_non_finite_torque_stops_the_run():
    ref, _ = paper_scene(100)
    model = build_model("iiwa14.xml")
    task = SlotTask(arm_slot(model), Constant(np.nan, "broken"), ref)
    with pytest.raises(
        BlowUpError,
        match=r"broken: controller returned a non-finite torque at "
        r"t = 0\.000 s \(joint 1\)",
    ):
        simulate(model, [task], SimSettings(100, DT))


def test_payload_really_changes_the_plant(arm):
    plain = build_model("iiwa14.xml")
    heavy = build_model("iiwa14.xml", [Payload("link7", 5.0, (0.0, 0.0, 0.05), 0.05)])
    link7 = mujoco.mj_name2id(plain, mujoco.mjtObj.mjOBJ_BODY, "link7")
    assert heavy.body_subtreemass[link7] == pytest.approx(plain.body_subtreemass[link7] + 5.0)
    assert heavy.body_subtreemass[0] == pytest.approx(plain.body_subtreemass[0] + 5.0)
    q = np.array([0.0, np.pi / 2, 0.0, 0.0, 0.0, 0.0, 0.0])  # arm horizontal
    torques = []
    for m in (plain, heavy):
        d = mujoco.MjData(m)
        d.qpos[:] = q
        mujoco.mj_inverse(m, d)
        torques.append(d.qfrc_inverse[1])
    np.testing.assert_allclose(torques[0], arm.gravity(q)[1], atol=1e-8)  # controller's model
    lever = 0.42 + 0.40 + 0.126 + 0.05  # flange distance from joint 2, plus the payload offset
    assert abs(torques[1] - torques[0]) == pytest.approx(5.0 * 9.81 * lever, rel=1e-6)


def test_disturbance_and_noise_reach_plant_and_controller(arm):
    n = 200
    ref, _ = paper_scene(n)
    dist = joint_disturbance(ref.t, np.full(7, 2.0), 5.0, np.full(7, 1.0), 0.1)
    noise = sensor_noise(np.random.default_rng(3), n, 7, 1e-3, 0.1)
    seen_q, applied = [], []

    class Spy(Constant):
        def torque(self, k, q, dq):
            seen_q.append(q.copy())
            return self.tau

    model = build_model("iiwa14.xml")
    task = SlotTask(
        arm_slot(model), Spy(0.0), ref, disturbance=dist, noise=noise, q0=ref.q[0], dq0=ref.dq[0]
    )
    result = simulate(
        model,
        [task],
        SimSettings(n, DT),
        on_step=lambda k, d: applied.append(d.qfrc_applied.copy()),
        on_step_every=1,
    )
    np.testing.assert_allclose(np.array(applied), dist)
    np.testing.assert_allclose(np.array(seen_q) - result.logs[0].q, noise.q, atol=1e-15)
    again = sensor_noise(np.random.default_rng(3), n, 7, 1e-3, 0.1)
    np.testing.assert_array_equal(again.q, noise.q)
    assert np.std(noise.dq) == pytest.approx(0.1, rel=0.1)


def test_two_arm_slots_in_the_dual_arm_scene(dual):
    """The transport stage's use: one controller per prefixed arm of dual_arm_scene.xml."""
    model = build_model("dual_arm_scene.xml")
    left, right = arm_slot(model, "left_"), arm_slot(model, "right_")
    assert (left.qpos, right.qpos, right.act) == (slice(0, 7), slice(7, 14), slice(7, 14))
    n = 300
    tasks = []
    for slot, q0, pin_arm in (
        (left, dual.q_left_start, dual.left),
        (right, dual.q_right_start, dual.right),
    ):
        z = np.zeros((n, 7))
        ref = sinusoid_reference(DT * np.arange(n), 7)._replace(q=np.tile(q0, (n, 1)), dq=z, ddq=z)
        gains = tune_pd(pin_arm, q0[None], 10.0)
        tasks.append(
            SlotTask(
                slot, PDController(gains, pin_arm, slot.prefix + "pd"), ref, q0=q0, dq0=np.zeros(7)
            )
        )
    result = simulate(model, tasks, SimSettings(n, DT))
    assert [log.name for log in result.logs] == ["left_pd", "right_pd"]
    for log, q0 in zip(result.logs, (dual.q_left_start, dual.q_right_start), strict=True):
        assert np.abs(log.q - q0).max() < 1e-3


def test_configuration_errors_name_what_is_wrong():
    model = build_model("iiwa14.xml")
    with pytest.raises(ModelError, match=r"arm prefixes present: ''"):
        arm_slot(model, "left_")
    ref, _ = paper_scene(10)
    task = SlotTask(arm_slot(model), Constant(0.0), ref)
    with pytest.raises(ModelError, match=r"control period 0\.002 s is not 1 × the model timestep"):
        simulate(model, [task], SimSettings(10, 2e-3))
    with pytest.raises(ModelError, match="reference has 10 samples, the run needs 20"):
        simulate(model, [task], SimSettings(20, DT))
    with pytest.raises(ModelError, match="payload body 'hand' not in"):
        build_model("iiwa14.xml", [Payload("hand", 1.0)])
    with pytest.raises(ModelError, match="armature needs 7 values"):
        set_armature(model, arm_slot(model), [0.1] * 6)
