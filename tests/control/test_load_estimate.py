"""The load estimator (control/load_estimate.py): the least-squares weighing and the run.

The weighing is checked against an independent computation: the torques an arm needs to
hold a known point mass (Pinocchio's gravity of the arm with that payload, no Jacobian of
the estimator's) must give back the mass to 1e-9 and the wrench about the flange, whose
moment is (p_mass − p_flange) × f from forward kinematics.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dualarm_cli.control.load_estimate import GRAVITY_M_S2, EstimatorTiming, LoadEstimator
from dualarm_cli.robot.model import NQ, Arm
from dualarm_cli.robot.payload import LAST_JOINT, FlangePayload, arm_with_payload

ROOT = Path(__file__).resolve().parents[2]


def _yawed(xyz, yaw_rad: float) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = xyz
    return T


def _held_torque(arm: Arm, q: np.ndarray, payload: FlangePayload) -> np.ndarray:
    """Quasi-static torque that holds ``payload``: gravity of the arm carrying it."""
    return arm_with_payload(arm, payload).gravity(q)


def _expected_wrench(arm: Arm, q: np.ndarray, payload: FlangePayload) -> np.ndarray:
    """The payload's wrench on the flange, world axes, about the flange origin (6,)."""
    pin.framesForwardKinematics(arm.model, arm.data, q)
    T_link = arm.T_world_base @ arm.data.oMi[LAST_JOINT].homogeneous
    T_flange = arm.T_world_base @ arm.data.oMf[arm.flange_id].homogeneous
    p_mass = T_link[:3, :3] @ payload.com_in_flange_m + T_link[:3, 3]
    f = np.array([0.0, 0.0, -payload.mass_kg * GRAVITY_M_S2])
    return np.concatenate([f, np.cross(p_mass - T_flange[:3, 3], f)])


def test_the_weighing_recovers_a_known_box_from_its_holding_torques():
    arms = [Arm("iiwa14.xml", _yawed([0, 0, 0], 0.0)), Arm("iiwa14.xml", _yawed([0, 0.9, 0], 1.2))]
    rng = np.random.default_rng(3)
    q = np.concatenate([rng.uniform(-1.0, 1.0, NQ) for _ in arms])
    payloads = [
        FlangePayload(4.3, np.array([0.05, -0.02, 0.11]), np.zeros((3, 3))),
        FlangePayload(5.7, np.array([-0.03, 0.08, 0.06]), np.zeros((3, 3))),
    ]
    tau = np.concatenate(
        [
            _held_torque(arm, q[NQ * i : NQ * (i + 1)], p)
            for i, (arm, p) in enumerate(zip(arms, payloads, strict=True))
        ]
    )
    est = LoadEstimator(None, arms, np.full(2 * NQ, 100.0), EstimatorTiming())
    # the window's sums, as torque() accumulates them over three steps at rest
    est.sum_tau, est.sum_q, est.count, est.dt = 3 * tau, 3 * q, 3, 1e-3
    est._weigh(2900)
    e = est.estimate
    np.testing.assert_allclose(e.share_kg, [p.mass_kg for p in payloads], rtol=1e-9)
    assert e.mass_kg == pytest.approx(10.0, rel=1e-9)
    for i, (arm, p) in enumerate(zip(arms, payloads, strict=True)):
        expected = _expected_wrench(arm, q[NQ * i : NQ * (i + 1)], p)
        np.testing.assert_allclose(e.wrench[i], expected, rtol=1e-9, atol=1e-9)
    assert np.all(e.residual_nm < 1e-9)
    assert e.time_s == pytest.approx(2.9)
    # the hand-over's model is the estimate as a point mass at the flange
    for loaded, p in zip(est.loaded, payloads, strict=True):
        assert loaded.model.inertias[LAST_JOINT].mass == pytest.approx(
            arms[0].model.inertias[LAST_JOINT].mass + p.mass_kg, rel=1e-12
        )


