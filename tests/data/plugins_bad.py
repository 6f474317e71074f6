"""Optimizer plugins that break the protocol, one way each (tests/plugins/test_registry.py)."""

import numpy as np

from dualarm_cli import SearchResult

NOT_CALLABLE = 42


def two_args(fitness, bounds):
    return None


def wrong_shape(fitness, bounds, rng, budget, settings):
    return SearchResult(np.full(3, 0.5), 1.0, 1)


def not_finite(fitness, bounds, rng, budget, settings):
    return SearchResult(np.full(len(bounds.lower), np.nan), 1.0, 1)


def wrong_type(fitness, bounds, rng, budget, settings):
    return [0.5] * len(bounds.lower)


def good(fitness, bounds, rng, budget, settings):
    """Random search: the best of ``budget`` uniform samples, in batches of 50."""
    best, best_f, history = None, np.inf, []
    for _ in range(max(1, budget // 50)):
        pop = bounds.sample(rng, 50)
        f = fitness(pop)
        i = int(np.argmin(f))
        if f[i] < best_f:
            best, best_f = pop[i], float(f[i])
        history.append(best_f)
    return SearchResult(best, best_f, 50 * len(history), history_best=np.array(history))


def raises_on_import():
    raise RuntimeError("never")
