"""Deterministic gradient-based optimizer of the eq (9) fitness (beyond the paper).

L-BFGS-B on the log of the intervals (the problem is badly scaled in h itself; in log h
every interval has the same relative resolution), with the exact adjoint gradient of
:mod:`dualarm_cli.trajectory.adjoint` and the box of the intervals as bounds. The
landscape has many local minima, so it is a multi-start: uniform interval vectors at
levels spread over [0.3, 1] × the upper bound; the best end point is the result. No
random numbers are drawn; ``rng`` is accepted so every optimizer has one signature.
"""

from __future__ import annotations

import time

import numpy as np

from dualarm_cli.optimize.params import GradientParams
from dualarm_cli.optimize.result import Bounds, OptimizerResult
from dualarm_cli.trajectory.adjoint import value_and_gradient
from dualarm_cli.trajectory.fitness import TrajectoryFitness


def start_points(bounds: Bounds, starts: int) -> np.ndarray:
    """Uniform starting vectors (starts, n), levels linspace(0.3, 1, starts) of the box."""
    levels = np.linspace(0.3, 1.0, starts) if starts > 1 else np.array([0.5])
    return bounds.clip(np.outer(levels, bounds.upper))


def gradient(
    fitness: TrajectoryFitness,
    bounds: Bounds,
    params: GradientParams | None = None,
    rng: np.random.Generator | None = None,
) -> OptimizerResult:
    """Multi-start L-BFGS-B with the adjoint gradient.

    Args:
        fitness: The eq (9) fitness (needs the spline structure for the adjoint).
        bounds: Interval box [s].
        params: Starts, iterations and tolerance (default :class:`GradientParams`).
        rng: Unused (deterministic).

    Returns:
        The result; a history entry is recorded at every evaluation that improves on the
        best so far (``history_evaluations`` its count; no population, so the mean
        history is the best's).
    """
    from scipy.optimize import minimize  # here: the package's import stays free of scipy.optimize

    del rng
    start = time.perf_counter()
    g = params or GradientParams()
    evaluations = 0
    history, counts = [], []

    def fun(z: np.ndarray):
        nonlocal evaluations
        evaluations += 1
        x = np.exp(z)
        value, grad = value_and_gradient(fitness, x)
        if not history or value[0] < history[-1]:  # best-so-far per evaluation
            history.append(float(value[0]))
            counts.append(evaluations)
        return float(value[0]), grad[0] * x

    box = list(zip(np.log(bounds.lower), np.log(bounds.upper), strict=True))
    best_x, best_f, ends = None, np.inf, []
    for x0 in start_points(bounds, g.starts):
        res = minimize(
            fun,
            np.log(x0),
            jac=True,
            method="L-BFGS-B",
            bounds=box,
            options={"maxiter": g.max_iterations, "ftol": g.tolerance, "gtol": 1e-9},
        )
        ends.append(float(res.fun))
        if res.fun < best_f:
            best_x, best_f = bounds.clip(np.exp(res.x)), float(res.fun)
    hist = np.array(history)
    return OptimizerResult(
        "gradient",
        best_x,
        best_f,
        float(np.mean(ends)),
        hist,
        hist,
        evaluations,
        time.perf_counter() - start,
        np.array(counts, dtype=np.int64),
    )
