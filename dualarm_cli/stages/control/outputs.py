"""What the ``control`` stage writes: tables, time series, Figure 8 and its companions (§6).

:func:`write_outputs` writes the tables and the time series in this process while the
figures are drawn in ``jobs`` worker processes (:mod:`dualarm_cli.runtime.pool`): each
figure is a pure function of its arrays (:mod:`dualarm_cli.report.figures.control`), so
where it is drawn does not change a byte of it.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from dualarm_cli.control.metrics import errors
from dualarm_cli.report.figures.drawing import FigureTask, draw_figure
from dualarm_cli.runtime.files import markdown_table
from dualarm_cli.runtime.io import TIMING_KEYS, csv_frames
from dualarm_cli.runtime.pool import result, shared_pool
from dualarm_cli.stages.control import tables
from dualarm_cli.stages.control.types import ControlResult
from dualarm_cli.stages.outcome import label_stopped

#: Columns of a stopped run that hold values measured only up to the stop.
UNTIL_STOP = ("max_abs_e1_rad", "rms_e1_rad", "max_abs_e2_rad_s", "min_barrier_margin_rad")


def _write_labelled(run_dir, name: str, df) -> None:
    """The CSV as measured (with its ``outcome`` column); the markdown names every stop."""
    run_dir.write_table(name, df, markdown=False)
    shown = df.drop(columns=[c for c in df.columns if c in TIMING_KEYS])  # timings.csv has them
    run_dir.write_text(f"{name}.md", markdown_table(label_stopped(shown, UNTIL_STOP), ".4g"))


_TERM_LABELS = {
    "both": "both terms (the law)",
    "barrier_only": "barrier term only",
    "adaptive_only": "leaky integral only (the PID)",
    "neither": "neither (PD part only)",
}


def figure_tasks(res: ControlResult) -> list[FigureTask]:
    """Every figure of the stage with its arrays, the costliest first (``error_pair`` and
    the gravity figure place their legends over every sample)."""
    from dualarm_cli.report.figures import control as figs

    setup, cfg = res.setup, res.setup.cfg
    labels = {r.name: r.label or r.name for r in cfg.all_runs}
    for name, out in res.nominal.items():  # a figure of a stopped run names the stop
        if not out.completed:
            labels[name] += f" — stopped: {tables.run_outcome(out)}"

    def err(name):
        out = res.nominal[name]
        e1, e2 = errors(out.log.q, out.log.dq, setup.reference)
        return out.log.t, e1, e2

    tasks = []
    if cfg.model_based_run is not None:
        run = cfg.model_based_run
        tasks.append(
            FigureTask(
                "figure_8_computed_torque", figs.error_pair, (err(run), labels[run], "(e)", "(f)")
            )
        )
    in_fig_8 = {cfg.baseline_run, cfg.proposed_run, cfg.model_based_run}
    for name, out in res.nominal.items():
        if name not in in_fig_8 and len(out.log.t) > 1:
            tasks.append(
                FigureTask(
                    f"figure_errors_{name}", figs.error_pair, (err(name), labels[name], "", "")
                )
            )
    blf_runs = [r.name for r in cfg.all_runs if r.controller == "blf"]
    tasks.append(
        FigureTask(
            "figure_gravity",
            figs.gravity_figure,
            ({labels[n]: err(n) for n in blf_runs}, setup.reference.t, setup.bounds),
        )
    )
    base, proposed = cfg.baseline_run, cfg.proposed_run
    tasks.append(
        FigureTask(
            "figure_8", figs.figure_8, (err(base), err(proposed), labels[base], labels[proposed])
        )
    )
    t, e1, _ = err(proposed)
    tasks.append(
        FigureTask("figure_barrier", figs.barrier_figure, (t, e1, setup.bounds, labels[proposed]))
    )
    if res.robustness:
        rows = [res.nominal[n] for n in cfg.robustness_runs] + res.robustness
        tasks.append(
            FigureTask(
                "figure_robustness",
                figs.robustness_figure,
                (tables.robustness_table(rows), {r.name: r.label or r.name for r in cfg.all_runs}),
            )
        )
    ablation = tables.ablation_table(res)
    if not ablation.empty:  # the law's terms on and off, drawn as the robustness chart is
        terms = ablation.assign(status=ablation["outcome"], run=ablation["terms"])
        tasks.append(
            FigureTask(
                "figure_ablation",
                figs.robustness_figure,
                (terms, _TERM_LABELS, "The law at the PD's gains: its terms on and off"),
            )
        )
    return tasks


def written_tables(res: ControlResult) -> dict[str, pd.DataFrame]:
    """The stage's tables by file name (no extension), as :func:`write_outputs` writes them.

    ``tracking`` (one row per nominal run), ``tracking_per_joint``, ``robustness`` (the
    robustness runs' cases), ``ablation`` (the law's terms on and off, when run),
    ``stability``, ``gravity`` and ``timeseries/<case>/<run>`` (decimated by
    ``simulation.log_every``).
    """
    setup, cfg = res.setup, res.setup.cfg
    labels = {r.name: r.label or r.name for r in cfg.all_runs}
    out = {
        "tracking": tables.tracking_table(res, labels),
        "tracking_per_joint": tables.per_joint_table(res.nominal.values()),
    }
    if res.robustness:
        rows = list(res.nominal[n] for n in cfg.robustness_runs) + res.robustness
        out["robustness"] = tables.robustness_table(rows)
    ablation = tables.ablation_table(res)
    if not ablation.empty:
        out["ablation"] = ablation
    gains = cfg.controllers.blf.to_gains()
    out["stability"] = tables.stability_table(setup, gains)
    out["gravity"] = tables.gravity_table(setup, gains, res.nominal)
    every = cfg.simulation.log_every
    for run in list(res.nominal.values()) + res.robustness:
        out[f"timeseries/{run.case}/{run.run}"] = tables.timeseries(run, setup.reference, every)
    return out


def result_tables(res) -> dict[str, pd.DataFrame]:
    """:func:`written_tables` as their CSVs hold them: a result's ``tables()``."""
    return csv_frames(written_tables(res))


