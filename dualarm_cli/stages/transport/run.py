"""The ``transport`` stage: the 10 kg coordinated lift in MuJoCo (paper §4.3, §6).

The master (left) arm follows the optimized master trajectory — the time intervals of
``optimize``'s best result, or optimized on the spot from the config's seed — and the
slave (right) the trajectory derived from it through the fixed grasp (exact twist map by
default, the paper's differential method selectable), between a 4 s hold before and a 4 s
hold after (the paper's timeline). Every configured run (controller × box model) is
simulated on a fresh scene; the stage writes Figure 9 (rendered frames) and an animation,
Figure 10 (a)–(g), the error/torque/box table with the paper's claims beside ours, the
claims table, time series and ``summary.json`` (:mod:`.transport_outputs`). The runs share
the reference and may run in worker processes (:mod:`dualarm_cli.runtime.pool`) with the same
results. Without GL every output but the frames and the animation is written and one
warning says why. A required run that blows up fails the stage (exit 2) after everything
is written.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from dualarm_cli.config.base import load_config
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.config.transport import TransportRunConfig, TransportStageConfig
from dualarm_cli.control import JointReference
from dualarm_cli.errors import ConfigError, DualarmError, SimulationError
from dualarm_cli.planning.timeline import dual_reference
from dualarm_cli.robot.dual import DualArm, build_dual_arm
from dualarm_cli.runtime.cache import ResultCache
from dualarm_cli.runtime.io import open_run
from dualarm_cli.runtime.parallel import check_scheduler
from dualarm_cli.runtime.pool import default_jobs, map_shared
from dualarm_cli.runtime.progress import progress_bar
from dualarm_cli.sim import SimSettings
from dualarm_cli.stages import controllers
from dualarm_cli.stages.master_csv import check_master_csv, source_name
from dualarm_cli.stages.transport.cached import load_outcome, run_keys, store_outcome
from dualarm_cli.stages.transport.mismatch import lift_mismatched
from dualarm_cli.stages.transport.outputs import write_outputs
from dualarm_cli.stages.transport.simulate import build_tasks, run_transport, scene_for
from dualarm_cli.stages.transport.trials import lift_over_trials, median_trial
from dualarm_cli.stages.transport.types import (
    MasterTiming,
    RunOutcome,
    TransportResult,
    TransportSetup,
)
from dualarm_cli.trajectory.fitness import make_fitness

__all__ = [
    "MasterTiming",
    "TransportResult",
    "TransportSetup",
    "check_intervals",
    "compute_transport",
    "master_from_csv",
    "master_timing",
    "prepare",
    "read_intervals",
    "run_from_cli",
    "write_outputs",
]

log = logging.getLogger(__name__)


#: Largest intervals CSV read [bytes] and longest motion it may describe [s] (as master_csv).
MAX_INTERVALS_BYTES = 1 << 20
MAX_MOTION_S = 600.0


def read_intervals(path: str, n: int) -> np.ndarray:
    """The ``interval_s`` column of a CSV, checked: n finite values > 0 [s].

    The format is ``optimize``'s ``best_intervals.csv`` (and ``<algorithm>_intervals.csv``):
    a header ``index,interval_s`` then one row per interval of the eq (30) path, ``index``
    0 … n − 1 and ``interval_s`` the interval's duration [s] (other columns are ignored).

    Raises:
        ConfigError: Missing file, missing column, wrong count or a bad value.
    """
    field = "motion.intervals_csv"
    p = Path(path)
    if not p.is_file():
        raise ConfigError(
            path,
            field,
            "file not found (run `dualarm optimize --config table2` in this folder first, "
            "or set it to null to optimize on the spot)",
        )
    if p.stat().st_size > MAX_INTERVALS_BYTES:
        raise ConfigError(path, field, f"larger than {MAX_INTERVALS_BYTES} bytes")
    try:
        df = pd.read_csv(p)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(path, field, f"cannot read CSV: {first}") from None
    if "interval_s" not in df.columns:
        raise ConfigError(path, field, f"no 'interval_s' column; columns are: {list(df.columns)}")
    return check_intervals(pd.to_numeric(df["interval_s"], errors="coerce"), n, path, field)


def check_intervals(x, n: int, name: str = "intervals", field: str = "intervals") -> np.ndarray:
    """``x`` as n finite intervals > 0 [s] (n,) adding up to at most :data:`MAX_MOTION_S`.

    Raises:
        ConfigError: Not one-dimensional, wrong count or a bad value (``name`` and ``field``
            say where they came from).
    """
    try:
        x = np.asarray(x, float)
    except (TypeError, ValueError):
        raise ConfigError(name, field, "expected an array of numbers") from None
    if x.ndim != 1:
        raise ConfigError(name, field, f"expected shape ({n},); got {x.shape}")
    if len(x) != n:
        raise ConfigError(name, field, f"has {len(x)} intervals, the planner has {n} steps")
    if not np.all(np.isfinite(x) & (x > 0)):
        raise ConfigError(name, field, "every interval must be a finite number > 0 s")
    if x.sum() > MAX_MOTION_S:
        raise ConfigError(
            name, field, f"the intervals add up to {x.sum():.4g} s; at most {MAX_MOTION_S:g} s"
        )
    return x


def master_timing(
    cfg: TransportStageConfig,
    waypoints: np.ndarray,
    cache: ResultCache | None = None,
    given: tuple[np.ndarray, str] | None = None,
    scheduler: str | None = None,
) -> MasterTiming:
    """Reads the intervals, or optimizes them on the spot (seed ``cfg.seed``, the best of
    ``motion.optimize_trials`` trials, seeded as ``optimize`` seeds them).

    ``given``: intervals [s] (n,) and a description of where they come from, used instead
    (the lifts over every trial of :mod:`.transport_trials`). ``scheduler``: a Dask
    scheduler's address to run the on-the-spot trials on.
    """
    from dualarm_cli.stages.trials import TrialTask, run_trials, trial_seeds

    fitness = make_fitness(waypoints, cfg.trajectory.to_settings())
    if given is not None:
        x, source = np.asarray(given[0], float), given[1]
    elif cfg.motion.intervals_csv is not None:
        x = read_intervals(cfg.motion.intervals_csv, cfg.planner.n_steps)
        source = f"file {cfg.motion.intervals_csv}"
    else:
        o, n = cfg.optimizer, cfg.motion.optimize_trials
        seeds = trial_seeds(cfg.seed, n)
        settings, fit = o.algorithm_settings(), cfg.trajectory.to_settings()
        bounds, budget = tuple(o.interval_bounds_s), o.evaluation_budget
        tasks = [
            TrialTask(
                "transport", t, o.algorithm, settings, fit, waypoints, seeds[t], bounds, budget
            )
            for t in range(n)
        ]
        outs = run_trials(tasks, cache=cache, scheduler=scheduler)
        best = min(outs, key=lambda out: out.parts.total)
        x = best.feasible.intervals
        how = f" (scheme {o.scheme}, newton {o.newton_mode})" if o.algorithm == "improved" else ""
        source = (
            f"optimized on the spot: {o.algorithm}{how}, seed {cfg.seed}, best of {n} "
            f"trial(s): test {best.trial + 1}"
        )
    scaled = x * cfg.motion.time_scale
    peaks = fitness.peaks(scaled, joints="all")
    return MasterTiming(
        scaled,
        source,
        float(fitness(x)),
        float(peaks.velocity[0]),
        float(peaks.acceleration[0]),
        np.asarray(waypoints, float),
    )


def master_from_csv(
    cfg: TransportStageConfig,
    dual: DualArm,
    master: tuple[np.ndarray, np.ndarray] | None = None,
) -> MasterTiming:
    """The master's own trajectory (``motion.master_csv``, or ``master``: the same samples
    as arrays ``(t [s] (m,), q [rad] (m, 7))``), checked against the start pose, the
    model's joint ranges and the ``trajectory`` limits (:mod:`.master_csv`)."""
    m = cfg.motion
    path = m.master_csv if master is None else master
    limits = dual.left.limits
    samples = check_master_csv(
        path,
        dual.q_left_start,
        limits.q_lower,
        limits.q_upper,
        cfg.trajectory.max_velocity_rad_s,
        cfg.trajectory.max_acceleration_rad_s2,
        m.start_tolerance_rad,
        m.time_scale,
        m.allow_limit_violations,
    )
    for warning in samples.warnings:
        log.warning("%s", warning)
    intervals = np.diff(samples.t_s)
    try:  # eq (9) of the samples as waypoints, before time_scale, as for the intervals
        fitness = float(make_fitness(samples.q_rad, cfg.trajectory)(intervals / m.time_scale))
    except DualarmError:  # no joint moves: eq (9) has nothing to measure
        fitness = float("nan")
    return MasterTiming(
        intervals,
        f"master_csv {source_name(path)} ({len(samples.t_s)} samples)",
        fitness,
        samples.peak_velocity_rad_s,
        samples.peak_acceleration_rad_s2,
        samples.q_rad,
        samples.warnings,
    )


