"""What every optimizer of paper §3.2 takes and returns: bounds, a counting fitness, a result.

An optimizer is a function ``(fitness, bounds, cfg, rng) -> OptimizerResult`` where
``fitness`` maps a population (B, n) of interval vectors to (B,) values of eq (9).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from dualarm_cli.errors import DualarmError

BatchFitness = Callable[[np.ndarray], np.ndarray]


class Bounds(NamedTuple):
    """Box of the decision variables [s], shape (n,) each, lower < upper."""

    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def uniform(cls, n: int, lower: float, upper: float) -> Bounds:
        if not 0 < lower < upper:
            raise DualarmError(
                f"need 0 < lower < upper for the interval bounds, got ({lower}, {upper})"
            )
        return cls(np.full(n, float(lower)), np.full(n, float(upper)))

    def sample(self, rng: np.random.Generator, size: int) -> np.ndarray:
        """Uniform random population (size, n)."""
        return rng.uniform(self.lower, self.upper, (size, len(self.lower)))

    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.clip(x, self.lower, self.upper)


@dataclass
class CountingFitness:
    """Wraps a batch fitness and counts the rows it evaluated."""

    fitness: BatchFitness
    evaluations: int = field(default=0)

    def __call__(self, population: np.ndarray) -> np.ndarray:
        pop = np.atleast_2d(population)
        self.evaluations += len(pop)
        if len(pop) == 0:
            return np.zeros(0)
        return np.asarray(self.fitness(pop), float)


@dataclass(frozen=True)
class OptimizerResult:
    """Outcome of one trial of one optimizer.

    Attributes:
        algorithm: ``sga``, ``esga``, ``improved``, ``gradient`` or ``cma``.
        best: Best interval vector found [s], (n,).
        best_fitness: Its eq (9) value.
        final_mean_fitness: Mean fitness of the final population (= best for gradient).
        history_best: Best fitness of the population after each generation (G + 1,),
            entry 0 the initial population.
        history_mean: Mean fitness of the population, same shape.
        evaluations: Fitness evaluations (rows), derivatives by differences included.
        wall_time_s: Wall time of the trial [s].
        history_evaluations: Cumulative fitness evaluations when each history entry was
            recorded, same shape as ``history_best`` and non-decreasing (``None``: not
            known; :func:`spread_evaluations` then gives an even spread).
    """

    algorithm: str
    best: np.ndarray
    best_fitness: float
    final_mean_fitness: float
    history_best: np.ndarray
    history_mean: np.ndarray
    evaluations: int
    wall_time_s: float
    history_evaluations: np.ndarray | None = None


def spread_evaluations(entries: int, evaluations: int) -> np.ndarray:
    """An even spread of ``evaluations`` over ``entries`` history entries, the last at
    ``evaluations``: the count assumed for a method that reports none, (entries,)."""
    k = np.arange(1, entries + 1)
    return np.maximum(np.round(k * max(evaluations, 0) / max(entries, 1)), 1).astype(np.int64)


class BestTracker:
    """Keeps the best individual ever seen and the per-generation history."""

    def __init__(self) -> None:
        self.best: np.ndarray | None = None
        self.best_f = np.inf
        self.hist_best: list[float] = []
        self.hist_mean: list[float] = []
        self.hist_evals: list[int] = []

    def offer(self, pop: np.ndarray, f: np.ndarray) -> None:
        i = int(np.argmin(f))
        if f[i] < self.best_f:
            self.best_f, self.best = float(f[i]), pop[i].copy()

    def record(self, pop: np.ndarray, f: np.ndarray, evaluations: int) -> None:
        """One history entry: the population's best and mean after ``evaluations``."""
        self.offer(pop, f)
        self.hist_best.append(float(f.min()))
        self.hist_mean.append(float(f.mean()))
        self.hist_evals.append(int(evaluations))

    def result(
        self, algorithm: str, f_final: np.ndarray, evaluations: int, wall: float
    ) -> OptimizerResult:
        return OptimizerResult(
            algorithm,
            self.best,
            self.best_f,
            float(np.mean(f_final)),
            np.array(self.hist_best),
            np.array(self.hist_mean),
            evaluations,
            wall,
            np.array(self.hist_evals, dtype=np.int64),
        )