@pytest.mark.slow
def test_the_estimated_run_weighs_the_box_and_lifts_it():
    """``blf_fair_box_estimated``, a faster lift: the box weighed to 2 %, the lift completed,
    and the hold before the lift (take-up, weighing, hand-over) within the paper's 0.004 rad
    of the reference it tracks (the lift-off part of it).

    The weighing happens in the hold before the motion, so the shortened motion does not
    change it. Flange axes taken for world axes in the estimator weigh far off the mass.
    """
    from dualarm_cli.config.base import load_config
    from dualarm_cli.config.transport import TransportStageConfig
    from dualarm_cli.stages.transport.run import prepare
    from dualarm_cli.stages.transport.simulate import run_transport

    cfg = load_config(
        TransportStageConfig,
        ROOT / "experiments/transport.yaml",
        [
            f"motion.intervals_csv={ROOT / 'tests/data/best_intervals.csv'}",
            "motion.time_scale=0.4",
            "motion.hold_after_s=0.3",
            "render.enabled=false",
        ],
    )
    setup = prepare(cfg)
    run = next(r for r in cfg.runs if r.name == "blf_fair_box_estimated")
    out = run_transport(setup, run)
    assert out.completed, out.failure
    (estimate,) = out.load_estimates
    assert estimate.mass_kg == pytest.approx(cfg.box.mass_kg, rel=0.02)
    assert estimate.share_kg == pytest.approx([0.5 * cfg.box.mass_kg] * 2, rel=0.02)
    from dualarm_cli.stages.transport.tables import arm_errors

    hold = out.t < setup.reference.motion_start_s
    for err in arm_errors(setup, out).values():
        assert np.abs(err.e1[hold]).max() < 0.004
    timing = cfg.box.estimate
    assert timing.measure_start_s + timing.measure_s <= estimate.time_s < timing.end_s
    rise = out.trace.centre_m[-1, 2] - out.trace.centre_m[0, 2]
    assert rise == pytest.approx(0.3, abs=0.01)


class _Still:
    """An inner controller that commands nothing (the estimator's own torques are tested)."""

    name = "still"

    def start(self, reference, bounds, dt):
        pass

    def torque(self, k, q, dq):
        return np.zeros(len(q))


def _ramp_estimator(**timing) -> tuple[LoadEstimator, np.ndarray]:
    from dualarm_cli.control.reference import JointReference

    arm = Arm("iiwa14.xml", _yawed([0, 0, 0], 0.0))
    q0 = np.array([0.3, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0])
    n = 2000
    t = 1e-3 * np.arange(n)
    ref = JointReference(t, np.tile(q0, (n, 1)), np.zeros((n, NQ)), np.zeros((n, NQ)))
    settings = dict(
        lift_start_s=0.0,
        lift_s=0.2,
        measure_start_s=1.0,
        measure_s=0.1,
        feed_s=0.1,
        force_rate_n_s=30.0,
        lift_detect_m=2e-4,
        lift_height_m=1.5e-3,
        offset_fade_start_s=1.5,
        offset_fade_s=0.2,
    )
    est = LoadEstimator(
        _Still(), [arm], np.full(NQ, 100.0), EstimatorTiming(**{**settings, **timing})
    )
    est.start(ref, None, 1e-3)
    return est, q0


def test_the_force_ramp_holds_the_reference_until_the_box_leaves_its_support():
    est, q0 = _ramp_estimator()
    zero = np.zeros(NQ)
    for k in range(100):  # on the support: the flange does not move, the force ramps
        tau = est.torque(k, q0, zero)
    assert est.k_lift is None and not est.level.any()
    assert est.force[0] == pytest.approx(30.0 * 100e-3)
    np.testing.assert_allclose(tau, est.jz[0] * est.force[0])
    # the flange rises past the threshold: lift-off detected, the ramp stops
    raised = q0 + est.dq_offset * (2 * est.timing.lift_detect_m / est.timing.lift_height_m)
    est.torque(100, raised, zero)
    assert est.k_lift == 100
    force = est.force[0]
    shift, rate = est.reference_shift(2000)
    assert shift[100] == pytest.approx(zero) and est.level[300] == pytest.approx(1.0)
    np.testing.assert_allclose(shift[300], est.dq_offset)
    np.testing.assert_allclose(rate, np.gradient(est.level, est.t)[:, None] * est.dq_offset)
    assert est.level[1700:].max() == pytest.approx(0.0)  # lowered again after the hand-over
    # on the raised reference the integral has no error left to integrate: the force holds
    for k in range(301, 320):
        est.torque(k, q0 + shift[k], zero)
    assert est.force[0] == pytest.approx(force, rel=1e-9)


def test_the_dynamic_feedforward_is_the_loads_rnea():
    est, q0 = _ramp_estimator(load_feedforward="dynamics")
    payload = FlangePayload(4.0, np.array([0.0, 0.0, 0.05]), np.zeros((3, 3)))
    est.loaded = [arm_with_payload(est.arms[0], payload)]
    est._ref = est._ref._replace(
        dq=np.full_like(est._ref.dq, 0.3), ddq=np.full_like(est._ref.ddq, -0.7)
    )
    arm, loaded = est.arms[0], est.loaded[0]
    dq, ddq = np.full(NQ, 0.3), np.full(NQ, -0.7)
    expected = loaded.inverse_dynamics(q0, dq, ddq) - arm.inverse_dynamics(q0, dq, ddq)
    np.testing.assert_allclose(est._load_torque(5, q0, 0.5), 0.5 * expected, rtol=1e-12)
    gravity_only = loaded.gravity(q0) - arm.gravity(q0)
    assert not np.allclose(expected, gravity_only)  # the inertial part is there
