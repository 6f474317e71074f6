"""The barrier-Lyapunov PD of paper §4 (eqs 14–21) against a direct, per-joint transcription."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm_cli.control import AffineBounds, BLFController, blf_pd_law, paper_gains
from dualarm_cli.control.blf_pd import (
    ADAPTIVE_LAWS,
    barrier_rate,
    barrier_term,
    normalized_error,
    virtual_control,
)
from dualarm_cli.control.reference import ErrorBounds, sinusoid_reference
from dualarm_cli.errors import ModelError


def direct(q, dq, q_d, dq_d, ka, kb, dka, dkb, v_hat, g, law, tau_g=None):
    """Eqs (15), (16), (18), (21) joint by joint with math scalars, as printed and read."""
    out = {k: [] for k in ("s", "alpha", "xi", "A", "tau", "v_dot")}
    for i in range(len(q)):
        e1, de1 = q[i] - q_d[i], dq[i] - dq_d[i]
        s = math.sqrt((dka[i] / ka[i]) ** 2 + (dkb[i] / kb[i]) ** 2 + g.beta[i])
        alpha = -(g.k1[i] + s) * e1 + dq_d[i]
        e2 = dq[i] - alpha
        h = 1.0 if e1 > 0 else 0.0
        xi = h * e1 / kb[i] + (1 - h) * e1 / ka[i]
        p2 = 2 * g.p
        u = h / (kb[i] ** p2 - e1**p2) + (1 - h) / (ka[i] ** p2 - e1**p2)
        A = u * e1 ** (p2 - 1)
        bracket = g.k2[i] * e2 + g.barrier_gain * A
        v_dot = 0.0
        if law == "sigma":
            bracket += v_hat[i]
            v_dot = g.k3 * e2 - g.k4 * v_hat[i]
        elif law == "integral":
            bracket += v_hat[i]
            v_dot = g.k3 * e1 + g.k4 * de1
        elif law == "pd_terms":
            bracket += g.k3 * e1 + g.k4 * de1
        tau = -g.kf[i] * bracket + (0.0 if tau_g is None else tau_g[i])
        for key, val in zip(out, (s, alpha, xi, A, tau, v_dot), strict=True):
            out[key].append(val)
    return {k: np.array(v) for k, v in out.items()}


def random_state(rng, n=7):
    ka, kb = rng.uniform(0.2, 4.0, n), rng.uniform(0.2, 4.0, n)
    frac = rng.uniform(-0.97, 0.97, n)
    e1 = np.where(frac > 0, frac * kb, frac * ka)
    q_d = rng.uniform(-1, 1, n)
    return dict(
        q=q_d + e1,
        dq=rng.uniform(-2, 2, n),
        q_d=q_d,
        dq_d=rng.uniform(-1, 1, n),
        ka=ka,
        kb=kb,
        dka=rng.uniform(-1, 1, n),
        dkb=rng.uniform(-1, 1, n),
    )


@pytest.mark.parametrize("law", ADAPTIVE_LAWS)
@pytest.mark.parametrize("p", [1, 2, 3])
def test_law_matches_direct_formulas(rng, law, p):
    g = paper_gains(adaptive_law=law, p=p, barrier_gain=1.7)
    for _ in range(20):
        x = random_state(rng)
        v_hat = rng.normal(0, 0.5, 7)
        tau_g = rng.normal(0, 10, 7)
        b = ErrorBounds(x["ka"], x["kb"], x["dka"], x["dkb"])
        got = blf_pd_law(x["q"], x["dq"], x["q_d"], x["dq_d"], b, v_hat, g, tau_g)
        ref = direct(**x, v_hat=v_hat, g=g, law=law, tau_g=tau_g)
        for key in ("s", "alpha", "xi", "A", "tau"):
            np.testing.assert_allclose(getattr(got, key), ref[key], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(got.v_hat_dot, ref["v_dot"], rtol=1e-10, atol=1e-12)


def test_pieces_match_their_equations(rng):
    x = random_state(rng)
    s = barrier_rate(x["ka"], x["kb"], x["dka"], x["dkb"], 0.2)
    np.testing.assert_allclose(s**2, (x["dka"] / x["ka"]) ** 2 + (x["dkb"] / x["kb"]) ** 2 + 0.2)
    e1 = x["q"] - x["q_d"]
    np.testing.assert_allclose(virtual_control(e1, x["dq_d"], 0.1, s), x["dq_d"] - (0.1 + s) * e1)
    ne = normalized_error(e1, x["ka"], x["kb"])
    assert np.all(np.abs(ne.xi) < 1)  # Lemma 2: inside the bounds ⇔ |ξ| < 1
    np.testing.assert_array_equal(ne.h, (e1 > 0).astype(float))


@given(
    frac=st.floats(-0.999, 0.999),
    ka=st.floats(0.05, 10),
    kb=st.floats(0.05, 10),
    p=st.integers(1, 4),
)
@settings(max_examples=200, deadline=None)
def test_barrier_term_is_the_gradient_of_the_blf(frac, ka, kb, p):
    """A = ∂V1/∂e1 with V1 = 1/(2p) log(1/(1 − ξ^2p)), and it has the sign of e1."""
    e1 = frac * (kb if frac > 0 else ka)

    def v1(e):
        xi = e / (kb if e > 0 else ka)
        return math.log(1.0 / (1.0 - xi ** (2 * p))) / (2 * p)

    k = kb if e1 > 0 else ka
    h = 1e-6 * k * (1 - abs(frac))
    A = float(barrier_term(np.array(e1), np.array(ka), np.array(kb), p))
    assert math.isfinite(A) and (A == 0 or math.copysign(1, A) == math.copysign(1, e1))
    if abs(e1) > 10 * h:
        fd = (v1(e1 + h) - v1(e1 - h)) / (2 * h)
        assert abs(A - fd) <= 1e-4 * abs(fd) + 1e-9


@given(
    fracs=st.lists(
        st.floats(-1.0, 1.0, exclude_min=True, exclude_max=True), min_size=7, max_size=7
    ),
    dq=st.lists(st.floats(-50, 50), min_size=7, max_size=7),
    law=st.sampled_from(ADAPTIVE_LAWS),
    p=st.integers(1, 3),
)
@settings(max_examples=200, deadline=None)
def test_torque_is_finite_whenever_the_error_is_inside_the_bounds(fracs, dq, law, p):
    ka, kb = np.full(7, 2.2), np.full(7, 0.6)
    frac = np.array(fracs)
    e1 = np.where(frac > 0, frac * kb, frac * ka)
    b = ErrorBounds(ka, kb, np.full(7, 0.8), np.full(7, 0.2))
    g = paper_gains(adaptive_law=law, p=p)
    step = blf_pd_law(e1, np.array(dq), np.zeros(7), np.zeros(7), b, np.zeros(7), g)
    assert np.all(np.isfinite(step.tau))


@given(
    frac=st.floats(-0.99, 0.99),
    e2=st.floats(-5, 5),
    ka=st.floats(0.1, 5),
    kb=st.floats(0.1, 5),
    dka=st.floats(-3, 3),
    dkb=st.floats(-3, 3),
    p=st.integers(1, 3),
)
@settings(max_examples=300, deadline=None)
def test_blf_derivative_bound_of_eq_18(frac, e2, ka, kb, dka, dkb, p):
    """With ė1 = e2 − (k1 + s) e1, V̇1 ≤ u e1^(2p−1) e2 − k1 ξ^2p/(1 − ξ^2p) (eq 18)."""
    k1, beta = 0.1, 0.2
    e1 = frac * (kb if frac > 0 else ka)
    s = math.sqrt((dka / ka) ** 2 + (dkb / kb) ** 2 + beta)
    de1 = e2 - (k1 + s) * e1
    k, dk = (kb, dkb) if e1 > 0 else (ka, dka)
    xi = e1 / k
    # d/dt of (1/2p) log(1/(1 − ξ^2p)) with ξ̇ = (ė1 − e1 k̇/k)/k
    v1_dot = xi ** (2 * p - 1) / (1 - xi ** (2 * p)) * (de1 - e1 * dk / k) / k
    A = float(barrier_term(np.array(e1), np.array(ka), np.array(kb), p))
    bound = A * e2 - k1 * xi ** (2 * p) / (1 - xi ** (2 * p))
    assert v1_dot <= bound + 1e-9 * (1 + abs(bound))


@pytest.mark.parametrize("law", ADAPTIVE_LAWS)
@pytest.mark.parametrize("p", [1, 2])
@pytest.mark.parametrize("gravity", [False, True])
def test_stepped_controller_equals_pure_law(arm, rng, law, p, gravity):
    """The runner's fast path (precomputed s, buffers, Euler step of v̂) equals the pure law."""
    n, dt = 400, 1e-3
    ref = sinusoid_reference(dt * np.arange(n), 7)
    bounds = AffineBounds(0.2, -3.0, 1.2, 0.8).error_bounds(ref)
    g = paper_gains(adaptive_law=law, p=p, barrier_gain=2.0)
    ctrl = BLFController(g, arm if gravity else None)
    ctrl.start(ref, bounds, dt)
    v_hat = np.zeros(7)
    for k in range(0, n, 7):
        q = ref.q[k] + rng.uniform(-0.5, 0.5, 7)
        dq = ref.dq[k] + rng.uniform(-1, 1, 7)
        b = ErrorBounds(*(x[k] for x in bounds))
        want = blf_pd_law(
            q, dq, ref.q[k], ref.dq[k], b, v_hat, g, arm.gravity(q) if gravity else None
        )
        got = ctrl.torque(k, q, dq).copy()
        np.testing.assert_allclose(got, want.tau, rtol=1e-9, atol=1e-9)
        v_hat = v_hat + dt * want.v_hat_dot
        np.testing.assert_allclose(ctrl.v_hat, v_hat, rtol=1e-9, atol=1e-12)


