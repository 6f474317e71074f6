"""The ``dualarm compare`` and ``dualarm calibrate`` commands (registered by :mod:`.cli`).

``compare`` checks a run's tables against a reference (exit 1 on a regression);
``calibrate`` sets the reference's tolerance classes from perturbed re-runs.
"""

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

    from dualarm_cli.cli.guard import out_console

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
    from dualarm_cli.cli.guard import run_guarded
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


def calibrate(
    run_dirs: Annotated[
        list[Path], typer.Argument(help="Folders of perturbed re-runs (BLAS, CPU features, seeds).")
    ],
    reference: Annotated[Path, typer.Option(help="Folder of reference tables.")],
    factor: Annotated[
        float, typer.Option(help="Tolerance = factor × the largest spread measured (≥ 1).")
    ] = 3.0,
    out: Annotated[
        Path | None,
        typer.Option(help="File written (default: the tolerance file read).", show_default=False),
    ] = None,
    tolerances: TolerancesOpt = None,
    floor_rel: Annotated[float, typer.Option(help="Least rel written.")] = 1e-12,
    floor_abs: Annotated[float, typer.Option(help="Least abs written.")] = 1e-15,
) -> None:
    """Sets each tolerance class to factor × how far the re-runs moved from the reference."""
    from rich import box
    from rich.table import Table

    from dualarm_cli.cli.guard import run_guarded
    from dualarm_cli.compare.calibrate import calibrate as run

    results: list = []
    run_guarded(
        lambda: results.append(
            run(
                run_dirs,
                reference,
                factor=factor,
                out=out,
                tolerance_file=tolerances,
                floor_rel=floor_rel,
                floor_abs=floor_abs,
            )
        ),
        True,
    )
    cal = results[0]
    console = _console()
    table = Table(title=f"{cal.runs} run(s) vs reference {reference}", box=box.SIMPLE_HEAD)
    for name in ("class", "mode", "before", "after", "measured"):
        table.add_column(name, overflow="fold")
    for c in cal.classes:
        table.add_row(c.name, c.mode, c.before, c.after, c.measured)
    console.print(table)
    for line in [*cal.notes, f"wrote {cal.out}"]:
        console.print(line, markup=False, highlight=False, soft_wrap=True)
