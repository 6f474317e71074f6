"""The 10 kg lift on a plant that is not the controllers' model (beyond the paper, §6).

Each ``mismatch`` case (:mod:`dualarm_cli.sim.plant_mismatch`) changes the simulated arms
only — link masses and inertias, joint friction, a one-step control delay, or the torque
sensor the weighing of the unknown box reads — and the listed runs are lifted on it with
the main lift's reference. Per case and run: the outcome, max |e1| over the whole run and
during the lift, max |e2| during the lift, the box's rise and tilt, and for a run that
weighs the box its estimate (``mismatch.csv``, ``summary.json``'s ``plant_mismatch``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from dualarm_cli.runtime.cache import ResultCache
from dualarm_cli.stages.transport.cached import cached_rows, run_keys
from dualarm_cli.stages.transport.types import TransportSetup

COLUMNS = (
    "case",
    "run",
    "outcome",
    "max_abs_e1_rad",
    "max_abs_e1_during_lift_rad",
    "max_abs_e2_during_lift_rad_s",
    "box_rise_m",
    "box_max_tilt_deg",
    "estimated_mass_kg",
    "estimate_error_percent",
)


def _lift(setup: TransportSetup, item: tuple[Any, Any]) -> list[dict]:
    """One (case, run) lift as one table row (a list: the cache's row format)."""
    from dualarm_cli.stages.transport.simulate import run_transport
    from dualarm_cli.stages.transport.verdicts import lift_figures

    case, run = item
    out = run_transport(setup, run, case.to_mismatch())
    row = lift_figures(setup, out)
    est, true_kg = out.estimated_mass_kg, setup.cfg.box.mass_kg
    return [
        {
            "case": case.name,
            "run": run.name,
            **{k: row[k] for k in COLUMNS[2:8]},
            "estimated_mass_kg": round(est, 4) if np.isfinite(est) else None,
            "estimate_error_percent": round(100 * (est - true_kg) / true_kg, 3)
            if np.isfinite(est)
            else None,
        }
    ]


def lift_mismatched(
    setup: TransportSetup,
    jobs: int = 1,
    cache: ResultCache | None = None,
    scheduler: str | None = None,
) -> pd.DataFrame:
    """Every ``mismatch`` case × run, lifted (a row read from ``cache`` when done before),
    in ``jobs`` processes or on the Dask cluster at ``scheduler``.

    Returns:
        One row per (case, run), columns :data:`COLUMNS` (empty when disabled).
    """
    cfg = setup.cfg
    mm = cfg.mismatch
    if not mm.enabled or not mm.cases:
        return pd.DataFrame(columns=list(COLUMNS))
    by_name = {r.name: r for r in cfg.all_runs}
    items = [(case, by_name[name]) for case in mm.cases for name in mm.runs]
    keys = []
    if cache is not None:
        for case, run in items:
            extra = {"mismatch": case.model_dump(mode="json"), "seed": cfg.seed}
            keys += run_keys(
                cfg,
                [(setup.timing.intervals_s, run)],
                "transport.mismatch",
                extra,
                timing=setup.timing,
            )
    rows = cached_rows(cache, keys, items, _lift, setup, jobs, scheduler)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def summarize(table: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """``{case: {run: row}}`` of :func:`lift_mismatched`'s table (NaN as ``None``)."""
    out: dict[str, dict[str, Any]] = {}
    for row in table.to_dict("records"):
        clean = {
            k: (None if isinstance(v, float) and not np.isfinite(v) else v)
            for k, v in row.items()
            if k not in ("case", "run")
        }
        out.setdefault(row["case"], {})[row["run"]] = clean
    return out
