"""Eq (9): every part against an independent computation on scipy's spline."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline

from dualarm_cli.errors import DualarmError
from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness, sample_fractions

pytest_plugins = ["optimize_support"]


def scipy_spline(h, q):
    t = np.concatenate([[0.0], np.cumsum(h)])
    z = np.zeros(q.shape[1])
    return t, make_interp_spline(t, q, k=5, bc_type=([(1, z), (2, z)], [(1, z), (2, z)]))


def test_parts_against_scipy(fitness, waypoints):
    h = np.random.default_rng(0).uniform(0.05, 0.3, 50)
    parts = fitness.parts(h)
    t, ref = scipy_spline(h, waypoints)
    jerk2 = sum(
        quad(lambda x: float(np.sum(ref(x, 3) ** 2)), t[i], t[i + 1], limit=200)[0]
        for i in range(50)
    )
    s = sample_fractions(10)
    ts = np.concatenate([t[i] + s * h[i] for i in range(50)])
    pv = np.sum(np.maximum(np.abs(ref(ts, 1)) - 0.4, 0) ** 2)
    pa = np.sum(np.maximum(np.abs(ref(ts, 2)) - 1.0, 0) ** 2)
    assert parts.t_f == pytest.approx(h.sum())
    assert parts.jerk_integral == pytest.approx(jerk2, rel=1e-8)
    assert parts.velocity_penalty == pytest.approx(pv, rel=1e-8, abs=1e-12)
    assert parts.acceleration_penalty == pytest.approx(pa, rel=1e-8)
    assert pa > 0
    assert parts.total == pytest.approx(h.sum() ** 2 + jerk2 + pv + pa, rel=1e-8)


def test_batch_equals_single(fitness):
    h = np.random.default_rng(1).uniform(0.05, 1.0, (5, 50))
    batch = fitness(h)
    assert np.allclose(batch, [fitness(x) for x in h], rtol=1e-12)
    assert isinstance(fitness(h[0]), float)


def test_static_joints_leave_fitness_unchanged(waypoints, fitness):
    every = make_fitness(waypoints, FitnessSettings(static_joint_tolerance_rad=0.0))
    assert len(every.moving) == 7 and len(fitness.moving) == 3
    h = np.random.default_rng(2).uniform(0.05, 1.0, (4, 50))
    assert np.allclose(every(h), fitness(h), rtol=1e-12)


def test_weights_from_config(waypoints):
    h = np.random.default_rng(3).uniform(0.05, 0.2, 50)
    base = make_fitness(waypoints, FitnessSettings()).parts(h)
    cfg = FitnessSettings(weight_time=2, weight_jerk=3, weight_velocity=4, weight_acceleration=5)
    total = make_fitness(waypoints, cfg)(h)
    expect = (
        2 * base.t_f**2
        + 3 * base.jerk_integral
        + 4 * base.velocity_penalty
        + 5 * base.acceleration_penalty
    )
    assert total == pytest.approx(expect, rel=1e-12)


def test_random_individuals_score_on_the_scale_of_the_papers_values(fitness):
    f = fitness(np.random.default_rng(4).uniform(0.05, 1.0, (200, 50)))
    assert 600 < np.median(f) < 1500


def test_peaks_include_all_joints(fitness):
    h = np.full(50, 0.2)
    assert np.allclose(fitness.peaks(h).velocity, fitness.peaks(h, joints="all").velocity)


def test_bad_waypoints():
    with pytest.raises(DualarmError):
        make_fitness(np.zeros((5, 3)), FitnessSettings())
    with pytest.raises(DualarmError):
        make_fitness(np.zeros(5), FitnessSettings())
    with pytest.raises(DualarmError, match="no joint moves"):
        make_fitness(np.ones((4, 3)), FitnessSettings())


def test_smallest_valid_input_scores_like_scipy():
    """Three intervals, four joints (np.eye(4)): the values of eq (9), not just its type.

    Guards the smallest accepted shape against an off-by-one in the pieces or the joints.
    """
    fit = make_fitness(np.eye(4), FitnessSettings())
    assert fit.n_intervals == 3 and list(fit.moving) == [0, 1, 2, 3]
    h = np.array([0.8, 0.5, 1.1])
    t, ref = scipy_spline(h, np.eye(4))
    jerk2 = sum(quad(lambda x: float(np.sum(ref(x, 3) ** 2)), t[i], t[i + 1])[0] for i in range(3))
    ts = np.concatenate([t[i] + sample_fractions(10) * h[i] for i in range(3)])
    pv = np.sum(np.maximum(np.abs(ref(ts, 1)) - 0.4, 0) ** 2)
    pa = np.sum(np.maximum(np.abs(ref(ts, 2)) - 1.0, 0) ** 2)
    parts = fit.parts(h)
    assert parts.jerk_integral == pytest.approx(jerk2, rel=1e-9)
    assert parts.velocity_penalty == pytest.approx(pv, rel=1e-9) and pv > 0
    assert parts.acceleration_penalty == pytest.approx(pa, rel=1e-9) and pa > 0
    assert fit(h) == pytest.approx(2.4**2 + jerk2 + pv + pa, rel=1e-9)
