"""The ``sweep`` stage: a grid of optimize experiments in one tidy table.

Loads a sweep file (:mod:`dualarm_cli.config.sweep`), expands the grid (the product of
the axes, in the order written), builds every point's trials as ``dualarm optimize``
would (:func:`dualarm_cli.stages.optimize.run.build_tasks`; toppra is not run), and runs
all of them through one executor: ``jobs`` local processes or a Dask cluster
(``--scheduler``), each finished trial stored in the result cache. Writes into ``<out>``
(default ``results/sweep``), atomically: ``sweep.csv/md`` (one row per grid point × trial:
the axis values, best fitness and its parts, time), ``figure_sweep`` and ``summary.json``.
With ``sweep.cases`` the grid is cases × axes and the table has a ``case`` column; with
``sweep.report: readings`` the stage also writes ``readings.csv/md`` and
``figure_readings`` (:mod:`dualarm_cli.report.readings`, paper §3.2–3.3, Tables 1–2).
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.config.sweep import GridPoint, load_sweep
from dualarm_cli.runtime.cache import ResultCache, canonical_json
from dualarm_cli.runtime.io import open_run
from dualarm_cli.runtime.progress import progress_bar
from dualarm_cli.stages.optimize.run import build_tasks, trials_table
from dualarm_cli.stages.trials import TrialOutcome, TrialTask, run_trials

log = logging.getLogger(__name__)


def sweep_tasks(points: list[GridPoint]) -> tuple[list[TrialTask], list[int]]:
    """Every point's trials (the plan computed once per distinct robot and planner).

    Returns:
        The tasks and, for each, the index of its grid point.
    """
    from dualarm_cli.stages.plan import compute_plan

    plans: dict[str, np.ndarray] = {}
    tasks, owner = [], []
    for p in points:
        c = p.config
        plan_key = canonical_json({"robot": c.robot, "planner": c.planner})
        if plan_key not in plans:
            plan_cfg = PlanStageConfig(robot=c.robot, planner=c.planner)
            plans[plan_key] = compute_plan(plan_cfg).waypoints.q_left
        point_tasks = build_tasks(c, plans[plan_key])
        tasks += point_tasks
        owner += [p.index] * len(point_tasks)
    return tasks, owner


def _cell(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, list | dict) else value


def sweep_table(
    points: list[GridPoint], owner: list[int], outcomes: list[TrialOutcome]
) -> pd.DataFrame:
    """One row per grid point × trial: ``point``, the axis values, then the trial columns."""
    trials = trials_table(outcomes)
    axes = list(points[0].values)
    front = pd.DataFrame(
        [{"point": i, **{a: _cell(points[i].values[a]) for a in axes}} for i in owner]
    )
    return pd.concat([front, trials], axis=1)


def summarize(table: pd.DataFrame, axes: list[str], wall_s: float, cache: ResultCache) -> dict:
    best = table.loc[table["best_fitness"].idxmin()]
    out: dict[str, Any] = {
        "stage": "sweep",
        "points": int(table["point"].nunique()),
        "trials": len(table),
        "best_point": int(best["point"]),
        **{f"best.{a}": best[a] for a in axes},
        "best_fitness": float(best["best_fitness"]),
        "median_best_fitness": {
            f"{a}={v}": float(g["best_fitness"].median())
            for a in axes
            for v, g in table.groupby(a, sort=False)
        },
        "wall_time_s": round(wall_s, 3),
        "trials_from_cache": cache.hits,
    }
    return json.loads(json.dumps(out, default=lambda o: o.item()))


def run_from_cli(
    config_path: Path,
    overrides: list[str],
    out: Path,
    quiet: bool,
    jobs: int | None = None,
    scheduler: str | None = None,
    cache: bool = True,
) -> dict:
    """Loads the sweep, runs every grid point's trials, writes ``<out>`` atomically."""
    from dualarm_cli.report.figures.sweep import figure_sweep

    extra = [f"experiment.jobs={jobs}"] if jobs is not None else []
    cfg, points = load_sweep(config_path, [*overrides, *extra])
    tasks, owner = sweep_tasks(points)
    store = ResultCache.from_env(cache)
    log.info("sweep: %d grid points, %d trials", len(points), len(tasks))
    started = time.perf_counter()
    with progress_bar("sweep", len(tasks), quiet) as advance:
        outcomes = run_trials(
            tasks, cfg.experiment.jobs, progress=advance, cache=store, scheduler=scheduler
        )
    wall = time.perf_counter() - started
    table = sweep_table(points, owner, outcomes)
    axes = list(points[0].values)
    summary = summarize(table, axes, wall, store)
    with open_run(out, "sweep", cfg, cfg.seed) as run:
        run.write_table("sweep", table)
        run.save_figure("figure_sweep", figure_sweep(table, axes, "Sweep: best fitness by axis"))
        if cfg.sweep.report == "readings":
            from dualarm_cli.report import readings

            summary["readings"] = readings.write_readings(run, table, cfg.optimizer.scheme)
        run.write_json("summary.json", summary)
    return summary
