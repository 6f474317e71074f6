"""Tables of the ``optimize`` stage: every trial, ours beside Tables 1–2, the histories
(paper §5.2, Tables 1–2, Figures 5–6)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.stages.trials import TrialOutcome

#: Labels of the reference optimizers' rows, by algorithm.
REFERENCES = {"gradient": "gradient (reference)", "cma": "cma-es (reference)"}
#: Suffix of an equal-budget peer's label (:mod:`dualarm_cli.stages.optimize.peers`).
PEER_TAG = " (peer)"


def is_side(label: str) -> bool:
    """Whether a row is a reference or a peer, not one of the table's runs."""
    return label in REFERENCES.values() or label.endswith(PEER_TAG)


def trials_table(outcomes: list[TrialOutcome]) -> pd.DataFrame:
    rows = []
    for o in outcomes:
        r, p = o.result, o.parts
        rows.append(
            {
                "run": o.label,
                "algorithm": r.algorithm,
                "test": o.trial + 1,
                "best_fitness": p.total,
                "search_best_fitness": r.best_fitness,
                "avg_fitness": r.final_mean_fitness,
                "time_s": r.wall_time_s,
                "evaluations": r.evaluations,
                "t_f_s": p.t_f,
                "jerk_integral": p.jerk_integral,
                "velocity_penalty": p.velocity_penalty,
                "acceleration_penalty": p.acceleration_penalty,
                "time_scale": o.feasible.scale,
            }
        )
    return pd.DataFrame(rows)


def paper_table(trials: pd.DataFrame) -> pd.DataFrame:
    """Ours beside the paper's, one row per run and test (the paper's values where it has
    the run: :data:`dualarm_cli.paper.TABLES`; empty beside methods beyond the paper). The
    peers have their own table (``peers.csv``)."""
    rows = []
    for _, r in trials[~trials["run"].str.endswith(PEER_TAG)].iterrows():
        paper_row = paper.TABLES.get(r["run"])
        k = int(r["test"]) - 1
        has = paper_row is not None and k < len(paper_row.best)
        rows.append(
            {
                "run": r["run"],
                "test": int(r["test"]),
                "best_fitness": r["best_fitness"],
                "avg_fitness": r["avg_fitness"],
                "time_s": r["time_s"],
                "paper_best_fitness": paper_row.best[k] if has else np.nan,
                "paper_avg_fitness": paper_row.avg[k] if has else np.nan,
                "paper_time_s": paper_row.time_s[k] if has else np.nan,
            }
        )
    return pd.DataFrame(rows)


def history_table(outcomes: list[TrialOutcome]) -> pd.DataFrame:
    """Every history entry of every trial: ``run, algorithm, test, generation`` (the
    entry's index: a generation for the GAs), ``evaluations`` (cumulative count at the
    entry), ``best_fitness, avg_fitness``."""
    frames = [
        pd.DataFrame(
            {
                "run": o.label,
                "algorithm": o.result.algorithm,
                "test": o.trial + 1,
                "generation": np.arange(len(o.result.history_best)),
                "evaluations": history_counts(o.result),
                "best_fitness": o.result.history_best,
                "avg_fitness": o.result.history_mean,
            }
        )
        for o in outcomes
    ]
    return pd.concat(frames, ignore_index=True)


def trial_intervals_table(outcomes: list[TrialOutcome]) -> pd.DataFrame:
    """Every GA trial's reported (feasible) intervals [s], one row per run, test, interval."""
    frames = [
        pd.DataFrame(
            {
                "run": o.label,
                "test": o.trial + 1,
                "index": np.arange(1, len(o.feasible.intervals) + 1),
                "interval_s": o.feasible.intervals,
            }
        )
        for o in outcomes
        if not is_side(o.label)
    ]
    return pd.concat(frames, ignore_index=True)


def generation_history(history: pd.DataFrame) -> pd.DataFrame:
    """The rows Figures 5–6 draw: methods whose history is one entry per generation (the
    GAs of §5.2, or an optimizer with a true ``per_generation`` attribute), and of those
    the runs with more than one entry."""
    if not len(history):
        return history
    per_gen = {a for a in history["algorithm"].unique() if _per_generation(a)}
    h = history[history["algorithm"].isin(per_gen) & ~history["run"].map(is_side)]
    multi = h.groupby(["run", "test"]).size().groupby("run").max() > 1
    return h[h["run"].isin(multi[multi].index)]


def _per_generation(algorithm: str) -> bool:
    from dualarm_cli.errors import DualarmError
    from dualarm_cli.plugins import registry

    if algorithm in ("sga", "esga", "improved"):
        return True
    try:
        return bool(getattr(registry.get_optimizer(algorithm), "per_generation", False))
    except DualarmError:  # a method no longer importable: not drawn per generation
        return False


def history_counts(result) -> np.ndarray:
    """The result's ``history_evaluations``, or the even spread of a result without."""
    from dualarm_cli.optimize.result import spread_evaluations

    counts = getattr(result, "history_evaluations", None)
    if counts is None or len(counts) != len(result.history_best):
        return spread_evaluations(len(result.history_best), result.evaluations)
    return np.asarray(counts)
