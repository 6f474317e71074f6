"""The optimize stage's time–jerk front and peer table of trajectories (beyond §5.2).

With ``references.front`` on, after the trials: the front of eq (9) over a log grid of
jerk weights (:mod:`dualarm_cli.optimize.front`), anchored at the gradient optimizer's
result at the paper's weights, and one row per method (its best trial) and for the
waypoints timed by toppra (:mod:`dualarm_cli.optimize.trajectory_peers`). Written as ``front``,
``peer_trajectories`` and ``figure_front``; ``summary.json`` gets a ``front`` entry saying
where the papers' best values lie against the front.
"""

from __future__ import annotations

import time
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.optimize.feasible import make_feasible
from dualarm_cli.optimize.front import (
    FrontPoint,
    FrontSettings,
    iso_fitness_position,
    time_jerk_front,
)
from dualarm_cli.optimize.gradient import gradient
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.optimize.trajectory_peers import intervals_from_times, trajectory_row
from dualarm_cli.report.figures.drawing import FigureTask
from dualarm_cli.runtime.parallel import one_blas_thread
from dualarm_cli.stages.optimize.tables import REFERENCES
from dualarm_cli.trajectory.fitness import TrajectoryFitness

#: Rows of the peer table for the waypoints timed by toppra: as timed, and scaled onto
#: the limits like every trial's result.
TOPPRA_ROWS = ("toppra-timed spline", "toppra-timed spline, scaled onto the limits")


class FrontOutputs(NamedTuple):
    """The front table, the peer table and the summary entry."""

    front: pd.DataFrame
    peers: pd.DataFrame
    summary: dict[str, Any]


def front_settings(cfg) -> FrontSettings:
    """Grid and iterations from ``references``, the tolerance from ``optimizer.gradient``."""
    r = cfg.references
    return FrontSettings(
        r.front_weights, *r.front_decades, r.front_max_iterations, cfg.optimizer.gradient.tolerance
    )


def _anchor(cfg, fitness: TrajectoryFitness, bounds: Bounds, outcomes) -> tuple[np.ndarray, float]:
    """The gradient optimizer's end point at the paper's weights (reused when it ran)."""
    done = [o for o in outcomes if o.label == REFERENCES["gradient"]]
    if done:
        return done[0].result.best, 0.0
    start = time.perf_counter()
    res = gradient(fitness, bounds, cfg.optimizer.gradient.to_params())
    return res.best, time.perf_counter() - start


def front_table(points: list[FrontPoint], fitness: TrajectoryFitness) -> pd.DataFrame:
    """One row per weight: the reported trajectory's t_f, S2, f at its weight and the paper's."""
    paper_weight = fitness.cfg.weight_jerk
    return pd.DataFrame(
        {
            "weight_jerk": [p.weight for p in points],
            "paper_weight": [bool(np.isclose(p.weight, paper_weight)) for p in points],
            "t_f_s": [p.parts.t_f for p in points],
            "jerk_integral": [p.parts.jerk_integral for p in points],
            "fitness": [p.parts.total for p in points],
            "fitness_paper_weights": [float(fitness(p.feasible.intervals)) for p in points],
            "time_scale": [p.feasible.scale for p in points],
            "evaluations": [p.evaluations for p in points],
            "time_s": [p.wall_time_s for p in points],
        }
    )


def peer_table(fitness: TrajectoryFitness, outcomes, toppra) -> pd.DataFrame:
    """Each run's best trial, then the toppra-timed spline (as timed, and scaled)."""
    rows = []
    for label in dict.fromkeys(o.label for o in outcomes):
        best = min((o for o in outcomes if o.label == label), key=lambda o: o.parts.total)
        r = trajectory_row(fitness, best.feasible.intervals)
        rows.append((label, best.trial + 1, *r, best.result.evaluations, best.result.wall_time_s))
    if toppra is not None and toppra.waypoint_times_s is not None:
        h = intervals_from_times(toppra.waypoint_times_s)
        for label, x in zip(TOPPRA_ROWS, (h, make_feasible(fitness, h).intervals), strict=True):
            rows.append((label, 1, *trajectory_row(fitness, x), 0, toppra.wall_time_s))
    columns = ["method", "test", "t_f_s", "jerk_integral", "fitness"]
    columns += ["peak_velocity_fraction", "peak_acceleration_fraction", "peak_jerk_rad_s3"]
    return pd.DataFrame(rows, columns=[*columns, "evaluations", "time_s"])


