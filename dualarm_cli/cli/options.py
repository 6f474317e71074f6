"""The options the ``dualarm`` commands share (typer annotations)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

ConfigOpt = Annotated[
    Path | None,
    typer.Option(
        "--config",
        "-c",
        help="Experiment YAML (default: the stage's file of the package's experiments/, "
        "see `dualarm config show STAGE`).",
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override any config key: dotted.key=value (repeatable)."),
]
OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="The folder this run writes, exactly (default: results/<stage>; optimize: "
        "results/optimize/<experiment.name>, e.g. results/optimize/table1).",
        show_default=False,
    ),
]
AllowReferenceOpt = Annotated[
    bool,
    typer.Option(
        "--allow-reference",
        help="Also write inside a reference folder (a folder named reference holding "
        "tolerances.yaml, e.g. results/reference), which is refused otherwise (default: off).",
    ),
]
QuietOpt = Annotated[
    bool, typer.Option("--quiet", "-q", help="No progress bars or summary (default: off).")
]
JobsOpt = Annotated[
    int | None,
    typer.Option(help="Sets experiment.jobs (default: the config's): local worker processes."),
]
SimJobsOpt = Annotated[
    int | None,
    typer.Option(
        help="Local worker processes for the simulations and figures (default: "
        "$DUALARM_SIM_JOBS or the cores)."
    ),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option(
        help="Dask scheduler address tcp://HOST:PORT (instead of local --jobs; default: none)."
    ),
]
NoCacheOpt = Annotated[
    bool,
    typer.Option(
        "--no-cache",
        help="Neither reuse nor store finished trials/runs (default: cache in "
        "$DUALARM_CACHE or results/.cache).",
    ),
]
