"""Simple optimizers of the intervals run at the improved GA's own budget (beyond the paper).

The paper's Tables 1–2 (§5.2) compare the improved algorithm of §3.2–3.3 only with two
GAs. These peers, each behind the optimizer protocol (:mod:`.protocol`) exactly as a
plugged-in method, say what the same number of evaluations of eq (9) buys elsewhere:

* ``es_log``: a (1+λ) evolution strategy on y = ln x (the intervals span a factor of 20,
  so a step in ln x is a relative change), its step adapted by the 1/5 success rule;
* ``de``: scipy's ``differential_evolution``, vectorized (one batch per generation);
* ``dual_annealing``: scipy's generalized simulated annealing with its local search,
  ``maxfun`` the budget;
* ``random_search``: uniform samples of the box, the floor any method must beat.

Every method sees the fitness through :class:`BudgetedFitness`, which evaluates at most
``budget`` rows (a batch that would pass it is cut) and records the best so far against
the evaluations at improvements: the history is per evaluation, a step function exact
at its entries; improvements closer than 1 % of the count share one entry (the latest,
so the recorded curve never lies below the method's). Every random draw comes from the
trial's generator.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm_cli.optimize.params import _FromMapping
from dualarm_cli.optimize.result import BatchFitness, Bounds, OptimizerResult


@dataclass(frozen=True)
class PeerParams(_FromMapping):
    """Settings of the peers (the ``settings`` mapping of the protocol).

    Attributes:
        es_offspring: λ of the (1+λ) ES, offspring per generation.
        es_sigma0: Initial step of the ES in ln x (0.3 ≈ a 35 % change of an interval).
        de_popsize: scipy's population multiplier (population = de_popsize · n).
        random_batch: Samples per batch of the random search.
    """

    es_offspring: int = 10
    es_sigma0: float = 0.3
    de_popsize: int = 15
    random_batch: int = 1000


#: Improvements within this factor of the previous entry's count share one entry (the
#: latest), so a history holds about ln(budget)/ln(THIN) entries, not one per improvement.
THIN = 1.01


class BudgetSpentError(Exception):
    """Raised by :class:`BudgetedFitness` once the budget is used up (ends scipy's loops)."""


class BudgetedFitness:
    """A fitness that evaluates at most ``budget`` rows and keeps the best-so-far history.

    Args:
        fitness: Batch fitness (B, n) → (B,).
        budget: Largest number of rows evaluated.
    """

    def __init__(self, fitness: BatchFitness, budget: int) -> None:
        self.fitness, self.budget, self.evaluations = fitness, int(budget), 0
        self.best: np.ndarray | None = None
        self.best_f = np.inf
        self.history: list[tuple[int, float]] = []

    @property
    def left(self) -> int:
        """Evaluations still allowed."""
        return self.budget - self.evaluations

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Values of the rows of ``x`` (B, n) → (B,); raises :class:`BudgetSpentError` when the
        budget is used up before or during the call (after evaluating the rows it allows)."""
        pop = np.atleast_2d(np.asarray(x, float))
        if self.left <= 0:
            raise BudgetSpentError
        cut = pop[: self.left]
        f = np.asarray(self.fitness(cut), float)
        self.evaluations += len(cut)
        i = int(np.argmin(f))
        if f[i] < self.best_f:
            self.best_f, self.best = float(f[i]), cut[i].copy()
            entry = (self.evaluations, self.best_f)
            if len(self.history) > 1 and self.evaluations <= self.history[-2][0] * THIN:
                self.history[-1] = entry  # one entry per THIN step of the count
            else:
                self.history.append(entry)
        if len(cut) < len(pop):
            raise BudgetSpentError
        return f

    def result(self, name: str, start: float) -> OptimizerResult:
        """The best point, its value and the per-evaluation history (last entry at the
        final count, so every curve ends where the method stopped)."""
        hist = list(self.history)
        if hist and hist[-1][0] != self.evaluations:
            hist.append((self.evaluations, self.best_f))
        counts = np.array([h[0] for h in hist], dtype=np.int64)
        best = np.array([h[1] for h in hist])
        return OptimizerResult(
            name,
            self.best,
            self.best_f,
            self.best_f,
            best,
            best,
            self.evaluations,
            time.perf_counter() - start,
            counts,
        )


def _run(name: str, method, fitness, bounds: Bounds, rng, budget: int, settings):
    """Calls ``method(F, bounds, rng, params)`` until it ends or spends the budget."""
    start = time.perf_counter()
    F = BudgetedFitness(fitness, budget)
    with contextlib.suppress(BudgetSpentError):  # the budget ends every peer
        method(F, bounds, rng, PeerParams.from_mapping(settings))
    return F.result(name, start)


def _es_log(F: BudgetedFitness, bounds: Bounds, rng, p: PeerParams) -> None:
    lo, hi = np.log(bounds.lower), np.log(bounds.upper)
    y = np.log(bounds.sample(rng, 1)[0])
    f = F(np.exp(y)[None])[0]
    sigma = p.es_sigma0
    n = len(y)
    while F.left > 0:
        kids = np.clip(y + sigma * rng.standard_normal((p.es_offspring, n)), lo, hi)
        fk = F(np.exp(kids))
        success = float(np.mean(fk < f))
        i = int(np.argmin(fk))
        if fk[i] < f:
            y, f = kids[i], fk[i]
        # 1/5 success rule (Rechenberg), smoothed over the λ offspring of a generation
        sigma = float(np.clip(sigma * np.exp((success - 0.2) / 0.8), 1e-8, hi[0] - lo[0]))


def _de(F: BudgetedFitness, bounds: Bounds, rng, p: PeerParams) -> None:
    from scipy.optimize import differential_evolution

    n = len(bounds.lower)
    population = p.de_popsize * n
    differential_evolution(
        lambda x: F(x.T),  # vectorized: x is (n, S)
        list(zip(bounds.lower, bounds.upper, strict=True)),
        popsize=p.de_popsize,
        maxiter=max(F.left // population, 1) + 1,  # the budget ends it, not maxiter
        tol=0.0,
        polish=False,
        vectorized=True,
        updating="deferred",
        rng=rng,
    )


def _dual_annealing(F: BudgetedFitness, bounds: Bounds, rng, p: PeerParams) -> None:
    from scipy.optimize import dual_annealing

    del p
    x0 = bounds.sample(rng, 1)[0]
    dual_annealing(
        lambda x: float(F(x[None])[0]),
        list(zip(bounds.lower, bounds.upper, strict=True)),
        maxfun=F.left,
        x0=x0,
        rng=rng,
    )


def _random_search(F: BudgetedFitness, bounds: Bounds, rng, p: PeerParams) -> None:
    while F.left > 0:
        F(bounds.sample(rng, min(p.random_batch, F.left)))


def es_log(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """(1+λ) ES in ln x with the 1/5 rule, from a uniform random start."""
    return _run("es_log", _es_log, fitness, bounds, rng, budget, settings)


def de(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """scipy's differential evolution (best1bin, Latin hypercube start, no polish)."""
    return _run("de", _de, fitness, bounds, rng, budget, settings)


def dual_annealing(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """scipy's dual annealing from a uniform random start, ``maxfun`` = the budget."""
    return _run("dual_annealing", _dual_annealing, fitness, bounds, rng, budget, settings)


def random_search(fitness, bounds: Bounds, rng, budget: int, settings: Mapping[str, Any]):
    """Uniform random samples of the box, the whole budget."""
    return _run("random_search", _random_search, fitness, bounds, rng, budget, settings)


#: Registry name → function of the peers (registered in :mod:`dualarm_cli.plugins.registry`).
PEERS = ("es_log", "de", "dual_annealing", "random_search")
# dual annealing evaluates one point per call: costlier per evaluation than the batches
dual_annealing.relative_cost = 3.0  # type: ignore[attr-defined]
