"""The ``control`` stage: barrier PD vs PD vs computed torque on one iiwa 14 (paper §4, §6).

Runs every configured controller variant on the same MuJoCo scene tracking ``θd = sin t``
with the §6 bounds, then the robustness cases (external disturbance, unknown payloads,
sensor noise) for the listed runs, and writes Figure 8, the tracking and robustness
tables, the sampled-loop stability scan, the gravity check, the time series and a summary.
A run that blows up is recorded with its partial log; if it was a ``required`` nominal
run, the stage then fails with :class:`~dualarm_cli.errors.SimulationError` (exit 2) after
writing everything, so the log survives beside the figures.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from dualarm_cli.cache import CacheKey, ResultCache, file_digest, make_key
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig, RunConfig
from dualarm_cli.control import JointController, PDGains, sinusoid_reference
from dualarm_cli.control.blf_pd import barrier_rate
from dualarm_cli.control.metrics import errors, tracking_metrics
from dualarm_cli.errors import SimulationError
from dualarm_cli.io import TIMING_KEYS, markdown_table, open_run
from dualarm_cli.pipeline import control_tables as tables
from dualarm_cli.pipeline import controllers
from dualarm_cli.pipeline.control_types import Case, ControlResult, ControlSetup, RunOutcome
from dualarm_cli.pipeline.outcome import label_stopped
from dualarm_cli.report.progress import progress_bar
from dualarm_cli.robot.model import NQ, Arm, resolve_model_file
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

__all__ = [
    "Case",
    "ControlResult",
    "ControlSetup",
    "RunOutcome",
    "build_controller",
    "compute_control",
    "prepare",
    "run_case",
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
    task = SlotTask(
        slot,
        build_controller(setup, run),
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


#: Config fields that choose or label runs but do not change any one simulation.
NOT_IN_KEY = {"runs", "baseline_run", "proposed_run", "model_based_run"}
#: The module whose imports within the package are the code a simulation runs (cache key).
RUN_MODULE = "dualarm_cli.pipeline.control"


def run_key(cfg: ControlStageConfig, run: RunConfig, case: Case) -> CacheKey:
    """Cache key of one simulation: the config it reads, the run, the case and the seed."""
    config = cfg.model_dump(mode="json", exclude=NOT_IN_KEY)
    rb = config["robustness"]
    del rb["runs"], rb["enabled"], rb["payload"]["masses_kg"]
    task = {
        "config": config,
        "run": run.model_dump(mode="json", exclude={"label", "required"}),
        "case": case._asdict(),
        "model_file": file_digest(resolve_model_file(cfg.robot.model_file)),
    }
    sources = (RUN_MODULE, *controllers.controller_modules([run]))
    return make_key("control.run", task, cfg.seed, sources)


def cached_run_case(
    setup: ControlSetup, run: RunConfig, case: Case, cache: ResultCache | None
) -> RunOutcome:
    """:func:`run_case`, loaded from the cache when done before and stored when new."""
    if cache is None or not cache.enabled:
        return run_case(setup, run, case)
    key = run_key(setup.cfg, run, case)
    hit = cache.load(key, RunOutcome)
    if hit is not None:
        return hit._replace(run=run.name)
    out = run_case(setup, run, case)
    cache.store(key, out)
    return out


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
    cfg: ControlStageConfig, progress=None, cache: ResultCache | None = None
) -> ControlResult:
    """Every nominal run, then every robustness case of the listed runs (no output files).

    With a ``cache``, each simulation done before with the same config is loaded, and each
    new one is stored as soon as it finishes (issue 6 item 5).
    """
    controllers.resolve_controllers(cfg.runs)  # a bad plug-in fails before any work
    warn_meaningless(cfg)
    setup = prepare(cfg)
    for run in cfg.runs:  # plug-ins are probed (torque shape) before any simulation
        if not run.is_builtin:
            build_controller(setup, run)
    advance = progress or (lambda: None)
    nominal = {}
    for run in cfg.runs:
        nominal[run.name] = cached_run_case(setup, run, Case("nominal"), cache)
        advance()
    robust = []
    if cfg.robustness.enabled:
        by_name = {r.name: r for r in cfg.runs}
        for case in robustness_cases(cfg):
            for name in cfg.robustness.runs:
                robust.append(cached_run_case(setup, by_name[name], case, cache))
                advance()
    return ControlResult(setup, nominal, robust)


def n_runs(cfg: ControlStageConfig) -> int:
    extra = len(robustness_cases(cfg)) * len(cfg.robustness.runs) if cfg.robustness.enabled else 0
    return len(cfg.runs) + extra


#: Columns of a stopped run that hold values measured only up to the stop (issue 12 item 4).
UNTIL_STOP = ("max_abs_e1_rad", "rms_e1_rad", "max_abs_e2_rad_s", "min_barrier_margin_rad")


def _write_labelled(run_dir, name: str, df) -> None:
    """The CSV as measured (with its ``outcome`` column); the markdown names every stop."""
    run_dir.write_table(name, df, markdown=False)
    shown = df.drop(columns=[c for c in df.columns if c in TIMING_KEYS])  # timings.csv has them
    run_dir.write_text(f"{name}.md", markdown_table(label_stopped(shown, UNTIL_STOP), ".4g"))


def write_outputs(run_dir, res: ControlResult) -> dict:
    """Tables, figures, time series and summary into an open run folder."""
    from dualarm_cli.report import control_figures as figs

    setup, cfg = res.setup, res.setup.cfg
    labels = {r.name: r.label or r.name for r in cfg.runs}
    _write_labelled(run_dir, "tracking", tables.tracking_table(res, labels))
    run_dir.write_table(
        "tracking_per_joint", tables.per_joint_table(res.nominal.values()), markdown=False
    )
    if res.robustness:
        rows = list(res.nominal[n] for n in cfg.robustness.runs) + res.robustness
        _write_labelled(run_dir, "robustness", tables.robustness_table(rows))
    gains = cfg.controllers.blf.to_gains()
    run_dir.write_table("stability", tables.stability_table(setup, gains), floatfmt=".4g")
    run_dir.write_table("gravity", tables.gravity_table(setup, gains, res.nominal), floatfmt=".4g")
    every = cfg.simulation.log_every
    for out in list(res.nominal.values()) + res.robustness:
        run_dir.write_table(
            f"timeseries/{out.case}/{out.run}",
            tables.timeseries(out, setup.reference, every),
            markdown=False,
        )

    for name, out in res.nominal.items():  # a figure of a stopped run names the stop
        if not out.completed:
            labels[name] += f" — stopped: {tables.run_outcome(out)}"

    def err(name):
        out = res.nominal[name]
        e1, e2 = errors(out.log.q, out.log.dq, setup.reference)
        return out.log.t, e1, e2

    run_dir.save_figure(
        "figure_8",
        figs.figure_8(
            err(cfg.baseline_run),
            err(cfg.proposed_run),
            labels[cfg.baseline_run],
            labels[cfg.proposed_run],
        ),
    )
    if cfg.model_based_run is not None:
        run_dir.save_figure(
            "figure_8_computed_torque",
            figs.error_pair(err(cfg.model_based_run), labels[cfg.model_based_run], "(e)", "(f)"),
        )
    in_fig_8 = {cfg.baseline_run, cfg.proposed_run, cfg.model_based_run}
    for name, out in res.nominal.items():
        if name not in in_fig_8 and len(out.log.t) > 1:
            run_dir.save_figure(
                f"figure_errors_{name}", figs.error_pair(err(name), labels[name], "", "")
            )
    t, e1, _ = err(cfg.proposed_run)
    run_dir.save_figure(
        "figure_barrier", figs.barrier_figure(t, e1, setup.bounds, labels[cfg.proposed_run])
    )
    blf_runs = [r.name for r in cfg.runs if r.controller == "blf"]
    run_dir.save_figure(
        "figure_gravity",
        figs.gravity_figure({labels[n]: err(n) for n in blf_runs}, setup.reference.t, setup.bounds),
    )
    if res.robustness:
        run_dir.save_figure(
            "figure_robustness",
            figs.robustness_figure(
                tables.robustness_table(
                    list(res.nominal[n] for n in cfg.robustness.runs) + res.robustness
                )
            ),
        )
    summary = tables.summary(res, labels)
    run_dir.write_json("summary.json", summary)
    return summary


def run_from_cli(
    config_path: Path, overrides: list[str], out: Path, quiet: bool, cache: bool = True
) -> dict:
    """Loads the config, runs every controller, writes ``results/control`` atomically."""
    cfg = load_config(ControlStageConfig, config_path, overrides)
    with progress_bar("control: closed-loop runs", n_runs(cfg), quiet) as advance:
        res = compute_control(cfg, advance, ResultCache.from_env(cache))
    with open_run(out, "control", cfg, cfg.seed) as run_dir:
        summary = write_outputs(run_dir, res)
        failed = [
            o
            for name, o in res.nominal.items()
            if not o.completed and next(r for r in cfg.runs if r.name == name).required
        ]
        if failed:
            first = failed[0]
            raise SimulationError(
                f"required run {first.run!r} blew up: {first.failure}", first.failure_time_s
            )
    return summary
