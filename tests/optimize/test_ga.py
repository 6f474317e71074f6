"""SGA, ESGA and the improved algorithm: results, determinism, history, ordering."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.optimize import esga, improved, sga
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import Bounds

pytest_plugins = ["optimize_support"]

SMALL = GAParams(population_size=10, generations=8)


@pytest.mark.parametrize("algorithm", [sga, esga, improved])
def test_result_shape_and_determinism(fitness, algorithm):
    b = Bounds.uniform(50, 0.05, 1.0)
    r1 = algorithm(fitness, b, SMALL, np.random.default_rng(3))
    r2 = algorithm(fitness, b, SMALL, np.random.default_rng(3))
    assert r1.best_fitness == r2.best_fitness and np.array_equal(r1.best, r2.best)
    assert r1.history_best.shape == r1.history_mean.shape == (9,)
    assert r1.best_fitness == pytest.approx(fitness(r1.best))
    assert r1.best_fitness <= r1.history_best.min() + 1e-9
    assert np.all(r1.best >= 0.05) and np.all(r1.best <= 1.0)
    assert r1.evaluations >= 10


@pytest.mark.parametrize("algorithm", [esga, improved])
def test_elitism_keeps_the_best(fitness, algorithm):
    r = algorithm(fitness, Bounds.uniform(50, 0.05, 1.0), SMALL, np.random.default_rng(0))
    assert np.all(np.diff(r.history_best) <= 1e-9)


@pytest.mark.slow
def test_paper_ordering_on_one_trial(fitness):
    cfg = GAParams(generations=40)
    b = Bounds.uniform(50, 0.05, 1.0)
    f = {
        a.__name__: a(fitness, b, cfg, np.random.default_rng(1)).best_fitness
        for a in (sga, esga, improved)
    }
    assert f["improved"] < f["esga"] < f["sga"]
