"""The kernel's skip of pieces that cannot reach a limit (convex hull of the Bernstein
coefficients) against dense samples and against sampling every piece, bit for bit."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm_cli.trajectory.bspline import hermite_basis
from dualarm_cli.trajectory.fitness import sample_fractions

DENSE = np.linspace(0.0, 1.0, 2001)


def _kernel():
    from dualarm_cli.trajectory import kernel

    return kernel


def _columns(rng, R, scale):
    """Hermite columns C (6, R) = ũ / h of pieces with h in [0.02, 2] s."""
    h = rng.uniform(0.02, 2.0, R)
    u = rng.normal(0.0, 1.0, (6, R)) * scale
    u[2:4] *= h  # h v
    u[4:6] *= h * h  # h² a
    return np.ascontiguousarray(u / h), 1.0 / h


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.sampled_from([1e-3, 1.0, 30.0]))
def test_hull_bounds_hold_on_dense_samples(seed, scale):
    C, inv = _columns(np.random.default_rng(seed), 64, scale)
    bound_v, bound_a = np.empty(64), np.empty(64)
    _kernel()._hull_bounds(C, inv, bound_v, bound_a)
    v = np.abs(C.T @ hermite_basis(DENSE, 1)).max(axis=1)
    a = np.abs((C * inv).T @ hermite_basis(DENSE, 2)).max(axis=1)
    assert np.all(v <= bound_v) and np.all(a <= bound_a)


def test_skipping_keeps_every_penalty_bit():
    """Limits set at and around each column's sampled peak: the penalties of the skipping
    path equal those of sampling every column, bit for bit, zero or not."""
    k = _kernel()
    rng = np.random.default_rng(5)
    basis = np.ascontiguousarray(hermite_basis(sample_fractions(10), 1))
    R = 300
    C, inv = _columns(rng, R, 1.0)
    peaks = np.abs(C.T @ basis).max(axis=1)
    bound_v, bound_a = np.empty(R), np.empty(R)
    k._hull_bounds(C, inv, bound_v, bound_a)
    spare, index = np.empty(9 * R), np.empty(R, np.int64)
    skipped = 0
    for limit in [*np.quantile(peaks, [0.02, 0.5, 0.98]), peaks[0], np.nextafter(peaks[0], 0)]:
        every, some = np.empty(R), np.full(R, np.nan)
        k._sample_penalty(C, basis, limit, every)
        k._penalty_where_needed(C, basis, limit, some, bound_v, spare, index)
        assert np.array_equal(every, some)
        skipped += np.sum(bound_v < limit)
    assert skipped > 0 and np.any(every > 0)


def test_a_column_of_nan_or_inf_is_sampled():
    k = _kernel()
    C = np.zeros((6, 3))
    C[2, 1], C[3, 2] = np.nan, np.inf
    bound_v, bound_a = np.empty(3), np.empty(3)
    k._hull_bounds(C, np.ones(3), bound_v, bound_a)
    basis = np.ascontiguousarray(hermite_basis(sample_fractions(4), 1))
    acc, every = np.empty(3), np.empty(3)
    k._penalty_where_needed(C, basis, 1.0, acc, bound_v, np.empty(27), np.empty(3, np.int64))
    k._sample_penalty(C, basis, 1.0, every)
    assert acc[0] == 0.0 and not np.isfinite(acc[1:]).any()
    assert np.array_equal(acc, every, equal_nan=True)
