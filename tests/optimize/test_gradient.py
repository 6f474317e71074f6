"""The gradient optimizer, the toppra bound and the time scaling onto the limits."""

from __future__ import annotations

import numpy as np

from dualarm_cli.optimize.feasible import make_feasible
from dualarm_cli.optimize.gradient import gradient
from dualarm_cli.optimize.params import GradientParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.optimize.toppra_bound import time_optimal_duration

pytest_plugins = ["optimize_support"]


def test_gradient_is_deterministic_and_good(fitness):
    cfg = GradientParams(starts=2, max_iterations=150)
    b = Bounds.uniform(50, 0.05, 1.0)
    r1, r2 = gradient(fitness, b, cfg), gradient(fitness, b, cfg, np.random.default_rng(9))
    assert r1.best_fitness == r2.best_fitness
    assert r1.best_fitness < 40  # random individuals are at ~1000, the GA at 150–600
    assert np.all(r1.best >= 0.05 - 1e-12) and np.all(r1.best <= 1.0 + 1e-12)


def test_toppra_duration_is_below_every_feasible_timing(fitness, waypoints):
    bound = time_optimal_duration(waypoints[:, fitness.moving], 0.4, 1.0, 400)
    assert 2.0 < bound.duration_s < 3.7
    # the lower interval bound alone allows 2.5 s; toppra says the limits need more
    assert bound.duration_s > 50 * 0.05


def test_make_feasible_scales_onto_the_limits(fitness):
    x = np.full(50, 0.06)
    assert fitness.peaks(x).acceleration[0] > 1.0
    res = make_feasible(fitness, x)
    assert res.scale > 1.0
    dense = fitness.peaks(res.intervals, 2000)
    assert dense.velocity[0] <= 0.4 and dense.acceleration[0] <= 1.0
    assert make_feasible(fitness, np.full(50, 0.5)).scale == 1.0
