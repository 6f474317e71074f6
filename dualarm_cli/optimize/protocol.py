"""The optimizer protocol: what a method of the intervals receives and returns (§3, §5.2).

Every optimizer, built-in or plugged in (:mod:`dualarm_cli.plugins.registry`), is called as::

    result = solve(fitness, bounds, rng, budget, settings)

* ``fitness``: eq (9) of the master waypoints, batched: a (B, n) array of interval
  vectors [s] gives (B,) values; a single (n,) vector gives a float. Every row counts
  as one evaluation.
* ``bounds``: :class:`~dualarm_cli.optimize.result.Bounds`, the box of every interval [s]
  (``lower``, ``upper``, each (n,); ``sample(rng, size)`` and ``clip(x)`` help).
* ``rng``: the trial's ``numpy.random.Generator``, seeded from the config seed and the
  trial index (use it for every random draw, so a trial is repeatable).
* ``budget``: the evaluation budget of the trial (``optimizer.evaluation_budget``); the
  GAs of the paper stop at their generations instead and ignore it.
* ``settings``: the read-only mapping the user gave in the config (``optimizer.settings``
  or the run's ``settings``), JSON values only.

It returns a :class:`SearchResult` (or an :class:`~dualarm_cli.optimize.result.OptimizerResult`
or a mapping with the same fields): the best intervals (n,), their fitness, the
evaluations it made and, optionally, a history: the best (and the mean) fitness at each
entry and the cumulative evaluations at that entry (``history_evaluations``; without it
the runner spreads the evaluations evenly over the entries). Its best-so-far against
evaluations is drawn in the convergence figure; Figures 5 and 6 draw the paper's GAs
per generation only. The runner re-checks the result on dense
sampling and scales it onto the limits (:mod:`dualarm_cli.optimize.feasible`), counts
the evaluations itself, and raises :class:`~dualarm_cli.errors.PluginError` naming the
method when the result has the wrong shape or is not finite.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from dualarm_cli.errors import DualarmError, PluginError
from dualarm_cli.optimize.result import BatchFitness, Bounds, OptimizerResult
from dualarm_cli.runtime.plugin_calls import real_array


class Optimizer(Protocol):
    """Signature of every optimizer of the intervals (see the module docstring)."""

    def __call__(
        self,
        fitness: BatchFitness,
        bounds: Bounds,
        rng: np.random.Generator,
        budget: int,
        settings: Mapping[str, Any],
    ) -> SearchResult | OptimizerResult | Mapping[str, Any]: ...


@dataclass(frozen=True)
class SearchResult:
    """What a plugged-in optimizer returns.

    Attributes:
        best: Best interval vector [s], (n,).
        best_fitness: Its eq (9) value.
        evaluations: Fitness evaluations (rows) the method made (the runner counts too).
        history_best: Optional best fitness at each history entry (H,), e.g. per
            generation or at each improvement.
        history_mean: Optional mean fitness of the population at each entry (H,).
        final_mean_fitness: Optional mean fitness of the final population.
        history_evaluations: Optional cumulative evaluations at each entry (H,),
            non-decreasing; ``None``: an even spread up to ``evaluations``.
    """

    best: np.ndarray
    best_fitness: float
    evaluations: int = 0
    history_best: np.ndarray | None = None
    history_mean: np.ndarray | None = None
    final_mean_fitness: float | None = None
    history_evaluations: np.ndarray | None = None


class EvaluationCounter:
    """The fitness a method is handed: accepts (n,) or (B, n) and counts the rows.

    Attributes:
        model: The eq (9) object itself (:class:`~dualarm_cli.trajectory.fitness.TrajectoryFitness`:
            ``parts``, ``peaks``, ``splines``), for methods that need its structure, e.g.
            :func:`dualarm_cli.trajectory.adjoint.value_and_gradient`; calls made through
            it are not counted.
        n: Number of intervals. evaluations: Rows evaluated so far.
        name: The method calling it (named by the errors of a bad call).
    """

    def __init__(self, fitness: BatchFitness, n: int, name: str = "fitness") -> None:
        self._fitness, self.model, self.n, self.evaluations = fitness, fitness, n, 0
        self.name = name

    def __call__(self, x: np.ndarray) -> np.ndarray | float:
        a = real_array(x)
        if a is None:
            raise PluginError(
                self.name, f"solve called the fitness with {type(x).__name__}, not real numbers"
            )
        single = a.ndim == 1
        pop = np.atleast_2d(a)
        if pop.ndim != 2 or pop.shape[1] != self.n:
            raise PluginError(
                self.name,
                f"solve called the fitness with shape {a.shape}; it expects (n,) or (B, n) "
                f"interval arrays with n = {self.n}",
            )
        if not np.isfinite(pop).all():
            raise PluginError(self.name, "solve called the fitness with non-finite intervals")
        self.evaluations += len(pop)
        try:
            values = np.asarray(self._fitness(pop), float) if len(pop) else np.zeros(0)
        except DualarmError as exc:  # intervals eq (9) cannot evaluate, e.g. ≤ 0 s
            raise PluginError(self.name, f"solve called the fitness badly: {exc}") from None
        return float(values[0]) if single else values
