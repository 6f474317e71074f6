"""What the ``optimize`` stage writes: Tables 1–2, Figures 5/6 and 7(a)–(c) (§5.2), the
peers' table and the convergence figure, and the time–jerk front (beyond the paper).

:func:`result_tables` and :func:`figure_tasks` are the stage's products as frames and
figure builders; :func:`write_outputs` writes exactly those (a result's ``tables()`` and
``figures()`` return them without files).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.report.figures.drawing import FigureTask
from dualarm_cli.runtime.io import csv_frames
from dualarm_cli.stages.optimize.run import OptimizeResult
from dualarm_cli.stages.optimize.tables import (
    REFERENCES,
    generation_history,
    history_table,
    is_side,
    paper_table,
    trial_intervals_table,
)

#: The figure each table of the paper is drawn beside.
FIGURE_OF_TABLE = {"table1": "figure_5", "table2": "figure_6", "none": "figure_fitness"}
#: Tables written with a Markdown twin, and its float format.
MARKDOWN_FORMAT = {
    "trials": ".6g",
    "table1": ".1f",
    "table2": ".1f",
    "peers": ".1f",
    "front": ".6g",
    "peer_trajectories": ".6g",
}


def _intervals_frame(x: np.ndarray) -> pd.DataFrame:
    """``index,interval_s``: the format :func:`~dualarm_cli.stages.transport.run.read_intervals`
    reads (``index`` 1 … n, ``interval_s`` [s])."""
    return pd.DataFrame({"index": np.arange(1, len(x) + 1), "interval_s": x})


def _ga(res: OptimizeResult) -> list:
    return [o for o in res.outcomes if not is_side(o.label)]


def written_tables(res: OptimizeResult) -> dict[str, pd.DataFrame]:
    """The stage's tables by file name (no extension), as :func:`write_outputs` writes them."""
    cfg, ga = res.cfg, _ga(res)
    every = history_table(res.outcomes)
    side = every["run"].map(is_side).astype(bool)
    # the GA-side runs' histories (one entry per generation for the paper's GAs), and the
    # references' and peers' apart: theirs are one entry per improvement, so how many
    # entries a trial has moves with the last bits of the machine
    out = {"trials": res.table, "history": every[~side].reset_index(drop=True)}
    if side.any():
        out["history_references"] = every[side].reset_index(drop=True)
    if cfg.experiment.table != "none":
        out[cfg.experiment.table] = paper_table(res.table)
    if len(res.peers):
        out["peers"] = res.peers
    if res.front is not None:
        out["front"], out["peer_trajectories"] = res.front.front, res.front.peers
    out["best_intervals"] = _intervals_frame(res.best.feasible.intervals)
    if ga:  # every GA trial's reported intervals: the transport claims over the trials
        out["trial_intervals"] = trial_intervals_table(ga)
    for algorithm, label in REFERENCES.items():  # the references' best, for transport
        done = [o for o in res.outcomes if o.label == label]
        if done:
            best = min(done, key=lambda o: o.parts.total)
            out[f"{algorithm}_intervals"] = _intervals_frame(best.feasible.intervals)
    return out


def result_tables(res) -> dict[str, pd.DataFrame]:
    """:func:`written_tables` as their CSVs hold them: a result's ``tables()``."""
    return csv_frames(written_tables(res))


def _one_figure_7(t, left, right, vmax, amax, letter):
    from dualarm_cli.report.figures.optimize import figure_7

    return figure_7(t, left, right, vmax, amax, letter)[0]


def figure_tasks(res: OptimizeResult, every: pd.DataFrame | None = None) -> list[FigureTask]:
    """Figure 5 or 6 (its table's; ``figure_fitness`` without one), the convergence figure
    (every method's best against evaluations), Figure 7 (a)–(c) and the front's figure."""
    from dualarm_cli.report.figures.convergence import figure_convergence
    from dualarm_cli.report.figures.optimize import figure_fitness

    cfg = res.cfg
    name = FIGURE_OF_TABLE[cfg.experiment.table]
    if every is None:  # every method's history (the writer passes the one it wrote)
        every = history_table(res.outcomes)
    hist = generation_history(every)
    title = name.replace("_", " ").capitalize() + ": fitness per generation"
    paper_rows = {r: paper.TABLES[r] for r in hist.get("run", []) if r in paper.TABLES}
    t = cfg.trajectory
    limits = (t.max_velocity_rad_s, t.max_acceleration_rad_s2)
    tasks = [
        FigureTask(name, figure_fitness, (hist, title, paper_rows)),
        FigureTask("figure_convergence", figure_convergence, (every,)),
    ]
    tasks += [FigureTask(f"figure_7{k}", _one_figure_7, (*res.motion, *limits, k)) for k in "abc"]
    if res.front is not None:
        from dualarm_cli.stages.optimize.front import front_figure_task

        tasks.append(front_figure_task(res))
    return tasks


def result_figures(res: OptimizeResult) -> dict[str, Any]:
    """The stage's figures as matplotlib figures by file name, drawn in this process."""
    return {task.name: task.build(*task.args) for task in figure_tasks(res)}


def write_outputs(run, res: OptimizeResult) -> None:
    """Tables, Figures 5/6 and 7(a)–(c), the best intervals and the summary."""
    from dualarm_cli.report.figures.drawing import draw_figure
    from dualarm_cli.runtime.pool import default_jobs, map_shared

    tables = written_tables(res)
    for name, df in tables.items():
        fmt = MARKDOWN_FORMAT.get(name)
        run.write_table(name, df, markdown=fmt is not None, floatfmt=fmt or ".6g")
    every = pd.concat([tables["history"], tables.get("history_references")], ignore_index=True)
    tasks = [(task, run.figure_paths(task.name)) for task in figure_tasks(res, every)]
    # each figure is a function of its arrays alone: drawn in worker processes (text
    # layout and rendering are most of this stage's time once the trials are cached)
    map_shared(draw_figure, None, tasks, default_jobs())
    run.write_json("summary.json", res.summary)
