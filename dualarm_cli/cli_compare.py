"""The ``dualarm compare`` command (registered by :mod:`.cli`): a run's tables against a
reference, exit 1 on a regression."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

TolerancesOpt = Annotated[
    Path | None,
    typer.Option(help="Tolerance YAML (default REFERENCE_DIR/tolerances.yaml)."),
]


def _console():
    from rich.console import Console

    from dualarm_cli.cli import out_console

    # not a terminal (CI logs, pipes): wide enough that each finding stays one line
    return out_console if out_console.is_terminal else Console(width=240)


def compare(
    run_dir: Annotated[Path, typer.Argument(help="Folder of the run to check.")],
    reference_dir: Annotated[Path, typer.Argument(help="Folder of reference tables.")],
    tolerances: TolerancesOpt = None,
    show_all: Annotated[
        bool, typer.Option("--all", help="Also list columns that moved within tolerance.")
    ] = False,
) -> None:
    """Compares every result table with a reference; exit 1 on a regression, 2 on bad input."""
    from dualarm_cli.cli import run_guarded
    from dualarm_cli.compare import compare_dirs, file_lines, render, shown, summary_line

    reports: list = []
    run_guarded(lambda: reports.append(compare_dirs(run_dir, reference_dir, tolerances)), True)
    report = reports[0]
    console = _console()
    if shown(report, show_all):
        console.print(render(report, show_all))
    for line in [*file_lines(report), summary_line(report)]:
        console.print(line, markup=False, highlight=False, soft_wrap=True)
    if report.regressed:
        raise typer.Exit(code=1)
