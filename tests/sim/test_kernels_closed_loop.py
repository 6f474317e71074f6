"""The compiled closed loop (control/blf_kernel.py, sim/step_kernel.py) against NumPy.

The compiled law must equal its NumPy reference to 1e-12 relative at random states (the
bounds' neighbourhood included), and the runner's compiled checks and logging must give
the NumPy loop's logs bit for bit, also when a check stops the run.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.control import AffineBounds, BLFController, paper_gains, sinusoid_reference
from dualarm_cli.control.blf_pd import ADAPTIVE_LAWS
from dualarm_cli.errors import ModelError
from dualarm_cli.runtime.kernel_switch import ENV, use_numba
from dualarm_cli.sim import (
    BlowUpError,
    SimSettings,
    SlotTask,
    arm_slot,
    build_model,
    sensor_noise,
    simulate,
)

DT = 1e-3


def _scene(n: int, dof: int = 7):
    ref = sinusoid_reference(DT * np.arange(n), dof)
    return ref, AffineBounds(0.2, -3.0, 1.2, 0.8).error_bounds(ref)


def _started(monkeypatch, backend: str, gains, ref, bounds, gravity=None) -> BLFController:
    monkeypatch.setenv(ENV, backend)
    ctrl = BLFController(gains, gravity)
    ctrl.start(ref, bounds, DT)
    assert ctrl.backend == backend
    return ctrl


@pytest.mark.parametrize("law", ADAPTIVE_LAWS)
@pytest.mark.parametrize("p", [1, 2])
def test_compiled_law_equals_the_numpy_reference(monkeypatch, rng, arm, law, p):
    n = 300
    ref, bounds = _scene(n)
    g = paper_gains(adaptive_law=law, p=p, barrier_gain=1.0 if p == 1 else 2.5)
    fast = _started(monkeypatch, "numba", g, ref, bounds, arm)
    slow = _started(monkeypatch, "numpy", g, ref, bounds, arm)
    for k in range(n):
        # errors anywhere in (−k_a, k_b), a fifth of them near a bound: for p = 1 up to the
        # clip (bit-equal there); for p > 1 up to |ξ| = 0.99, beyond which an ulp of ξ^2p
        # (libm's pow against NumPy's) is amplified by 1/(1 − ξ^2p) in both paths alike
        frac = rng.uniform(-1.0, 1.0, 7)
        near = rng.random(7) < 0.2
        edge = (0.99, 0.999999) if p == 1 else (0.9, 0.99)
        frac[near] = np.sign(frac[near]) * rng.uniform(*edge, near.sum())
        e1 = np.where(frac > 0, frac * bounds.kb[k], frac * bounds.ka[k])
        q, dq = ref.q[k] + e1, ref.dq[k] + rng.normal(0.0, 1.0, 7)
        want = slow.torque(k, q, dq).copy()
        got = fast.torque(k, q, dq)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)
        np.testing.assert_allclose(fast.v_hat, slow.v_hat, rtol=1e-12, atol=1e-300)


def test_compiled_law_passes_nan_through_like_numpy(monkeypatch):
    ref, bounds = _scene(2)
    fast = _started(monkeypatch, "numba", paper_gains(), ref, bounds)
    q = ref.q[0].copy()
    q[3] = np.nan
    tau = fast.torque(0, q, np.zeros(7))
    assert np.isnan(tau[3]) and np.isfinite(np.delete(tau, 3)).all()


def test_an_unknown_backend_is_named(monkeypatch):
    monkeypatch.setenv(ENV, "fortran")
    with pytest.raises(ModelError, match="DUALARM_KERNEL='fortran' is not a kernel backend"):
        use_numba()


def _run(monkeypatch, backend: str, n: int, **task):
    """One BLF run of the single-arm §6 test on ``backend``; the result or the blow-up."""
    monkeypatch.setenv(ENV, backend)
    ref, bounds = _scene(n)
    model = build_model("iiwa14.xml")
    gains = task.pop("gains", paper_gains())
    t = SlotTask(arm_slot(model), BLFController(gains), ref, bounds, q0=ref.q[0], **task)
    try:
        return simulate(model, [t], SimSettings(n, DT))
    except BlowUpError as exc:
        return exc


def _same_logs(a, b) -> None:
    for la, lb in zip(a.logs, b.logs, strict=True):
        for field in ("t", "q", "dq", "tau_cmd"):
            np.testing.assert_array_equal(getattr(la, field), getattr(lb, field))


def test_compiled_runner_logs_equal_the_numpy_loop_bit_for_bit(monkeypatch):
    """Noisy measurement, a start far off the reference, torques past the motors' limits."""
    noise = sensor_noise(np.random.default_rng(0), 800, 7, 1e-4, 1e-3)
    strong = paper_gains(kf=np.full(7, 8.0))
    runs = [
        _run(monkeypatch, b, 800, dq0=np.full(7, 2.0), noise=noise, gains=strong)
        for b in ("numba", "numpy")
    ]
    assert all(r.completed for r in runs)
    _same_logs(*runs)
    log = runs[0].logs[0]
    assert (np.abs(log.tau_cmd) > log.tau_max).any()  # the clip was exercised


