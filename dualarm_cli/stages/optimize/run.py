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
from dualarm_cli.stages.optimize.front import with_front
from dualarm_cli.stages.optimize.peers import (
    n_peer_tasks,
    peer_budget,
    peer_tasks,
    peers_summary,
    peers_table,
)
from dualarm_cli.stages.optimize.tables import (
    REFERENCES,
    is_side,
    trials_table,
)
from dualarm_cli.stages.trials import TrialOutcome, TrialTask, run_trials, trial_seeds
from dualarm_cli.trajectory.bspline import fit
from dualarm_cli.trajectory.fitness import TrajectoryFitness, make_fitness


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
            if not is_side(o.label) and _deterministic_name(o.result.algorithm)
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
        fitness: Eq (9) of those waypoints (a :class:`TrajectoryFitness`).
        outcomes: Every trial, references included (:class:`TrialOutcome`: ``label``,
            ``trial``, ``parts`` (eq (9)'s terms, ``parts.total``), ``feasible.intervals``
            the reported intervals [s] (n,), ``result`` the optimizer's own result with
            ``history_best`` per generation).
        table: One row per trial (:func:`trials_table`; ``tables()["trials"]``).
        best: The best GA-side trial; ``best.feasible.intervals`` [s] (n,) is
            ``best_intervals.csv`` and what :func:`compute_transport` takes as ``intervals``.
        motion: Both arms along the best trajectory (:func:`arm_motion`): ``(t [s] (m,),
            left, right)``, each arm ``(q [rad], dq [rad/s], ddq [rad/s²])`` of shape (m, 7).
        toppra: Time-optimal bound (``duration_s`` [s]), or ``None``.
        summary: The ``summary.json`` content.
        peers: The peers' table (:func:`~dualarm_cli.stages.optimize.peers.peers_table`;
            ``tables()["peers"]``).
        front: The time–jerk front and the peer table of trajectories
            (``references.front``; ``tables()["front"]``, ``["peer_trajectories"]``), or
            ``None``.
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
    peers: pd.DataFrame
    front: Any = None

    def tables(self) -> dict[str, pd.DataFrame]:
        """The stage's tables by file name, equal to the CSVs it writes (10 significant
        digits there): ``trials``, ``history``, the paper's ``table1``/``table2`` beside
        ours, ``best_intervals`` (``index,interval_s``), ``trial_intervals`` and the
        references' ``<algorithm>_intervals`` (docs/optimize.md)."""
        from dualarm_cli.stages.optimize.outputs import result_tables

        return result_tables(self)

    def figures(self) -> dict:
        """Figure 5 or 6 (fitness per generation) and Figure 7 (a)–(c) as matplotlib
        figures by file name, nothing written (close them with ``plt.close``)."""
        from dualarm_cli.stages.optimize.outputs import result_figures

        return result_figures(self)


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
    budget = None
    if cfg.references.peers.methods:  # after the runs: a matched budget is what they spent
        budget = peer_budget(cfg, _runs(cfg), outcomes)
        outcomes += run_trials(
            peer_tasks(cfg, waypoints, budget.evaluations),
            cfg.experiment.jobs,
            progress=progress,
            cache=cache,
            scheduler=scheduler,
        )
    toppra = bound[0] if bound else None
    table = trials_table(outcomes)
    ga = [o for o in outcomes if not is_side(o.label)]
    best = min(ga or outcomes, key=lambda o: o.parts.total)
    motion = arm_motion(cfg, waypoints, best.feasible.intervals)
    summary = summarize(cfg, outcomes, table, best, motion, fitness, toppra)
    peers = peers_table(cfg, table, budget)
    summary["peers"] = peers_summary(peers, budget)
    res = OptimizeResult(
        cfg, waypoints, fitness, outcomes, table, best, motion, toppra, summary, peers
    )
    return with_front(res) if cfg.references.front else res


def n_tasks(cfg: OptimizeStageConfig) -> int:
    """How many trials :func:`compute_optimize` runs (for a progress bar)."""
    return len(build_tasks(cfg, np.zeros((3, 7)))) + n_peer_tasks(cfg)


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
    from dualarm_cli.stages.optimize.outputs import write_outputs

    with open_run(out_dir, "optimize", cfg, cfg.seed) as run:
        write_outputs(run, res)
    return res.summary
