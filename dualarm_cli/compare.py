"""``dualarm compare``: every result table of a run against a reference, column by column.

Implements issue 6 item 3. Tables are the ``*.csv`` files under both folders (recursively,
hidden folders skipped), matched by relative path. A value passes when
``|ours − ref| ≤ abs + rel·|ref|`` (numbers; NaN equals NaN) or when it is equal (text).
Tolerances live beside the reference in ``tolerances.yaml``
(:mod:`dualarm_cli.config.tolerances`: per table and column glob, absolute and relative;
row keys; timing columns compared as ratios within an order of magnitude, or skipped).

A regression is a value out of tolerance, or a table, column or row of the reference
missing from the run; tables, columns or rows only in the run are reported, not failed.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from rich import box
from rich.table import Table

from dualarm_cli.config.tolerances import (
    TableRule,
    Tolerances,
    is_timing_column,
    load_tolerances,
)
from dualarm_cli.errors import DualarmError


@dataclass(frozen=True)
class Finding:
    """One thing that moved. ``kind``: regression, missing, extra, timing or within."""

    table: str
    column: str
    row: str
    reference: str
    ours: str
    difference: str
    tolerance: str
    kind: str
    count: int = 1

    @property
    def failed(self) -> bool:
        return self.kind in ("regression", "missing", "timing")


@dataclass
class CompareReport:
    """Every finding and what was compared."""

    run_dir: Path
    reference_dir: Path
    findings: list[Finding] = field(default_factory=list)
    tables: int = 0
    values: int = 0

    @property
    def regressed(self) -> bool:
        return any(f.failed for f in self.findings)


#: Folders of a results folder that hold no stage's tables.
NOT_STAGES = frozenset({"reference", "bench", "ci"})


def _tables(root: Path) -> dict[str, Path]:
    """The stage tables under ``root``: not hidden, not timings, not reference/bench/ci."""
    out = {}
    for p in sorted(root.rglob("*.csv")):
        rel = p.relative_to(root)
        if any(part.startswith(".") for part in rel.parts) or p.name == "timings.csv":
            continue
        if len(rel.parts) > 1 and rel.parts[0] in NOT_STAGES:
            continue
        out[rel.as_posix()] = p
    return out


def _read(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()


def _fmt(v: object) -> str:
    if isinstance(v, float | np.floating):
        return f"{float(v):.10g}"
    return "" if v is None else str(v)


def _row_labels(df: pd.DataFrame, key: tuple[str, ...] | None) -> list[str]:
    if key:
        return [
            ", ".join(f"{k}={_fmt(v)}" for k, v in zip(key, r, strict=True))
            for r in df[list(key)].itertuples(index=False)
        ]
    labels = [f"row {i + 1}" for i in range(len(df))]
    text = next((c for c in df.columns if not pd.api.types.is_numeric_dtype(df[c])), None)
    if text is None:
        return labels
    return [f"{lab} ({text}={v})" for lab, v in zip(labels, df[text].astype(str), strict=True)]


def _align(ref: pd.DataFrame, ours: pd.DataFrame, key, name: str, report: CompareReport):
    """Rows of both in matching order, with their labels; missing/extra rows reported."""
    if key:
        for df, where in ((ref, "reference"), (ours, "run")):
            absent = [k for k in key if k not in df.columns]
            if absent:
                if where == "reference":
                    raise DualarmError(f"{name}: key columns {absent} not in the reference table")
                report.findings.append(
                    Finding(name, ",".join(absent), "", "", "", "", "", "missing")
                )
                return None
        r_lab, o_lab = _row_labels(ref, key), _row_labels(ours, key)
        o_index = {lab: i for i, lab in enumerate(o_lab)}
        pairs = [(i, o_index[lab]) for i, lab in enumerate(r_lab) if lab in o_index]
        missing = [lab for lab in r_lab if lab not in o_index]
        extra = sorted(set(o_lab) - set(r_lab))
    else:
        n = min(len(ref), len(ours))
        r_lab = _row_labels(ref, None)
        pairs = [(i, i) for i in range(n)]
        missing, extra = r_lab[n:], _row_labels(ours, None)[n:]
    if missing:
        report.findings.append(
            Finding(name, "", missing[0], "", "", "", "", "missing", len(missing))
        )
    if extra:
        report.findings.append(Finding(name, "", extra[0], "", "", "", "", "extra", len(extra)))
    ri = [p[0] for p in pairs]
    oi = [p[1] for p in pairs]
    return (
        ref.iloc[ri].reset_index(drop=True),
        ours.iloc[oi].reset_index(drop=True),
        [r_lab[i] for i in ri],
    )


def _worst(report, name, col, labels, a, b, mask, score, diff, tol_text, kind) -> None:
    """Adds one finding for the rows in ``mask``: the one of highest ``score``, and a count."""
    rows = np.flatnonzero(mask)
    if len(rows):
        i = rows[np.argmax(score[rows])]
        report.findings.append(
            Finding(
                name, col, labels[i], _fmt(a[i]), _fmt(b[i]), diff[i], tol_text, kind, len(rows)
            )
        )


def _compare_column(
    name: str,
    col: str,
    r: pd.Series,
    o: pd.Series,
    labels: list[str],
    tol: Tolerances,
    rule: TableRule,
    report: CompareReport,
) -> None:
    """Compares one column of aligned rows and records what moved (module docstring rules)."""
    explicit = next((t for g, t in rule.columns.items() if fnmatch.fnmatchcase(col, g)), None)
    timing = explicit is None and is_timing_column(col, tol.timing.columns)
    if (explicit and explicit.skip) or (timing and tol.timing.mode == "skip") or len(r) == 0:
        return
    report.values += len(r)
    numeric = all(
        pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s) for s in (r, o)
    )
    if not numeric:
        a = r.astype(str).where(r.notna(), "").to_numpy()
        b = o.astype(str).where(o.notna(), "").to_numpy()
        changed = a != b
        order = -np.arange(len(a), dtype=float)  # first changed row
        _worst(
            report,
            name,
            col,
            labels,
            a,
            b,
            changed,
            order,
            ["changed"] * len(a),
            "equal",
            "regression",
        )
        return
    a, b = r.to_numpy(float), o.to_numpy(float)
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    with np.errstate(divide="ignore", invalid="ignore"):
        if timing:
            t = tol.timing
            small = (np.abs(a) < t.floor) & (np.abs(b) < t.floor)
            ratio = np.where(a != 0, b / a, np.inf)
            out = ~same & ~small & ~((ratio <= t.max_ratio) & (ratio >= 1 / t.max_ratio))
            score = np.nan_to_num(np.abs(np.log(np.abs(ratio))), nan=np.inf)
            diff = [f"×{x:.3g}" for x in ratio]
            tol_text = f"ratio in [1/{t.max_ratio:g}, {t.max_ratio:g}]"
            _worst(report, name, col, labels, a, b, out, score, diff, tol_text, "timing")
            return
        t = explicit or tol.default
        delta = np.abs(b - a)
        allowed = t.abs + t.rel * np.abs(a)
        out = ~same & ~(delta <= allowed)
        score = np.nan_to_num(delta / np.maximum(allowed, 1e-300), nan=np.inf)
    diff = [f"{x:+.3g}" for x in b - a]
    tol_text = f"{t.abs:g} + {t.rel:g}·|ref|"
    _worst(report, name, col, labels, a, b, out, score, diff, tol_text, "regression")
    _worst(report, name, col, labels, a, b, ~same & ~out, delta, diff, tol_text, "within")


def compare_dirs(
    run_dir: Path, reference_dir: Path, tolerance_file: Path | None = None
) -> CompareReport:
    """Compares every table of ``reference_dir`` with the same table of ``run_dir``.

    Raises:
        DualarmError: A folder is missing, the reference has no tables or an unreadable one.
        ConfigError: The tolerance file is unreadable or has an unknown key.
    """
    run_dir, reference_dir = Path(run_dir), Path(reference_dir)
    if not run_dir.is_dir():
        raise DualarmError(
            f"run folder not found: {run_dir} (make it with `make reproduce PROFILE=ci` or "
            f"`dualarm reproduce --profile ci --results {run_dir}`)"
        )
    if not reference_dir.is_dir():
        raise DualarmError(f"reference folder not found: {reference_dir}")
    tol = load_tolerances(reference_dir, tolerance_file)
    ref_tables, our_tables = _tables(reference_dir), _tables(run_dir)
    if not ref_tables:
        raise DualarmError(f"no tables (*.csv) under the reference folder {reference_dir}")
    report = CompareReport(run_dir, reference_dir)
    for name in sorted(set(our_tables) - set(ref_tables)):
        report.findings.append(Finding(name, "", "", "", "", "", "", "extra"))
    for name, ref_path in ref_tables.items():
        rule = tol.table_rule(name)
        if rule.skip:
            continue
        if name not in our_tables:
            report.findings.append(Finding(name, "", "", "", "", "", "", "missing"))
            continue
        try:
            ref = _read(ref_path)
        except (pd.errors.ParserError, UnicodeDecodeError, OSError) as exc:
            raise DualarmError(
                f"unreadable reference table {ref_path}: {exc}".splitlines()[0]
            ) from None
        try:
            ours = _read(our_tables[name])
        except (pd.errors.ParserError, UnicodeDecodeError, OSError) as exc:
            report.findings.append(Finding(name, "", "", "", str(exc)[:60], "", "", "missing"))
            continue
        report.tables += 1
        for col in ref.columns:
            if col not in ours.columns:
                report.findings.append(Finding(name, col, "", "", "", "", "", "missing"))
        for col in ours.columns:
            if col not in ref.columns:
                report.findings.append(Finding(name, col, "", "", "", "", "", "extra"))
        aligned = _align(ref, ours, rule.key, name, report)
        if aligned is None:
            continue
        r, o, labels = aligned
        for col in (c for c in ref.columns if c in ours.columns):
            _compare_column(name, col, r[col], o[col], labels, tol, rule, report)
    return report


STATUS = {
    "regression": "[red]FAIL[/]",
    "timing": "[red]FAIL (timing)[/]",
    "missing": "[red]FAIL (missing)[/]",
    "extra": "[yellow]extra[/]",
    "within": "[green]within[/]",
}


def render(report: CompareReport, show_within: bool = False) -> Table:
    """A rich table of the findings (within-tolerance moves only with ``show_within``).

    One line per table and column: its worst value, and how many more rows moved.
    """
    table = Table(
        title=f"{report.run_dir} vs reference {report.reference_dir}", box=box.SIMPLE_HEAD
    )
    for name in ("table", "column", "row / key", "reference", "ours", "difference", "tolerance"):
        table.add_column(name, overflow="fold")
    table.add_column("status", no_wrap=True)
    for f in report.findings:
        if f.kind == "within" and not show_within:
            continue
        more = f" (+{f.count - 1} more)" if f.count > 1 else ""
        row = (f.table, f.column, f.row + more, f.reference, f.ours, f.difference, f.tolerance)
        table.add_row(*row, STATUS[f.kind])
    return table


def summary_line(report: CompareReport) -> str:
    n = {k: sum(f.kind == k for f in report.findings) for k in ("within", "extra")}
    failed = sum(f.failed for f in report.findings)
    verdict = f"{failed} regression(s)" if failed else "no regression"
    return (
        f"{verdict}: {report.tables} tables, {report.values} values compared; "
        f"{n['within']} column(s) moved within tolerance, {n['extra']} extra"
    )