def prepare(
    cfg: TransportStageConfig,
    cache: ResultCache | None = None,
    intervals: np.ndarray | None = None,
    master: tuple[np.ndarray, np.ndarray] | None = None,
    scheduler: str | None = None,
) -> TransportSetup:
    """Plans the master waypoints, fixes their timing (``intervals``, ``master``: as
    :func:`compute_transport`; trials optimized on the spot run on the Dask cluster at
    ``scheduler`` if given), and builds both arms' reference."""
    from dualarm_cli.stages.plan import compute_plan

    if intervals is not None and master is not None:
        raise ConfigError("compute_transport", "intervals", "give intervals or master, not both")
    dual = build_dual_arm(cfg.robot)
    if master is not None or (intervals is None and cfg.motion.master_csv is not None):
        timing = master_from_csv(cfg, dual, master)
    else:
        q_waypoints = compute_plan(
            PlanStageConfig(robot=cfg.robot, planner=cfg.planner), dual
        ).waypoints.q_left
        given = median_trial(cfg) if cfg.motion.lifted_trial == "median" else None
        if intervals is not None:
            given = (check_intervals(intervals, cfg.planner.n_steps), "intervals given")
        timing = master_timing(cfg, q_waypoints, cache, given, scheduler=scheduler)
    return setup_for(cfg, dual, timing)


