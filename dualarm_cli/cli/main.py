"""The ``dualarm`` command line: parse, load and validate the config, call the library, write.

Every :class:`~dualarm_cli.errors.DualarmError` ends the command with one line on stderr
and exit code 2. Stage logic lives in :mod:`dualarm_cli.stages`; this module only wires
options to it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from dualarm_cli.cli import compare as cli_compare
from dualarm_cli.cli import config as cli_config
from dualarm_cli.cli.guard import State, out_console, run_guarded
from dualarm_cli.cli.options import (
    AllowReferenceOpt,
    ConfigOpt,
    JobsOpt,
    NoCacheOpt,
    OutOpt,
    QuietOpt,
    SchedulerOpt,
    SetOpt,
    SimJobsOpt,
)

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Reproduce dual-arm coordinated transport (plan, optimize, control, transport).",
)


@app.callback()
def main_options(
    debug: Annotated[
        bool,
        typer.Option(
            "--debug",
            help="After a plugin's one-line error, also print the plugin's own traceback "
            "(default: off).",
        ),
    ] = False,
) -> None:
    """Options of every command (before the command's name: dualarm --debug optimize …)."""
    State.debug = debug


def _out(out: Path | None, default: str | None) -> Path | None:
    """The output folder: ``--out`` or the stage's default (checked in :func:`_stage`).

    ``default=None``: the stage derives it from its config (optimize: one folder per
    experiment) and checks it itself before any work.
    """
    return out if out is not None else (Path(default) if default is not None else None)


def _config_path(config: Path | None, stage: str) -> Path:
    from dualarm_cli.config.resources import experiment_path, resolve_experiment

    return resolve_experiment(config) if config is not None else experiment_path(stage)


def _stage(
    run: Callable[..., dict],
    stage: str,
    config: Path | None,
    set_,
    allow_reference: bool,
    out: Path | None,
    *args,
    **kwargs,
):
    """Calls a stage's ``run_from_cli`` with the run's provenance recorded (io.invocation).

    The output folder is checked first, before any work, once the experiment file is known
    (a folder holding it is refused).
    """
    from dualarm_cli.runtime.io import invocation
    from dualarm_cli.runtime.outdir import allowing_reference, check_output_dir

    path = _config_path(config, stage)
    with invocation(path, list(set_ or [])) as written, allowing_reference(allow_reference):
        out = check_output_dir(out) if out is not None else None
        summary = run(path, list(set_ or []), out, *args, **kwargs)
    return {**(summary or {}), "_written": list(written)}


def _run_stage(
    module: str,
    stage: str,
    args: tuple,
    default_out: str | None,
    cache: bool | None = None,
    **options,
) -> None:
    """One stage command: the stage module's ``run_from_cli`` under the guard (one-line
    errors, exit 2). ``args``: the options every stage takes, ``(config, set_, out, quiet,
    allow_reference)``; ``cache=None`` for a stage without a result cache."""
    import importlib

    config, set_, out, quiet, allow_reference = args
    run = importlib.import_module(module).run_from_cli
    kwargs = options if cache is None else {**options, "cache": cache}
    run_guarded(
        lambda: _stage(
            run, stage, config, set_, allow_reference, _out(out, default_out), quiet, **kwargs
        ),
        quiet,
        cache=cache is not False,
    )


@app.command()
def plan(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    out: OutOpt = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
) -> None:
    """Master path, IK of both arms, slave velocities/accelerations (paper §2, §5.1)."""
    _run_stage(
        "dualarm_cli.stages.plan",
        "plan",
        (config, set_, out, quiet, allow_reference),
        "results/plan",
    )


@app.command()
def optimize(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    out: OutOpt = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
    algorithm: Annotated[
        str | None,
        typer.Option(
            help="Sets optimizer.algorithm (default: the config's; improved): sga | esga | "
            "improved | gradient | cma, an entry point of dualarm.optimizers, or "
            "module:attribute (a plugin). Runs it alone (no table)."
        ),
    ] = None,
    scheme: Annotated[
        int | None,
        typer.Option(
            help="Sets optimizer.scheme (default: the config's; 1): the feature-selection "
            "scheme of eq (13), 1, 2 or 3; runs the improved algorithm alone."
        ),
    ] = None,
    trials: Annotated[
        int | None,
        typer.Option(
            help="Sets experiment.trials (default: the config's): independent trials per run; "
            "a deterministic method (gradient) runs once."
        ),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option(help="Sets seed (default: the config's; 0): root of every trial's seed."),
    ] = None,
    jobs: JobsOpt = None,
    scheduler: SchedulerOpt = None,
    no_cache: NoCacheOpt = False,
) -> None:
    """GA optimization of the 50 time intervals (paper §3, §5.2): Tables 1–2, Figures 5–7."""
    _run_stage(
        "dualarm_cli.stages.optimize.run",
        "optimize",
        (config, set_, out, quiet, allow_reference),
        None,  # one folder per experiment, derived from the config by the stage
        cache=not no_cache,
        algorithm=algorithm,
        scheme=scheme,
        trials=trials,
        seed=seed,
        jobs=jobs,
        scheduler=scheduler,
    )


@app.command()
def sweep(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    out: OutOpt = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
    jobs: JobsOpt = None,
    scheduler: SchedulerOpt = None,
    no_cache: NoCacheOpt = False,
) -> None:
    """A grid of optimize runs (seeds × schemes × weights or limits) into one tidy table."""
    _run_stage(
        "dualarm_cli.stages.sweep",
        "sweep",
        (config, set_, out, quiet, allow_reference),
        "results/sweep",
        cache=not no_cache,
        jobs=jobs,
        scheduler=scheduler,
    )


@app.command()
def control(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    out: OutOpt = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
    jobs: SimJobsOpt = None,
    scheduler: SchedulerOpt = None,
    no_cache: NoCacheOpt = False,
) -> None:
    """Single-arm barrier-Lyapunov PD versus PD and computed torque in MuJoCo (paper §4, §6)."""
    _run_stage(
        "dualarm_cli.stages.control.run",
        "control",
        (config, set_, out, quiet, allow_reference),
        "results/control",
        cache=not no_cache,
        jobs=jobs,
        scheduler=scheduler,
    )


@app.command()
def transport(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    out: OutOpt = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
    jobs: SimJobsOpt = None,
    scheduler: SchedulerOpt = None,
    no_cache: NoCacheOpt = False,
) -> None:
    """The 10 kg dual-arm lift in MuJoCo (paper §4.3, §6): Figures 9–10 and a table."""
    _run_stage(
        "dualarm_cli.stages.transport.run",
        "transport",
        (config, set_, out, quiet, allow_reference),
        "results/transport",
        cache=not no_cache,
        jobs=jobs,
        scheduler=scheduler,
    )


# compare and calibrate live in cli/compare.py (this module only registers them, here: the
# order of --help)
app.command()(cli_compare.compare)
app.command()(cli_compare.calibrate)


@app.command()
def reproduce(
    profile: Annotated[
        str, typer.Option(help="Profile in experiments/profiles.yaml: full | ci.")
    ] = "full",
    results: Annotated[Path, typer.Option("--results", help="Results folder.")] = Path("results"),
    experiments: Annotated[
        Path | None,
        typer.Option(
            "--experiments", help="Folder of the experiment files (default: the package's)."
        ),
    ] = None,
    only: Annotated[
        list[str] | None, typer.Option(help="Run only these steps (repeatable).")
    ] = None,
    quiet: QuietOpt = False,
    allow_reference: AllowReferenceOpt = False,
    jobs: Annotated[
        int | None,
        typer.Option(
            help="Local worker processes of every step (default: each step's own: "
            "experiment.jobs for the optimizer steps, $DUALARM_SIM_JOBS or the cores for "
            "the simulations)."
        ),
    ] = None,
    scheduler: SchedulerOpt = None,
) -> None:
    """The whole paper: plan, Tables 1–2, control, transport, then REPORT.md (one display)."""
    from dualarm_cli.stages.reproduce import reproduce as run

    run_guarded(
        lambda: run(results, profile, experiments, quiet, only, allow_reference, jobs, scheduler),
        quiet,
        results=results,
    )


@app.command()
def report(
    results: Annotated[
        Path, typer.Option("--results", help="Results folder holding the stages' outputs.")
    ] = Path("results"),
    quiet: QuietOpt = False,
) -> None:
    """Writes RESULTS/REPORT.md: every table and figure of the paper beside ours."""
    from dualarm_cli.report.paper_report import write_report

    def _run() -> None:
        path = write_report(results)
        if not quiet:
            out_console.print(f"wrote {path}", markup=False, highlight=False)

    run_guarded(_run, quiet)


app.add_typer(cli_config.config_app, name="config")


def main() -> None:  # pragma: no cover - console entry for python -m
    app(prog_name="dualarm")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
