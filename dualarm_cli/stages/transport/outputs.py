"""What the ``transport`` stage writes: Figure 9 and the animation, Figure 10, tables (§6).

:func:`write_outputs` writes the tables, time series and summary in this process while
``jobs`` worker processes (:mod:`dualarm_cli.runtime.pool`) render the frames and draw the
figures. Every output is a pure function of the stage's arrays: a figure of its errors
or traces, a rendered frame of its recorded MuJoCo state (a fresh renderer per batch of
frames; the image of a state does not depend on the frames drawn before it), so where
and in which batches they are made does not change a byte of them.
"""

from __future__ import annotations

import logging
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.errors import RenderUnavailableError
from dualarm_cli.report.figures.drawing import FigureTask, draw_figure
from dualarm_cli.runtime import files
from dualarm_cli.runtime.io import csv_frames
from dualarm_cli.runtime.pool import result, shared_pool
from dualarm_cli.stages.transport import tables
from dualarm_cli.stages.transport.mismatch import summarize as summarize_mismatch
from dualarm_cli.stages.transport.simulate import scene_for
from dualarm_cli.stages.transport.trials import counted_runs
from dualarm_cli.stages.transport.trials import summarize as summarize_trials
from dualarm_cli.stages.transport.types import TransportResult
from dualarm_cli.stages.transport.verdicts import verdicts

log = logging.getLogger(__name__)

#: Frames of the animation rendered per batch: batches spread the rendering over the
#: workers; each builds its scene and renderer once (a fraction of a second).
FRAMES_PER_BATCH = 24


class RenderTask(NamedTuple):
    """Frames to render: the scene (from the config and the start joints) and the states.

    Attributes:
        cfg: The stage's config. q_left, q_right: Start joints [rad] (7,) each.
        qpos: MuJoCo states to render (m, nq). width, height: Frame size [px].
        view: Camera ``lookat``, ``distance``, ``azimuth``, ``elevation``.
    """

    cfg: TransportStageConfig
    q_left: np.ndarray
    q_right: np.ndarray
    qpos: np.ndarray
    width: int
    height: int
    view: dict[str, Any]


def render_frames(_shared: Any, task: RenderTask) -> list[np.ndarray] | str:
    """The frames of one batch, or why none could be rendered (runs in a worker)."""
    from dualarm_cli.sim.render import render_states

    model = scene_for(task.cfg, task.q_left, task.q_right).model
    try:
        return render_states(model, task.qpos, task.width, task.height, **task.view)
    except RenderUnavailableError as exc:
        return str(exc)


def _render_tasks(res: TransportResult) -> tuple[list[RenderTask], list[RenderTask], list]:
    """The batches of Figure 9's strip and of the animation, and the strip's times [s]."""
    cfg, ref = res.setup.cfg, res.setup.reference
    r, states = cfg.render, res.outcomes[cfg.render_run].states
    cam = r.camera
    view = dict(
        lookat=cam.lookat_m,
        distance=cam.distance_m,
        azimuth=cam.azimuth_deg,
        elevation=cam.elevation_deg,
    )

    def nearest(times):
        return [int(np.argmin(np.abs(states.t - t))) for t in times]

    def task(idx, width, height):
        return RenderTask(cfg, ref.q_left[0], ref.q_right[0], states.qpos[idx], width, height, view)

    t_end = float(states.t[-1])
    strip_t = np.linspace(ref.motion_start_s, min(ref.motion_end_s, t_end), r.strip_frames)
    idx = nearest(strip_t)
    strip = [task(idx, r.strip_width, r.strip_height)]
    gif = []
    if r.animation:
        frames = nearest(np.arange(0.0, t_end + 1e-9, r.gif_speedup / r.gif_fps))
        gif = [
            task(frames[i : i + FRAMES_PER_BATCH], r.gif_width, r.gif_height)
            for i in range(0, len(frames), FRAMES_PER_BATCH)
        ]
    return strip, gif, list(states.t[idx])


def _figure_tasks(res: TransportResult, labels: dict[str, str]) -> list[FigureTask]:
    """Figure 10 of the proposed run and of its PD twin, 10(g) and the load transfer."""
    from dualarm_cli.report.figures import transport as figs

    setup, cfg = res.setup, res.setup.cfg
    ref = setup.reference
    motion = (ref.motion_start_s, ref.motion_end_s)
    twins = [
        (n, f)
        for n, f in ((cfg.proposed_run, "figure_10"), (cfg.baseline_run, "figure_10_pd"))
        if n is not None
    ]
    errs = {n: tables.arm_errors(setup, res.outcomes[n]) for n, _ in twins}
    ylims = figs.shared_limits(*errs.values())  # a run and its PD twin on the same scales
    load = (cfg.box.load_ramp_start_s, cfg.box.load_ramp_start_s + cfg.box.load_ramp_s)
    tasks = []
    for name, fig_name in twins:
        out = res.outcomes[name]
        release = figs.support_release_s(out.trace)
        # the master's intervals: which trial's lift this one figure shows
        label = f"{labels[name]}\nmaster: {setup.timing.source}"
        args = (out.t, errs[name], label, motion, ylims, load, release)
        tasks.append(FigureTask(fig_name, figs.figure_10, args))
    shown = [n for n in (cfg.proposed_run, cfg.baseline_run) if n is not None]
    paths = {labels[n]: tables.flange_paths(setup, res.outcomes[n]) for n in shown}
    traces = {labels[n]: res.outcomes[n].trace for n in shown}
    tasks.append(FigureTask("figure_load_transfer", figs.load_transfer_figure, (traces, motion)))
    tasks.append(FigureTask("figure_10g", figs.figure_10g, (paths, motion)))
    return tasks


