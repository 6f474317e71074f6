"""``dualarm reproduce``: the whole paper in one command, under one progress display.

Runs plan (§2) → optimize Tables 1 and 2 (§3, §5.2) → the readings of §3.2–3.3 (a sweep)
→ control (§4, §6) → transport (§6)
from ``experiments/*.yaml`` into a results folder, then writes ``REPORT.md``. A profile
(``experiments/profiles.yaml``) adds ``--set`` overrides per step: ``full`` is the paper's
settings, ``ci`` the same pipeline with smaller settings. Each step publishes its own run
folder atomically, so an interruption leaves every finished stage complete and no
half-written one; finished trials and simulations are cached, so a re-run resumes.
``jobs`` and ``scheduler`` go to every step that runs work items (the optimizer trials,
the readings sweep's trials, the control cases and the lifts). The run's wall times
(per step and in total) go to ``<results>/timings.json``, and the summary ends with the
verdicts (:mod:`dualarm_cli.report.verdicts`) counted per claim group.
"""

from __future__ import annotations

import json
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


#: The file of the run's wall times [s], beside REPORT.md in the results folder.
TIMINGS_JSON = "timings.json"
#: The stages whose ``run_from_cli`` takes ``jobs`` and ``scheduler``.
DISTRIBUTED = frozenset({"optimize", "sweep", "control", "transport"})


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
    jobs: int | None = None,
    scheduler: str | None = None,
) -> dict[str, Any]:
    """Runs every step (or ``only`` those) of ``profile`` into ``results`` and the report.

    ``jobs``: local worker processes of every step (``None``: each step's default);
    ``scheduler``: a Dask scheduler's address, on whose workers the steps' work items run.

    ``results`` and every step's folder in it are checked before the first step runs
    (:func:`dualarm_cli.runtime.outdir.check_output_dir`); ``allow_reference`` lets them lie in a
    reference folder.

    Returns:
        Per step, its wall time [s]; the whole run's; the verdicts per claim group; and
        the report's path.
    """
    from dualarm_cli.runtime.outdir import allowing_reference
    from dualarm_cli.runtime.parallel import check_scheduler

    if scheduler:
        check_scheduler(scheduler)
    parallel = {"jobs": jobs, "scheduler": scheduler}
    with allowing_reference(allow_reference):
        return _reproduce(results, profile, experiments, quiet, only, parallel)


def _reproduce(
    results: Path,
    profile: str,
    experiments: Path | None,
    quiet: bool,
    only: list[str] | None,
    parallel: dict[str, Any],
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
    done: dict[str, Any] = {"stage": "reproduce", "profile": profile}
    started = time.perf_counter()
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
            kwargs = parallel if step.stage in DISTRIBUTED else {}
            with invocation(experiments / step.experiment, step_overrides, profile):
                _stage_runner(step.stage)(
                    experiments / step.experiment,
                    step_overrides,
                    results / step.out,
                    True,
                    **kwargs,
                )
            done[f"{step.name}_wall_s"] = round(time.perf_counter() - start, 2)
            log.info("%s done in %.1f s", step.name, done[f"{step.name}_wall_s"])
            progress.advance(task)
        progress.update(task, description="reproduce: report")
        results.mkdir(parents=True, exist_ok=True)
        done["report"] = str(write_report(results))
        progress.advance(task)
    done["total_wall_s"] = round(time.perf_counter() - started, 2)
    _write_timings(results, done, [s.name for s in steps])
    done["verdicts"] = verdict_counts(results)
    return done


def _write_timings(results: Path, done: dict[str, Any], steps: list[str]) -> Path:
    """``<results>/timings.json``: the profile, each step's and the whole run's wall time [s].

    A run resumed from the cache reports the resumed run's time, not the first attempt's.
    """
    from dualarm_cli.runtime.files import atomic_write_text

    doc = {
        "profile": done["profile"],
        "steps_wall_s": {name: done[f"{name}_wall_s"] for name in steps},
        "total_wall_s": done["total_wall_s"],
    }
    path = results / TIMINGS_JSON
    atomic_write_text(path, json.dumps(doc, indent=2) + "\n")
    return path


def verdict_counts(results: Path) -> dict[str, dict[str, int]]:
    """Per claim group (Table 1, Table 2, …), how many claims hold: ``{holds: count}``.

    The groups are the verdict table's sections, in its order; a group whose stage was
    not run is left out.
    """
    from dualarm_cli.report import verdicts as v

    groups = {
        "Table 1": lambda root: v.fitness_rows(root, "table1"),
        "Table 2": lambda root: v.fitness_rows(root, "table2"),
        "readings of §3.2": v.readings_rows,
        "Figure 8 (control)": v.control_rows,
        "10 kg lift (transport)": v.transport_rows,
        "simulation speed": v.speed_rows,
        "beyond the paper": v.beyond_rows,
    }
    out: dict[str, dict[str, int]] = {}
    for name, rows in groups.items():
        counts: dict[str, int] = {}
        for row in rows(results):
            if row.holds != v.MISSING:
                word = row.holds.split(" ")[0]  # "yes (faster)" counts as yes
                counts[word] = counts.get(word, 0) + 1
        if counts:
            out[name] = counts
    return out