def test_compiled_runner_stops_where_the_numpy_loop_stops(monkeypatch):
    """A law too weak to hold the arm: both loops stop at the same step, joint and kind."""
    weak = paper_gains(k2=np.full(7, 0.6), kf=np.full(7, 0.01), adaptive_law="none")
    fast, slow = (_run(monkeypatch, b, 3000, gains=weak) for b in ("numba", "numpy"))
    assert isinstance(fast, BlowUpError) and isinstance(slow, BlowUpError)
    assert (fast.kind, fast.joint, fast.time_s) == (slow.kind, slow.joint, slow.time_s)
    assert str(fast) == str(slow)
    _same_logs(fast.result, slow.result)


def test_two_slots_log_both_states_before_a_check_fails(monkeypatch):
    """One slot per arm in the dual scene: the compiled path's multi-slot branch."""
    from dualarm_cli.sim.dual_scene import load_scene

    out = []
    for backend in ("numba", "numpy"):
        monkeypatch.setenv(ENV, backend)
        model, _ = load_scene()
        ref, bounds = _scene(400)
        tasks = [
            SlotTask(
                arm_slot(model, f"{side}_"),
                BLFController(paper_gains()),
                ref,
                bounds,
                q0=ref.q[0],
                name=side,
            )
            for side in ("left", "right")
        ]
        try:
            out.append(simulate(model, tasks, SimSettings(400, DT)))
        except BlowUpError as exc:
            out.append(exc.result)
    _same_logs(*out)
    assert len(out[0].logs) == 2


def test_step_kernels_check_their_own_steps_band_and_log_before_clipping():
    from dualarm_cli.sim import step_kernel

    kernels = step_kernel.compiled()
    band = np.empty((3, 2, 2))
    band[:, 0], band[:, 1] = -1.0, 1.0
    band[1, 1, 0] = 0.5  # step 1 allows less on joint 1
    log = np.zeros((3, 3, 2))
    q, dq = np.array([0.7, 0.0]), np.array([0.1, -0.2])
    assert kernels.log_and_check(0, q, dq, band, log)
    assert not kernels.log_and_check(1, q, dq, band, log)
    np.testing.assert_array_equal(log[1, :2], [q, dq])  # logged even when it fails
    assert not kernels.log_and_check(2, np.array([1.0, 0.0]), dq, band, log)  # strict
    assert not kernels.log_and_check(2, np.array([np.nan, 0.0]), dq, band, log)
    assert not kernels.log_and_check(2, q, np.array([0.0, 1e16]), band, log)
    limits, ctrl = np.array([[-100.0, -50.0], [100.0, 50.0]]), np.zeros(2)
    assert kernels.log_and_clip(2, np.array([500.0, -60.0]), log, limits, ctrl) == -1
    np.testing.assert_array_equal(ctrl, [100.0, -50.0])
    np.testing.assert_array_equal(log[2, 2], [500.0, -60.0])  # commanded, not clipped
    assert kernels.log_and_clip(2, np.array([np.inf, np.nan]), log, limits, ctrl) == 1
