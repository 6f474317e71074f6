"""The ``control`` stage: barrier PD vs PD vs computed torque on one iiwa 14 (paper §4, §6).

Runs every configured controller variant on the same MuJoCo scene tracking ``θd = sin t``
with the §6 bounds, then the robustness cases (external disturbance, unknown payloads,
sensor noise) for the listed runs, and writes Figure 8, the tracking and robustness
tables, the sampled-loop stability scan, the gravity check, the time series and a summary
(:mod:`.control_outputs`). The runs are independent and may run in worker processes
(:func:`run_cases`, :mod:`dualarm_cli.runtime.pool`) with the same results.
A run that blows up is recorded with its partial log; if it was a ``required`` nominal
run, the stage then fails with :class:`~dualarm_cli.errors.SimulationError` (exit 2) after
writing everything, so the log survives beside the figures.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig, RunConfig
from dualarm_cli.control import JointController, PDGains, sinusoid_reference
from dualarm_cli.control.blf_pd import barrier_rate
from dualarm_cli.control.metrics import tracking_metrics
from dualarm_cli.errors import SimulationError
from dualarm_cli.robot.model import NQ, Arm, resolve_model_file
from dualarm_cli.runtime.cache import CacheKey, ResultCache, file_digest, make_key
from dualarm_cli.runtime.io import open_run
from dualarm_cli.runtime.parallel import check_scheduler
from dualarm_cli.runtime.pool import default_jobs, map_shared
from dualarm_cli.runtime.progress import progress_bar
from dualarm_cli.sim import (
    BlowUpError,
    Payload,
    SimSettings,
    SlotTask,
    arm_slot,
    build_model,
    joint_disturbance,
    sensor_noise,
    set_armature,
    simulate,
)
from dualarm_cli.sim.plant_mismatch import DelayedController, perturb_plant
from dualarm_cli.stages import controllers
from dualarm_cli.stages.control.outputs import write_outputs
from dualarm_cli.stages.control.types import Case, ControlResult, ControlSetup, RunOutcome

__all__ = [
    "Case",
    "ControlResult",
    "ControlSetup",
    "RunOutcome",
    "build_controller",
    "compute_control",
    "prepare",
    "run_case",
    "run_cases",
    "run_from_cli",
    "write_outputs",
]


log = logging.getLogger(__name__)


def blf_linear_gains(setup: ControlSetup) -> PDGains:
    """The barrier PD's linear part as a PD: ``K_p = K_f k2 (k1 + s̄)``, ``K_d = K_f k2``.

    ``s̄`` is the time average of ``s`` over the run; the barrier term A and the adaptive
    term v̂ are left out, so a run with these gains shows what those two terms add.
    """
    g, b = setup.cfg.controllers.blf.to_gains(), setup.bounds
    s_mean = barrier_rate(b.ka, b.kb, b.dka, b.dkb, g.beta).mean(axis=0)
    return PDGains(g.kf * g.k2 * (g.k1 + s_mean), g.kf * g.k2, np.full(NQ, np.nan))


def prepare(cfg: ControlStageConfig) -> ControlSetup:
    """Builds the shared pieces; the noise is drawn once from ``cfg.seed`` for every run."""
    sim = cfg.simulation
    dt = sim.substeps * sim.timestep_s
    n = max(1, round(sim.duration_s / dt))
    arm = Arm(cfg.robot.model_file)
    r = cfg.reference
    reference = sinusoid_reference(
        dt * np.arange(n), NQ, r.amplitude_rad, r.frequency_rad_s, r.offset_rad, r.phase_rad
    )
    bounds = cfg.bounds.to_bounds().error_bounds(reference)
    pd_gains = controllers.tuned_pd_gains(
        cfg.controllers.pd, arm, controllers.design_samples(reference)
    )
    rb = cfg.robustness
    noise = sensor_noise(
        np.random.default_rng(cfg.seed), n, NQ, rb.noise.q_std_rad, rb.noise.dq_std_rad_s
    )
    d = rb.disturbance
    disturbance = joint_disturbance(
        reference.t, d.sine_amplitude_nm, d.sine_frequency_rad_s, d.step_nm, d.step_time_s
    )
    settings = SimSettings(n, dt, sim.substeps, sim.joint_limit_margin_rad)
    return ControlSetup(cfg, arm, settings, reference, bounds, pd_gains, noise, disturbance)


def build_controller(setup: ControlSetup, run: RunConfig) -> JointController:
    """The controller of one run, built-in or plug-in, through the one factory."""
    gains = setup.pd_gains if run.pd_gains == "tuned" else blf_linear_gains(setup)
    context = controllers.make_context(
        run,
        setup.cfg.controllers,
        (setup.arm,),
        setup.arm,
        setup.reference,
        setup.bounds,
        setup.settings.control_dt_s,
        gains,
    )
    return controllers.build_controller(run, context)


def run_case(setup: ControlSetup, run: RunConfig, case: Case) -> RunOutcome:
    """Simulates one run under one case; a blow-up is returned as a failed outcome."""
    cfg, ref = setup.cfg, setup.reference
    pl = cfg.robustness.payload
    payloads = (
        [Payload(pl.body, case.payload_kg, tuple(pl.com_in_body_m), pl.radius_m)]
        if case.payload_kg > 0
        else []
    )
    model = build_model(cfg.robot.model_file, payloads, cfg.simulation.timestep_s)
    slot = arm_slot(model)
    if cfg.simulation.armature_kgm2 is not None:
        set_armature(model, slot, cfg.simulation.armature_kgm2)
    dq0 = ref.dq[0] if cfg.simulation.initial_state == "on_reference" else np.zeros(NQ)
    ctrl = build_controller(setup, run)
    if case.mismatch:  # the plant changes, the controller keeps the nominal model
        mismatch = mismatch_cases(cfg)[case.mismatch]
        perturb_plant(model, [slot], mismatch)
        if mismatch.delay_steps:
            ctrl = DelayedController(ctrl, mismatch.delay_steps)
    task = SlotTask(
        slot,
        ctrl,
        ref,
        setup.bounds,
        disturbance=setup.disturbance if case.disturbance else None,
        noise=setup.noise if case.noise else None,
        q0=ref.q[0],
        dq0=dq0,
        name=run.name,
    )
    failure, kind, t_fail, joint = "", "", float("nan"), 0
    try:
        result = simulate(model, [task], setup.settings)
    except BlowUpError as exc:
        result, failure, kind, t_fail, joint = exc.result, str(exc), exc.kind, exc.time_s, exc.joint
    log = result.logs[0]
    metrics = tracking_metrics(log.q, log.dq, log.tau_cmd, log.tau_max, ref, setup.bounds)
    return RunOutcome(
        case.name, run.name, log, metrics, failure, kind, t_fail, joint, result.real_time_factor
    )


def robustness_cases(cfg: ControlStageConfig) -> list[Case]:
    cases = [Case("disturbance", disturbance=True)]
    cases += [
        Case(f"payload_{m:g}kg", payload_kg=m) for m in cfg.robustness.payload.masses_kg if m > 0
    ]
    cases.append(Case("sensor_noise", noise=True))
    return cases


def mismatch_cases(cfg: ControlStageConfig) -> dict:
    """The plant-mismatch cases this stage runs, by name: all but those that change only
    the torque sensor (no controller here reads torques; the lift's weighing does)."""
    mm = cfg.robustness.mismatch
    cases = [c.to_mismatch() for c in mm.cases] if mm.enabled else []
    return {
        m.name: m
        for m in cases
        if m.link_mass_scale != 1.0 or any(m.coulomb_nm) or any(m.viscous_nms_rad) or m.delay_steps
    }


def mismatch_items(cfg: ControlStageConfig) -> list[tuple[RunConfig, Case]]:
    """(run, case) of every plant-mismatch case for ``robustness.mismatch.runs``."""
    if not cfg.robustness.enabled:
        return []
    by_name = {r.name: r for r in cfg.all_runs}
    return [
        (by_name[name], Case(f"plant_{case}", mismatch=case))
        for case in mismatch_cases(cfg)
        for name in cfg.robustness.mismatch.runs
    ]


#: Config fields that choose or label runs but do not change any one simulation.
NOT_IN_KEY = {"runs", "extra_runs", "baseline_run", "proposed_run", "model_based_run"}
#: The module whose imports within the package are the code a simulation runs (cache key).
RUN_MODULE = "dualarm_cli.stages.control.run"


def run_key(cfg: ControlStageConfig, run: RunConfig, case: Case) -> CacheKey:
    """Cache key of one simulation: the config it reads, the run, the case and the seed."""
    config = cfg.model_dump(mode="json", exclude=NOT_IN_KEY)
    rb = config["robustness"]
    del rb["runs"], rb["enabled"], rb["include_extra_runs"], rb["payload"]["masses_kg"]
    del rb["mismatch"]["runs"], rb["mismatch"]["enabled"]
    task = {
        "config": config,
        "run": run.model_dump(mode="json", exclude={"label", "required"}),
        "case": case._asdict(),
        "model_file": file_digest(resolve_model_file(cfg.robot.model_file)),
    }
    sources = (RUN_MODULE, *controllers.controller_modules([run]))
    return make_key("control.run", task, cfg.seed, sources)


def _run_item(setup: ControlSetup, item: tuple[RunConfig, Case]) -> RunOutcome:
    """One (run, case) item of :func:`run_cases` (module level: workers receive it)."""
    return run_case(setup, *item)


def outcome_problem(outcome: RunOutcome) -> str | None:
    """Why a cached run does not hold a consistent log (shapes per joint), or ``None``.

    The log holds n steps of the arm's 7 joints: ``t`` (n,), ``q``, ``dq``, ``tau_cmd``
    (n, 7), ``tau_max`` and every per-joint metric (7,).
    """
    log_ = outcome.log
    n = log_.t.shape[0] if log_.t.ndim == 1 else -1
    shapes = {"t": (log_.t, (n,)), "tau_max": (log_.tau_max, (NQ,))}
    shapes |= {k: (getattr(log_, k), (n, NQ)) for k in ("q", "dq", "tau_cmd")}
    for name, value in outcome.metrics._asdict().items():
        if isinstance(value, np.ndarray):
            shapes[f"metrics.{name}"] = (value, (NQ,))
    for name, (x, shape) in shapes.items():
        if n < 0 or x.shape != shape or x.dtype.kind != "f":
            return f"{name} has shape {x.shape}; expected {shape} of floats"
    return None


def run_cases(
    setup: ControlSetup,
    items: list[tuple[RunConfig, Case]],
    cache: ResultCache | None = None,
    jobs: int = 1,
    progress=None,
    scheduler: str | None = None,
) -> list[RunOutcome]:
    """Every (run, case) simulated, in ``jobs`` processes or on the Dask cluster at
    ``scheduler``; outcomes in item order.

    Each item done before with the same config is loaded from ``cache``, and each new one
    is stored as soon as it finishes. The runs are independent (each builds its own scene
    and controller from ``setup``), so the outcomes do not depend on ``jobs``.
    """
    advance = progress or (lambda: None)
    use_cache = cache is not None and cache.enabled
    keys = [run_key(setup.cfg, run, case) for run, case in items] if use_cache else []
    out: list[RunOutcome | None] = [None] * len(items)
    for i, key in enumerate(keys):
        hit = cache.load(key, RunOutcome, outcome_problem)
        if hit is not None:
            out[i] = hit._replace(run=items[i][0].name)
            advance()
    todo = [i for i, o in enumerate(out) if o is None]

    def finished(j: int, outcome: RunOutcome) -> None:
        out[todo[j]] = outcome
        if use_cache:
            cache.store(keys[todo[j]], outcome)
        advance()

    map_shared(_run_item, setup, [items[i] for i in todo], jobs, finished, scheduler)
    return out  # type: ignore[return-value]


def warn_meaningless(cfg: ControlStageConfig) -> list[str]:
    """One warning line per setting that makes part of the experiment meaningless."""
    rb, end = cfg.robustness, cfg.simulation.duration_s
    out = []
    if rb.enabled and any(rb.disturbance.step_nm) and rb.disturbance.step_time_s >= end:
        out.append(
            f"robustness.disturbance.step_time_s = {rb.disturbance.step_time_s:g} s is not "
            f"before the end of the run (simulation.duration_s = {end:g} s): the disturbance "
            "case runs without its step"
        )
    for line in out:
        log.warning(line)
    return out


def compute_control(
    cfg: ControlStageConfig,
    progress=None,
    cache: ResultCache | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
) -> ControlResult:
    """Every nominal run, then every robustness case of the listed runs (no output files).

    With a ``cache``, each simulation done before with the same config is loaded, and each
    new one is stored as soon as it finishes. ``jobs``: worker processes for the
    simulations (:func:`run_cases`), or ``scheduler``: the address of a Dask cluster to
    run them on; the result depends on neither.
    """
    controllers.resolve_controllers(cfg.all_runs)  # a bad plug-in fails before any work
    warn_meaningless(cfg)
    setup = prepare(cfg)
    for run in cfg.all_runs:  # plug-ins are probed (torque shape) before any simulation
        if not run.is_builtin:
            build_controller(setup, run)
    items = [(run, Case("nominal")) for run in cfg.all_runs]
    if cfg.robustness.enabled:
        by_name = {r.name: r for r in cfg.all_runs}
        items += [
            (by_name[name], case) for case in robustness_cases(cfg) for name in cfg.robustness_runs
        ]
        items += mismatch_items(cfg)
    outs = run_cases(setup, items, cache, jobs, progress, scheduler)
    nominal = {run.name: o for run, o in zip(cfg.all_runs, outs, strict=False)}
    return ControlResult(setup, nominal, outs[len(cfg.all_runs) :])


def n_runs(cfg: ControlStageConfig) -> int:
    extra = len(robustness_cases(cfg)) * len(cfg.robustness_runs) if cfg.robustness.enabled else 0
    return len(cfg.all_runs) + extra + len(mismatch_items(cfg))


def run_from_cli(
    config_path: Path,
    overrides: list[str],
    out: Path,
    quiet: bool,
    cache: bool = True,
    jobs: int | None = None,
    scheduler: str | None = None,
) -> dict:
    """Loads the config, runs every controller, writes ``results/control`` atomically.

    ``jobs``: worker processes for the simulations and the figures; default
    :func:`~dualarm_cli.runtime.pool.default_jobs` (``$DUALARM_SIM_JOBS`` or the cores).
    ``scheduler``: a Dask scheduler's address; the simulations run on its workers (the
    figures still in ``jobs`` local processes).
    """
    if scheduler:
        check_scheduler(scheduler)
    cfg = load_config(ControlStageConfig, config_path, overrides)
    jobs = default_jobs() if jobs is None else jobs
    with progress_bar("control: closed-loop runs", n_runs(cfg), quiet) as advance:
        res = compute_control(cfg, advance, ResultCache.from_env(cache), jobs, scheduler)
    with open_run(out, "control", cfg, cfg.seed) as run_dir:
        summary = write_outputs(run_dir, res, jobs)
        failed = [
            o
            for name, o in res.nominal.items()
            if not o.completed and next(r for r in cfg.all_runs if r.name == name).required
        ]
        if failed:
            first = failed[0]
            raise SimulationError(
                f"required run {first.run!r} blew up: {first.failure}", first.failure_time_s
            )
    return summary