def result_figures(res: ControlResult) -> dict[str, Any]:
    """The stage's figures as matplotlib figures by file name, drawn in this process."""
    return {task.name: task.build(*task.args) for task in figure_tasks(res)}


#: Tables with a Markdown twin written by :func:`markdown_table`, and its float format
#: (``tracking`` and ``robustness`` get theirs from :func:`_write_labelled`).
MARKDOWN_FORMAT = {"ablation": ".6g", "stability": ".4g", "gravity": ".4g"}


def write_outputs(run_dir, res: ControlResult, jobs: int = 1) -> dict:
    """Tables, figures, time series and summary into an open run folder.

    Args:
        run_dir: The open run folder (:func:`dualarm_cli.runtime.io.open_run`).
        res: The stage's result.
        jobs: Worker processes drawing the figures while this one writes the tables.
    """
    cfg = res.setup.cfg
    tasks = figure_tasks(res)
    with shared_pool(None, max(1, min(jobs, len(tasks)))) as pool:
        drawn = [pool.submit(draw_figure, (t, run_dir.figure_paths(t.name))) for t in tasks]
        for name, df in written_tables(res).items():
            if name in ("tracking", "robustness"):
                _write_labelled(run_dir, name, df)
                continue
            fmt = MARKDOWN_FORMAT.get(name)
            run_dir.write_table(name, df, markdown=fmt is not None, floatfmt=fmt or ".6g")
        labels = {r.name: r.label or r.name for r in cfg.all_runs}
        for name, out in res.nominal.items():  # the summary's labels name each stop
            if not out.completed:
                labels[name] += f" — stopped: {tables.run_outcome(out)}"
        summary = tables.summary(res, labels)
        run_dir.write_json("summary.json", summary)
        for future in drawn:
            result(future)
    return summary
