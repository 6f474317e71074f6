"""The standard genetic algorithm (SGA) of paper §5.2, the baseline of Table 1.

The paper does not define it; this is the textbook real-coded GA with the paper's
population, generations, crossover probability and mutation schedule: roulette selection
on 1/f, one-point crossover, uniform-reset mutation of one gene, generational
replacement (no elitism). The best individual ever evaluated is the result.
"""

from __future__ import annotations

import time

import numpy as np

from dualarm_cli.optimize import operators as op
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import (
    BatchFitness,
    BestTracker,
    Bounds,
    CountingFitness,
    OptimizerResult,
)


def _reevaluate(fitness, pop: np.ndarray, f: np.ndarray, changed: np.ndarray) -> np.ndarray:
    f = f.copy()
    if len(changed):
        f[changed] = fitness(pop[changed])
    return f


def sga(
    fitness: BatchFitness, bounds: Bounds, cfg: GAParams, rng: np.random.Generator
) -> OptimizerResult:
    """Runs one SGA trial.

    Args:
        fitness: Batch fitness of eq (9), (B, n) → (B,).
        bounds: Interval box [s].
        cfg: Population, generations, crossover and mutation probabilities.
        rng: The trial's generator.
    """
    start = time.perf_counter()
    F = CountingFitness(fitness)
    pop = bounds.sample(rng, cfg.population_size)
    f = F(pop)
    track = BestTracker()
    track.record(pop, f, F.evaluations)
    for gen in range(cfg.generations):
        sel = op.roulette(f, rng)
        pop, f = pop[sel], f[sel]
        pop, crossed = op.one_point_crossover(pop, cfg.crossover_probability, rng)
        pop, mutated = op.uniform_mutation(pop, cfg.mutation_probability(gen), bounds, rng)
        f = _reevaluate(F, pop, f, np.union1d(crossed, mutated))
        track.record(pop, f, F.evaluations)
    return track.result("sga", f, F.evaluations, time.perf_counter() - start)
