"""The elite GA (ESGA) and the improved algorithm of paper §3.2–3.3.

One generation (Steps 2–9 of §3.3): individual optimization (improved only), binary
tournament with at most ``tournament_max_copies`` copies, individual optimization, the
arithmetic crossover of eq (10), individual optimization, the mutation of eq (11),
individual optimization, and elite retention over the generation's parents ∪ offspring.
ESGA is the same loop without the individual optimization.

Readings of §3.3 (options of :class:`~dualarm_cli.optimize.params.GAParams`, defaults the
project's first reading): which steps run the individual optimization and on whom
(``individual_steps``, ``individual_targets``), the elite rule of Step 9 (``elite_rule``)
and an evaluation budget (``max_evaluations``: the loop ends with the generation that
spends it).
"""

from __future__ import annotations

import math
import time

import numpy as np

from dualarm_cli.optimize import operators as op
from dualarm_cli.optimize.newton import newton_pass
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import (
    BatchFitness,
    BestTracker,
    Bounds,
    CountingFitness,
    OptimizerResult,
)
from dualarm_cli.optimize.sga import _reevaluate


def _evolve(
    name: str,
    fitness: BatchFitness,
    bounds: Bounds,
    cfg: GAParams,
    rng: np.random.Generator,
    individual: bool,
) -> OptimizerResult:
    start = time.perf_counter()
    F = CountingFitness(fitness)
    track = BestTracker()

    def local(pop, f, step, changed=None):
        if not individual or step not in cfg.individual_steps:
            return pop, f
        if cfg.individual_targets == "all":
            pop, f = optimize_rows(pop, f)
        else:
            if cfg.individual_targets == "offspring":  # none new at steps 2 and 4
                rows = np.asarray(changed if changed is not None else [], int)
            else:  # best_half
                rows = np.argsort(f, kind="stable")[: math.ceil(len(f) / 2)]
            if len(rows) == 0:
                return pop, f
            sub, f_sub = optimize_rows(pop[rows], f[rows])
            pop, f = pop.copy(), f.copy()
            pop[rows], f[rows] = sub, f_sub
        track.offer(pop, f)
        return pop, f

    def optimize_rows(pop, f):
        return newton_pass(
            F,
            pop,
            f,
            bounds,
            cfg.newton_iterations,
            cfg.probabilities,
            cfg.newton_mode,
            cfg.newton_step_s,
            rng,
            reading=cfg.feature_reading,
            early_stop=cfg.newton_early_stop,
        )

    pop = bounds.sample(rng, cfg.population_size)
    f = F(pop)
    track.record(pop, f, F.evaluations)
    for gen in range(cfg.generations):
        pop, f = local(pop, f, 2)  # step 2
        parents, f_parents = pop, f
        sel = op.tournament(f, cfg.tournament_max_copies, rng)  # step 3
        pop, f = local(pop[sel], f[sel], 4)  # step 4
        pop, changed = op.arithmetic_crossover(pop, cfg.crossover_probability, rng)  # step 5
        pop, f = local(pop, _reevaluate(F, pop, f, changed), 6, changed)  # step 6
        pop, changed = op.eq11_mutation(
            pop, cfg.mutation_probability(gen), gen, cfg.generations, bounds, rng, cfg.mutation_form
        )
        pop, f = local(pop, _reevaluate(F, pop, f, changed), 8, changed)  # steps 7–8
        pop, f = op.elite_retention(parents, f_parents, pop, f, cfg.retention_share)  # step 9
        track.record(pop, f, F.evaluations)
        if cfg.max_evaluations and F.evaluations >= cfg.max_evaluations:
            break
    return track.result(name, f, F.evaluations, time.perf_counter() - start)


def esga(
    fitness: BatchFitness, bounds: Bounds, cfg: GAParams, rng: np.random.Generator
) -> OptimizerResult:
    """One ESGA trial: tournament, eq (10), eq (11), elite retention (no Newton)."""
    return _evolve("esga", fitness, bounds, cfg, rng, individual=False)


def improved(
    fitness: BatchFitness, bounds: Bounds, cfg: GAParams, rng: np.random.Generator
) -> OptimizerResult:
    """One trial of the paper's improved algorithm: ESGA plus eqs (12)–(13) at steps 2, 4, 6, 8."""
    return _evolve("improved", fitness, bounds, cfg, rng, individual=True)
