"""``dualarm reproduce``: the whole paper in one command, under one progress display.

Runs plan (§2) → optimize Tables 1 and 2 (§3, §5.2) → the readings of §3.2–3.3 (a sweep)
→ control (§4, §6) → transport (§6)
from ``experiments/*.yaml`` into a results folder, then writes ``REPORT.md``. A profile
(``experiments/profiles.yaml``) adds ``--set`` overrides per step: ``full`` is the paper's
settings, ``ci`` the same pipeline with smaller settings. Each step publishes its own run
folder atomically, so an interruption leaves every finished stage complete and no
half-written one; finished trials and simulations are cached, so a re-run resumes.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from dualarm_cli.config.profiles import STEPS, load_profile
from dualarm_cli.errors import ConfigError
from dualarm_cli.runtime.io import invocation

log = logging.getLogger(__name__)


def _stage_runner(stage: str) -> Callable[..., dict]:
    from dualarm_cli.stages import plan, sweep
    from dualarm_cli.stages.control import run as control
    from dualarm_cli.stages.optimize import run as optimize
    from dualarm_cli.stages.transport import run as transport

    return {
        "plan": plan.run_from_cli,
        "optimize": optimize.run_from_cli,
        "sweep": sweep.run_from_cli,
        "control": control.run_from_cli,
        "transport": transport.run_from_cli,
    }[stage]


def reproduce(
    results: Path,
    profile: str = "full",
    experiments: Path | None = None,
    quiet: bool = False,
    only: list[str] | None = None,
    allow_reference: bool = False,
) -> dict[str, Any]:
    """Runs every step (or ``only`` those) of ``profile`` into ``results`` and the report.

    ``results`` and every step's folder in it are checked before the first step runs
    (:func:`dualarm_cli.runtime.outdir.check_output_dir`); ``allow_reference`` lets them lie in a
    reference folder.

    Returns:
        Per step, its wall time [s] and headline summary; and the report's path.
    """
    from dualarm_cli.runtime.outdir import allowing_reference

    with allowing_reference(allow_reference):
        return _reproduce(results, profile, experiments, quiet, only)


def _reproduce(
    results: Path, profile: str, experiments: Path | None, quiet: bool, only: list[str] | None
) -> dict[str, Any]:
    from dualarm_cli.report.paper_report import write_report

    if experiments is None:
        from dualarm_cli.config.resources import experiments_dir

        experiments = experiments_dir()
    overrides = load_profile(experiments / "profiles.yaml", profile, results)
    names = [s.name for s in STEPS]
    unknown = [o for o in only or [] if o not in names]
    if unknown:
        raise ConfigError(
            "--only", "", f"unknown step {unknown[0]!r}; steps are: {', '.join(names)}"
        )
    from dualarm_cli.runtime.cache import cache_beside
    from dualarm_cli.runtime.outdir import check_output_dir

    results = check_output_dir(results, "--results", container=True)
    steps = [s for s in STEPS if not only or s.name in only]
    for step in steps:  # each step replaces its folder: all refused before the first runs
        check_output_dir(
            results / step.out,
            f"--results {results}: {step.name}'s folder",
            experiment=experiments / step.experiment,
        )
    done: dict[str, Any] = {"stage": f"reproduce ({profile})"}
    with (
        cache_beside(results),
        Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TextColumn("{task.completed}/{task.total} steps"),
            TimeElapsedColumn(),
            disable=quiet,
        ) as progress,
    ):
        task = progress.add_task("reproduce", total=len(steps) + 1)
        for step in steps:
            progress.update(task, description=f"reproduce: {step.name}")
            start = time.perf_counter()
            step_overrides = overrides.get(step.name, [])
            with invocation(experiments / step.experiment, step_overrides, profile):
                _stage_runner(step.stage)(
                    experiments / step.experiment, step_overrides, results / step.out, True
                )
            done[f"{step.name}_wall_s"] = round(time.perf_counter() - start, 2)
            log.info("%s done in %.1f s", step.name, done[f"{step.name}_wall_s"])
            progress.advance(task)
        progress.update(task, description="reproduce: report")
        results.mkdir(parents=True, exist_ok=True)
        done["report"] = str(write_report(results))
        progress.advance(task)
    return done
