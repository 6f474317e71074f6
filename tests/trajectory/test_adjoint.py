"""The adjoint gradient of eq (9) against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.trajectory.adjoint import value_and_gradient

pytest_plugins = ["optimize_support"]


@pytest.mark.parametrize("low, high", [(0.05, 1.0), (0.05, 0.12), (0.3, 1.0)])
def test_gradient_matches_finite_differences(fitness, low, high):
    x = np.random.default_rng(int(100 * high)).uniform(low, high, 50)
    value, grad = value_and_gradient(fitness, x)
    assert value[0] == pytest.approx(fitness(x), rel=1e-12)
    e = 1e-6 * x
    fd = np.array(
        [
            (fitness(x + e[i] * np.eye(50)[i]) - fitness(x - e[i] * np.eye(50)[i])) / (2 * e[i])
            for i in range(50)
        ]
    )
    assert np.abs(grad[0] - fd).max() <= 1e-5 * np.abs(fd).max()


def test_batched_gradient(fitness):
    x = np.random.default_rng(7).uniform(0.05, 1.0, (3, 50))
    _, g = value_and_gradient(fitness, x)
    for b in range(3):
        assert np.allclose(g[b], value_and_gradient(fitness, x[b]).gradient[0])
