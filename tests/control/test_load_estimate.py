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
    """``blf_fair_box_estimated``, a faster lift: the box weighed to 3 %, the lift completed.

    The stage's own run weighs 9.807 kg of the 10 kg (−1.9 %, both arms ≈ 4.90 kg); the
    weighing happens in the hold before the motion, so the shortened motion does not change
    it. Flange axes taken for world axes in the estimator give 12.8 kg here.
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
    assert estimate.mass_kg == pytest.approx(cfg.box.mass_kg, rel=0.03)
    assert estimate.share_kg == pytest.approx([0.49 * cfg.box.mass_kg] * 2, rel=0.02)
    timing = cfg.box.estimate
    assert timing.measure_start_s + timing.measure_s <= estimate.time_s < timing.end_s
    rise = out.trace.centre_m[-1, 2] - out.trace.centre_m[0, 2]
    assert rise == pytest.approx(0.3, abs=0.01)
