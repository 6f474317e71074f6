"""The batched clamped quintic spline against scipy's B-spline and its own properties."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import make_interp_spline

from dualarm_cli.errors import DualarmError
from dualarm_cli.trajectory import banded, bspline

pytest_plugins = ["optimize_support"]


def reference(h: np.ndarray, q: np.ndarray):
    t = np.concatenate([[0.0], np.cumsum(h)])
    z = np.zeros(q.shape[1])
    return t, make_interp_spline(t, q, k=5, bc_type=([(1, z), (2, z)], [(1, z), (2, z)]))


def in_every_piece(t: np.ndarray) -> np.ndarray:
    """Seven times in each knot interval, both knots included (sorted, shape (7 n,)).

    Both splines are quintic on every interval, and two quintics that agree at six points
    are the same polynomial: agreement here means agreement on the whole interval, for the
    position and so for every derivative, however short the interval. (An even grid of
    2001 times over ~25 s puts only ~4 times in a 0.05 s interval.)
    """
    s = np.linspace(0.0, 1.0, 7)
    return (t[:-1, None] + np.diff(t)[:, None] * s[None, :]).ravel()


def test_matches_scipy_on_waypoints(waypoints):
    rng = np.random.default_rng(0)
    h = rng.uniform(0.05, 1.0, (8, 50))
    sp = bspline.fit(h, waypoints)
    for b in range(len(h)):
        t, ref = reference(h[b], waypoints)
        tt = in_every_piece(t)
        for order in range(4):
            scale = max(1.0, np.abs(ref(tt, order)).max())
            assert np.abs(sp(tt, order, member=b) - ref(tt, order)).max() <= 1e-9 * scale


@settings(max_examples=25, deadline=None)
@given(n=st.integers(2, 12), seed=st.integers(0, 2**31 - 1))
def test_matches_scipy_random(n, seed):
    rng = np.random.default_rng(seed)
    h = rng.uniform(0.05, 1.0, n)
    q = rng.normal(size=(n + 1, 2))
    sp = bspline.fit(h, q)
    t, ref = reference(h, q)
    tt = in_every_piece(t)
    for order in range(4):
        scale = max(1.0, np.abs(ref(tt, order)).max())
        assert np.abs(sp(tt, order) - ref(tt, order)).max() <= 1e-9 * scale


def test_interpolates_and_clamped(waypoints):
    h = np.random.default_rng(1).uniform(0.05, 1.0, (3, 50))
    sp = bspline.fit(h, waypoints)
    for b in range(3):
        knots = sp.knots[b]
        assert np.allclose(sp(knots, 0, member=b), waypoints, atol=1e-12)
        for order in (1, 2):
            ends = sp(knots[[0, -1]], order, member=b)
            assert np.abs(ends).max() < 1e-12


def test_continuity_up_to_fourth_derivative():
    rng = np.random.default_rng(2)
    h, q = rng.uniform(0.05, 1.0, (1, 6)), rng.normal(size=(7, 1))
    sp = bspline.fit(h, q)
    u = sp.scaled_pieces()[0, :, 0]  # (n, 6)
    for order in range(5):
        left = (u @ bspline.hermite_basis(np.array([1.0]), order))[:, 0] * h[0] ** -order
        right = (u @ bspline.hermite_basis(np.array([0.0]), order))[:, 0] * h[0] ** -order
        assert np.allclose(left[:-1], right[1:], rtol=1e-8, atol=1e-8)


def test_derivatives_match_finite_differences(waypoints):
    h = np.random.default_rng(3).uniform(0.05, 1.0, 50)
    sp = bspline.fit(h, waypoints)
    t = np.linspace(0.01, h.sum() - 0.01, 400)
    e = 1e-5
    for order in (1, 2, 3):
        fd = (sp(t + e, order - 1) - sp(t - e, order - 1)) / (2 * e)
        exact = sp(t, order)
        assert np.abs(fd - exact).max() <= 1e-5 * max(1.0, np.abs(exact).max())


def test_time_scaling_equivariance():
    rng = np.random.default_rng(4)
    h, q = rng.uniform(0.05, 1.0, 9), rng.normal(size=(10, 3))
    a, b = bspline.fit(h, q), bspline.fit(2.0 * h, q)
    assert np.allclose(b.v, a.v / 2) and np.allclose(b.a, a.a / 4)


def test_banded_solver_matches_dense():
    rng = np.random.default_rng(5)
    h, q = rng.uniform(0.05, 1.0, (4, 7)), rng.normal(size=(8, 2))
    D, U, rhs = bspline.assemble(h, q)
    y = banded.solve(banded.factor(D, U), rhs)
    for b in range(4):
        m = D.shape[1]
        A = np.zeros((2 * m, 2 * m))
        for i in range(m):
            A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = D[b, i]
            if i < m - 1:
                A[2 * i : 2 * i + 2, 2 * i + 2 : 2 * i + 4] = U[b, i]
                A[2 * i + 2 : 2 * i + 4, 2 * i : 2 * i + 2] = U[b, i].T
        assert np.all(np.linalg.eigvalsh(A) > 0)
        assert np.allclose(A @ y[b].reshape(2 * m, -1), rhs[b].reshape(2 * m, -1))


@pytest.mark.parametrize(
    "h", [np.array([0.1, -0.2, 0.3]), np.array([0.1, np.nan, 0.3]), np.array([0.1, 0.2])]
)
def test_bad_input_raises(h):
    with pytest.raises(DualarmError):
        bspline.fit(h, np.zeros((4, 2)))
