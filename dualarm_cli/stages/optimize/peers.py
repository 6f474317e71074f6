"""The equal-budget peers beside Tables 1–2: their budget, their trials and their table.

The peers (``references.peers``, :mod:`dualarm_cli.config.peers`) run after the runs of
the table, because a ``matched`` budget is the median ``evaluations`` of the improved
GA's own trials (paper §5.2's settings: population, generations). They run on the same
trial seeds as the GAs. The peers' table (``peers.csv``) has one row per run, GA,
reference and peer: the median eq (9) value of the reported (feasible) trajectory over
the trials, its range, a bootstrap interval of the median, the median evaluations and
the median wall time per trial.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.config.optimize import OptimizeStageConfig
from dualarm_cli.optimize.peers import PEERS
from dualarm_cli.stages.optimize.tables import PEER_TAG
from dualarm_cli.stages.trials import TrialOutcome, TrialTask, trial_seeds


class PeerBudget(NamedTuple):
    """The peers' evaluation budget and where it came from.

    Attributes:
        evaluations: Evaluations per peer trial.
        source: ``matched to RUN`` (median of that run's trials), ``fixed`` or
            ``optimizer.evaluation_budget`` (no run of the improved algorithm to match).
    """

    evaluations: int
    source: str


def peer_label(method: str) -> str:
    """The table label of a peer method."""
    return method + PEER_TAG


def is_peer(label: str) -> bool:
    return label.endswith(PEER_TAG)


def budget_run(cfg: OptimizeStageConfig, runs) -> str | None:
    """Label of the run a matched budget follows: ``budget_run``, else the first run of
    the improved algorithm (``None`` when there is none)."""
    want = cfg.references.peers.budget_run
    for run in runs:
        algorithm = run.algorithm or cfg.optimizer.algorithm
        if run.label == want or (want is None and algorithm == "improved"):
            return run.label
    return None


def peer_budget(cfg: OptimizeStageConfig, runs, outcomes: list[TrialOutcome]) -> PeerBudget:
    """The peers' budget from the finished runs (see :class:`PeerBudget`)."""
    peers = cfg.references.peers
    if peers.budget != "matched":
        return PeerBudget(int(peers.budget), "fixed")
    label = budget_run(cfg, runs)
    spent = [o.result.evaluations for o in outcomes if o.label == label]
    if not spent:
        return PeerBudget(cfg.optimizer.evaluation_budget, "optimizer.evaluation_budget")
    return PeerBudget(int(np.median(spent)), f"matched to {label}")


def peer_tasks(cfg: OptimizeStageConfig, waypoints: np.ndarray, budget: int) -> list[TrialTask]:
    """One task per peer method and trial, on the trial seeds of the GAs."""
    peers = cfg.references.peers
    seeds = trial_seeds(cfg.seed, cfg.experiment.trials)
    from dualarm_cli.stages.optimize.run import is_deterministic

    tasks = []
    for method in peers.methods:
        settings = (
            peers.peer_settings() if method in PEERS else cfg.optimizer.algorithm_settings(method)
        )
        n = 1 if is_deterministic(method) else cfg.experiment.trials
        tasks += [
            TrialTask(
                peer_label(method),
                t,
                method,
                settings,
                cfg.trajectory.to_settings(),
                waypoints,
                seeds[t],
                tuple(cfg.optimizer.interval_bounds_s),
                budget,
            )
            for t in range(n)
        ]
    return tasks


def n_peer_tasks(cfg: OptimizeStageConfig) -> int:
    """How many peer trials :func:`peer_tasks` makes (for a progress bar)."""
    from dualarm_cli.stages.optimize.run import is_deterministic

    trials = cfg.experiment.trials
    return sum(1 if is_deterministic(m) else trials for m in cfg.references.peers.methods)


def bootstrap_median(
    values: np.ndarray, resamples: int, confidence: float, rng: np.random.Generator
) -> tuple[float, float]:
    """Percentile bootstrap interval of the median of ``values`` (k,).

    Args:
        values: One value per trial.
        resamples: Bootstrap resamples (each k draws with replacement).
        confidence: Level of the interval, e.g. 0.95.
        rng: The generator of the draws.

    Returns:
        (low, high); the median itself lies inside (for one value both equal it).
    """
    v = np.asarray(values, float)
    idx = rng.integers(0, len(v), (resamples, len(v)))
    medians = np.median(v[idx], axis=1)
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(medians, [alpha, 1.0 - alpha])
    m = float(np.median(v))
    return min(float(lo), m), max(float(hi), m)


def peers_table(
    cfg: OptimizeStageConfig, trials: pd.DataFrame, budget: PeerBudget | None
) -> pd.DataFrame:
    """One row per run of ``trials`` (GAs, references, peers), in table order.

    Columns: ``run, kind`` (ga, reference, peer), ``trials``, ``median, min, max`` and
    ``ci_low, ci_high`` (bootstrap interval of the median) of the reported eq (9) value,
    ``evaluations`` (median), ``budget`` (the peers' budget; the references' and GAs'
    own), ``time_s`` (median wall time per trial [s]).
    """
    p = cfg.references.peers
    rng = np.random.default_rng(p.bootstrap_seed)
    rows = []
    for run, g in trials.groupby("run", sort=False):
        values = g["best_fitness"].to_numpy(float)
        lo, hi = bootstrap_median(values, p.bootstrap_resamples, p.confidence, rng)
        kind = "peer" if is_peer(run) else "reference" if "(reference)" in run else "ga"
        rows.append(
            {
                "run": run,
                "kind": kind,
                "trials": len(g),
                "median": float(np.median(values)),
                "min": float(values.min()),
                "max": float(values.max()),
                "ci_low": lo,
                "ci_high": hi,
                "evaluations": float(g["evaluations"].median()),
                "budget": budget.evaluations if kind == "peer" and budget else np.nan,
                "time_s": float(g["time_s"].median()),
            }
        )
    return pd.DataFrame(rows)


def peers_summary(table: pd.DataFrame, budget: PeerBudget | None) -> dict:
    """The ``peers`` entry of ``summary.json``: the budget and each row's median, interval,
    evaluations and time."""
    return {
        "budget": budget.evaluations if budget else None,
        "budget_source": budget.source if budget else None,
        "rows": {
            r["run"]: {
                "kind": r["kind"],
                "trials": int(r["trials"]),
                "median": r["median"],
                "min": r["min"],
                "max": r["max"],
                "ci": [r["ci_low"], r["ci_high"]],
                "evaluations": r["evaluations"],
                "time_s": r["time_s"],
            }
            for _, r in table.iterrows()
        },
    }
