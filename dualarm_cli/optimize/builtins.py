"""The package's optimizers behind the optimizer protocol (:mod:`.protocol`), and CMA-ES.

Each function here is what the registry names ``sga``, ``esga``, ``improved``,
``gradient`` and ``cma`` resolve to (the peers of :mod:`.peers` are registered beside
them): it reads its settings mapping into the method's
frozen dataclass (:mod:`.params`) and calls the method, exactly as a plugged-in
optimizer is called. CMA-ES (beyond the paper) uses pycma, the reference implementation,
on the intervals mapped from an unbounded coordinate (:func:`box_map`) with the trial's
evaluation budget.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from dualarm_cli.optimize.esga import esga as run_esga
from dualarm_cli.optimize.esga import improved as run_improved
from dualarm_cli.optimize.gradient import gradient as run_gradient
from dualarm_cli.optimize.params import CMAParams, GAParams, GradientParams
from dualarm_cli.optimize.result import BatchFitness, Bounds, CountingFitness, OptimizerResult
from dualarm_cli.optimize.sga import sga as run_sga


def sga(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """The standard GA of §5.2 (``budget`` unused: it stops at its generations)."""
    del budget
    return run_sga(fitness, bounds, GAParams.from_mapping(settings), rng)


def esga(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """The elite GA of §3.2.1 (``budget`` unused)."""
    del budget
    return run_esga(fitness, bounds, GAParams.from_mapping(settings), rng)


def improved(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """The paper's improved algorithm, §3.2–3.3 (``budget`` unused)."""
    del budget
    return run_improved(fitness, bounds, GAParams.from_mapping(settings), rng)


def gradient(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """Multi-start L-BFGS-B with the adjoint gradient (deterministic; ``rng`` unused).

    Needs the eq (9) fitness object itself for the adjoint: the runner's evaluation
    counter hands it out as ``fitness.model``.
    """
    del budget
    inner = getattr(fitness, "model", fitness)
    return run_gradient(inner, bounds, GradientParams.from_mapping(settings), rng)


gradient.deterministic = True  # type: ignore[attr-defined]


def cma(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """CMA-ES (pycma) from the box's centre, in the unbounded coordinate of :func:`box_map`."""
    return cma_es(fitness, bounds, CMAParams.from_mapping(settings), rng, budget)


# A hint for the trial runner, which starts the costliest trials first so that the
# workers finish together: pycma's bookkeeping makes one run cost several GA trials.
cma.relative_cost = 5.0  # type: ignore[attr-defined]


def box_map(z: np.ndarray, bounds: Bounds) -> np.ndarray:
    """``x = lower + (upper − lower)(1 + sin z)/2``: every real z is inside the box.

    CMA-ES then searches an unbounded space, which avoids pycma's per-sample boundary
    handling (most of its run time here) while the box stays exact.
    """
    return bounds.lower + (bounds.upper - bounds.lower) * 0.5 * (1.0 + np.sin(z))


def cma_es(
    fitness: BatchFitness,
    bounds: Bounds,
    params: CMAParams,
    rng: np.random.Generator,
    budget: int,
) -> OptimizerResult:
    """One CMA-ES run with at most ``budget`` evaluations, from the box's centre (z = 0).

    pycma draws from NumPy's global generator seeded by its ``seed`` option; the seed is
    drawn from ``rng``, so the run is repeatable from the trial's seed.

    Args:
        fitness: Batch fitness (B, n) → (B,).
        bounds: Interval box [s].
        params: Step size (in z of :func:`box_map`) and population.
        rng: The trial's generator (gives pycma's seed).
        budget: Largest number of evaluations.

    Returns:
        The result; the history holds the best-so-far and the mean of each generation.
    """
    import cma as pycma

    start = time.perf_counter()
    F = CountingFitness(fitness)
    options = {
        "maxfevals": int(budget),
        "seed": int(rng.integers(1, 2**31 - 1)),
        "verbose": -9,
        "verb_log": 0,  # pycma would otherwise write outcmaes/ into the working folder
    }
    if params.population_size:
        options["popsize"] = params.population_size
    es = pycma.CMAEvolutionStrategy(np.zeros(len(bounds.lower)), params.sigma0, options)
    hist_best, hist_mean, hist_evals = [], [], []
    best_x, best_f = None, np.inf
    f = np.array([np.inf])
    while not es.stop():
        zs = np.array(es.ask())
        xs = box_map(zs, bounds)
        f = F(xs)
        es.tell(list(zs), list(f))
        i = int(np.argmin(f))
        if f[i] < best_f:
            best_x, best_f = xs[i].copy(), float(f[i])
        hist_best.append(best_f)
        hist_mean.append(float(np.mean(f)))
        hist_evals.append(F.evaluations)
    return OptimizerResult(
        "cma",
        best_x,
        best_f,
        float(np.mean(f)),
        np.array(hist_best),
        np.array(hist_mean),
        F.evaluations,
        time.perf_counter() - start,
        np.array(hist_evals, dtype=np.int64),
    )
