"""Tables of the ``optimize`` stage: every trial, ours beside Tables 1–2, the histories
(paper §5.2, Tables 1–2, Figures 5–6)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.stages.trials import TrialOutcome

#: Labels of the reference optimizers' rows, by algorithm.
REFERENCES = {"gradient": "gradient (reference)", "cma": "cma-es (reference)"}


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
    the run: :data:`dualarm_cli.paper.TABLES`; empty beside methods beyond the paper)."""
    rows = []
    for _, r in trials.iterrows():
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
    frames = [
        pd.DataFrame(
            {
                "run": o.label,
                "test": o.trial + 1,
                "generation": np.arange(len(o.result.history_best)),
                "best_fitness": o.result.history_best,
                "avg_fitness": o.result.history_mean,
            }
        )
        for o in outcomes
        if o.label not in REFERENCES.values()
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
        if o.label not in REFERENCES.values()
    ]
    return pd.concat(frames, ignore_index=True)