def _finish_rendering(run_dir, res: TransportResult, batches: list, strip_t: list) -> str:
    """Figure 9 from the strip's batch, the animation from the others; ``"ok"``,
    ``"disabled"`` or why they were not written (the strip is written if it rendered)."""
    from dualarm_cli.report.figures.transport import figure_9
    from dualarm_cli.sim.render import write_animation

    cfg = res.setup.cfg
    if not cfg.render.enabled:
        return "disabled"
    strip, gif = batches[0], batches[1:]
    if isinstance(strip, str):
        return strip
    run = res.outcomes[cfg.render_run].run
    files.save_figure_files(
        figure_9(strip, strip_t, f"{run.label or run.name}\nmaster: {res.setup.timing.source}"),
        *run_dir.figure_paths("figure_9"),
    )
    failed = [b for b in gif if isinstance(b, str)]
    if failed:
        return failed[0]
    if gif:
        frames = [frame for batch in gif for frame in batch]
        write_animation(run_dir.path("transport.gif"), frames, cfg.render.gif_fps)
    return "ok"


def labels_of(res: TransportResult) -> tuple[dict[str, str], dict[str, str]]:
    """Each run's label for the tables, and for the figures (a stopped run names its stop)."""
    labels = {r.name: r.label or r.name for r in res.setup.cfg.all_runs}
    figure_labels = dict(labels)
    for name, out in res.outcomes.items():
        if not out.completed:
            figure_labels[name] += f" — stopped: {tables.run_outcome(out)}"
    return labels, figure_labels


#: Tables written with a Markdown twin beside the CSV, and their float format there.
MARKDOWN_FORMAT = {"claims": ".4g", "over_trials": ".4g", "mismatch": ".4g"}


def written_tables(res: TransportResult) -> dict[str, pd.DataFrame]:
    """The stage's tables by file name (no extension), as :func:`write_outputs` writes them.

    ``transport`` (one row per run and arm), ``claims`` (the paper's claims beside ours),
    ``timeseries/<run>`` and ``timeseries/<run>_box`` (decimated by
    ``simulation.log_every``) and, when asked, ``over_trials`` and ``mismatch`` (the lifts
    on a plant that is not the model).
    """
    setup, cfg = res.setup, res.setup.cfg
    out = {
        "transport": tables.transport_table(setup, res.outcomes, labels_of(res)[0]),
        "claims": tables.claims_table(setup, res.outcomes),
    }
    for name, run in res.outcomes.items():
        out[f"timeseries/{name}"] = tables.timeseries(setup, run, cfg.simulation.log_every)
        out[f"timeseries/{name}_box"] = tables.box_series(run)
    if res.over_trials is not None:
        out["over_trials"] = res.over_trials
    if res.mismatch is not None:
        out["mismatch"] = res.mismatch
    return out


def result_tables(res) -> dict[str, pd.DataFrame]:
    """:func:`written_tables` as their CSVs hold them: a result's ``tables()``."""
    return csv_frames(written_tables(res))


def result_figures(res: TransportResult) -> dict[str, Any]:
    """Figure 10 (a)–(f) of the proposed run and of its PD twin, 10(g) and the load
    transfer as matplotlib figures by file name, drawn in this process, nothing written
    (Figure 9 and the animation need MuJoCo's renderer and are left to the stage)."""
    return {t.name: t.build(*t.args) for t in _figure_tasks(res, labels_of(res)[1])}


def write_outputs(run_dir, res: TransportResult, jobs: int = 1) -> dict:
    """Tables, figures, frames, time series and summary into an open run folder.

    Args:
        run_dir: The open run folder (:func:`dualarm_cli.runtime.io.open_run`).
        res: The stage's result.
        jobs: Worker processes rendering and drawing while this one writes the tables.
    """
    setup, cfg = res.setup, res.setup.cfg
    figure_labels = labels_of(res)[1]  # a figure of a stopped run names the stop
    strip, gif, strip_t = _render_tasks(res) if cfg.render.enabled else ([], [], [])
    figures = _figure_tasks(res, figure_labels)
    with shared_pool(None, max(1, min(jobs, len(strip + gif + figures)))) as pool:
        # the longest first: the frames, then the figures
        frames = [pool.submit(render_frames, t) for t in strip + gif]
        drawn = [pool.submit(draw_figure, (t, run_dir.figure_paths(t.name))) for t in figures]
        frames_by_name = written_tables(res)
        for name, df in frames_by_name.items():
            fmt = MARKDOWN_FORMAT.get(name)
            run_dir.write_table(name, df, markdown=fmt is not None, floatfmt=fmt or ".6g")
        run_dir.write_text("transport.md", tables.transport_markdown(frames_by_name["transport"]))
        rendering = _finish_rendering(run_dir, res, [result(f) for f in frames], strip_t)
        if rendering not in ("ok", "disabled"):
            log.warning("Figure 9 and transport.gif not written: %s", rendering)
        # the labels name each stop here, as in the figures
        summary = tables.summary(setup, res.outcomes, figure_labels, rendering)
        summary.update(verdicts(setup, res.outcomes))
        if res.over_trials is not None:
            summary["over_trials"] = summarize_trials(
                res.over_trials, counted_runs(cfg, res.over_trials)
            )
        if res.mismatch is not None:
            summary["plant_mismatch"] = summarize_mismatch(res.mismatch)
        run_dir.write_json("summary.json", summary)
        for future in drawn:
            result(future)
    return summary