def setup_for(cfg: TransportStageConfig, dual: DualArm, timing: MasterTiming) -> TransportSetup:
    """Both arms' reference, bounds and simulation settings for a master timing."""
    sim, p = cfg.simulation, cfg.planner
    dt = sim.substeps * sim.timestep_s
    ref = dual_reference(
        dual,
        timing.waypoints,
        timing.intervals_s,
        cfg.motion.hold_before_s,
        cfg.motion.hold_after_s,
        dt,
        p.ik,
        p.slave_method,
        p.dt_velocity_s,
        p.dt_acceleration_s,
    )
    joint_ref = {
        "left": JointReference(ref.t, ref.q_left, ref.dq_left, ref.ddq_left),
        "right": JointReference(ref.t, ref.q_right, ref.dq_right, ref.ddq_right),
    }
    affine = cfg.bounds.to_bounds()
    bounds = {side: affine.error_bounds(r) for side, r in joint_ref.items()}
    settings = SimSettings(len(ref.t), dt, sim.substeps, sim.joint_limit_margin_rad)
    return TransportSetup(cfg, dual, timing, ref, joint_ref, bounds, settings)


def _run_item(setup: TransportSetup, run: TransportRunConfig) -> RunOutcome:
    """One run of :func:`compute_transport` (module level: workers receive it)."""
    return run_transport(setup, run)


