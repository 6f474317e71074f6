"""The time–jerk front of eq (9), the peer table's trajectory figures and toppra's stamps."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.errors import DualarmError
from dualarm_cli.optimize.feasible import make_feasible
from dualarm_cli.optimize.front import (
    FrontSettings,
    iso_fitness_position,
    local_minimum,
    time_jerk_front,
    weight_grid,
    with_jerk_weight,
)
from dualarm_cli.optimize.gradient import gradient
from dualarm_cli.optimize.params import GradientParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.optimize.toppra_bound import time_optimal_duration, times_at
from dualarm_cli.optimize.trajectory_peers import dense_peaks, intervals_from_times, trajectory_row
from dualarm_cli.runtime.parallel import one_blas_thread
from dualarm_cli.trajectory.adjoint import value_and_gradient
from dualarm_cli.trajectory.bspline import fit

pytest_plugins = ["optimize_support"]

SETTINGS = FrontSettings(weights=4, decades_below=1.0, decades_above=1.0, max_iterations=5000)
BOX = Bounds.uniform(50, 0.05, 1.0)


@pytest.fixture(scope="module")
def front(fitness):
    with one_blas_thread():  # as the stage runs it (many BLAS threads are slow here)
        anchor = gradient(fitness, BOX, GradientParams(starts=1)).best
        return time_jerk_front(fitness, BOX, anchor, SETTINGS)


def test_weight_grid_spans_the_decades_and_holds_the_paper_weight():
    grid = weight_grid(1.0, SETTINGS)
    assert grid[0] == pytest.approx(0.1) and grid[-1] == pytest.approx(10.0)
    assert np.all(np.diff(grid) > 0) and np.isclose(grid, 1.0).sum() == 1
    assert len(weight_grid(1.0, FrontSettings(weights=9, decades_below=4, decades_above=4))) == 9
    with pytest.raises(DualarmError):
        weight_grid(0.0, SETTINGS)
    for bad in ({"weights": 1}, {"decades_below": 0.0}, {"decades_above": -1.0}):
        with pytest.raises(DualarmError):
            FrontSettings(**bad)


def test_front_is_monotone_larger_weight_longer_and_smoother(front, fitness):
    """A larger jerk weight never buys a shorter t_f or more jerk (before and after scaling)."""
    assert [p.weight for p in front] == sorted(p.weight for p in front)
    raw = [with_jerk_weight(fitness, p.weight).parts(p.optimum) for p in front]
    for parts in ([p.parts for p in front], raw):
        tf, s2 = [q.t_f for q in parts], [q.jerk_integral for q in parts]
        assert np.all(np.diff(tf) > 0), tf
        assert np.all(np.diff(s2) < 0), s2
    for p in front:  # reported under the same limits as every trial, on a dense resampling
        row = trajectory_row(fitness, p.feasible.intervals)
        assert max(row.velocity_fraction, row.acceleration_fraction) <= 1 + 1e-9, p.weight
    # the ends are where one term dominates: the time term at the smallest weight, the jerk
    # term at the largest
    lo, hi = front[0], front[-1]
    assert lo.parts.t_f**2 > 5 * lo.weight * lo.parts.jerk_integral
    assert hi.weight * hi.parts.jerk_integral > hi.parts.t_f**2 / 4


def test_every_front_point_is_a_local_minimum(front, fitness, rng):
    """No better point along random directions of the log-intervals, and a small projected
    gradient (components pushing out of the box do not count)."""
    for p in front:
        f = with_jerk_weight(fitness, p.weight)
        z = np.log(p.optimum)
        value, grad = value_and_gradient(f, p.optimum)
        g = grad[0] * p.optimum  # d f / d log h
        lo, hi = np.log(BOX.lower), np.log(BOX.upper)
        free = ~(((z <= lo + 1e-9) & (g > 0)) | ((z >= hi - 1e-9) & (g < 0)))
        assert np.linalg.norm(g[free]) < 1e-2 * value[0], p.weight
        for _ in range(20):
            d = rng.standard_normal(50)
            d /= np.linalg.norm(d)
            for step in (1e-3, 1e-2):
                x = np.exp(np.clip(z + step * d, lo, hi))
                assert f(x) >= value[0] * (1 - 1e-9), (p.weight, step)


def test_each_weight_starts_from_its_neighbours_optimum(front, fitness):
    """The warm start: re-running a weight from its neighbour's optimum (towards the
    paper's weight) ends where the front's point is."""
    centre = next(i for i, p in enumerate(front) if p.weight == pytest.approx(1.0))
    for i, p in enumerate(front):
        if i == centre:
            continue
        neighbour = front[i - 1] if i > centre else front[i + 1]
        x, _ = local_minimum(with_jerk_weight(fitness, p.weight), BOX, neighbour.optimum, SETTINGS)
        np.testing.assert_allclose(x, p.optimum, rtol=1e-12)


def test_iso_fitness_position_against_a_hand_made_front():
    t_f, jerk = np.array([2.0, 1.0]), np.array([1.0, 10.0])
    out = iso_fitness_position(t_f, jerk, 20.0, 1.0, 1.0)
    assert out["front_min_fitness"] == 5.0 and out["ratio"] == 4.0
    assert out["every_reachable_pair_dominated"] and out["dominated_share"] == 1.0
    # level 10.5: t in [1, 2) needs S2 = 10.5 − t² ≥ 10 (never); t ≥ 2 needs S2 ≥ 1
    out = iso_fitness_position(t_f, jerk, 10.5, 1.0, 1.0)
    assert not out["every_reachable_pair_dominated"]
    lo, hi = out["dominated_t_f_range_s"]
    assert lo == pytest.approx(2.0, abs=2e-3) and hi == pytest.approx(np.sqrt(9.5), abs=2e-3)
    assert out["dominated_share"] == pytest.approx((hi - 2.0) / (hi - 1.0), abs=2e-3)
    # below the front's fitness everywhere: nothing on the level set is dominated
    out = iso_fitness_position(t_f, jerk, 4.0, 1.0, 1.0)
    assert out["dominated_share"] == 0.0 and np.isnan(out["dominated_t_f_range_s"][0])


def test_dense_peaks_agree_with_the_fitness_check_and_a_difference_of_a(fitness, waypoints):
    x = make_feasible(fitness, np.full(50, 0.08)).intervals
    v, a, j = dense_peaks(waypoints, x, 400)
    peaks = fitness.peaks(x, 400, joints="all")
    assert v == pytest.approx(peaks.velocity[0]) and a == pytest.approx(peaks.acceleration[0])
    sp = fit(x, waypoints)
    t = np.linspace(0.0, float(sp.duration[0]), 200_001)
    jerk_fd = np.abs(np.diff(sp(t, 2), axis=0) / np.diff(t)[:, None]).max()
    assert j == pytest.approx(jerk_fd, rel=2e-3)
    row = trajectory_row(fitness, x)
    assert row.velocity_fraction <= 1 + 1e-9 and row.acceleration_fraction <= 1 + 1e-9
    assert row.fitness == pytest.approx(fitness(x)) and row.t_f == pytest.approx(x.sum())


def test_times_at_on_analytic_profiles():
    grid = np.linspace(0.0, 1.0, 11)
    s = np.array([0.0, 0.05, 0.37, 1.0])
    # constant ṡ = 2: t = s / 2
    np.testing.assert_allclose(times_at(grid, np.full(11, 2.0), s), s / 2, atol=1e-15)
    # ṡ² = 2 u s from rest: s = u t² / 2, t = sqrt(2 s / u)
    u = 3.0
    np.testing.assert_allclose(times_at(grid, np.sqrt(2 * u * grid), s), np.sqrt(2 * s / u))


@pytest.mark.parametrize("grid_points", [1000, 333])
def test_toppra_timed_spline_lasts_toppras_duration(fitness, waypoints, grid_points):
    """Waypoints on the grid (1000 = 20 × 50) or between grid points (333)."""
    bound = time_optimal_duration(waypoints[:, fitness.moving], 0.4, 1.0, grid_points)
    stamps = bound.waypoint_times_s
    assert stamps.shape == (51,) and stamps[0] == 0.0
    h = intervals_from_times(stamps)
    assert np.all(h > 0)
    assert h.sum() == pytest.approx(bound.duration_s, rel=1e-12)
    row = trajectory_row(fitness, h)
    assert row.t_f == pytest.approx(h.sum(), rel=1e-12)
    assert row.t_f >= bound.duration_s - 1e-9


def test_slowed_copies_of_front_points_dominate_the_level_set_between_them():
    # point (1, 10) slowed by c takes (c, 10 / c⁵); the level 10.5 at t ∈ [1, 2) needs
    # S2 = 10.5 − t² ≥ 10 / t⁵, which holds from t ≈ 1.011 on (undominated without slowing)
    t_f, jerk = np.array([2.0, 1.0]), np.array([1.0, 10.0])
    out = iso_fitness_position(t_f, jerk, 10.5, 1.0, 1.0, max_slowdown=np.array([5.0, 5.0]))
    lo, hi = out["dominated_t_f_range_s"]
    assert lo == pytest.approx(1.011, abs=2e-3) and hi == pytest.approx(np.sqrt(10.5), abs=2e-2)
    assert out["dominated_share"] > 0.99 and not out["every_reachable_pair_dominated"]
    # the box allows no slowdown: exactly as without it
    none = iso_fitness_position(t_f, jerk, 10.5, 1.0, 1.0)
    capped = iso_fitness_position(t_f, jerk, 10.5, 1.0, 1.0, max_slowdown=np.array([0.5, 1.0]))
    assert capped == none
    # only the slow point may slow down: [1, 2) is undominated again, the smooth end gains
    out = iso_fitness_position(t_f, jerk, 10.5, 1.0, 1.0, max_slowdown=np.array([5.0, 1.0]))
    lo, hi = out["dominated_t_f_range_s"]
    assert lo == pytest.approx(2.0, abs=2e-3) and hi > none["dominated_t_f_range_s"][1]


def test_a_sliver_between_sampled_weights_counts_as_dominated_but_a_gap_does_not():
    # two points far apart in t; the level set between them is undominated over a share
    # that grows with the level: a thin sliver (≤ GAP_SHARE) is a sampling gap, more is not
    from dualarm_cli.optimize.front import GAP_SHARE

    # point 1 dominates t ≤ √(L − 8), point 2 t ≥ 2.9: the gap (√(L − 8), 2.9) of the
    # reachable [1, √(L − 0.6)] is 0.057 % at L = 16.40 and 9 % at L = 15
    t_f, jerk = np.array([1.0, 2.9]), np.array([8.0, 0.6])
    thin = iso_fitness_position(t_f, jerk, 16.40, 1.0, 1.0)
    assert 0 < 1 - thin["dominated_share"] <= GAP_SHARE
    assert thin["dominated_but_gaps"] and not thin["every_reachable_pair_dominated"]
    wide = iso_fitness_position(t_f, jerk, 15.0, 1.0, 1.0)
    assert 1 - wide["dominated_share"] > GAP_SHARE and not wide["dominated_but_gaps"]
