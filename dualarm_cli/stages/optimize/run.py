"""The ``optimize`` stage: GA optimization of the master's time intervals (paper §3, §5.2).

Loads the config, computes the master waypoints as ``plan`` does, runs every run × trial
of the experiment through :mod:`dualarm_cli.stages.trials` (plus the gradient
optimizer, CMA-ES and toppra's time-optimal duration as references; every method, a
plugged-in one included, through the registry), and writes into
``<out>/<experiment.name>``: the trials, the paper's Table 1 or 2 beside ours, Figures 5/6
and 7(a)–(c), ``best_intervals.csv`` and ``summary.json``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.config.base import load_config
from dualarm_cli.config.optimize import OptimizeStageConfig, RunSpec
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.errors import DualarmError
from dualarm_cli.optimize.toppra_bound import ToppraBound, time_optimal_duration
from dualarm_cli.planning.master_slave import slave_joint_path, slave_motion_exact
from dualarm_cli.plugins import registry
from dualarm_cli.robot.dual import build_dual_arm
from dualarm_cli.runtime.cache import ResultCache
from dualarm_cli.runtime.io import open_run
from dualarm_cli.runtime.progress import progress_bar
from dualarm_cli.stages.optimize.tables import (
    REFERENCES,
    history_table,
    paper_table,
    trial_intervals_table,
    trials_table,
)
from dualarm_cli.stages.trials import TrialOutcome, TrialTask, run_trials, trial_seeds
from dualarm_cli.trajectory.bspline import fit
from dualarm_cli.trajectory.fitness import TrajectoryFitness, make_fitness

#: The figure each table of the paper is drawn beside.
FIGURE_OF_TABLE = {"table1": "figure_5", "table2": "figure_6", "none": "figure_fitness"}


def _cli_overrides(algorithm, scheme, trials, seed, jobs) -> list[str]:
    out = []
    if algorithm is not None or scheme is not None:
        out.append("experiment.runs=[]")
        out.append("experiment.extra_runs=[]")
        out.append("experiment.table=none")
    if algorithm is not None:
        out.append(f"optimizer.algorithm={algorithm}")
    if scheme is not None:
        out.append(f"optimizer.scheme={scheme}")
        if algorithm is None:
            out.append("optimizer.algorithm=improved")
    for key, value in (("experiment.trials", trials), ("seed", seed), ("experiment.jobs", jobs)):
        if value is not None:
            out.append(f"{key}={value}")
    return out


def _runs(cfg: OptimizeStageConfig) -> list[RunSpec]:
    runs = [*cfg.experiment.runs, *cfg.experiment.extra_runs]
    if cfg.experiment.runs:
        return runs
    o = cfg.optimizer
    label = o.algorithm + (f" scheme {o.scheme}" if o.algorithm == "improved" else "")
    return [RunSpec.model_construct(label=label), *cfg.experiment.extra_runs]


def _deterministic_name(name: str) -> bool:
    try:
        return is_deterministic(name)
    except DualarmError:  # a result named by a plugin that is no longer importable
        return False


def is_deterministic(algorithm: str) -> bool:
    """Whether a method draws no random numbers (it then runs once, whatever ``trials``)."""
    return bool(getattr(registry.get_optimizer(algorithm), "deterministic", False))


def build_tasks(cfg: OptimizeStageConfig, waypoints: np.ndarray) -> list[TrialTask]:
    """Every run × trial, plus one trial of each configured reference optimizer.

    Every method is resolved (imported and its signature checked) here, before any work.
    A deterministic method gets one trial.
    """
    seeds = trial_seeds(cfg.seed, cfg.experiment.trials)
    fitness = cfg.trajectory.to_settings()
    tasks = []

    def add(label: str, opt, settings, trials: int) -> None:
        n = 1 if is_deterministic(opt.algorithm) else trials
        tasks.extend(
            TrialTask(
                label,
                t,
                opt.algorithm,
                settings,
                fitness,
                waypoints,
                seeds[t],
                tuple(opt.interval_bounds_s),
                opt.evaluation_budget,
            )
            for t in range(n)
        )

    for run in _runs(cfg):
        update = {
            k: v
            for k, v in (
                ("algorithm", run.algorithm),
                ("scheme", run.scheme),
                ("newton_mode", run.newton_mode),
            )
            if v is not None
        }
        opt = cfg.optimizer.model_copy(update=update)
        settings = {**opt.algorithm_settings(), **(run.settings or {})}
        add(run.label, opt, settings, cfg.experiment.trials)
    for algorithm, label in REFERENCES.items():
        if getattr(cfg.references, algorithm):
            opt = cfg.optimizer.model_copy(update={"algorithm": algorithm})
            add(label, opt, opt.algorithm_settings(), 1)
    return tasks


def arm_motion(
    cfg: OptimizeStageConfig,
    waypoints: np.ndarray,
    intervals: np.ndarray,
    samples_per_interval: int = 10,
):
    """Both arms along the optimized master trajectory (dense), slave through the grasp.

    Returns:
        ``(t, (q, dq, ddq) of the master, (q, dq, ddq) of the slave)``, arrays (T, 7).
    """
    dual = build_dual_arm(cfg.robot.to_spec())
    sp = fit(intervals, waypoints)
    t = np.linspace(0.0, float(sp.duration[0]), samples_per_interval * len(intervals) + 1)
    left = tuple(sp(t, k) for k in range(3))
    ik = cfg.planner.ik.to_settings()
    q_r = slave_joint_path(dual, dual.T_left_right, left[0], dual.q_right_start, ik)
    slave = slave_motion_exact(dual, dual.T_left_right, *left, q_r)
    return t, left, (q_r, slave.dq, slave.ddq)


def summarize(
    cfg, outcomes, trials: pd.DataFrame, best: TrialOutcome, motion, fitness, toppra
) -> dict[str, Any]:
    _, left, right = motion
    peaks = fitness.peaks(best.feasible.intervals, joints="all")
    out: dict[str, Any] = {
        "stage": "optimize",
        "experiment": cfg.experiment.name,
        "best_run": best.label,
        "best_test": best.trial + 1,
        "best_fitness": best.parts.total,
        "t_f": best.parts.t_f,
        "jerk_integral": best.parts.jerk_integral,
        "velocity_penalty": best.parts.velocity_penalty,
        "acceleration_penalty": best.parts.acceleration_penalty,
        "time_scale_applied": best.feasible.scale,
        "limits": {
            "max_velocity_rad_s": cfg.trajectory.max_velocity_rad_s,
            "max_acceleration_rad_s2": cfg.trajectory.max_acceleration_rad_s2,
        },
        "master_peaks_check_sampling": {
            "velocity_rad_s": float(peaks.velocity[0]),
            "acceleration_rad_s2": float(peaks.acceleration[0]),
        },
        "peaks_figure_sampling": {
            "master_velocity_rad_s": float(np.abs(left[1]).max()),
            "master_acceleration_rad_s2": float(np.abs(left[2]).max()),
            "slave_velocity_rad_s": float(np.abs(right[1]).max()),
            "slave_acceleration_rad_s2": float(np.abs(right[2]).max()),
        },
        "median_best_fitness": {
            k: float(g["best_fitness"].median()) for k, g in trials.groupby("run", sort=False)
        },
        "median_time_s": {
            k: float(g["time_s"].median()) for k, g in trials.groupby("run", sort=False)
        },
    }
    # a method that draws no random numbers ran once, whatever experiment.trials says
    out["deterministic_runs"] = sorted(
        {
            o.label
            for o in outcomes
            if o.label not in REFERENCES.values() and _deterministic_name(o.result.algorithm)
        }
    )
    for algorithm, label in REFERENCES.items():
        ref = [o for o in outcomes if o.label == label]
        if ref:
            out[algorithm] = {
                "best_fitness": ref[0].parts.total,
                "t_f": ref[0].parts.t_f,
                "time_s": ref[0].result.wall_time_s,
                "evaluations": ref[0].result.evaluations,
            }
    if toppra is not None:
        out["toppra"] = {"time_optimal_t_f": toppra.duration_s, "time_s": toppra.wall_time_s}
    return out


class OptimizeResult(NamedTuple):
    """Everything the optimize stage computed (no files written).

    Attributes:
        cfg: The validated config. waypoints: Master waypoints [rad] (n + 1, 7).
        fitness: Eq (9) of those waypoints. outcomes: Every trial, references included.
        table: One row per trial (:func:`trials_table`). best: The best GA-side trial.
        motion: Both arms along the best trajectory (:func:`arm_motion`).
        toppra: Time-optimal bound, or ``None``. summary: The ``summary.json`` content.
    """

    cfg: OptimizeStageConfig
    waypoints: np.ndarray
    fitness: TrajectoryFitness
    outcomes: list[TrialOutcome]
    table: pd.DataFrame
    best: TrialOutcome
    motion: tuple
    toppra: ToppraBound | None
    summary: dict[str, Any]


def compute_optimize(
    cfg: OptimizeStageConfig,
    progress=None,
    cache: ResultCache | None = None,
    scheduler: str | None = None,
) -> OptimizeResult:
    """Runs every run × trial and the references; see :class:`OptimizeResult`.

    Args:
        cfg: The stage config (:func:`dualarm_cli.load_config`).
        progress: Called once per finished trial.
        cache: Finished trials to reuse and store (``None``: no cache).
        scheduler: Dask scheduler address, instead of ``experiment.jobs`` local processes.
    """
    from dualarm_cli.stages.plan import compute_plan

    plan = compute_plan(PlanStageConfig(robot=cfg.robot, planner=cfg.planner))
    waypoints = plan.waypoints.q_left
    fitness = make_fitness(waypoints, cfg.trajectory.to_settings())
    tasks = build_tasks(cfg, waypoints)
    bound: list[ToppraBound] = []

    def toppra_reference() -> None:  # needs no trial: computed here while the trials run
        if cfg.references.toppra:
            t = cfg.trajectory
            bound.append(
                time_optimal_duration(
                    waypoints[:, fitness.moving],
                    t.max_velocity_rad_s,
                    t.max_acceleration_rad_s2,
                    cfg.references.toppra_grid_points,
                )
            )

    outcomes = run_trials(
        tasks,
        cfg.experiment.jobs,
        progress=progress,
        cache=cache,
        scheduler=scheduler,
        meanwhile=toppra_reference,
    )
    toppra = bound[0] if bound else None
    table = trials_table(outcomes)
    ga = [o for o in outcomes if o.label not in REFERENCES.values()]
    best = min(ga or outcomes, key=lambda o: o.parts.total)
    motion = arm_motion(cfg, waypoints, best.feasible.intervals)
    summary = summarize(cfg, outcomes, table, best, motion, fitness, toppra)
    return OptimizeResult(cfg, waypoints, fitness, outcomes, table, best, motion, toppra, summary)


def n_tasks(cfg: OptimizeStageConfig) -> int:
    """How many trials :func:`compute_optimize` runs (for a progress bar)."""
    return len(build_tasks(cfg, np.zeros((3, 7))))


def _one_figure_7(t, left, right, vmax, amax, letter):
    from dualarm_cli.report.figures.optimize import figure_7

    return figure_7(t, left, right, vmax, amax, letter)[0]


def write_outputs(run, res: OptimizeResult) -> None:
    """Tables, Figures 5/6 and 7(a)–(c), the best intervals and the summary."""
    from dualarm_cli.report.figures.drawing import FigureTask, draw_figure
    from dualarm_cli.report.figures.optimize import figure_fitness
    from dualarm_cli.runtime.pool import default_jobs, map_shared

    cfg, table, best, motion = res.cfg, res.table, res.best, res.motion
    ga = [o for o in res.outcomes if o.label not in REFERENCES.values()]
    run.write_table("trials", table)
    run.write_table("history", history_table(ga), markdown=False)
    if cfg.experiment.table != "none":
        run.write_table(cfg.experiment.table, paper_table(table), floatfmt=".1f")
    name = FIGURE_OF_TABLE[cfg.experiment.table]
    hist = history_table(ga) if ga else pd.DataFrame()
    if len(hist):
        multi = hist.groupby(["run", "test"]).size().groupby("run").max() > 1
        hist = hist[hist["run"].isin(multi[multi].index)]  # runs that report a history
    title = name.replace("_", " ").capitalize() + ": fitness per generation"
    paper_rows = {r: paper.TABLES[r] for r in hist.get("run", []) if r in paper.TABLES}
    t = cfg.trajectory
    limits = (t.max_velocity_rad_s, t.max_acceleration_rad_s2)
    tasks = [(FigureTask(name, figure_fitness, (hist, title, paper_rows)), run.figure_paths(name))]
    tasks += [
        (
            FigureTask(f"figure_7{k}", _one_figure_7, (*motion, *limits, k)),
            run.figure_paths(f"figure_7{k}"),
        )
        for k in "abc"
    ]
    # each figure is a function of its arrays alone: drawn in worker processes (text
    # layout and rendering are most of this stage's time once the trials are cached)
    map_shared(draw_figure, None, tasks, default_jobs())
    run.write_table(
        "best_intervals",
        pd.DataFrame(
            {
                "index": np.arange(1, len(best.feasible.intervals) + 1),
                "interval_s": best.feasible.intervals,
            }
        ),
        markdown=False,
    )
    if ga:  # every GA trial's reported intervals: the transport claims over the trials
        run.write_table("trial_intervals", trial_intervals_table(ga), markdown=False)
    for algorithm, label in REFERENCES.items():  # the references' best, for transport
        done = [o for o in res.outcomes if o.label == label]
        if done:
            x = min(done, key=lambda o: o.parts.total).feasible.intervals
            frame = pd.DataFrame({"index": np.arange(1, len(x) + 1), "interval_s": x})
            run.write_table(f"{algorithm}_intervals", frame, markdown=False)
    run.write_json("summary.json", res.summary)


def default_out(cfg: OptimizeStageConfig) -> Path:
    """``results/optimize/<experiment.name>``: where a run goes without ``--out``."""
    return Path("results") / "optimize" / cfg.experiment.name


def run_from_cli(
    config_path: Path,
    overrides: list[str],
    out: Path | None,
    quiet: bool,
    algorithm: str | None = None,
    scheme: int | None = None,
    trials: int | None = None,
    seed: int | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    cache: bool = True,
) -> dict:
    """Loads the config, runs the experiment, writes ``out`` atomically.

    ``out=None``: ``results/optimize/<experiment.name>`` (one folder per experiment, so
    Tables 1 and 2 and the default experiment never overwrite each other).

    ``scheduler`` (``tcp://HOST:PORT``) runs the trials on a Dask cluster instead of
    ``experiment.jobs`` local processes; ``cache=False`` neither reuses nor stores
    finished trials (:mod:`dualarm_cli.runtime.cache`).
    """
    from dualarm_cli.runtime.outdir import check_output_dir

    extra = _cli_overrides(algorithm, scheme, trials, seed, jobs)
    cfg = load_config(OptimizeStageConfig, config_path, [*overrides, *extra])
    out_dir = check_output_dir(out if out is not None else default_out(cfg))
    with progress_bar(f"optimize: {cfg.experiment.name}", n_tasks(cfg), quiet) as advance:
        res = compute_optimize(cfg, advance, ResultCache.from_env(cache), scheduler)
    with open_run(out_dir, "optimize", cfg, cfg.seed) as run:
        write_outputs(run, res)
    return res.summary
