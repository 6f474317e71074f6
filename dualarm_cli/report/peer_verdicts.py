"""Verdict rows: does the improved GA (paper §3.2–3.3) beat simple methods at its budget?

Read from a results folder: ``optimize/<table>/peers.csv`` (every run's median over the
trials and the peers' budget, :mod:`dualarm_cli.stages.optimize.peers`), its
``summary.json`` (which run the budget was matched to) and, for the readings of
§3.2–3.3, ``readings/readings.csv`` beside Table 1's ``history_references.csv``. A reading spends
its own number of evaluations; the peers' histories are best-so-far against evaluations
(an anytime value: the peers' runs do not depend on their budget until they stop), so a
reading is compared with the peers' median best-so-far at the reading's own median
evaluations, or at the peers' budget when the reading spent more (the row says so).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from dualarm_cli.optimize.front import GAP_SHARE, level_set_dominated
from dualarm_cli.report.verdict_rows import Verdict, _csv, _fmt, _json

DOCS = "docs/optimize.md#peers-at-the-improved-gas-budget"
LABELS = {"table1": "Table 1", "table2": "Table 2"}


def _matched_run(summary: dict | None) -> str | None:
    source = str(((summary or {}).get("peers") or {}).get("budget_source") or "")
    return source.removeprefix("matched to ") if source.startswith("matched to ") else None


def table_rows(root: Path, table: str) -> list[Verdict]:
    """One row per table: the matched run's median against the best peer's median."""
    folder = root / "optimize" / table
    peers = _csv(folder / "peers.csv")
    run = _matched_run(_json(folder / "summary.json"))
    if peers is None or run is None or run not in set(peers["run"]):
        return []
    own = peers[peers["run"] == run].iloc[0]
    side = peers[peers["kind"] == "peer"]
    if not len(side):
        return []
    best = side.loc[side["median"].idxmin()]
    beats = own["median"] < best["median"]
    return [
        Verdict(
            f"beyond: the improved GA beats simple methods at its own budget "
            f"({LABELS[table]}, {run}; peers.csv)",
            "—",
            f"{run} {_fmt(own['median'])} vs best peer {best['run'].removesuffix(' (peer)')} "
            f"{_fmt(best['median'])} (medians of {int(own['trials'])} trials, "
            f"{own['evaluations']:.0f} evaluations)",
            "yes" if beats else "no",
            DOCS,
        )
    ]


def anytime_median(history: pd.DataFrame, evaluations: float) -> float:
    """Median over tests of a run's best so far after ``evaluations`` (NaN if none yet).

    Args:
        history: One run's rows ``test, evaluations, best_fitness``.
        evaluations: The count to read at.
    """
    values = []
    for _, t in history.groupby("test"):
        seen = t[t["evaluations"] <= evaluations]
        values.append(float(seen["best_fitness"].min()) if len(seen) else np.nan)
    return float(np.median(values)) if values else float("nan")


def reading_rows(root: Path) -> list[Verdict]:
    """One row per reading of §3.2–3.3 (scheme 1, Table 1's row): its median against the
    peers' best-so-far at its own median evaluations (Table 1's peers)."""
    readings = _csv(root / "readings" / "readings.csv")
    history = _csv(root / "optimize" / "table1" / "history_references.csv")
    summary = _json(root / "optimize" / "table1" / "summary.json") or {}
    budget = (summary.get("peers") or {}).get("budget")
    if readings is None or history is None or not budget or "evaluations" not in history:
        return []
    peers = history[history["run"].str.endswith(" (peer)")]
    if not len(peers):
        return []
    rows = []
    for _, r in readings[
        (readings["scheme"] == 1) & (readings["algorithm"] == "improved")
    ].iterrows():
        at = min(float(r["median_evaluations"]), float(budget))
        medians = {run: anytime_median(h, at) for run, h in peers.groupby("run", sort=False)}
        medians = {k: v for k, v in medians.items() if v == v}
        if not medians:
            continue
        name, value = min(medians.items(), key=lambda kv: kv[1])
        more = float(r["median_evaluations"]) > float(budget)
        note = f"; the reading spent more, the peers stop at {budget:.0f}" if more else ""
        rows.append(
            Verdict(
                f"beyond: reading {r['reading']} of §3.2 beats simple methods at its budget "
                "(scheme 1; readings.csv, Table 1's peers)",
                "—",
                f"{_fmt(r['median_best_fitness'])} vs best peer "
                f"{name.removesuffix(' (peer)')} {_fmt(value)} at "
                f"{at:.0f} evaluations{note}",
                "yes" if r["median_best_fitness"] < value else "no",
                DOCS,
            )
        )
    return rows


FRONT_DOCS = "docs/optimize.md#the-timejerk-front-and-the-trajectories-side-by-side"


def front_rows(root: Path) -> list[Verdict]:
    """Where each table's reported best lies against the time–jerk front of eq (9)
    (``optimize/<table>/summary.json``, ``front``): on it, or dominated by it."""
    rows = []
    for table, label in LABELS.items():
        front = (_json(root / "optimize" / table / "summary.json") or {}).get("front") or {}
        where = (front.get("paper_best_against_front") or {}).get(table)
        if not where:
            continue
        lo, hi = where["dominated_t_f_range_s"]
        on_front = not level_set_dominated(where)
        rows.append(
            Verdict(
                f"beyond: {label}'s reported best lies on the time–jerk front of eq (9) "
                f"({table}/front.csv, the gradient optimizer over "
                f"{front.get('weights', '?')} jerk weights)",
                _fmt(where["paper_best"]),
                f"{where['ratio']:.2f}× the front's f at the paper's weight "
                f"({_fmt(where['front_min_fitness'])}); every (t_f, ∫jerk²) with f = "
                f"{_fmt(where['paper_best'])} the front reaches is dominated by a front point "
                f"or a slower copy, but for slivers under {100 * GAP_SHARE:g} % between its "
                f"weights (t_f {lo:.2f}–{hi:.2f} s)"
                if not on_front
                else f"{where['ratio']:.2f}× the front's f; "
                f"{100 * where['dominated_share']:.3g} % of the pairs dominated",
                "yes" if on_front else "no",
                FRONT_DOCS,
            )
        )
    return rows


def peer_rows(root: Path) -> list[Verdict]:
    """Every peer verdict of a results folder: Tables 1–2, each reading, the front."""
    root = Path(root)
    return [
        *table_rows(root, "table1"),
        *table_rows(root, "table2"),
        *reading_rows(root),
        *front_rows(root),
    ]