def test_clipped_xi_keeps_a_crossing_measurement_finite(arm):
    ref = sinusoid_reference(np.zeros(1), 7)
    bounds = AffineBounds(0.2, -3.0, 1.2, 0.8).error_bounds(ref)
    ctrl = BLFController(paper_gains())
    ctrl.start(ref, bounds, 1e-3)
    tau = ctrl.torque(0, bounds.kb[0] * 1.5, np.zeros(7))  # measured beyond k_b
    assert np.all(np.isfinite(tau)) and np.all(tau < 0)  # pushes back, finite


def test_bad_inputs_raise_model_error():
    with pytest.raises(ModelError, match="unknown adaptive law 'pi'; laws are: sigma"):
        paper_gains(adaptive_law="pi")
    ref = sinusoid_reference(np.zeros(3), 7)
    with pytest.raises(ModelError, match="needs error bounds"):
        BLFController(paper_gains()).start(ref, None, 1e-3)
    with pytest.raises(ModelError, match=r"reference.q has shape \(3, 7\), expected \(3, 6\)"):
        BLFController(
            paper_gains(
                kf=np.ones(6), k1=np.full(6, 0.1), beta=np.full(6, 0.2), k2=np.full(6, 30.0)
            )
        ).start(ref, ErrorBounds(*[np.ones((3, 7))] * 4), 1e-3)
