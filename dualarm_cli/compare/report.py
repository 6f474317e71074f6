"""The findings of ``dualarm compare`` and their display.

A finding is one line of the compare table: a table, column and row (or key), the worst
value of those that moved, and how many more did. Tables present on one side only are
not table lines but one summary line each way (:func:`file_lines`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rich import box
from rich.table import Table

from dualarm_cli.compare.spread import Spread

#: Kinds of finding that fail the compare.
FAILING = frozenset(
    {"regression", "timing", "missing", "missing_file", "duplicate", "unreadable", "group"}
)


@dataclass(frozen=True)
class Finding:
    """One thing that moved; ``kind``: one of :data:`FAILING`, ``extra``, ``extra_file``
    or ``within`` (a move inside the tolerance)."""

    table: str
    column: str = ""
    row: str = ""
    reference: str = ""
    ours: str = ""
    difference: str = ""
    tolerance: str = ""
    kind: str = "regression"
    count: int = 1

    @property
    def failed(self) -> bool:
        return self.kind in FAILING


@dataclass
class CompareReport:
    """Every finding, what was compared, and the spread measured per (table, column)."""

    run_dir: Path
    reference_dir: Path
    findings: list[Finding] = field(default_factory=list)
    tables: int = 0
    values: int = 0
    spreads: dict[tuple[str, str], Spread] = field(default_factory=dict)

    @property
    def regressed(self) -> bool:
        return any(f.failed for f in self.findings)


STATUS = {
    "regression": "[red]FAIL[/]",
    "timing": "[red]FAIL (timing)[/]",
    "missing": "[red]FAIL (missing)[/]",
    "duplicate": "[red]FAIL (duplicate)[/]",
    "unreadable": "[red]FAIL (unreadable)[/]",
    "group": "[red]FAIL (group)[/]",
    "extra": "[yellow]extra[/]",
    "within": "[green]within[/]",
}
#: Longest row / key cell; the rest is cut (the table stays one line per finding).
ROW_WIDTH = 60
#: Table names a file summary line lists before ``(+N more)``.
LISTED_FILES = 3


def _cut(text: str, width: int) -> str:
    return text if len(text) <= width else text[: width - 1] + "…"


def render(report: CompareReport, show_within: bool = False) -> Table:
    """A rich table of the findings (within-tolerance moves only with ``show_within``).

    One line per table and column: its worst row and how many more rows moved. Tables on
    one side only are left to :func:`file_lines`.
    """
    table = Table(
        title=f"{report.run_dir} vs reference {report.reference_dir}", box=box.SIMPLE_HEAD
    )
    for name in ("table", "column", "row / key", "reference", "ours", "difference", "tolerance"):
        table.add_column(
            name, overflow="fold", max_width=ROW_WIDTH if name == "row / key" else None
        )
    table.add_column("status", no_wrap=True)
    for f in report.findings:
        if f.kind in ("missing_file", "extra_file") or (f.kind == "within" and not show_within):
            continue
        more = f" (+{f.count - 1} more)" if f.count > 1 else ""
        row = _cut(f.row, ROW_WIDTH - len(more)) + more
        cells = (f.table, f.column, row, f.reference, f.ours, f.difference, f.tolerance)
        table.add_row(*cells, STATUS[f.kind])
    return table


def shown(report: CompareReport, show_within: bool = False) -> bool:
    """Whether :func:`render` has a line to show."""
    return any(
        f.kind not in ("missing_file", "extra_file") and (show_within or f.kind != "within")
        for f in report.findings
    )


def _listed(names: list[str]) -> str:
    head = ", ".join(names[:LISTED_FILES])
    return head + (f", … (+{len(names) - LISTED_FILES} more)" if len(names) > LISTED_FILES else "")


def file_lines(report: CompareReport) -> list[str]:
    """One line each way for the tables present on one side only (none when there are none)."""
    lines = []
    missing = [f.table for f in report.findings if f.kind == "missing_file"]
    extra = [f.table for f in report.findings if f.kind == "extra_file"]
    if missing:
        lines.append(
            f"FAIL: {len(missing)} reference table(s) missing from the run: {_listed(missing)}"
        )
    if extra:
        lines.append(f"{len(extra)} extra file(s) in the run: {_listed(extra)}")
    return lines


def summary_line(report: CompareReport) -> str:
    """The verdict: regressions (or none), what was compared, what moved within tolerance."""
    within = sum(f.kind == "within" for f in report.findings)
    extra = sum(f.kind in ("extra", "extra_file") for f in report.findings)
    failed = sum(f.failed for f in report.findings)
    verdict = f"{failed} regression(s)" if failed else "no regression"
    return (
        f"{verdict}: {report.tables} tables, {report.values} values compared; "
        f"{within} column(s) moved within tolerance, {extra} extra"
    )