def compute_transport(
    cfg: TransportStageConfig | None = None,
    progress=None,
    cache: ResultCache | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    intervals: np.ndarray | None = None,
    master: tuple[np.ndarray, np.ndarray] | None = None,
) -> TransportResult:
    """The reference, then every run (no I/O): the library's transport stage.

    The master's timing is, in this order: ``master``; ``intervals``; the config's
    ``motion.master_csv``; its ``motion.intervals_csv`` (:func:`read_intervals`); else
    optimized on the spot. ``motion.time_scale`` applies to each.

    Args:
        cfg: The stage's config (default: the packaged ``transport`` experiment, whose
            ``motion.intervals_csv`` names ``optimize``'s output in the working folder).
        progress: Called once after the reference and once per run.
        cache: Serves on-the-spot optimization and every lift done before with the same
            config, run and master motion (:mod:`.cached`); each new lift is stored as it
            finishes. ``None``: nothing is read or stored.
        jobs: Worker processes for the runs, which share the reference and are
            independent (each on its own scene), so the result does not depend on it.
        scheduler: The address of a Dask cluster to run them on instead (the same
            result).
        intervals: The master's N time intervals over the eq (30) path [s] (N,), N =
            ``planner.n_steps`` (e.g. ``compute_optimize(...).summary``'s best, or
            ``np.full(50, 0.2)``), instead of ``motion.intervals_csv``.
        master: The master's own joint trajectory sampled in time, ``(t [s] (m,), q
            [rad] (m, 7))``, instead of ``motion.master_csv`` (checked as that file is).

    Returns:
        :class:`~dualarm_cli.stages.transport.types.TransportResult`: the shared setup
        (reference of both arms), every run's logs by name; ``tables()`` and
        ``figures()`` give what the stage writes.

    Raises:
        ConfigError: Bad intervals or samples (one line naming them), both given, or a
            bad plug-in controller.
    """
    if cfg is None:
        from dualarm_cli.config.resources import default_config

        cfg = default_config("transport")
    advance = progress or (lambda: None)
    controllers.resolve_controllers(cfg.all_runs)  # a bad plug-in fails before the reference
    setup = prepare(cfg, cache, intervals, master, scheduler)
    plugins = [run for run in cfg.all_runs if not run.is_builtin]
    if plugins:  # probed (torque shape) on the run's own scene before any simulation
        scene = scene_for(cfg, setup.joint_ref["left"].q[0], setup.joint_ref["right"].q[0])
        for run in plugins:
            build_tasks(setup, run, scene)
    advance()
    runs = list(cfg.all_runs)
    use_cache = cache is not None and cache.enabled
    keys = (
        run_keys(
            cfg, [(setup.timing.intervals_s, r) for r in runs], "transport.run", timing=setup.timing
        )
        if use_cache
        else []
    )
    outs: list[RunOutcome | None] = [None] * len(runs)
    for i, key in enumerate(keys):
        outs[i] = load_outcome(cache, key, runs[i])
    todo = [i for i, o in enumerate(outs) if o is None]
    for _ in range(len(runs) - len(todo)):
        advance()

    def finished(j: int, out: RunOutcome) -> None:
        outs[todo[j]] = out
        if use_cache:
            store_outcome(cache, keys[todo[j]], out)
        advance()

    map_shared(_run_item, setup, [runs[i] for i in todo], jobs, finished, scheduler)
    if len(todo) < len(runs):
        log.info("transport: %d of %d lifts read from the cache", len(runs) - len(todo), len(runs))
    over = (
        lift_over_trials(setup, jobs, cache if use_cache else None, scheduler)
        if cfg.motion.trial_intervals_csv
        else None
    )
    mismatch = (
        lift_mismatched(setup, jobs, cache if use_cache else None, scheduler)
        if cfg.mismatch.enabled
        else None
    )
    outcomes = {run.name: out for run, out in zip(runs, outs, strict=True)}
    return TransportResult(setup, outcomes, over, mismatch)


def run_from_cli(
    config_path: Path,
    overrides: list[str],
    out: Path,
    quiet: bool,
    cache: bool = True,
    jobs: int | None = None,
    scheduler: str | None = None,
) -> dict:
    """Loads the config, runs the lift, writes ``out`` atomically (``cache=False``: trials
    optimized on the spot are neither reused nor stored). ``jobs``: worker processes for
    the runs, the frames and the figures; default
    :func:`~dualarm_cli.runtime.pool.default_jobs` (``$DUALARM_SIM_JOBS`` or the cores).
    ``scheduler``: a Dask scheduler's address; the lifts run on its workers (the frames
    and figures still in ``jobs`` local processes)."""
    if scheduler:
        check_scheduler(scheduler)
    cfg = load_config(TransportStageConfig, config_path, overrides)
    jobs = default_jobs() if jobs is None else jobs
    with progress_bar("transport: reference and runs", len(cfg.all_runs) + 1, quiet) as advance:
        res = compute_transport(cfg, advance, ResultCache.from_env(cache), jobs, scheduler)
    with open_run(out, "transport", cfg, cfg.seed) as run_dir:
        summary = write_outputs(run_dir, res, jobs)
        failed = [o for o in res.outcomes.values() if o.run.required and not o.completed]
        if failed:
            first = failed[0]
            raise SimulationError(
                f"required run {first.run.name!r} blew up: {first.failure}", first.failure_time_s
            )
    return summary
