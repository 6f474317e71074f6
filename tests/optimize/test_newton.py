"""Individual optimization: eq (13) feature selection and eq (12) Newton passes."""

from __future__ import annotations

import numpy as np

from dualarm_cli.optimize.newton import newton_pass, select_features
from dualarm_cli.optimize.result import Bounds


def test_schemes_select_max_min_random():
    rng = np.random.default_rng(0)
    pop = rng.uniform(0.05, 1, (400, 10))
    mx, mn = pop.argmax(axis=1), pop.argmin(axis=1)
    s1 = select_features(pop, 0.5, 1.0, rng)
    assert np.all((s1 == mx) | (s1 == mn)) and 0.4 < np.mean(s1 == mx) < 0.6
    assert np.all(select_features(pop, 1.0, 1.0, rng) == mx)
    s3 = select_features(pop, 0.0, 0.0, rng)
    assert 0.05 < np.mean(s3 == mx) < 0.2


def quadratic(x):
    return 1.0 + np.sum((np.atleast_2d(x) - 0.3) ** 2, axis=1)


def test_pass_never_worsens_and_changes_one_gene():
    rng = np.random.default_rng(1)
    b = Bounds.uniform(5, 0.05, 1.0)
    pop = b.sample(rng, 20)
    f = quadratic(pop)
    for mode in ("printed", "minimize"):
        new, fn = newton_pass(quadratic, pop, f, b, 3, (0.0, 0.0), mode, 1e-6, rng)
        assert np.all(fn <= f) and np.allclose(fn, quadratic(new))
        assert np.all(np.sum(new != pop, axis=1) <= 1)
        assert np.all(new >= 0.05) and np.all(new <= 1.0)


def test_minimize_mode_finds_the_1d_minimum():
    rng = np.random.default_rng(2)
    b = Bounds.uniform(3, 0.05, 1.0)
    pop = b.sample(rng, 10)
    new, _ = newton_pass(quadratic, pop, quadratic(pop), b, 3, (1.0, 1.0), "minimize", 1e-5, rng)
    col = pop.argmax(axis=1)
    assert np.allclose(new[np.arange(10), col], 0.3, atol=1e-4)


def test_printed_step_goes_to_a_bound():
    b = Bounds.uniform(1, 0.05, 1.0)
    pop = np.array([[0.5]])
    new, _ = newton_pass(
        lambda x: 10 + np.atleast_2d(x)[:, 0],
        pop,
        np.array([10.5]),
        b,
        1,
        (0, 0),
        "printed",
        1e-6,
        np.random.default_rng(0),
    )
    assert new[0, 0] == 0.05  # x − f/f′ = 0.5 − 10.5 → clipped


def test_zero_iterations_is_identity():
    pop = np.ones((2, 3)) * 0.5
    out, _ = newton_pass(
        quadratic,
        pop,
        quadratic(pop),
        Bounds.uniform(3, 0.05, 1),
        0,
        (0, 0),
        "printed",
        1e-6,
        np.random.default_rng(0),
    )
    assert out is pop


def _records(fitness):
    """``fitness`` that also records every batch it is given (a copy)."""
    seen = []

    def f(pop):
        seen.append(np.array(pop, copy=True))
        return fitness(pop)

    return f, seen


def _plateaus(x):
    """Flat where the genes sum to less than 2.5 (zero forward differences: non-finite
    steps), steep above (steps to the bounds: revisits)."""
    x = np.atleast_2d(x)
    return 1.0 + 50.0 * np.maximum(np.sum(x, axis=1) - 2.5, 0.0) ** 2


def test_the_compiled_printed_pass_equals_the_numpy_one(monkeypatch):
    """Same iterates, batches (in order, row for row) and results, to the last bit, with
    the compiled bookkeeping of each iteration and with NumPy's; k = 1–5 iterations."""
    b = Bounds.uniform(6, 0.05, 1.0)
    for seed in range(40):
        rng = np.random.default_rng(seed)
        pop = b.sample(rng, int(rng.integers(1, 31)))
        k = int(rng.integers(1, 6))
        step = [1e-6, 1e-3, 0.3][seed % 3]
        fitness = [quadratic, _plateaus][seed % 2]
        out = {}
        for backend in ("numba", "numpy"):
            monkeypatch.setenv("DUALARM_KERNEL", backend)
            rec, batches = _records(fitness)
            new, fn = newton_pass(
                rec, pop, fitness(pop), b, k, (0.3, 0.6), "printed", step,
                np.random.default_rng(seed),
            )  # fmt: skip
            out[backend] = (new, fn, batches)
        (n1, f1, b1), (n2, f2, b2) = out["numba"], out["numpy"]
        assert np.array_equal(n1, n2) and np.array_equal(f1, f2), seed
        assert len(b1) == len(b2), seed
        assert all(np.array_equal(p, q) for p, q in zip(b1, b2, strict=True)), seed