def _monotone(front: pd.DataFrame) -> bool:
    """Larger jerk weight: no shorter t_f and no larger S2 (to a relative 1e-9)."""
    t, s = front["t_f_s"].to_numpy(), front["jerk_integral"].to_numpy()
    return bool(np.all(np.diff(t) >= -1e-9 * t[1:]) and np.all(np.diff(s) <= 1e-9 * s[:-1]))


def front_summary(
    front: pd.DataFrame,
    fitness: TrajectoryFitness,
    toppra,
    anchor_time_s: float = 0.0,
    max_slowdown: np.ndarray | None = None,
) -> dict[str, Any]:
    """The front's span and where each paper table's best value lies against it.

    ``time_s`` is the front's wall time, its anchor's (when it was not reused) included;
    ``max_slowdown`` as for :func:`~dualarm_cli.optimize.front.iso_fitness_position`.
    """
    c = fitness.cfg
    at = front[front["paper_weight"]].iloc[0]
    position = {
        table: {
            "paper_best": level,
            **iso_fitness_position(
                front["t_f_s"],
                front["jerk_integral"],
                level,
                c.weight_time,
                c.weight_jerk,
                max_slowdown,
            ),
        }
        for table, runs in (("table1", paper.TABLE1_RUNS), ("table2", paper.TABLE2_RUNS))
        for level in [min(min(paper.TABLES[r].best) for r in runs)]
    }
    return {
        "weights": len(front),
        "weight_range": [float(front["weight_jerk"].min()), float(front["weight_jerk"].max())],
        "t_f_range_s": [float(front["t_f_s"].min()), float(front["t_f_s"].max())],
        "jerk_integral_range": [
            float(front["jerk_integral"].min()),
            float(front["jerk_integral"].max()),
        ],
        "monotone": _monotone(front),
        "at_paper_weight": {
            "t_f": float(at["t_f_s"]),
            "jerk_integral": float(at["jerk_integral"]),
            "fitness": float(at["fitness"]),
        },
        "toppra_time_optimal_t_f": None if toppra is None else toppra.duration_s,
        "paper_best_against_front": position,
        "evaluations": int(front["evaluations"].sum()),
        "time_s": float(front["time_s"].sum()) + anchor_time_s,
    }


def with_front(res):
    """``res`` (an ``OptimizeResult``) with its ``front`` and ``summary["front"]`` filled."""
    cfg, fitness = res.cfg, res.fitness
    bounds = Bounds.uniform(fitness.n_intervals, *cfg.optimizer.interval_bounds_s)
    # one BLAS thread, as every trial runs: L-BFGS-B's small products otherwise spin
    # threads on every core, which on a loaded machine costs many times the work
    with one_blas_thread():
        anchor, anchor_time = _anchor(cfg, fitness, bounds, res.outcomes)
        points = time_jerk_front(fitness, bounds, anchor, front_settings(cfg))
    front = front_table(points, fitness)
    # how much slower each reported trajectory may run with every interval still in the box
    slowdown = np.array([np.min(bounds.upper / p.feasible.intervals) for p in points])
    summary = front_summary(front, fitness, res.toppra, anchor_time, slowdown)
    out = FrontOutputs(front, peer_table(fitness, res.outcomes, res.toppra), summary)
    return res._replace(front=out, summary={**res.summary, "front": summary})


def front_figure_task(res) -> FigureTask:
    """The front's figure (``figure_front``) as a task of the stage's figure drawer."""
    from dualarm_cli.report.figures.front import figure_front

    out = res.front
    levels = {
        f"paper's best, {k.replace('table', 'Table ')}": v["paper_best"]
        for k, v in out.summary["paper_best_against_front"].items()
    }
    toppra = out.summary["toppra_time_optimal_t_f"]
    c = res.fitness.cfg
    args = (out.front, res.table, (c.weight_time, c.weight_jerk), toppra, levels)
    return FigureTask("figure_front", figure_front, args)
